#include "server/log_line.h"

#include <cstdio>
#include <ctime>

namespace specula::server {

std::string rfc3339Utc(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  const auto ms = duration_cast<milliseconds>(t.time_since_epoch()).count();
  const long long secs = ms >= 0 ? ms / 1000 : (ms - 999) / 1000;  // floor, for times before 1970
  const std::time_t tt = std::time_t(secs);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[96];  // room for any int the format could print
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, int(ms - secs * 1000));
  return buf;
}

std::string logLine(std::chrono::system_clock::time_point t, const std::string& msg, const nlohmann::ordered_json& fields) {
  nlohmann::ordered_json line;
  line["ts"] = rfc3339Utc(t);
  line["msg"] = msg;
  if (fields.is_object())
    for (const auto& [key, value] : fields.items()) line[key] = value;
  // Client bytes (a path, a header) need not be UTF-8: replace rather than throw.
  return line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void writeLog(const std::string& msg, const nlohmann::ordered_json& fields) {
  const std::string line = logLine(std::chrono::system_clock::now(), msg, fields) + "\n";
  std::fwrite(line.data(), 1, line.size(), stderr);
}

}  // namespace specula::server
