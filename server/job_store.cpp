#include "server/job_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace specula::server {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMarker = ".submitted";
constexpr const char* kStatus = ".json";

std::string record(const api::JobStatus& status, const JobOrigin& origin) {
  nlohmann::json j;
  j["version"] = 1;
  j["status"] = api::toJson(status);
  j["idempotency_key"] = origin.idempotencyKey ? nlohmann::json(*origin.idempotencyKey) : nullptr;
  j["request_digest"] = storedDigest(origin.digest);
  return j.dump();
}

StoredJob parseRecord(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw std::runtime_error("cannot read");
  const nlohmann::json j = nlohmann::json::parse(text.str());
  StoredJob s;
  s.status = api::jobStatusFromJson(j.at("status"));
  if (j.contains("idempotency_key") && j.at("idempotency_key").is_string())
    s.origin.idempotencyKey = j.at("idempotency_key").get<std::string>();
  s.origin.digest = digestFromStore(j.value("request_digest", ""));
  return s;
}

void throwErrno(const std::string& what, const fs::path& path) {
  throw std::runtime_error(what + " " + path.string() + ": " + std::strerror(errno));
}

}  // namespace

JobStore::JobStore(fs::path dataDir) {
  if (dataDir.empty()) return;
  dir_ = dataDir / "jobs";
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw std::runtime_error("cannot create " + dir_.string() + ": " + (ec ? ec.message() : "not a directory"));
  // Fail at startup, not at the first finished job, when the folder is not writable.
  const fs::path probe = dir_ / ".write-probe";
  writeAtomic(probe, "", 0);
  fs::remove(probe, ec);
}

fs::path JobStore::file(const std::string& id, const char* ext) const { return dir_ / (id + ext); }

void JobStore::writeAtomic(const fs::path& path, const void* data, size_t size) const {
  const fs::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throwErrno("cannot create", tmp);
  // A failed write (disk full, EFBIG over RLIMIT_FSIZE, EIO) leaves no partial file behind.
  auto fail = [&](const char* what, bool fdOpen, const fs::path& named) {
    const int err = errno;
    if (fdOpen) ::close(fd);
    ::unlink(tmp.c_str());
    errno = err;
    throwErrno(what, named);
  };
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) errno = ENOSPC;
    if (n <= 0) fail("cannot write", true, tmp);
    p += n;
    left -= size_t(n);
  }
  if (::fsync(fd) != 0) fail("cannot flush", true, tmp);
  if (::close(fd) != 0) fail("cannot flush", false, tmp);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename into", false, path);
  // The rename itself must survive a crash too.
  if (const int dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void JobStore::markSubmitted(const Job& job) {
  if (!enabled()) return;
  const std::string r = record(job.status(), job.origin());
  writeAtomic(file(job.id(), kMarker), r.data(), r.size());
}

void JobStore::saveFinished(const api::JobStatus& s, const JobOrigin& origin, const ImageBytes& image) {
  if (!enabled()) return;
  if (image) writeAtomic(file(s.id, s.format == ImageFormat::Exr ? ".exr" : ".png"), image->data(), image->size());
  const std::string r = record(s, origin);
  writeAtomic(file(s.id, kStatus), r.data(), r.size());
  std::error_code ec;
  fs::remove(file(s.id, kMarker), ec);
}

void JobStore::remove(const std::string& id) {
  if (!enabled()) return;
  std::error_code ec;
  for (const char* ext : {kStatus, ".png", ".exr", kMarker}) fs::remove(file(id, ext), ec);
}

std::optional<std::vector<unsigned char>> JobStore::readImage(const std::string& id, ImageFormat format) const {
  if (!enabled()) return std::nullopt;
  std::ifstream in(file(id, format == ImageFormat::Exr ? ".exr" : ".png"), std::ios::binary);
  if (!in) return std::nullopt;
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<StoredJob> JobStore::load() {
  std::vector<StoredJob> jobs;
  if (!enabled()) return jobs;
  std::set<std::string> ids;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir_, ec)) {
    const fs::path p = entry.path();
    if (p.extension() == ".tmp") {  // a write the crash cut short
      fs::remove(p, ec);
      continue;
    }
    if ((p.extension() == kStatus || p.extension() == kMarker) && isJobId(p.stem().string()))
      ids.insert(p.stem().string());
  }
  for (const std::string& id : ids) {
    const bool finished = fs::exists(file(id, kStatus), ec);
    try {
      StoredJob s = parseRecord(file(id, finished ? kStatus : kMarker));
      if (s.status.id != id) throw std::runtime_error("the id inside does not match the file name");
      if (!finished || !api::isTerminal(s.status.state)) {
        s.status.state = api::JobState::Failed;
        s.status.queuePosition = 0;
        s.status.error = api::JobError{"interrupted", "the server stopped while the job was queued or running"};
        s.status.finishedAt = unixNow();
        const Job job(s.origin, s.status);
        saveFinished(job, nullptr);
      } else {
        fs::remove(file(id, kMarker), ec);  // the crash came between status and marker removal
      }
      jobs.push_back(std::move(s));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "specula serve: skipping stored job %s: %s\n", id.c_str(), e.what());
    }
  }
  return jobs;
}

}  // namespace specula::server
