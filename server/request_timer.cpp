#include "server/request_timer.h"

#include <chrono>
#include <optional>

namespace specula::server {
namespace {

thread_local std::optional<std::chrono::steady_clock::time_point> requestStart;

}  // namespace

void markRequestStart() { requestStart = std::chrono::steady_clock::now(); }

double takeRequestSeconds() {
  if (!requestStart) return 0;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - *requestStart).count();
  requestStart.reset();
  return s;
}

}  // namespace specula::server
