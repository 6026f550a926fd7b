// `specula serve`: the HTTP render server, on its own (jobs in memory and --data-dir) or as a
// replica of a cluster (--cluster: jobs in PostgreSQL). SIGTERM or SIGINT drains it: new jobs get
// 503; on its own the waiting jobs are canceled and the running ones get --grace-seconds to finish
// (a second signal cuts that short) and are canceled after; a replica stops claiming, lets its
// pieces finish within the grace and hands the rest back to the cluster. Then the server stops
// and the process exits 0.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <thread>

#include <httplib.h>

#include "server/cli_args.h"
#include "server/commands.h"
#include "server/http_server.h"
#include "server/http_util.h"
#include "server/cluster/cluster_jobs.h"
#include "server/job_service.h"
#include "server/log_line.h"
#include "server/serve_config.h"

namespace specula::cli {

int runServe(int argc, char** argv) {
  for (int i = 2; i < argc; ++i)
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::fputs(serveUsage().c_str(), stdout);
      return 0;
    }
  ServeConfig config;
  try {
    config = loadServeConfig(argc, argv, 2);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "specula serve: %s\n%s", e.what(), serveUsage().c_str());
    return 2;
  }

  // Every thread started from here on inherits the mask: the signals reach only sigwait below.
  sigset_t stopSignals;
  sigemptyset(&stopSignals);
  sigaddset(&stopSignals, SIGTERM);
  sigaddset(&stopSignals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stopSignals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a client that hangs up must not kill the server
  std::signal(SIGXFSZ, SIG_IGN);  // a data dir over RLIMIT_FSIZE fails the write (EFBIG), not the process

  server::Metrics metrics;
  std::unique_ptr<server::JobBackend> jobs;
  if (config.clusterUrl.empty()) {
    try {
      server::ServiceSettings settings;
      settings.workers = config.workers;
      settings.queue = config.queue;
      settings.run = {config.threads, config.jobTimeLimitS, size_t(config.maxSceneMemoryMb) << 20};
      settings.keepFinishedS = config.keepFinishedS;
      settings.dataDir = config.dataDir;
      jobs = std::make_unique<server::JobService>(settings, metrics);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "specula serve: --data-dir: %s\n", e.what());
      return 2;
    }
  } else {
    try {
      cluster::ClusterServiceSettings settings;
      settings.queue = config.queue;
      cluster::WorkerSettings& w = settings.workers;
      w.workers = config.workers;
      w.run = {config.threads, config.jobTimeLimitS, size_t(config.maxSceneMemoryMb) << 20};
      w.load = server::http::sceneLoadOptions(config);
      w.keepFinishedS = config.keepFinishedS;
      w.cluster.url = config.clusterUrl;
      w.cluster.replicaId = cluster::newReplicaId();
      w.cluster.piecePixels = config.piecePixels;
      w.cluster.leaseS = config.leaseS;
      w.cluster.heartbeatS = std::max(0.2, config.leaseS / 5);
      w.cluster.maxAttempts = config.maxAttempts;
      jobs = std::make_unique<cluster::ClusterJobService>(settings, metrics);
    } catch (const std::exception& e) {
      server::writeLog("cannot join the cluster", {{"error", e.what()}});
      return 1;
    }
  }

  server::ConnectionLimits limits;
  limits.headTimeout = std::chrono::seconds(config.headTimeoutS);
  limits.bodyTimeout = std::chrono::seconds(config.bodyTimeoutS);
  limits.maxConnections = size_t(config.maxConnections);
  limits.warmThreads = size_t(config.httpThreads);
  server::GuardedServer svr(limits);
  server::RouteContext ctx{*jobs, metrics, config};
  server::configureServer(svr, ctx);
  int port = config.port;
  if (port == 0) port = svr.bind_to_any_port(config.host);
  else if (!svr.bind_to_port(config.host, port)) port = -1;
  if (port <= 0) {
    server::writeLog("cannot listen on " + config.host + ":" + std::to_string(config.port));
    return 1;
  }
  // From here on stderr is the server's log: JSON lines (server/log_line.h).
  server::writeLog("listening on http://" + config.host + ":" + std::to_string(port),
                   {{"host", config.host}, {"port", port}, {"config", describeConfig(config)}});
  std::thread http([&svr] { svr.listen_after_bind(); });

  int sig = 0;
  sigwait(&stopSignals, &sig);
  server::writeLog("draining: refusing new jobs", {{"signal", strsignal(sig)}, {"grace_s", config.graceS}});
  jobs->shutdown(config.graceS, [&stopSignals] {
    const timespec now{0, 0};
    return sigtimedwait(&stopSignals, nullptr, &now) > 0;  // a second signal: stop waiting
  });
  svr.stop();
  http.join();
  jobs.reset();
  server::writeLog("stopped");
  return 0;
}

}  // namespace specula::cli
