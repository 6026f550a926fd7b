#include "server/cluster/job_rows.h"

#include <algorithm>

namespace specula::cluster {
namespace {

// Columns: 0 id, 1 state, 2 created_at, 3 started_at, 4 width, 5 height, 6 format,
// 7 samples_planned, 8 tiles_total, 9 pieces, 10 final_status, 11 samples, 12 tiles, 13 rays,
// 14 fraction, 15 eta_s, 16 error_estimate, 17 queue position, 18 the database's now.
const char* const kStatusSelect =
    "SELECT j.id, j.state, j.created_at, j.started_at, j.width, j.height, j.format, j.samples_planned,"
    " j.tiles_total, j.pieces, j.final_status, p.samples, p.tiles, p.rays, p.fraction, p.eta_s, p.error_estimate,"
    " CASE WHEN j.state = 'queued' THEN (SELECT count(*) FROM specula_jobs q WHERE q.state = 'queued' AND q.seq < j.seq) + 1"
    " ELSE 0 END,"
    " extract(epoch FROM clock_timestamp())::double precision"
    " FROM specula_jobs j LEFT JOIN LATERAL ("
    "  SELECT coalesce(sum(samples_done), 0) AS samples, coalesce(sum(tiles_done), 0) AS tiles,"
    "  coalesce(sum(rays), 0) AS rays, max(fraction) AS fraction, max(eta_s) AS eta_s,"
    "  max(error_estimate) AS error_estimate"
    "  FROM specula_pieces WHERE job_id = j.id AND kind = 'render') p ON true";

std::optional<double> optionalDouble(const PgResult& r, int row, int col) {
  if (r.isNull(row, col)) return std::nullopt;
  return r.float64(row, col);
}

api::JobStatus statusFromRow(const PgResult& r, int row) {
  if (!r.isNull(row, 10)) return api::jobStatusFromJson(nlohmann::json::parse(r.text(row, 10)));
  api::JobStatus s;
  s.id = r.text(row, 0);
  s.state = api::parseJobState(r.text(row, 1)).value_or(api::JobState::Queued);
  s.createdAt = r.float64(row, 2);
  s.startedAt = optionalDouble(r, row, 3);
  s.width = int(r.int64(row, 4));
  s.height = int(r.int64(row, 5));
  s.format = r.text(row, 6) == "exr" ? ImageFormat::Exr : ImageFormat::Png;
  api::JobProgress& p = s.progress;
  p.samplesPlanned = r.int64(row, 7);
  p.tilesTotal = r.int64(row, 8);
  p.samplesDone = std::min(p.samplesPlanned, r.int64(row, 11));
  p.tilesDone = std::min(p.tilesTotal, r.int64(row, 12));
  p.rays = uint64_t(r.int64(row, 13));
  s.queuePosition = int(r.int64(row, 17));
  const double now = r.float64(row, 18);
  if (s.startedAt) p.elapsedS = std::max(0.0, now - *s.startedAt);
  const bool onePiece = r.int64(row, 9) == 1;
  if (onePiece) {
    // The replica rendering the whole frame reports its own forecast (core/render/render_eta.h).
    p.fraction = optionalDouble(r, row, 14).value_or(0.0);
    p.etaS = optionalDouble(r, row, 15);
    p.errorEstimate = optionalDouble(r, row, 16);
  } else if (p.samplesPlanned > 0) {
    // Pieces of a fixed sample count: the share of samples done, at the rate of the job so far.
    p.fraction = double(p.samplesDone) / double(p.samplesPlanned);
    if (p.fraction >= 0.02 && p.fraction < 1 && p.elapsedS > 0) p.etaS = p.elapsedS * (1 - p.fraction) / p.fraction;
  }
  if (s.state == api::JobState::Running && p.fraction >= 1) p.fraction = 0.999;  // 1 once succeeded
  return s;
}

}  // namespace

std::optional<api::JobStatus> selectStatus(PgConnection& conn, const std::string& id) {
  const PgResult r = conn.exec(std::string(kStatusSelect) + " WHERE j.id = $1", {id});
  if (r.rows() == 0) return std::nullopt;
  return statusFromRow(r, 0);
}

std::vector<api::JobStatus> selectAllStatuses(PgConnection& conn) {
  const PgResult r = conn.exec(std::string(kStatusSelect) + " ORDER BY j.seq");
  std::vector<api::JobStatus> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(statusFromRow(r, i));
  return out;
}

bool finishJob(PgConnection& conn, const std::string& id, api::JobState state, const std::optional<api::JobError>& error,
               const std::optional<api::JobResult>& result, const std::string& imageShaHex) {
  // The row lock orders this against every other end of the same job.
  const PgResult locked = conn.exec("SELECT state FROM specula_jobs WHERE id = $1 FOR UPDATE", {id});
  if (locked.rows() == 0) return false;
  const auto was = api::parseJobState(locked.text(0, 0));
  if (!was || api::isTerminal(*was)) return false;
  std::optional<api::JobStatus> s = selectStatus(conn, id);
  if (!s) return false;
  const PgResult now = conn.exec("SELECT extract(epoch FROM clock_timestamp())::double precision");
  s->state = state;
  s->queuePosition = 0;
  s->queueEtaS.reset();
  s->finishedAt = now.float64(0, 0);
  s->progress.etaS.reset();
  s->error = error;
  s->result = result;
  if (state == api::JobState::Succeeded) {  // as a single server reports it (server/job.cpp)
    s->progress.fraction = 1;
    s->progress.etaS = 0.0;
    s->progress.samplesDone = result ? result->samples : s->progress.samplesDone;
    s->progress.tilesDone = s->progress.tilesTotal;
    if (result) {
      s->progress.rays = result->rays;
      s->progress.errorEstimate = result->errorEstimate;
    }
  }
  conn.exec(
      "UPDATE specula_jobs SET state = $2, finished_at = $3, final_status = $4::jsonb,"
      " image_sha256 = CASE WHEN $5 = '' THEN NULL ELSE decode($5, 'hex') END WHERE id = $1",
      {id, api::jobStateName(state), *s->finishedAt, api::toJson(*s).dump(), imageShaHex});
  return true;
}

}  // namespace specula::cluster
