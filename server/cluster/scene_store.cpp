#include "server/cluster/scene_store.h"

#include <stdexcept>

#include "server/body_digest.h"

namespace specula::cluster {
namespace {

bool isLongDataUri(const nlohmann::json& v) {
  if (!v.is_string()) return false;
  const std::string& s = v.get_ref<const std::string&>();
  return s.size() >= kDataUriMinBytes && s.compare(0, 5, "data:") == 0;
}

std::string escapePointerToken(const std::string& key) {  // RFC 6901: ~ -> ~0, / -> ~1
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

// Every long data URI under `node`, moved into `out` (pointer -> text) and replaced by "".
void moveDataUris(nlohmann::ordered_json& node, const std::string& pointer, std::map<std::string, std::string>& out) {
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it)
      moveDataUris(it.value(), pointer + "/" + escapePointerToken(it.key()), out);
  } else if (node.is_array()) {
    for (size_t i = 0; i < node.size(); ++i) moveDataUris(node[i], pointer + "/" + std::to_string(i), out);
  } else if (isLongDataUri(node)) {
    out[pointer] = node.get<std::string>();
    node = "";
  }
}

}  // namespace

SplitScene splitScene(const server::SceneSubmission& submission) {
  // ordered_json keeps the members in the order the client wrote them.
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(submission.body, nullptr, false);
  if (doc.is_discarded()) throw std::invalid_argument("the scene body is not JSON");
  std::map<std::string, std::string> moved;
  moveDataUris(doc, "", moved);
  SplitScene out;
  out.text = doc.dump();
  out.refs = {{"files", nlohmann::json::object()}, {"data", nlohmann::json::object()}};
  for (const auto& [pointer, text] : moved) {
    const std::string sha = server::sha256Hex(text);
    out.refs["data"][pointer] = sha;
    out.blobs[sha] = Bytes(text.begin(), text.end());
  }
  for (const auto& [name, bytes] : submission.assets) {
    const std::string sha = server::sha256Hex(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    out.refs["files"][name] = sha;
    out.blobs[sha] = bytes;
  }
  return out;
}

std::string joinScene(const std::string& text, const nlohmann::json& refs, const std::map<std::string, Bytes>& blobs) {
  if (!refs.contains("data") || refs["data"].empty()) return text;
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(text);
  for (const auto& [pointer, sha] : refs["data"].items()) {
    const auto blob = blobs.find(sha.get<std::string>());
    if (blob == blobs.end()) throw std::runtime_error("the data at " + pointer + " is missing from the job's blobs");
    doc[nlohmann::ordered_json::json_pointer(pointer)] = std::string(blob->second.begin(), blob->second.end());
  }
  return doc.dump();
}

void storeBlob(PgConnection& conn, const std::string& jobId, const std::string& shaHex, const Bytes& bytes) {
  // Touching created_at of a blob that exists keeps the collector (which only takes unlinked blobs
  // older than a few minutes) from deleting it before the link below is committed.
  conn.exec(
      "INSERT INTO specula_blobs (sha256, size, bytes) VALUES (decode($1, 'hex'), $2, $3) "
      "ON CONFLICT (sha256) DO UPDATE SET created_at = now()",
      {shaHex, int64_t(bytes.size()), PgParam::bytea(bytes.data(), bytes.size())});
  conn.exec(
      "INSERT INTO specula_job_blobs (job_id, sha256) VALUES ($1, decode($2, 'hex')) ON CONFLICT DO NOTHING",
      {jobId, shaHex});
}

void storeBlobs(PgConnection& conn, const std::string& jobId, const SplitScene& scene) {
  for (const auto& [sha, bytes] : scene.blobs) storeBlob(conn, jobId, sha, bytes);
}

Bytes loadBlob(PgConnection& conn, const std::string& shaHex) {
  const PgResult r = conn.exec("SELECT bytes FROM specula_blobs WHERE sha256 = decode($1, 'hex')", {shaHex});
  if (r.rows() == 0) throw std::runtime_error("blob " + shaHex + " is missing from the database");
  return r.bytes(0, 0);
}

SceneDesc loadScene(PgConnection& conn, const std::string& jobId, const api::LoadOptions& base) {
  const PgResult r = conn.exec("SELECT scene, scene_refs FROM specula_jobs WHERE id = $1", {jobId});
  if (r.rows() == 0) throw std::runtime_error("job " + jobId + " is gone");
  const nlohmann::json refs = nlohmann::json::parse(r.text(0, 1));
  std::map<std::string, Bytes> blobs;
  for (const char* kind : {"data", "files"})
    if (refs.contains(kind))
      for (const auto& [key, sha] : refs[kind].items())
        if (!blobs.count(sha.get<std::string>())) blobs[sha.get<std::string>()] = loadBlob(conn, sha.get<std::string>());
  const std::string text = joinScene(r.text(0, 0), refs, blobs);

  api::LoadOptions options = base;
  std::map<std::string, std::string> files;  // name -> sha
  if (refs.contains("files"))
    for (const auto& [name, sha] : refs["files"].items()) files[name] = sha.get<std::string>();
  options.readAsset = [&files, &blobs](const std::string& name, long long) -> std::variant<Bytes, std::string> {
    const auto f = files.find(name);
    if (f == files.end()) return "\"" + name + "\" was not stored with the job";
    return blobs.at(f->second);
  };
  return api::parseSceneText(text, options);
}

}  // namespace specula::cluster
