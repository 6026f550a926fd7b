// `specula healthcheck`: GET /healthz (or --path) of a running server; exit 0 when it answers 200.
// Meant for container HEALTHCHECKs; host and port default to SPECULA_HOST / SPECULA_PORT.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <httplib.h>

#include "server/cli_args.h"
#include "server/commands.h"

namespace specula::cli {
namespace {

constexpr const char* kUsage =
    "usage: specula healthcheck [--host H] [--port P] [--path /healthz] [--timeout SECONDS]\n";

std::string envOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

}  // namespace

int runHealthcheck(int argc, char** argv) {
  try {
    const Args args(argc, argv, 2, {"--host", "--port", "--path", "--timeout"}, {});
    if (!args.positional().empty()) throw UsageError("unexpected argument \"" + args.positional().front() + "\"");
    std::string host = args.value("--host").value_or(envOr("SPECULA_HOST", "127.0.0.1"));
    if (host == "0.0.0.0") host = "127.0.0.1";  // a listen-everywhere address is not one to connect to
    if (host == "::") host = "::1";
    long long port = 8080;
    if (auto p = args.integer("--port", 1, 65535)) port = *p;
    else if (const std::string e = envOr("SPECULA_PORT", ""); !e.empty()) port = std::atoll(e.c_str());
    if (port < 1 || port > 65535) throw UsageError("SPECULA_PORT must be in [1, 65535]");
    const std::string path = args.value("--path").value_or("/healthz");
    const long long timeout = args.integer("--timeout", 1, 3600).value_or(5);

    httplib::Client client(host, int(port));
    client.set_connection_timeout(time_t(timeout));
    client.set_read_timeout(time_t(timeout));
    const auto res = client.Get(path);
    if (!res) {
      std::fprintf(stderr, "specula healthcheck: %s:%lld: %s\n", host.c_str(), port, httplib::to_string(res.error()).c_str());
      return 1;
    }
    if (res->status != 200) {
      std::fprintf(stderr, "specula healthcheck: %s answered %d\n", path.c_str(), res->status);
      return 1;
    }
    std::printf("ok\n");
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "specula healthcheck: %s\n%s", e.what(), kUsage);
    return 2;
  }
}

}  // namespace specula::cli
