#include "api/asset_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "api/asset_path.h"

namespace specula::api {
namespace {

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string openProblem(const std::string& relative, int err) {
  switch (err) {
    case EXDEV: return leavesRootMessage(relative);
    case ENOENT:
    case ENOTDIR: return "file not found: " + quotedName(relative) + " (relative to the asset root)";
    default: return "cannot open " + quotedName(relative) + ": " + std::strerror(err);
  }
}

std::string overLimit(const std::string& relative, long long size, long long maxBytes) {
  return "file " + quotedName(relative) + " is " + std::to_string(size) + " bytes, over the limit of " +
         std::to_string(maxBytes);
}

// Opens and checks the file; `fd` holds it when the result is nullopt; `size` is its fstat size.
std::optional<std::string> openChecked(const std::filesystem::path& root, const std::string& relative,
                                       long long maxBytes, BeneathMethod method, Fd& fd, long long& size) {
  if (auto problem = assetNameProblem(root, relative)) return problem;
  Fd rootFd;
  rootFd.fd = ::open(root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (rootFd.fd < 0) return std::string("cannot open the asset root: ") + std::strerror(errno);
  int err = 0;
  fd.fd = openBeneath(rootFd.fd, relative, method, err);
  if (fd.fd < 0) return openProblem(relative, err);
  struct stat st {};
  if (::fstat(fd.fd, &st) != 0) return "cannot open " + quotedName(relative) + ": " + std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return "not a regular file: " + quotedName(relative);
  size = static_cast<long long>(st.st_size);
  if (size > maxBytes) return overLimit(relative, size, maxBytes);
  return std::nullopt;
}

}  // namespace

std::variant<AssetBytes, std::string> readAssetFile(const std::filesystem::path& root, const std::string& relative,
                                                    long long maxBytes, BeneathMethod method) {
  Fd fd;
  long long size = 0;
  if (auto problem = openChecked(root, relative, maxBytes, method, fd, size)) return *problem;
  // The size may change while we read: read to the end, never past the limit.
  AssetBytes bytes;
  bytes.reserve(size_t(size));
  unsigned char buf[65536];
  while (true) {
    const ssize_t n = ::read(fd.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return "cannot read " + quotedName(relative) + ": " + std::strerror(errno);
    if (n == 0) break;
    if ((long long)(bytes.size()) + n > maxBytes) return overLimit(relative, (long long)bytes.size() + n, maxBytes);
    bytes.insert(bytes.end(), buf, buf + n);
  }
  return bytes;
}

std::optional<std::string> checkAssetFile(const std::filesystem::path& root, const std::string& relative,
                                          long long maxBytes, BeneathMethod method) {
  Fd fd;
  long long size = 0;
  return openChecked(root, relative, maxBytes, method, fd, size);
}

}  // namespace specula::api
