#include "server/serve_config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <thread>
#include <vector>

#include "server/cli_args.h"
#include "server/cluster/db/url_redaction.h"

namespace specula::cli {
namespace {

// Where a value came from, so an error names what the user typed.
struct Source {
  std::string name;  // "--workers" or "SPECULA_WORKERS"
  std::string text;
};

long long integerIn(const Source& s, long long lo, long long hi) {
  size_t used = 0;
  long long n = 0;
  try {
    n = std::stoll(s.text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.text.empty() || used != s.text.size() || n < lo || n > hi)
    throw UsageError(s.name + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got \"" + s.text + "\"");
  return n;
}

double secondsAtLeast(const Source& s, double lo, bool loExclusive) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s.text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.text.empty() || used != s.text.size() || !std::isfinite(v) || v < lo || (loExclusive && v == lo))
    throw UsageError(s.name + " must be a number of seconds " + (loExclusive ? "> " : ">= ") +
                     std::to_string(int(lo)) + ", got \"" + s.text + "\"");
  return v;
}

std::filesystem::path existingDir(const Source& s) {
  if (s.text.empty()) return {};
  std::error_code ec;
  if (!std::filesystem::is_directory(s.text, ec)) throw UsageError(s.name + ": no such directory \"" + s.text + "\"");
  return std::filesystem::absolute(s.text, ec);
}

std::string token(const Source& s) {
  for (unsigned char c : s.text)
    if (c <= ' ' || c >= 0x7f) throw UsageError(s.name + " must be printable ASCII without spaces");
  return s.text;
}

struct Option {
  const char* flag;
  const char* var;
  const char* help;
  void (*apply)(ServeConfig&, const Source&);
};

const Option kOptions[] = {
    {"--host", "SPECULA_HOST", "address to listen on (default 127.0.0.1)",
     [](ServeConfig& c, const Source& s) {
       if (s.text.empty()) throw UsageError(s.name + " must not be empty");
       c.host = s.text;
     }},
    {"--port", "SPECULA_PORT", "TCP port, 0 = any free one (default 8080)",
     [](ServeConfig& c, const Source& s) { c.port = int(integerIn(s, 0, 65535)); }},
    {"--workers", "SPECULA_WORKERS", "jobs rendered at the same time (default 1; a cluster replica may have 0: it serves the API only)",
     [](ServeConfig& c, const Source& s) { c.workers = int(integerIn(s, 0, 256)); }},
    {"--threads", "SPECULA_THREADS", "render threads per job (default hardware threads / workers)",
     [](ServeConfig& c, const Source& s) { c.threads = int(integerIn(s, 1, 1024)); }},
    {"--queue", "SPECULA_QUEUE", "jobs that may wait for a worker (default 16)",
     [](ServeConfig& c, const Source& s) { c.queue = int(integerIn(s, 0, 1'000'000)); }},
    {"--http-threads", "SPECULA_HTTP_THREADS", "connection threads kept ready; more start when all are busy (default 32)",
     [](ServeConfig& c, const Source& s) { c.httpThreads = int(integerIn(s, 2, 4096)); }},
    {"--max-connections", "SPECULA_MAX_CONNECTIONS", "connections served at once, one more gets 503 (default 512)",
     [](ServeConfig& c, const Source& s) { c.maxConnections = int(integerIn(s, 2, 65536)); }},
    {"--head-timeout-s", "SPECULA_HEAD_TIMEOUT_S", "seconds a request's head may take from its first byte (default 10)",
     [](ServeConfig& c, const Source& s) { c.headTimeoutS = int(integerIn(s, 1, 3600)); }},
    {"--body-timeout-s", "SPECULA_BODY_TIMEOUT_S", "seconds a request's body may take after its head (default 60)",
     [](ServeConfig& c, const Source& s) { c.bodyTimeoutS = int(integerIn(s, 1, 86400)); }},
    {"--max-body-bytes", "SPECULA_MAX_BODY_BYTES", "largest request body (default 16 MiB)",
     [](ServeConfig& c, const Source& s) { c.maxBodyBytes = size_t(integerIn(s, 1, 1LL << 34)); }},
    {"--max-pixels", "SPECULA_MAX_PIXELS", "largest width x height (default 4096 x 4096)",
     [](ServeConfig& c, const Source& s) { c.limits.maxPixels = integerIn(s, 1, 1LL << 30); }},
    {"--max-spp", "SPECULA_MAX_SPP", "largest render.spp (default 4096)",
     [](ServeConfig& c, const Source& s) { c.limits.maxSpp = int(integerIn(s, 1, 1 << 24)); }},
    {"--max-depth", "SPECULA_MAX_DEPTH", "largest render.max_depth (default 32)",
     [](ServeConfig& c, const Source& s) { c.limits.maxDepth = int(integerIn(s, 0, 1024)); }},
    {"--max-triangles", "SPECULA_MAX_TRIANGLES", "most triangles over all meshes (default 5000000)",
     [](ServeConfig& c, const Source& s) { c.limits.maxTriangles = integerIn(s, 0, 1LL << 32); }},
    {"--max-scene-memory-mb", "SPECULA_MAX_SCENE_MEMORY_MB", "MiB of Embree memory one scene may build with, 0 = no cap (default 0)",
     [](ServeConfig& c, const Source& s) { c.maxSceneMemoryMb = int(integerIn(s, 0, 1 << 20)); }},
    {"--job-time-limit", "SPECULA_JOB_TIME_LIMIT", "seconds a job may take before it fails, 0 = none (default 600)",
     [](ServeConfig& c, const Source& s) { c.jobTimeLimitS = secondsAtLeast(s, 0, false); }},
    {"--keep-finished", "SPECULA_KEEP_FINISHED", "seconds a finished job is kept (default 86400)",
     [](ServeConfig& c, const Source& s) { c.keepFinishedS = secondsAtLeast(s, 0, true); }},
    {"--grace-seconds", "SPECULA_GRACE_SECONDS", "on SIGTERM, seconds running jobs may finish (default 20)",
     [](ServeConfig& c, const Source& s) { c.graceS = secondsAtLeast(s, 0, false); }},
    {"--assets-dir", "SPECULA_ASSETS_DIR", "scene file references resolve here (default ./scenes if it exists)",
     [](ServeConfig& c, const Source& s) { c.assetsDir = existingDir(s); }},
    {"--data-dir", "SPECULA_DATA_DIR", "finished jobs persist here (default: memory only)",
     [](ServeConfig& c, const Source& s) { c.dataDir = std::filesystem::path(s.text); }},
    {"--api-token", "SPECULA_API_TOKEN", "require \"Authorization: Bearer TOKEN\" on /v1 (prefer the variable)",
     [](ServeConfig& c, const Source& s) { c.apiToken = token(s); }},
    {"--cors-origin", "SPECULA_CORS_ORIGIN", "value of Access-Control-Allow-Origin (default: no CORS)",
     [](ServeConfig& c, const Source& s) { c.corsOrigin = token(s); }},
    {"--cluster", "SPECULA_CLUSTER_URL", "cluster mode: share jobs with the replicas of this PostgreSQL URL",
     [](ServeConfig& c, const Source& s) {
       if (s.text.rfind("postgresql://", 0) != 0 && s.text.rfind("postgres://", 0) != 0)
         throw UsageError(s.name + " must be a postgresql:// URL");
       c.clusterUrl = s.text;
     }},
    {"--piece-pixels", "SPECULA_PIECE_PIXELS", "cluster: pixels per piece of a frame (default 65536)",
     [](ServeConfig& c, const Source& s) { c.piecePixels = integerIn(s, 256, 1LL << 30); }},
    {"--lease-seconds", "SPECULA_LEASE_SECONDS", "cluster: a claim on a piece expires this long after its last heartbeat (default 10)",
     [](ServeConfig& c, const Source& s) { c.leaseS = secondsAtLeast(s, 1, false); }},
    {"--max-attempts", "SPECULA_MAX_ATTEMPTS", "cluster: claims of one piece before its job fails (default 4)",
     [](ServeConfig& c, const Source& s) { c.maxAttempts = int(integerIn(s, 1, 100)); }},
};

}  // namespace

std::string serveUsage() {
  std::string u = "usage: specula serve [options]; each option also reads its environment variable\n";
  for (const Option& o : kOptions) {
    std::string left = std::string("  ") + o.flag + " / " + o.var;
    left.resize(std::max<size_t>(left.size() + 1, 48), ' ');
    u += left + o.help + "\n";
  }
  return u;
}

ServeConfig loadServeConfig(int argc, char** argv, int first, const EnvLookup& env) {
  std::vector<std::string> flags;
  for (const Option& o : kOptions) flags.push_back(o.flag);
  const Args args(argc, argv, first, flags, {});
  if (!args.positional().empty()) throw UsageError("unexpected argument \"" + args.positional().front() + "\"");
  const EnvLookup getenv = env ? env : [](const char* name) -> const char* { return std::getenv(name); };

  ServeConfig config;
  bool assetsGiven = false;
  for (const Option& o : kOptions) {
    std::optional<Source> source;
    if (auto v = args.value(o.flag)) source = Source{o.flag, *v};
    else if (const char* e = getenv(o.var); e && *e) source = Source{o.var, e};  // empty = unset
    if (!source) continue;
    o.apply(config, *source);
    if (std::string(o.flag) == "--assets-dir") assetsGiven = true;
  }
  if (!assetsGiven) {
    std::error_code ec;
    if (std::filesystem::is_directory("scenes", ec)) config.assetsDir = std::filesystem::absolute("scenes", ec);
  }
  if (!config.clusterUrl.empty() && !config.dataDir.empty())
    throw UsageError("--data-dir and --cluster exclude each other: a cluster keeps its jobs in the database");
  if (config.workers == 0 && config.clusterUrl.empty())
    throw UsageError("--workers 0 is for a cluster replica that only serves the API (--cluster)");
  if (config.threads == 0)
    config.threads = std::max(1, int(std::thread::hardware_concurrency()) / std::max(1, config.workers));
  return config;
}

std::string describeConfig(const ServeConfig& c) {
  auto or_ = [](const std::filesystem::path& p, const char* none) { return p.empty() ? std::string(none) : p.string(); };
  return "workers " + std::to_string(c.workers) + " x " + std::to_string(c.threads) + " threads, queue " +
         std::to_string(c.queue) + ", max " + std::to_string(c.limits.maxPixels) + " pixels / " +
         std::to_string(c.limits.maxSpp) + " spp" +
         (c.maxSceneMemoryMb > 0 ? ", scene memory " + std::to_string(c.maxSceneMemoryMb) + " MiB" : std::string()) +
         ", job time limit " +
         (c.jobTimeLimitS > 0 ? std::to_string(int(c.jobTimeLimitS)) + " s" : std::string("none")) +
         ", assets " + or_(c.assetsDir, "(none)") + ", data " + or_(c.dataDir, "(memory only)") + ", auth " +
         (c.apiToken.empty() ? "off" : "on") + (c.corsOrigin.empty() ? "" : ", CORS " + c.corsOrigin) +
         (c.clusterUrl.empty() ? "" : ", cluster " + cluster::redactUrl(c.clusterUrl) + ", pieces of " +
                                          std::to_string(c.piecePixels) + " pixels");
}

}  // namespace specula::cli
