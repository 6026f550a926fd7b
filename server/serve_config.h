#pragma once
// Settings of `specula serve`, with their defaults, filled in one place from flags and SPECULA_*
// environment variables (a flag overrides its variable; an empty variable counts as unset). A bad
// value is a UsageError naming the flag or the variable; the caller exits with code 2.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "api/scene_loader.h"

namespace specula::cli {

struct ServeConfig {
  std::string host = "127.0.0.1";     // --host / SPECULA_HOST (0.0.0.0 to listen on every interface)
  int port = 8080;                     // --port / SPECULA_PORT; 0 picks a free port (printed at startup)
  int workers = 1;                     // --workers: jobs rendered at the same time
  int threads = 0;                     // --threads: render threads per job; 0 = hardware threads / workers
  int queue = 16;                      // --queue: jobs that may wait beyond the `workers` running ones
  int httpThreads = 32;                // --http-threads: connection threads kept ready (more start when all are busy)
  int maxConnections = 512;            // --max-connections: connections served at once; one more gets 503
  int headTimeoutS = 10;               // --head-timeout-s: a request's head, from its first byte
  int bodyTimeoutS = 60;               // --body-timeout-s: a request's body, from its head's end
  std::size_t maxBodyBytes = 16u << 20;  // --max-body-bytes
  api::LoadLimits limits = defaultLimits();  // --max-pixels, --max-spp, --max-depth, --max-triangles
  int maxSceneMemoryMb = 0;            // --max-scene-memory-mb: Embree memory per scene build; 0 = no cap
  double jobTimeLimitS = 600;          // --job-time-limit: hard cap per job; 0 = none
  double keepFinishedS = 24 * 3600;    // --keep-finished: finished jobs are forgotten after this
  double graceS = 20;                  // --grace-seconds: SIGTERM lets running jobs finish this long
  std::filesystem::path assetsDir;     // --assets-dir: scene file references resolve here; empty = none allowed
  std::filesystem::path dataDir;       // --data-dir: finished jobs persist here; empty = memory only
  std::string apiToken;                // --api-token / SPECULA_API_TOKEN: empty = no authentication
  std::string corsOrigin;              // --cors-origin: Access-Control-Allow-Origin; empty = no CORS headers
  // Cluster mode (docs/cluster.md): replicas sharing one PostgreSQL; empty = one process on its own.
  std::string clusterUrl;              // --cluster / SPECULA_CLUSTER_URL: postgresql://...
  long long piecePixels = 65536;       // --piece-pixels: pixels per piece of a frame
  double leaseS = 10;                  // --lease-seconds: a claim on a piece lasts this long without a heartbeat
  int maxAttempts = 4;                 // --max-attempts: claims of one piece before its job fails

  static api::LoadLimits defaultLimits() {
    api::LoadLimits l;
    l.maxPixels = 4096LL * 4096;
    l.maxSpp = 4096;
    l.maxDepth = 32;
    l.maxTriangles = 5'000'000;
    return l;
  }
};

using EnvLookup = std::function<const char*(const char*)>;

// argv[first..] are the flags. `env` defaults to std::getenv.
ServeConfig loadServeConfig(int argc, char** argv, int first, const EnvLookup& env = nullptr);
std::string serveUsage();
std::string describeConfig(const ServeConfig& config);  // one startup line; the token is redacted

}  // namespace specula::cli
