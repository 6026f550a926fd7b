#pragma once
// Finished jobs on disk, so a restart keeps them: in DIR/jobs/, per job ID.json (status document and
// the Idempotency-Key it came with) and ID.png or ID.exr (the image), each written to a temporary
// file and renamed into place. An accepted job leaves ID.submitted until it finishes: a marker
// found at startup without its ID.json is a job the server lost (crash, kill -9), and comes back
// as failed with reason "interrupted". A store with an empty folder does nothing.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "server/job.h"

namespace specula::server {

struct StoredJob {
  JobOrigin origin;
  api::JobStatus status;
};

class JobStore {
 public:
  explicit JobStore(std::filesystem::path dataDir);  // creates DIR/jobs; throws std::runtime_error
  bool enabled() const { return !dir_.empty(); }

  void markSubmitted(const Job& job);
  // Image first, then the status, then the marker goes: a crash in between leaves the marker.
  void saveFinished(const api::JobStatus& status, const JobOrigin& origin, const ImageBytes& image);
  void saveFinished(const Job& job, const ImageBytes& image) { saveFinished(job.status(), job.origin(), image); }
  void remove(const std::string& id);
  std::optional<std::vector<unsigned char>> readImage(const std::string& id, ImageFormat format) const;
  // Every finished job, interrupted ones first turned into failed and saved. Unreadable files
  // are reported on stderr and skipped.
  std::vector<StoredJob> load();

 private:
  std::filesystem::path file(const std::string& id, const char* ext) const;
  void writeAtomic(const std::filesystem::path& path, const void* data, size_t size) const;

  std::filesystem::path dir_;
};

}  // namespace specula::server
