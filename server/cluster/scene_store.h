#pragma once
// A job's scene in the cluster's database, so that any replica can render it without the files
// of the replica that accepted it. The request's JSON is stored with every long data URI moved
// out, and each file the scene names is stored as read when the job was accepted; both kinds of
// bytes go to specula_blobs under their SHA-256 (the same texture used by many jobs is stored
// once), linked to the job by specula_job_blobs (a blob goes when its last job has gone).
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_loader.h"
#include "server/cluster/db/pg.h"
#include "server/job_backend.h"

namespace specula::cluster {

using Bytes = std::vector<unsigned char>;

// Data URIs this long or longer leave the scene text.
inline constexpr size_t kDataUriMinBytes = 1024;

struct SplitScene {
  std::string text;  // the scene JSON, long data URIs replaced by ""
  // {"files": {name: sha256 hex}, "data": {JSON pointer: sha256 hex}}
  nlohmann::json refs;
  std::map<std::string, Bytes> blobs;  // sha256 hex -> bytes
};

// Pure: what storeScene writes. Throws std::invalid_argument when the body is not JSON.
SplitScene splitScene(const server::SceneSubmission& submission);
// The inverse on the text: the data URIs put back at their pointers.
std::string joinScene(const std::string& text, const nlohmann::json& refs, const std::map<std::string, Bytes>& blobs);

// In the caller's transaction, after the job's row exists: the blobs (inserted or touched) and
// the job's links to them.
void storeBlobs(PgConnection& conn, const std::string& jobId, const SplitScene& scene);
void storeBlob(PgConnection& conn, const std::string& jobId, const std::string& shaHex, const Bytes& bytes);
Bytes loadBlob(PgConnection& conn, const std::string& shaHex);  // throws std::runtime_error if absent

// The job's scene, parsed again as the accepting replica parsed it (the same limits), its files
// served from the database.
SceneDesc loadScene(PgConnection& conn, const std::string& jobId, const api::LoadOptions& options);

}  // namespace specula::cluster
