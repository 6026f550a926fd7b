// `specula serve`: the HTTP render server. SIGTERM or SIGINT drains it: new jobs get 503, the
// waiting ones are canceled, the running ones get --grace-seconds to finish (a second signal cuts
// that short) and are canceled after; then the server stops and the process exits 0.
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
  std::unique_ptr<server::JobService> jobs;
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

  httplib::Server svr;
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
