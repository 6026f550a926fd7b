#include "server/process_stats.h"

#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <ctime>

#include <fstream>
#include <sstream>
#include <vector>

namespace specula::server {
namespace {

std::string readAll(const char* path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double bootTime() {  // the "btime" line of /proc/stat
  std::istringstream in(readAll("/proc/stat"));
  std::string key;
  double value = 0;
  while (in >> key) {
    if (key == "btime" && in >> value) return value;
    in.ignore(1 << 20, '\n');
  }
  return 0;
}

int countOpenFds() {
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return 0;
  int n = 0;
  while (const dirent* e = readdir(dir))
    if (e->d_name[0] != '.') ++n;
  closedir(dir);
  return n - 1;  // the directory's own descriptor
}

}  // namespace

bool parseProcStat(const std::string& stat, double ticksPerSecond, double pageBytes, double bootTimeSeconds,
                   ProcessStats& out) {
  // "pid (comm) state ppid ...": comm may hold spaces and parentheses, so fields start after the last ')'.
  const size_t close = stat.rfind(')');
  if (close == std::string::npos || ticksPerSecond <= 0) return false;
  std::istringstream in(stat.substr(close + 1));
  std::vector<std::string> f;  // f[0] is field 3 (state) of proc(5)
  for (std::string w; in >> w;) f.push_back(w);
  if (f.size() < 22) return false;
  try {
    const auto field = [&](int n) { return std::stod(f[size_t(n - 3)]); };  // n: proc(5)'s 1-based number
    out.cpuSeconds = (field(14) + field(15)) / ticksPerSecond;                // utime + stime
    out.startTimeSeconds = bootTimeSeconds + field(22) / ticksPerSecond;     // starttime
    out.virtualBytes = field(23);                                             // vsize
    out.residentBytes = field(24) * pageBytes;                                // rss, in pages
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

std::optional<ProcessStats> readProcessStats() {
  ProcessStats s;
  if (!parseProcStat(readAll("/proc/self/stat"), double(sysconf(_SC_CLK_TCK)), double(sysconf(_SC_PAGESIZE)),
                     bootTime(), s))
    return std::nullopt;
  // The kernel's exact CPU time rather than /proc's clock ticks (10 ms: a process that has served a
  // few requests would report 0).
  timespec cpu{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu) == 0) s.cpuSeconds = double(cpu.tv_sec) + cpu.tv_nsec * 1e-9;
  s.openFds = countOpenFds();
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) == 0) s.maxFds = double(limit.rlim_cur);
  return s;
}

}  // namespace specula::server
