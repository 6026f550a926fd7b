#pragma once
// The fixture of the cluster's end-to-end tests: a throwaway PostgreSQL for the suite
// (cluster/postgres_suite.h), a fresh database for each test, and replicas of `specula serve
// --cluster` on it (each with one render thread and a 2 s lease, so that failover is quick).
// Known answers come from `specula render` of the same scene on one machine.
#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "cluster/postgres_suite.h"
#include "server/server_process.h"

namespace specula::test {

inline constexpr double kLeaseS = 2;

class ReplicaCluster : public PostgresSuite {
 protected:
  void SetUp() override;

  // A replica of this test's database; `extra` flags after the defaults.
  std::unique_ptr<ServerProcess> replica(const std::vector<std::string>& extra = {});
  std::vector<std::unique_ptr<ServerProcess>> replicas(int n, const std::vector<std::string>& extra = {});
  cluster::PgConnection db() const { return cluster::PgConnection::open(url_, 10); }
  const std::string& url() const { return url_; }

 private:
  std::string url_;
};

// A bundled scene (scenes/NAME) with its sample count lowered and, if given, its format set.
std::string bundledScene(const std::string& name, int spp, const std::string& format = "");
// `specula render` of `scene` on this machine with the bundled scenes as the asset folder: the
// image's bytes (the known answer).
std::string oneNodeRender(const std::string& scene, const std::string& format = "png");
// The process id inside a replica id (host-pid-random), or -1.
pid_t replicaPid(const std::string& replicaId);
// A counter or gauge of the replica's /metrics, or -1 when absent.
double metric(const ServerProcess& replica, const std::string& name);

}  // namespace specula::test
