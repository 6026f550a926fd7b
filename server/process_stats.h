#pragma once
// The server process's own figures, for the standard process_* metrics of Prometheus's client
// libraries: read from /proc/self/stat, /proc/stat (boot time), /proc/self/fd and getrlimit.
#include <optional>
#include <string>

namespace specula::server {

struct ProcessStats {
  double cpuSeconds = 0;        // user + system
  double residentBytes = 0;
  double virtualBytes = 0;
  double startTimeSeconds = 0;  // since the Unix epoch
  double openFds = 0;
  double maxFds = 0;            // the soft RLIMIT_NOFILE (RLIM_INFINITY as it is)
};

// Fills cpu, memory and start time from the text of /proc/<pid>/stat; false if it does not parse.
bool parseProcStat(const std::string& stat, double ticksPerSecond, double pageBytes, double bootTimeSeconds,
                   ProcessStats& out);

// nullopt when /proc is not readable (not Linux, or not mounted).
std::optional<ProcessStats> readProcessStats();

}  // namespace specula::server
