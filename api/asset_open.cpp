#include "api/asset_open.h"

#include <fcntl.h>
#include <linux/openat2.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <deque>
#include <vector>

namespace specula::api {
namespace {

constexpr int kFileFlags = O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY;
constexpr int kMaxSymlinks = 40;  // as the kernel's own limit

std::deque<std::string> components(const std::string& path) {
  std::deque<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t slash = path.find('/', start);
    out.push_back(path.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return out;
}

// -1 with `err` set, or the fd (retrying the kernel's EAGAIN: a rename raced a `..` check).
int openat2Beneath(int rootFd, const std::string& relative, int& err) {
  open_how how{};
  how.flags = kFileFlags;
  how.resolve = RESOLVE_BENEATH | RESOLVE_NO_MAGICLINKS;
  for (int attempt = 0; attempt < 16; ++attempt) {
    const long fd = ::syscall(SYS_openat2, rootFd, relative.c_str(), &how, sizeof how);
    if (fd >= 0) return int(fd);
    err = errno;
    if (err != EAGAIN && err != EINTR) return -1;
  }
  return -1;
}

// One component at a time, each opened O_NOFOLLOW relative to the directory before it. A symlink
// is read (readlinkat) and its target's components walked in its place, never handed to the
// kernel to follow: absolute targets and `..` above the root give EXDEV. `..` pops back to the
// directory fd walked through, so it cannot climb above the root. Limitation against the kernel
// path: a directory renamed out of the root while walked through is not noticed (openat2 notices).
int walkBeneath(int rootFd, const std::string& relative, int& err) {
  std::vector<int> dirs;  // the directories walked into, beneath rootFd (owned)
  struct CloseAll {
    std::vector<int>& fds;
    ~CloseAll() {
      for (int fd : fds) ::close(fd);
    }
  } closeAll{dirs};
  auto here = [&] { return dirs.empty() ? rootFd : dirs.back(); };
  auto openHere = [&] {  // the path ends at a directory: open it (the caller refuses it)
    const int fd = ::openat(here(), ".", kFileFlags);
    if (fd < 0) err = errno;
    return fd;
  };
  std::deque<std::string> pending = components(relative);
  int symlinks = 0;
  while (!pending.empty()) {
    const std::string name = pending.front();
    pending.pop_front();
    const bool last = pending.empty();
    if (name.empty() || name == ".") {
      if (last) return openHere();
      continue;
    }
    if (name == "..") {
      if (dirs.empty()) {
        err = EXDEV;
        return -1;
      }
      ::close(dirs.back());
      dirs.pop_back();
      if (last) return openHere();
      continue;
    }
    const int flags = last ? kFileFlags | O_NOFOLLOW : O_RDONLY | O_CLOEXEC | O_DIRECTORY | O_NOFOLLOW;
    const int fd = ::openat(here(), name.c_str(), flags);
    if (fd >= 0) {
      if (last) return fd;
      dirs.push_back(fd);
      continue;
    }
    err = errno;
    if (err != ELOOP && err != ENOTDIR) return -1;
    // ELOOP (or ENOTDIR, for O_DIRECTORY): perhaps a symlink. Read it and walk its target.
    std::string target(4096, '\0');
    const ssize_t n = ::readlinkat(here(), name.c_str(), target.data(), target.size());
    if (n < 0) return -1;  // not a symlink (EINVAL): the open's own error stands
    if (size_t(n) >= target.size()) {
      err = ENAMETOOLONG;
      return -1;
    }
    target.resize(size_t(n));
    if (++symlinks > kMaxSymlinks) {
      err = ELOOP;
      return -1;
    }
    if (target.empty()) {
      err = ENOENT;
      return -1;
    }
    if (target[0] == '/') {
      err = EXDEV;
      return -1;
    }
    const std::deque<std::string> parts = components(target);
    pending.insert(pending.begin(), parts.begin(), parts.end());
  }
  return openHere();  // the relative path was empty
}

}  // namespace

int openBeneath(int rootFd, const std::string& relative, BeneathMethod method, int& err) {
  if (method == BeneathMethod::Auto) {
    const int fd = openat2Beneath(rootFd, relative, err);
    if (fd >= 0 || (err != ENOSYS && err != EPERM)) return fd;  // seccomp filters say either
  }
  return walkBeneath(rootFd, relative, err);
}

}  // namespace specula::api
