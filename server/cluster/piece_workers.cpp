#include "server/cluster/piece_workers.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "core/embree/embree_errors.h"
#include "core/image/image_io.h"
#include "core/render/error_estimate.h"
#include "core/render/film_region.h"
#include "core/scene/prepared_scene.h"
#include "server/body_digest.h"
#include "server/cluster/job_rows.h"
#include "server/cluster/scene_store.h"
#include "server/cluster/session_limits.h"
#include "server/log_line.h"

namespace specula::cluster {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kTile = 16;         // the renderer's tile size: pieces are cut on this grid
constexpr size_t kSceneCache = 2;  // jobs whose built scene a replica keeps

std::string key(const std::string& jobId, int idx) { return jobId + "/" + std::to_string(idx); }

Clock::time_point after(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

void log(const std::string& what, const std::string& jobId, int idx, const std::string& detail = "") {
  nlohmann::json fields = {{"job_id", jobId}, {"piece", idx}};
  if (!detail.empty()) fields["detail"] = detail;
  server::writeLog(what, fields);
}

}  // namespace

struct PieceWorkers::Prepared {
  SceneDesc desc;
  std::unique_ptr<PreparedScene> scene;
};

PieceWorkers::PieceWorkers(WorkerSettings settings, server::Metrics& metrics, ClusterCounters& counters)
    : settings_(std::move(settings)), metrics_(metrics), counters_(counters) {
  for (int i = 0; i < settings_.workers; ++i) threads_.emplace_back([this, i] { workLoop(i); });
  heartbeat_ = std::thread([this] { heartbeatLoop(); });
}

PieceWorkers::~PieceWorkers() { drain(0, nullptr); }

int PieceWorkers::inFlight() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return int(active_.size());
}

bool PieceWorkers::sleepFor(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_until(lock, after(seconds), [&] { return stopping_.load() || !claiming_.load(); });
  return claiming_ && !stopping_;
}

std::unique_ptr<PgConnection> PieceWorkers::connect() {
  try {
    auto conn = std::make_unique<PgConnection>(PgConnection::open(settings_.cluster.url, 3));
    setSessionLimits(*conn, settings_.cluster.leaseS);
    return conn;
  } catch (const PgError&) {
    ++counters_.databaseErrors;
    return nullptr;
  }
}

void PieceWorkers::workLoop(int) {
  std::unique_ptr<PgConnection> conn;
  double backoff = 0.1;
  while (claiming_ && !stopping_) {
    if (!conn || !conn->ok()) {
      conn = connect();
      if (!conn) {
        sleepFor(backoff);
        backoff = std::min(backoff * 2, 2.0);
        continue;
      }
    }
    std::optional<Claim> c;
    try {
      c = claim(*conn);
    } catch (const PgError& e) {
      ++counters_.databaseErrors;
      if (e.connectionLost()) conn.reset();
      else server::writeLog("cluster: claiming failed", {{"error", e.what()}});
      sleepFor(backoff);
      backoff = std::min(backoff * 2, 2.0);
      continue;
    } catch (const std::exception& e) {
      server::writeLog("cluster: claiming failed", {{"error", e.what()}});
      sleepFor(backoff);
      backoff = std::min(backoff * 2, 2.0);
      continue;
    }
    backoff = 0.1;
    if (!c) {
      sleepFor(settings_.cluster.idlePollS);
      continue;
    }
    auto active = std::make_shared<Active>();
    active->claim = *c;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_[key(c->jobId, c->idx)] = active;
    }
    try {
      if (c->kind == "merge") mergePieces(*conn, active);
      else renderPiece(*conn, active);
    } catch (const std::exception& e) {
      // A database error that is not a lost connection, after the transaction's own retries:
      // the claim is left to expire, and another attempt (here or elsewhere) takes the piece.
      ++counters_.databaseErrors;
      log("cluster: piece abandoned", c->jobId, c->idx, e.what());
      if (!conn->ok()) conn.reset();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_.erase(key(c->jobId, c->idx));
    }
    cv_.notify_all();
  }
}

std::optional<PieceWorkers::Claim> PieceWorkers::claim(PgConnection& conn) {
  std::optional<Claim> out;
  transaction(conn, [&](PgConnection& c) {
    out.reset();
    // The oldest job's first claimable piece (a merge before any render), skipping rows that
    // other replicas are claiming at this moment. A running piece whose lease ran out is
    // claimable: its replica died, paused or lost the database.
    const PgResult r = c.exec(
        "WITH c AS ("
        " SELECT p.job_id, p.idx, p.state AS was FROM specula_pieces p JOIN specula_jobs j ON j.id = p.job_id"
        " WHERE j.state IN ('queued', 'running')"
        "  AND (p.state = 'queued' OR (p.state = 'running' AND p.lease_until < clock_timestamp()))"
        " ORDER BY (p.kind = 'merge') DESC, j.seq, p.idx LIMIT 1 FOR UPDATE OF p SKIP LOCKED)"
        " UPDATE specula_pieces p SET state = 'running', epoch = p.epoch + 1, owner = $1,"
        "  lease_until = clock_timestamp() + make_interval(secs => $2), attempts = p.attempts + 1"
        " FROM c WHERE p.job_id = c.job_id AND p.idx = c.idx"
        " RETURNING p.job_id, p.idx, p.kind, p.epoch, p.attempts, p.x0, p.y0, p.x1, p.y1, c.was, p.last_error",
        {settings_.cluster.replicaId, settings_.cluster.leaseS});
    if (r.rows() == 0) return;
    Claim cl;
    cl.jobId = r.text(0, 0);
    cl.idx = int(r.int64(0, 1));
    cl.kind = r.text(0, 2);
    cl.epoch = r.int64(0, 3);
    cl.attempts = int(r.int64(0, 4));
    cl.rect = {int(r.int64(0, 5)), int(r.int64(0, 6)), int(r.int64(0, 7)), int(r.int64(0, 8))};
    cl.expired = r.text(0, 9) == "running";
    if (cl.attempts > settings_.cluster.maxAttempts) {
      // Claimed too often: the replicas taking it keep dying or losing it. The job ends here.
      std::string msg = "piece " + std::to_string(cl.idx) + " was claimed " + std::to_string(cl.attempts - 1) +
                        " times without being committed (the replicas rendering it stopped or lost their claim)";
      if (!r.isNull(0, 10)) msg += "; last error: " + r.text(0, 10);
      finishJob(c, cl.jobId, api::JobState::Failed, api::JobError{"piece_failed", msg});
      return;
    }
    c.exec(
        "UPDATE specula_jobs SET state = 'running', started_at = extract(epoch FROM clock_timestamp())"
        " WHERE id = $1 AND state = 'queued'",
        {cl.jobId});
    out = cl;
  });
  if (out) {
    ++counters_.claimed;
    if (out->attempts > 1) ++counters_.retried;
    if (out->expired) ++counters_.leaseExpiries;
  }
  return out;
}

std::shared_ptr<const PieceWorkers::Prepared> PieceWorkers::prepared(PgConnection& conn, const std::string& jobId) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = scenes_.find(jobId); it != scenes_.end()) return it->second;
  }
  auto p = std::make_shared<Prepared>();
  p->desc = loadScene(conn, jobId, settings_.load);
  p->scene = std::make_unique<PreparedScene>(p->desc, settings_.run.maxSceneMemoryBytes);
  std::lock_guard<std::mutex> lock(mutex_);
  scenes_[jobId] = p;
  sceneOrder_.push_back(jobId);
  while (sceneOrder_.size() > kSceneCache) {
    scenes_.erase(sceneOrder_.front());
    sceneOrder_.erase(sceneOrder_.begin());
  }
  return p;
}

bool PieceWorkers::persist(PgConnection& conn, const std::function<void(PgConnection&)>& fn, Clock::time_point until) {
  PgConnection* c = &conn;
  while (true) {
    try {
      if (!c->ok()) {
        c->reset();
        setSessionLimits(*c, settings_.cluster.leaseS);
      }
      transaction(*c, fn);
      return true;
    } catch (const PgError& e) {
      ++counters_.databaseErrors;
      if (!e.connectionLost()) throw;
    }
    if (Clock::now() >= until || stopping_) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

void PieceWorkers::fail(PgConnection& conn, const Claim& c, const std::string& reason, const std::string& message) {
  log("cluster: piece failed its job", c.jobId, c.idx, message);
  persist(
      conn,
      [&](PgConnection& t) {
        t.exec("UPDATE specula_pieces SET last_error = $3 WHERE job_id = $1 AND idx = $2", {c.jobId, c.idx, message});
        finishJob(t, c.jobId, api::JobState::Failed, api::JobError{reason, message});
      },
      after(settings_.cluster.leaseS));
}

void PieceWorkers::release(PgConnection& conn, const Claim& c) {
  persist(
      conn,
      [&](PgConnection& t) {
        t.exec(
            "UPDATE specula_pieces SET state = 'queued', owner = NULL, lease_until = NULL, attempts = attempts - 1"
            " WHERE job_id = $1 AND idx = $2 AND epoch = $3 AND state = 'running'",
            {c.jobId, c.idx, c.epoch});
      },
      after(1));
}

bool PieceWorkers::commitFenced(PgConnection& conn, const Claim& c, const char* what,
                                const std::function<bool(PgConnection&)>& body) {
  bool refused = false;
  const bool done = persist(conn, [&](PgConnection& t) { refused = !body(t); }, after(settings_.cluster.leaseS * 3));
  if (!done) {
    log(std::string("cluster: a ") + what + " could not be committed (database unreachable)", c.jobId, c.idx);
    return false;
  }
  if (refused) {
    ++counters_.refusedStale;
    log(std::string("cluster: ") + what + " refused as stale (the claim had passed on, or the job ended)", c.jobId, c.idx);
    return false;
  }
  return true;
}

void PieceWorkers::renderPiece(PgConnection& conn, const std::shared_ptr<Active>& active) {
  const Claim& c = active->claim;
  std::shared_ptr<const Prepared> p;
  try {
    p = prepared(conn, c.jobId);
  } catch (const PgError& e) {
    ++counters_.databaseErrors;
    if (!e.connectionLost()) fail(conn, c, "render_error", e.what());
    return;  // the database went away: the claim expires and someone takes the piece again
  } catch (const SceneMemoryLimitError& e) {
    return fail(conn, c, "memory_limit", std::string(e.what()) + ", the server's --max-scene-memory-mb");
  } catch (const std::exception& e) {
    return fail(conn, c, "render_error", e.what());
  }

  const ImageSettings& image = p->desc.image;
  const bool whole = c.rect.x0 == 0 && c.rect.y0 == 0 && c.rect.x1 == image.width && c.rect.y1 == image.height;
  RenderOptions options;
  options.threads = settings_.run.threads;
  options.tileSize = kTile;
  options.cancel = &active->cancel;
  if (!whole) options.region = c.rect;
  {
    std::lock_guard<std::mutex> lock(active->mutex);
    active->eta.emplace(int64_t(c.rect.area()), p->desc.render.timeLimitS.value_or(0));
  }
  options.onProgress = [&active](const RenderProgress& progress) {
    std::lock_guard<std::mutex> lock(active->mutex);
    active->progress = progress;
    active->forecast = active->eta->update(progress);
  };
  RenderStats stats;
  std::vector<unsigned char> film;
  try {
    Renderer renderer(*p->scene, std::move(options));
    stats = renderer.run();
    metrics_.addRender(stats);
    if (stats.status == RenderStatus::Canceled) {
      if (!active->lost) release(conn, c);  // drained, not lost: hand the claim back at once
      return;
    }
    film = encodeFilmRegion(extractRegion(renderer.film(), c.rect));
  } catch (const std::exception& e) {
    return fail(conn, c, "render_error", e.what());
  }
  if (active->lost) return;

  // Fenced by the epoch: refused when the claim has passed to another replica meanwhile, or the
  // job has ended. The commit that completes the set makes the merge claimable.
  if (!commitFenced(conn, c, "piece", [&](PgConnection& t) {
        const PgResult r = t.exec(
            "UPDATE specula_pieces p SET state = 'committed', film = $4, samples_done = $5, rays = $6, seconds = $7,"
            " tiles_done = $8, fraction = 1, eta_s = 0, error_estimate = $9, render_status = $10,"
            " owner = NULL, lease_until = NULL"
            " FROM specula_jobs j WHERE p.job_id = $1 AND p.idx = $2 AND p.epoch = $3 AND p.state = 'running'"
            " AND j.id = p.job_id AND j.state = 'running' RETURNING p.idx",
            {c.jobId, c.idx, c.epoch, PgParam::bytea(film.data(), film.size()), stats.samples, int64_t(stats.rays),
             stats.seconds, active->progress.tilesDone,
             stats.estimatedRelError >= 0 ? std::optional<double>(stats.estimatedRelError) : std::nullopt,
             stats.status == RenderStatus::TimeLimit ? "time_limit" : "completed"});
        if (r.rows() == 0) return false;
        const PgResult j = t.exec(
            "UPDATE specula_jobs SET pieces_done = pieces_done + 1 WHERE id = $1 RETURNING pieces_done, pieces", {c.jobId});
        if (j.int64(0, 0) == j.int64(0, 1)) {
          t.exec(
              "UPDATE specula_jobs SET rendered_at = extract(epoch FROM clock_timestamp()) WHERE id = $1", {c.jobId});
          t.exec("UPDATE specula_pieces SET state = 'queued' WHERE job_id = $1 AND kind = 'merge' AND state = 'waiting'",
                 {c.jobId});
        }
        return true;
      }))
    return;
  ++counters_.committed;
}

void PieceWorkers::mergePieces(PgConnection& conn, const std::shared_ptr<Active>& active) {
  const Claim& c = active->claim;
  try {
    const PgResult job = conn.exec(
        "SELECT width, height, format, exposure, tonemap, pieces, started_at, rendered_at, random_sampler"
        " FROM specula_jobs WHERE id = $1",
        {c.jobId});
    if (job.rows() == 0) return;
    const int w = int(job.int64(0, 0)), h = int(job.int64(0, 1));
    const ImageFormat format = job.text(0, 2) == "exr" ? ImageFormat::Exr : ImageFormat::Png;
    const float exposure = float(job.float64(0, 3));
    const Tonemap tonemap = Tonemap(job.int64(0, 4));
    const int64_t pieces = job.int64(0, 5);
    const PgResult r = conn.exec(
        "SELECT film, samples_done, rays, error_estimate, render_status FROM specula_pieces"
        " WHERE job_id = $1 AND kind = 'render' AND state = 'committed' ORDER BY idx",
        {c.jobId});
    if (r.rows() != pieces)
      return fail(conn, c, "render_error",
                  "the merge found " + std::to_string(r.rows()) + " of " + std::to_string(pieces) + " pieces committed");
    Film film(w, h, kTile);
    api::JobResult result;
    for (int i = 0; i < r.rows(); ++i) {
      const std::vector<unsigned char> bytes = r.bytes(i, 0);
      storeRegion(film, decodeFilmRegion(bytes.data(), bytes.size()));
      result.samples += r.int64(i, 1);
      result.rays += uint64_t(r.int64(i, 2));
      if (r.text(i, 4) == "time_limit") result.renderStatus = "time_limit";
    }
    if (pieces == 1 && !r.isNull(0, 3)) result.errorEstimate = r.float64(0, 3);
    if (pieces > 1 && job.boolean(0, 8)) {  // independent samples: the estimate is honest (error_estimate.h)
      const double e = estimateImageError(film).relativeRmse;
      if (e >= 0) result.errorEstimate = e;
    }
    if (!job.isNull(0, 6) && !job.isNull(0, 7)) result.renderSeconds = std::max(0.0, job.float64(0, 7) - job.float64(0, 6));
    const std::vector<unsigned char> png = encodeImage(film.image(), format, exposure, tonemap);
    result.imageBytes = png.size();
    const std::string sha = server::sha256Hex(std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    if (!commitFenced(conn, c, "merge", [&](PgConnection& t) {
          const PgResult m = t.exec(
              "UPDATE specula_pieces SET state = 'committed', owner = NULL, lease_until = NULL"
              " WHERE job_id = $1 AND idx = $2 AND epoch = $3 AND state = 'running' RETURNING idx",
              {c.jobId, c.idx, c.epoch});
          if (m.rows() == 0) return false;
          storeBlob(t, c.jobId, sha, png);
          if (!finishJob(t, c.jobId, api::JobState::Succeeded, std::nullopt, result, sha)) return false;
          // The films have served their purpose; the image is the job's from now on.
          t.exec("UPDATE specula_pieces SET film = NULL WHERE job_id = $1", {c.jobId});
          return true;
        }))
      return;
    ++counters_.merged;
  } catch (const PgError& e) {
    ++counters_.databaseErrors;
    if (!e.connectionLost()) fail(conn, c, "render_error", std::string("merge: ") + e.what());
  } catch (const std::exception& e) {
    fail(conn, c, "render_error", std::string("merge: ") + e.what());
  }
}

void PieceWorkers::heartbeatLoop() {
  std::unique_ptr<PgConnection> conn;
  auto lastHousekeeping = Clock::now() - std::chrono::hours(1);
  while (!stopping_) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_until(lock, after(settings_.cluster.heartbeatS), [&] { return stopping_.load(); });
    }
    if (stopping_) break;
    if (!conn || !conn->ok()) conn = connect();
    if (!conn) continue;
    try {
      beat(*conn);
      if (Clock::now() - lastHousekeeping > std::chrono::seconds(10)) {
        housekeeping(*conn);
        lastHousekeeping = Clock::now();
      }
    } catch (const PgError& e) {
      ++counters_.databaseErrors;
      if (e.connectionLost()) conn.reset();
      else server::writeLog("cluster: heartbeat failed", {{"error", e.what()}});
    } catch (const std::exception& e) {
      server::writeLog("cluster: heartbeat failed", {{"error", e.what()}});
    }
  }
}

void PieceWorkers::beat(PgConnection& conn) {
  std::vector<std::shared_ptr<Active>> pieces;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [k, a] : active_) pieces.push_back(a);
  }
  for (const auto& a : pieces) {
    RenderProgress p;
    RenderForecast f;
    {
      std::lock_guard<std::mutex> lock(a->mutex);
      p = a->progress;
      f = a->forecast;
    }
    const Claim& c = a->claim;
    // Progress never goes back: a piece tried again keeps the counts of its earlier attempt
    // until it has passed them.
    const PgResult r = conn.exec(
        "UPDATE specula_pieces p SET lease_until = clock_timestamp() + make_interval(secs => $4),"
        " samples_done = greatest(p.samples_done, $5), rays = greatest(p.rays, $6), tiles_done = greatest(p.tiles_done, $7),"
        " fraction = greatest(coalesce(p.fraction, 0), $8), eta_s = $9, error_estimate = $10"
        " FROM specula_jobs j WHERE p.job_id = $1 AND p.idx = $2 AND p.epoch = $3 AND p.state = 'running' AND j.id = p.job_id"
        " RETURNING j.state, j.started_at, extract(epoch FROM clock_timestamp())::double precision",
        {c.jobId, c.idx, c.epoch, settings_.cluster.leaseS, p.samplesDone, int64_t(p.rays), p.tilesDone, f.fraction,
         f.etaS, p.estimatedRelError >= 0 ? std::optional<double>(p.estimatedRelError) : std::nullopt});
    if (r.rows() == 0 || r.text(0, 0) != "running") {
      // Taken over by another replica, or the job was canceled, removed or ended: stop here.
      if (!a->lost)
        log(r.rows() == 0 ? "cluster: the claim is gone (taken over, or the job removed); piece stopped" : "cluster: job ended; piece stopped",
            c.jobId, c.idx);
      a->lost = true;
      a->cancel = true;
      continue;
    }
    const double limit = settings_.run.timeLimitS;
    if (limit > 0 && !r.isNull(0, 1) && r.float64(0, 2) - r.float64(0, 1) > limit) {
      char msg[96];
      std::snprintf(msg, sizeof msg, "time limit exceeded (the server allows %g s per job)", limit);
      transaction(conn, [&](PgConnection& t) {
        finishJob(t, c.jobId, api::JobState::Failed, api::JobError{"time_limit", msg});
      });
      a->lost = true;
      a->cancel = true;
    }
  }
}

void PieceWorkers::housekeeping(PgConnection& conn) {
  // Finished jobs past --keep-finished go (their pieces and links with them), then the blobs that
  // no job links to any more, once they are a few minutes old (a job being accepted links its
  // blobs in the same transaction that touches them).
  conn.exec("DELETE FROM specula_jobs WHERE finished_at < extract(epoch FROM clock_timestamp()) - $1",
            {settings_.keepFinishedS});
  conn.exec(
      "DELETE FROM specula_blobs b WHERE b.created_at < clock_timestamp() - interval '5 minutes'"
      " AND NOT EXISTS (SELECT 1 FROM specula_job_blobs l WHERE l.sha256 = b.sha256)");
}

void PieceWorkers::drain(double graceS, const std::function<bool()>& hurry) {
  claiming_ = false;
  cv_.notify_all();
  const auto deadline = after(graceS);
  while (inFlight() > 0 && Clock::now() < deadline && !(hurry && hurry()))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [k, a] : active_) a->cancel = true;  // their workers hand the claims back
  }
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  stopping_ = true;
  cv_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
}

}  // namespace specula::cluster
