#include "server/metrics.h"

#include <cstdio>
#include <sstream>

namespace specula::server {
namespace {

constexpr api::JobState kStates[] = {api::JobState::Queued, api::JobState::Running, api::JobState::Succeeded,
                                     api::JobState::Failed, api::JobState::Canceled};

std::string escapeLabel(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

void header(std::ostringstream& o, const char* name, const char* type, const char* help) {
  o << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n';
}

}  // namespace

void Metrics::countRequest(const std::string& route, int status) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{route, status}];
}

void Metrics::addRender(const RenderStats& stats) {
  std::lock_guard<std::mutex> lock(mutex_);
  renderSeconds_ += stats.seconds;
  rays_ += stats.rays;
}

void Metrics::countStorageError() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++storageErrors_;
}

void Metrics::countFinished(api::JobState state) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++finished_[state];
}

std::string Metrics::exposition(const Gauges& g) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::ostringstream o;
  o.precision(12);
  header(o, "specula_jobs", "gauge", "Jobs the server holds, by state.");
  for (api::JobState s : kStates) {
    const auto it = g.jobs.find(s);
    o << "specula_jobs{state=\"" << api::jobStateName(s) << "\"} " << (it == g.jobs.end() ? 0 : it->second) << '\n';
  }
  header(o, "specula_queue_depth", "gauge", "Jobs waiting for a worker.");
  o << "specula_queue_depth " << g.queueDepth << '\n';
  header(o, "specula_jobs_running", "gauge", "Jobs being rendered.");
  o << "specula_jobs_running " << g.running << '\n';
  header(o, "specula_workers", "gauge", "Render workers (jobs rendered at the same time).");
  o << "specula_workers " << g.workers << '\n';
  header(o, "specula_jobs_finished_total", "counter", "Jobs that reached a final state since start, by state.");
  for (api::JobState s : kStates) {
    if (!api::isTerminal(s)) continue;
    const auto it = finished_.find(s);
    o << "specula_jobs_finished_total{state=\"" << api::jobStateName(s) << "\"} "
      << (it == finished_.end() ? 0 : it->second) << '\n';
  }
  header(o, "specula_render_seconds_total", "counter", "Wall seconds spent rendering.");
  o << "specula_render_seconds_total " << renderSeconds_ << '\n';
  header(o, "specula_rays_traced_total", "counter", "Rays traced (camera, secondary and shadow).");
  o << "specula_rays_traced_total " << rays_ << '\n';
  header(o, "specula_storage_errors_total", "counter", "Writes to --data-dir that failed (job kept in memory).");
  o << "specula_storage_errors_total " << storageErrors_ << '\n';
  header(o, "specula_http_requests_total", "counter", "HTTP requests answered, by route pattern and status.");
  for (const auto& [key, n] : requests_)
    o << "specula_http_requests_total{route=\"" << escapeLabel(key.first) << "\",status=\"" << key.second << "\"} " << n
      << '\n';
  return o.str();
}

}  // namespace specula::server
