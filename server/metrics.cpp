#include "server/metrics.h"

#include <cstdio>
#include <optional>
#include <sstream>

#include "core/embree/embree_version.h"
#include "server/process_stats.h"
#include "specula_build_info.h"  // generated at configure time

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

std::string label(const char* name, const std::string& value) { return std::string(name) + "=\"" + escapeLabel(value) + '"'; }

// The standard names of Prometheus's client libraries (process collector).
void writeProcess(std::ostringstream& o) {
  const std::optional<ProcessStats> p = readProcessStats();
  if (!p) return;
  header(o, "process_cpu_seconds_total", "counter", "Total user and system CPU time spent in seconds.");
  o << "process_cpu_seconds_total " << p->cpuSeconds << '\n';
  header(o, "process_resident_memory_bytes", "gauge", "Resident memory size in bytes.");
  o << "process_resident_memory_bytes " << p->residentBytes << '\n';
  header(o, "process_virtual_memory_bytes", "gauge", "Virtual memory size in bytes.");
  o << "process_virtual_memory_bytes " << p->virtualBytes << '\n';
  header(o, "process_open_fds", "gauge", "Number of open file descriptors.");
  o << "process_open_fds " << p->openFds << '\n';
  header(o, "process_max_fds", "gauge", "Maximum number of open file descriptors.");
  o << "process_max_fds " << p->maxFds << '\n';
  header(o, "process_start_time_seconds", "gauge", "Start time of the process since unix epoch in seconds.");
  o << "process_start_time_seconds " << p->startTimeSeconds << '\n';
}

}  // namespace

const std::vector<double>& Metrics::requestBuckets() {
  static const std::vector<double> kBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1,
                                               0.25,   0.5,   1,      2.5,   5,    10,    30,   60};
  return kBuckets;
}

const std::vector<double>& Metrics::renderBuckets() {
  static const std::vector<double> kBuckets = {0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1,   2.5,  5,
                                               10,   30,    60,   120, 300,  600, 1800, 3600};
  return kBuckets;
}

void Metrics::countRequest(const std::string& route, const std::string& method, int status, double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{route, method, status}];
  auto it = requestSeconds_.find({route, method});
  if (it == requestSeconds_.end()) it = requestSeconds_.emplace(std::make_pair(route, method), Histogram(requestBuckets())).first;
  it->second.observe(seconds);
}

void Metrics::addRender(const RenderStats& stats) {
  std::lock_guard<std::mutex> lock(mutex_);
  renderSeconds_ += stats.seconds;
  rays_ += stats.rays;
  renderDurations_.observe(stats.seconds);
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
  if (const auto& c = g.cluster) {
    const std::pair<const char*, std::pair<uint64_t, const char*>> counters[] = {
        {"specula_cluster_pieces_claimed_total", {c->claimed, "Pieces this replica claimed."}},
        {"specula_cluster_pieces_retried_total", {c->retried, "Claims of a piece that had been claimed before."}},
        {"specula_cluster_lease_expiries_total", {c->leaseExpiries, "Claims taken over from an expired lease."}},
        {"specula_cluster_pieces_committed_total", {c->committed, "Pieces this replica rendered and committed."}},
        {"specula_cluster_commits_refused_stale_total",
         {c->refusedStale, "Commits refused because the claim had passed to another replica or the job ended."}},
        {"specula_cluster_merges_total", {c->merged, "Frames this replica merged from their pieces."}},
        {"specula_cluster_database_errors_total", {c->databaseErrors, "Failed calls to the cluster's database."}},
    };
    for (const auto& [name, value] : counters) {
      header(o, name, "counter", value.second);
      o << name << ' ' << value.first << '\n';
    }
    header(o, "specula_cluster_database_up", "gauge", "1 when the cluster's database answers this replica.");
    o << "specula_cluster_database_up " << (c->databaseReady ? 1 : 0) << '\n';
  }
  header(o, "specula_render_duration_seconds", "histogram", "Wall seconds per finished render.");
  renderDurations_.write(o, "specula_render_duration_seconds", "");
  header(o, "specula_http_requests_total", "counter", "HTTP requests answered, by route pattern, method and status.");
  for (const auto& [key, n] : requests_)
    o << "specula_http_requests_total{" << label("route", std::get<0>(key)) << ',' << label("method", std::get<1>(key))
      << ",status=\"" << std::get<2>(key) << "\"} " << n << '\n';
  header(o, "specula_http_request_duration_seconds", "histogram",
         "Seconds from routing a request to writing its response, by route pattern and method.");
  for (const auto& [key, h] : requestSeconds_)
    h.write(o, "specula_http_request_duration_seconds", label("route", key.first) + ',' + label("method", key.second));
  header(o, "specula_build_info", "gauge", "The version, commit and Embree version of this build; always 1.");
  o << "specula_build_info{" << label("version", kSpeculaVersion) << ',' << label("commit", kSpeculaCommit) << ','
    << label("embree_version", embreeVersion()) << "} 1\n";
  writeProcess(o);
  return o.str();
}

}  // namespace specula::server
