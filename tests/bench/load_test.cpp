// The load run of tests/server/load_test.cpp with any settings, printing the figures:
//   load_test [--seconds S] [--connections N] [--workers W] [--queue Q] [--in-flight K]
//             [--cancel F] [--size PX] [--spp N] [--rss-limit-mb M]
// Exit code 0 when every guarantee held, 1 otherwise (each violation is printed).
#include <cstdio>
#include <cstring>
#include <string>

#include "server/load_client.h"

int main(int argc, char** argv) {
  specula::test::LoadSettings s;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "load_test: %s needs a value\n", flag.c_str());
      return 2;
    }
    const char* v = argv[++i];
    if (flag == "--seconds") s.seconds = std::stod(v);
    else if (flag == "--connections") s.connections = std::stoi(v);
    else if (flag == "--workers") s.workers = std::stoi(v);
    else if (flag == "--queue") s.queue = std::stoi(v);
    else if (flag == "--in-flight") s.inFlightPerConnection = std::stoi(v);
    else if (flag == "--cancel") s.cancelFraction = std::stod(v);
    else if (flag == "--size") s.size = std::stoi(v);
    else if (flag == "--spp") s.spp = std::stoi(v);
    else if (flag == "--rss-limit-mb") s.rssLimitMb = std::stod(v);
    else {
      std::fprintf(stderr, "load_test: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  std::printf("load_test: %d connections x %d in flight, %d workers + queue %d, %dx%d at %d spp, %.0f%% canceled, %g s\n",
              s.connections, s.inFlightPerConnection, s.workers, s.queue, s.size, s.size, s.spp,
              100 * s.cancelFraction, s.seconds);
  const specula::test::LoadReport r = specula::test::runLoad(s);
  for (const std::string& v : r.violations) std::printf("VIOLATION: %s\n", v.c_str());
  std::printf("%s\n", r.summary().c_str());
  return r.violations.empty() ? 0 : 1;
}
