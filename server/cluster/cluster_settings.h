#pragma once
// The settings of one cluster replica (`specula serve --cluster URL`): where the database is, who
// this replica is in it, how frames are cut into pieces, and the timing of leases.
#include <cstdint>
#include <string>

namespace specula::cluster {

struct ClusterSettings {
  std::string url;        // postgresql://... (--cluster / SPECULA_CLUSTER_URL)
  std::string replicaId;  // unique per process: host, pid and random bits (newReplicaId)
  // Pixels per piece of a frame (--piece-pixels): 65536 is 256 tiles, a few seconds of work for
  // a 16-spp scene on one core; a frame no larger is one piece.
  int64_t piecePixels = 65536;
  double leaseS = 10;      // a claim expires this long after its last heartbeat (--lease-seconds)
  double heartbeatS = 2;   // how often a replica extends its claims and reports progress
  int maxAttempts = 4;     // a piece claimed more often than this fails its job (--max-attempts)
  double idlePollS = 0.1;  // how often an idle worker looks for work
  int httpConnections = 8;  // database connections the HTTP handlers share
};

std::string newReplicaId();

}  // namespace specula::cluster
