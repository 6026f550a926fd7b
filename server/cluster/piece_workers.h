#pragma once
// The rendering side of a cluster replica: `workers` threads that each claim a piece of some job
// from the database (FOR UPDATE SKIP LOCKED, oldest job first, merges before renders), render it
// and commit its film data fenced by the claim's epoch; and one heartbeat thread that extends the
// claims in flight, reports their progress, and stops a piece whose job was canceled, removed or
// timed out, or whose claim another replica has taken over (a paused replica's late commit is
// refused by the epoch). The commit that completes a job's set makes its merge claimable; a merge
// copies the regions into one film in piece order, encodes the image and ends the job.
//
// A database that goes away stops nothing but the claiming: a piece in flight goes on rendering,
// its commit is retried until it succeeds or the claim is surely lost.
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "api/scene_loader.h"
#include "core/render/render_eta.h"
#include "core/render/renderer.h"
#include "server/cluster/cluster_counters.h"
#include "server/cluster/cluster_settings.h"
#include "server/cluster/db/pg.h"
#include "server/job_runner.h"
#include "server/metrics.h"

namespace specula::cluster {

struct WorkerSettings {
  ClusterSettings cluster;
  int workers = 1;
  server::RunSettings run;     // render threads, the server's job time limit, the scene memory cap
  api::LoadOptions load;       // the limits scenes were accepted under (files come from the database)
  double keepFinishedS = 86400;
};

class PieceWorkers {
 public:
  PieceWorkers(WorkerSettings settings, server::Metrics& metrics, ClusterCounters& counters);
  ~PieceWorkers();  // stops claiming, cancels and releases what is in flight, joins

  int inFlight() const;  // pieces rendering or merging here now
  // Stops claiming; waits for the pieces in flight until `graceS` has passed or hurry() says so;
  // then cancels the rest and hands their claims back (another replica takes them at once).
  void drain(double graceS, const std::function<bool()>& hurry);

 private:
  struct Claim {
    std::string jobId;
    int idx = 0;
    std::string kind;  // "render" | "merge"
    int64_t epoch = 0;
    int attempts = 0;
    TileRect rect{0, 0, 0, 0};
    bool expired = false;  // taken over from a claim whose lease had run out
  };
  // A piece being worked on here, as the heartbeat sees it.
  struct Active {
    Claim claim;
    std::atomic<bool> cancel{false};
    std::atomic<bool> lost{false};  // the claim is no longer ours (or the job ended): do not commit
    std::mutex mutex;
    RenderProgress progress;
    std::optional<RenderEta> eta;
    RenderForecast forecast;
  };
  struct Prepared;  // a job's scene, parsed and built, shared by the pieces of that job

  void workLoop(int index);
  std::optional<Claim> claim(PgConnection& conn);
  void renderPiece(PgConnection& conn, const std::shared_ptr<Active>& active);
  void mergePieces(PgConnection& conn, const std::shared_ptr<Active>& active);
  std::shared_ptr<const Prepared> prepared(PgConnection& conn, const std::string& jobId);
  // Runs fn in a transaction on `conn`, reconnecting and retrying while the database is away,
  // until `until` (steady clock); false when it never got through.
  bool persist(PgConnection& conn, const std::function<void(PgConnection&)>& fn, std::chrono::steady_clock::time_point until);
  // Runs a fenced commit (body: false when the database refuses it as stale) through persist();
  // true when it went in; logs and counts the other outcomes.
  bool commitFenced(PgConnection& conn, const Claim& c, const char* what, const std::function<bool(PgConnection&)>& body);
  void fail(PgConnection& conn, const Claim& c, const std::string& reason, const std::string& message);
  void release(PgConnection& conn, const Claim& c);
  void heartbeatLoop();
  void beat(PgConnection& conn);
  void housekeeping(PgConnection& conn);
  bool sleepFor(double seconds);  // false when stopping
  std::unique_ptr<PgConnection> connect();

  const WorkerSettings settings_;
  server::Metrics& metrics_;
  ClusterCounters& counters_;
  std::atomic<bool> claiming_{true};
  std::atomic<bool> stopping_{false};
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, std::shared_ptr<Active>> active_;  // key: job id / piece index
  std::map<std::string, std::shared_ptr<const Prepared>> scenes_;  // the latest few jobs' scenes
  std::vector<std::string> sceneOrder_;
  std::vector<std::thread> threads_;
  std::thread heartbeat_;
};

}  // namespace specula::cluster
