#include "server/cluster/cluster_jobs.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/image/image_io.h"
#include "core/render/film_region.h"
#include "core/render/piece_plan.h"
#include "core/render/renderer.h"
#include "server/cluster/db/migrations.h"
#include "server/cluster/db/schema.h"
#include "server/cluster/job_rows.h"
#include "server/cluster/scene_store.h"
#include "server/log_line.h"

namespace specula::cluster {
namespace {

using Clock = std::chrono::steady_clock;
using server::CancelReason;
constexpr int kTile = 16;
// Admission (the queue bound and Idempotency-Key) is serialised cluster-wide by this advisory
// lock, "specadmi" in ASCII.
constexpr int64_t kAdmissionLockKey = 0x7370656361646d69;

api::JobError cancelError(CancelReason why) {
  return *server::canceledOutcome(why).error;
}

// Waits for the database at start: a replica may come up before PostgreSQL does.
PgConnection connectAtStart(const std::string& url, double waitS) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(waitS));
  while (true) {
    try {
      return PgConnection::open(url, 3);
    } catch (const PgError& e) {
      if (Clock::now() >= deadline) throw;
      server::writeLog("cluster: waiting for the database", {{"error", e.what()}});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

}  // namespace

ClusterJobService::ClusterJobService(ClusterServiceSettings settings, server::Metrics& metrics, double startupWaitS)
    : settings_(std::move(settings)),
      metrics_(metrics),
      pool_(settings_.workers.cluster.url, settings_.workers.cluster.httpConnections, settings_.workers.cluster.leaseS) {
  {
    PgConnection conn = connectAtStart(settings_.workers.cluster.url, startupWaitS);
    const int version = migrate(conn, clusterMigrations());
    server::writeLog("cluster: database ready",
                     {{"database", conn.where()}, {"schema_version", version}, {"replica", settings_.workers.cluster.replicaId}});
  }
  ready_ = true;
  pool_.onLost([this] {
    ++counters_.databaseErrors;
    ready_ = false;
  });
  workers_ = std::make_unique<PieceWorkers>(settings_.workers, metrics_, counters_);
  probe_ = std::thread([this] { probeLoop(); });
}

ClusterJobService::~ClusterJobService() { shutdown(0); }

void ClusterJobService::probeLoop() {
  std::unique_ptr<PgConnection> conn;
  while (!stopping_) {
    std::string why;
    try {
      if (!conn) conn = std::make_unique<PgConnection>(PgConnection::open(settings_.workers.cluster.url, 2));
      conn->exec("SELECT 1");
    } catch (const PgError& e) {
      why = std::string("the cluster database is unavailable: ") + e.what();
      conn.reset();
    }
    if (why.empty() != ready_.load())
      server::writeLog(why.empty() ? "cluster: database reachable again" : "cluster: database unreachable",
                       why.empty() ? nlohmann::json::object() : nlohmann::json{{"error", why}});
    {
      std::lock_guard<std::mutex> lock(whyMutex_);
      why_ = why;
    }
    ready_ = why.empty();
    for (int i = 0; i < 10 && !stopping_; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

bool ClusterJobService::ready(std::string& why) const {
  if (ready_) return true;
  std::lock_guard<std::mutex> lock(whyMutex_);
  why = why_.empty() ? "the cluster database is unavailable" : why_;
  return false;
}

server::JobBackend::Submission ClusterJobService::submit(server::SceneSubmission submission, server::JobOrigin origin) {
  if (!accepting_) return {Admission::ShuttingDown, std::nullopt};
  const SceneDesc& scene = submission.scene;
  const RenderSettings& rs = scene.render;
  const bool whole = rs.targetError.has_value() || rs.timeLimitS.has_value();
  const std::vector<TileRect> pieces =
      whole ? std::vector<TileRect>{{0, 0, scene.image.width, scene.image.height}}
            : planPieces(scene.image.width, scene.image.height, kTile, settings_.workers.cluster.piecePixels);
  const int64_t tiles = int64_t((scene.image.width + kTile - 1) / kTile) * ((scene.image.height + kTile - 1) / kTile);
  const SplitScene split = splitScene(submission);
  const std::string id = server::newJobId();
  const std::string digest = server::storedDigest(origin.digest);

  std::optional<std::pair<Admission, std::string>> earlier;  // a replay or reuse, by job id
  Admission admission = Admission::Accepted;
  pool_.with([&](PgConnection& conn) {
    transaction(conn, [&](PgConnection& t) {
      earlier.reset();
      admission = Admission::Accepted;
      t.exec("SELECT pg_advisory_xact_lock($1)", {kAdmissionLockKey});
      if (origin.idempotencyKey) {
        const PgResult k =
            t.exec("SELECT id, body_digest FROM specula_jobs WHERE idempotency_key = $1", {*origin.idempotencyKey});
        if (k.rows() > 0) {
          const bool same = server::sameBody(server::digestFromStore(k.text(0, 1)), origin.digest);
          earlier = std::make_pair(same ? Admission::Replayed : Admission::KeyReused, k.text(0, 0));
          return;
        }
      }
      const PgResult q = t.exec("SELECT count(*) FROM specula_jobs WHERE state = 'queued'");
      if (q.int64(0, 0) >= settings_.queue) {
        admission = Admission::QueueFull;
        return;
      }
      t.exec(
          "INSERT INTO specula_jobs (id, state, created_at, idempotency_key, body_digest, scene, scene_refs, width,"
          " height, format, exposure, tonemap, random_sampler, samples_planned, tiles_total, pieces)"
          " VALUES ($1, 'queued', extract(epoch FROM clock_timestamp()), $2, $3, $4, $5::jsonb, $6, $7, $8, $9, $10,"
          " $11, $12, $13, $14)",
          {id, origin.idempotencyKey, digest, split.text, split.refs.dump(), scene.image.width, scene.image.height,
           api::imageFormatName(scene.image.format), double(scene.image.exposure), int(scene.image.tonemap),
           rs.sampler == SamplerType::Random,
           int64_t(scene.image.width) * scene.image.height * rs.spp, tiles * renderPassCount(rs.spp),
           int(pieces.size())});
      for (size_t i = 0; i < pieces.size(); ++i) {
        const TileRect& p = pieces[i];
        t.exec(
            "INSERT INTO specula_pieces (job_id, idx, kind, x0, y0, x1, y1, state) VALUES ($1, $2, 'render', $3, $4, $5,"
            " $6, 'queued')",
            {id, int(i), p.x0, p.y0, p.x1, p.y1});
      }
      t.exec(
          "INSERT INTO specula_pieces (job_id, idx, kind, x0, y0, x1, y1, state) VALUES ($1, $2, 'merge', 0, 0, $3, $4,"
          " 'waiting')",
          {id, int(pieces.size()), scene.image.width, scene.image.height});
      storeBlobs(t, id, split);
    });
  });
  if (earlier) return {earlier->first, status(earlier->second)};
  if (admission != Admission::Accepted) return {admission, std::nullopt};
  return {Admission::Accepted, status(id)};
}

std::optional<api::JobStatus> ClusterJobService::status(const std::string& id) const {
  return pool_.with([&](PgConnection& conn) { return selectStatus(conn, id); });
}

std::vector<api::JobStatus> ClusterJobService::list() const {
  return pool_.with([&](PgConnection& conn) { return selectAllStatuses(conn); });
}

server::JobBackend::Cancel ClusterJobService::cancel(const std::string& id, CancelReason why) {
  // The job ends at once; the replicas rendering its pieces see it at their next heartbeat and
  // stop within a tile's work, and their commits are refused.
  return pool_.with([&](PgConnection& conn) {
    return transaction(conn, [&](PgConnection& t) {
      const PgResult r = t.exec("SELECT state FROM specula_jobs WHERE id = $1", {id});
      if (r.rows() == 0) return Cancel::NotFound;
      return finishJob(t, id, api::JobState::Canceled, cancelError(why)) ? Cancel::Requested : Cancel::Finished;
    });
  });
}

bool ClusterJobService::remove(const std::string& id) {
  return pool_.with([&](PgConnection& conn) {
    return conn.exec("DELETE FROM specula_jobs WHERE id = $1", {id}).affectedRows() > 0;
  });
}

server::ImageBytes ClusterJobService::image(const std::string& id) const {
  return pool_.with([&](PgConnection& conn) -> server::ImageBytes {
    const PgResult r = conn.exec(
        "SELECT b.bytes FROM specula_jobs j JOIN specula_blobs b ON b.sha256 = j.image_sha256"
        " WHERE j.id = $1 AND j.state = 'succeeded'",
        {id});
    if (r.rows() == 0) return nullptr;
    return std::make_shared<const std::vector<unsigned char>>(r.bytes(0, 0));
  });
}

std::optional<server::JobBackend::Preview> ClusterJobService::preview(const std::string& id, ImageFormat format) const {
  return pool_.with([&](PgConnection& conn) -> std::optional<Preview> {
    const PgResult job =
        conn.exec("SELECT width, height, exposure, tonemap, samples_planned FROM specula_jobs WHERE id = $1", {id});
    if (job.rows() == 0) return std::nullopt;
    const PgResult r = conn.exec(
        "SELECT film, samples_done FROM specula_pieces WHERE job_id = $1 AND kind = 'render' AND state = 'committed'"
        " AND film IS NOT NULL ORDER BY idx",
        {id});
    if (r.rows() == 0) return std::nullopt;
    Film film(int(job.int64(0, 0)), int(job.int64(0, 1)), kTile);
    int64_t samples = 0;
    for (int i = 0; i < r.rows(); ++i) {
      const std::vector<unsigned char> bytes = r.bytes(i, 0);
      storeRegion(film, decodeFilmRegion(bytes.data(), bytes.size()));
      samples += r.int64(i, 1);
    }
    const int64_t planned = std::max<int64_t>(1, job.int64(0, 4));
    return Preview{encodeImage(film.image(), format, float(job.float64(0, 2)), Tonemap(job.int64(0, 3))),
                   std::min(1.0, double(samples) / double(planned))};
  });
}

bool ClusterJobService::waitFinished(const std::string& id, std::chrono::milliseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  // The state alone, not the whole status (its aggregate over the pieces): SSE streams and
  // synchronous renders poll this several times a second.
  const auto ended = [&] {
    return pool_.with([&](PgConnection& conn) {
      const PgResult r = conn.exec("SELECT state FROM specula_jobs WHERE id = $1", {id});
      if (r.rows() == 0) return true;
      const auto state = api::parseJobState(r.text(0, 0));
      return !state || api::isTerminal(*state);
    });
  };
  while (true) {
    if (ended()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::min<Clock::duration>(std::chrono::milliseconds(100), deadline - Clock::now()));
  }
}

int ClusterJobService::retryAfterSeconds() const {
  try {
    return pool_.with([&](PgConnection& conn) {
      // The recent jobs' average time, for each job waiting, shared by the replicas at work.
      const PgResult r = conn.exec(
          "SELECT (SELECT avg(finished_at - started_at) FROM (SELECT finished_at, started_at FROM specula_jobs"
          "  WHERE state = 'succeeded' ORDER BY finished_at DESC LIMIT 20) recent),"
          " (SELECT count(*) FROM specula_jobs WHERE state = 'queued'),"
          " (SELECT count(DISTINCT owner) FROM specula_pieces WHERE state = 'running')");
      const double avg = r.isNull(0, 0) ? 1.0 : r.float64(0, 0);
      const double wait = avg * double(r.int64(0, 1) + 1) / double(std::max<int64_t>(1, r.int64(0, 2)));
      return int(std::clamp(std::ceil(wait), 1.0, 300.0));
    });
  } catch (const std::exception&) {
    return 5;
  }
}

server::Metrics::Gauges ClusterJobService::gauges() const {
  server::Metrics::Gauges g;
  try {
    pool_.with([&](PgConnection& conn) {
      const PgResult r = conn.exec("SELECT state, count(*) FROM specula_jobs GROUP BY state");
      for (int i = 0; i < r.rows(); ++i)
        if (const auto s = api::parseJobState(r.text(i, 0))) g.jobs[*s] = int(r.int64(i, 1));
    });
  } catch (const std::exception&) {  // the scrape still answers, with the replica's own figures
  }
  g.queueDepth = g.jobs.count(api::JobState::Queued) ? g.jobs[api::JobState::Queued] : 0;
  g.running = workers_ ? workers_->inFlight() : 0;
  g.workers = settings_.workers.workers;
  server::Metrics::ClusterFigures c;
  c.claimed = counters_.claimed;
  c.retried = counters_.retried;
  c.leaseExpiries = counters_.leaseExpiries;
  c.committed = counters_.committed;
  c.refusedStale = counters_.refusedStale;
  c.merged = counters_.merged;
  c.databaseErrors = counters_.databaseErrors;
  c.databaseReady = ready_;
  g.cluster = c;
  return g;
}

void ClusterJobService::shutdown(double graceS, const std::function<bool()>& hurry) {
  accepting_ = false;
  if (workers_) workers_->drain(graceS, hurry);
  stopping_ = true;
  if (probe_.joinable()) probe_.join();
}

}  // namespace specula::cluster
