#pragma once
// A cluster job's status document, read from its row in specula_jobs and the progress its pieces
// report (specula_pieces), in one query; and the one place a job becomes terminal (its final
// status document written into the row, so that later reads return exactly what was published).
#include <optional>
#include <string>
#include <vector>

#include "api/job_status.h"
#include "server/cluster/db/pg.h"

namespace specula::cluster {

std::optional<api::JobStatus> selectStatus(PgConnection& conn, const std::string& id);
std::vector<api::JobStatus> selectAllStatuses(PgConnection& conn);  // oldest first

// Ends a queued or running job as `state` with its error or result (and image), in the caller's
// transaction; false when it had already ended (the first end wins). The status document
// published is the one selectStatus gives now, with the end filled in.
bool finishJob(PgConnection& conn, const std::string& id, api::JobState state, const std::optional<api::JobError>& error,
               const std::optional<api::JobResult>& result = std::nullopt, const std::string& imageShaHex = "");

}  // namespace specula::cluster
