#pragma once
// The jobs of a cluster replica (`specula serve --cluster URL`): every route's answer comes from
// the shared PostgreSQL, so any replica answers for any job and none keeps state a client depends
// on. A submission is checked here (the scene parsed with this replica's files), cut into pieces
// (core/render/piece_plan.h; one piece for target_error and time_limit_s, whose stopping rule
// needs the whole image) and written with its files in one transaction, which also holds the
// cluster-wide queue bound and Idempotency-Key under an advisory lock. Rendering is the piece
// workers' (piece_workers.h), which this replica runs too.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "server/cluster/cluster_counters.h"
#include "server/cluster/cluster_settings.h"
#include "server/cluster/db_pool.h"
#include "server/cluster/piece_workers.h"
#include "server/job_backend.h"

namespace specula::cluster {

struct ClusterServiceSettings {
  WorkerSettings workers;
  int queue = 16;  // jobs that may wait cluster-wide before a submission gets 429
};

class ClusterJobService : public server::JobBackend {
 public:
  // Connects, migrates the schema (waiting for a database that is not up yet, up to
  // startupWaitS), starts the workers. Throws when the database stays out of reach or its schema
  // is newer than this replica.
  ClusterJobService(ClusterServiceSettings settings, server::Metrics& metrics, double startupWaitS = 30);
  ~ClusterJobService() override;

  Submission submit(server::SceneSubmission scene, server::JobOrigin origin) override;
  std::optional<api::JobStatus> status(const std::string& id) const override;
  std::vector<api::JobStatus> list() const override;
  Cancel cancel(const std::string& id, server::CancelReason why) override;
  bool remove(const std::string& id) override;
  server::ImageBytes image(const std::string& id) const override;
  std::optional<Preview> preview(const std::string& id, ImageFormat format) const override;
  bool waitFinished(const std::string& id, std::chrono::milliseconds timeout) const override;
  bool accepting() const override { return accepting_; }
  bool ready(std::string& why) const override;
  int retryAfterSeconds() const override;
  server::Metrics::Gauges gauges() const override;
  // Stops accepting and claiming, lets the pieces in flight finish within the grace, hands the
  // others back to the cluster: no job is canceled because one replica stops.
  void shutdown(double graceS, const std::function<bool()>& hurry = nullptr) override;

 private:
  void probeLoop();

  const ClusterServiceSettings settings_;
  server::Metrics& metrics_;
  ClusterCounters counters_;
  mutable DbPool pool_;
  std::atomic<bool> accepting_{true};
  std::atomic<bool> ready_{false};
  std::atomic<bool> stopping_{false};
  mutable std::mutex whyMutex_;
  std::string why_;
  std::unique_ptr<PieceWorkers> workers_;
  std::thread probe_;
};

}  // namespace specula::cluster
