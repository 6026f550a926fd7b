// `specula healthcheck [URL]`: GET /livez (or the URL's path, or --path) of a running server; exit 0
// when it answers 200. Meant for container HEALTHCHECKs; without a URL, host and port default to
// SPECULA_HOST / SPECULA_PORT.
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include <httplib.h>

#include "server/cli_args.h"
#include "server/commands.h"

namespace specula::cli {
namespace {

constexpr const char* kUsage =
    "usage: specula healthcheck [http://HOST:PORT[/PATH]] [--host H] [--port P] [--path /livez] [--timeout SECONDS]\n";

struct Target {
  std::string host;
  long long port = 8080;
  std::string path;
};

// http://host[:port][/path] (the scheme may be left out; [v6] hosts in brackets).
Target parseUrl(std::string url) {
  Target t;
  if (url.rfind("http://", 0) == 0) url = url.substr(7);
  else if (url.find("://") != std::string::npos) throw UsageError("only http:// URLs are supported, got \"" + url + "\"");
  const size_t slash = url.find('/');
  if (slash != std::string::npos) {
    t.path = url.substr(slash);
    url = url.substr(0, slash);
  }
  const size_t colon = url.rfind(':');
  const size_t bracket = url.rfind(']');
  if (colon != std::string::npos && (bracket == std::string::npos || colon > bracket)) {
    const std::string port = url.substr(colon + 1);
    char* end = nullptr;
    t.port = std::strtoll(port.c_str(), &end, 10);
    if (port.empty() || *end || t.port < 1 || t.port > 65535) throw UsageError("bad port in URL: \"" + port + "\"");
    url = url.substr(0, colon);
  }
  if (url.size() > 2 && url.front() == '[' && url.back() == ']') url = url.substr(1, url.size() - 2);
  if (url.empty()) throw UsageError("URL has no host");
  t.host = url;
  return t;
}

std::string envOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

}  // namespace

int runHealthcheck(int argc, char** argv) {
  try {
    const Args args(argc, argv, 2, {"--host", "--port", "--path", "--timeout"}, {});
    if (args.positional().size() > 1) throw UsageError("unexpected argument \"" + args.positional()[1] + "\"");
    std::optional<Target> url;
    if (!args.positional().empty()) url = parseUrl(args.positional().front());
    std::string host = url ? url->host : args.value("--host").value_or(envOr("SPECULA_HOST", "127.0.0.1"));
    if (host == "0.0.0.0") host = "127.0.0.1";  // a listen-everywhere address is not one to connect to
    if (host == "::") host = "::1";
    long long port = 8080;
    if (url) port = url->port;
    else if (auto p = args.integer("--port", 1, 65535)) port = *p;
    else if (const std::string e = envOr("SPECULA_PORT", ""); !e.empty()) port = std::atoll(e.c_str());
    if (port < 1 || port > 65535) throw UsageError("SPECULA_PORT must be in [1, 65535]");
    const std::string path = url && !url->path.empty() ? url->path : args.value("--path").value_or("/livez");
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
