// The cluster's migrations, oldest first. Released migrations are never edited: a change to the
// schema is a new entry at the end with the next version (server/cluster/db/migrations.h).
#include "server/cluster/db/schema.h"

namespace specula::cluster {

const std::vector<Migration>& clusterMigrations() {
  static const std::vector<Migration> migrations{
      // Content-addressed blobs: the files and long data URIs of jobs' scenes, and their images,
      // each stored once under its SHA-256; specula_job_blobs links them to the jobs that use them.
      // A job: its scene (the request's JSON with long data URIs moved to blobs; scene_refs names
      // the blobs), what its status document needs, and once it ended, that document as published.
      // A piece: a tile-aligned rectangle of a job's frame (kind render) or the job's merge, with
      // the claim on it (epoch, owner, lease), its progress and, once committed, its film data.
      {1, "blobs, jobs and pieces",
       "CREATE TABLE specula_blobs ("
       " sha256 bytea PRIMARY KEY,"
       " size bigint NOT NULL,"
       " bytes bytea NOT NULL,"
       " created_at timestamptz NOT NULL DEFAULT now());"
       "CREATE TABLE specula_jobs ("
       " id text PRIMARY KEY,"
       " seq bigserial NOT NULL UNIQUE,"
       " state text NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'canceled')),"
       " created_at double precision NOT NULL,"
       " started_at double precision,"
       " rendered_at double precision,"
       " finished_at double precision,"
       " idempotency_key text UNIQUE,"
       " body_digest text NOT NULL,"
       " scene text NOT NULL,"
       " scene_refs jsonb NOT NULL,"
       " width int NOT NULL,"
       " height int NOT NULL,"
       " format text NOT NULL,"
       " exposure double precision NOT NULL,"
       " tonemap int NOT NULL,"
       " random_sampler boolean NOT NULL,"
       " samples_planned bigint NOT NULL,"
       " tiles_total bigint NOT NULL,"
       " pieces int NOT NULL,"
       " pieces_done int NOT NULL DEFAULT 0,"
       " final_status jsonb,"
       " image_sha256 bytea);"
       "CREATE INDEX specula_jobs_by_state ON specula_jobs (state, seq);"
       "CREATE INDEX specula_jobs_by_finish ON specula_jobs (finished_at) WHERE finished_at IS NOT NULL;"
       "CREATE TABLE specula_job_blobs ("
       " job_id text NOT NULL REFERENCES specula_jobs (id) ON DELETE CASCADE,"
       " sha256 bytea NOT NULL,"
       " PRIMARY KEY (job_id, sha256));"
       "CREATE INDEX specula_job_blobs_by_blob ON specula_job_blobs (sha256);"
       "CREATE TABLE specula_pieces ("
       " job_id text NOT NULL REFERENCES specula_jobs (id) ON DELETE CASCADE,"
       " idx int NOT NULL,"
       " kind text NOT NULL CHECK (kind IN ('render', 'merge')),"
       " x0 int NOT NULL, y0 int NOT NULL, x1 int NOT NULL, y1 int NOT NULL,"
       " state text NOT NULL CHECK (state IN ('waiting', 'queued', 'running', 'committed')),"
       " epoch bigint NOT NULL DEFAULT 0,"
       " owner text,"
       " lease_until timestamptz,"
       " attempts int NOT NULL DEFAULT 0,"
       " samples_done bigint NOT NULL DEFAULT 0,"
       " tiles_done bigint NOT NULL DEFAULT 0,"
       " rays bigint NOT NULL DEFAULT 0,"
       " seconds double precision NOT NULL DEFAULT 0,"
       " fraction double precision,"
       " eta_s double precision,"
       " error_estimate double precision,"
       " render_status text,"
       " last_error text,"
       " film bytea,"
       " PRIMARY KEY (job_id, idx));"
       "CREATE INDEX specula_pieces_claimable ON specula_pieces (state, lease_until)"
       " WHERE state IN ('queued', 'running');"},
  };
  return migrations;
}

}  // namespace specula::cluster
