#pragma once
// What a cluster replica counts for /metrics (specula_cluster_* in server/metrics.cpp): pieces it
// claimed (and of those, claims of a piece tried before, and takeovers of an expired lease),
// pieces it committed, commits the database refused as stale (the claim had passed to another
// replica), merges, and database errors.
#include <atomic>
#include <cstdint>

namespace specula::cluster {

struct ClusterCounters {
  std::atomic<uint64_t> claimed{0}, retried{0}, leaseExpiries{0}, committed{0}, refusedStale{0}, merged{0},
      databaseErrors{0};
};

}  // namespace specula::cluster
