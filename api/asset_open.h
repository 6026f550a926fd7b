#pragma once
// Opening a file beneath a directory, the kernel holding every component to it: no check of a
// name that a later open could see differently (a symlink swapped in between cannot escape).
#include <string>

namespace specula::api {

enum class BeneathMethod {
  Auto,  // openat2(RESOLVE_BENEATH), or the walk where openat2 is unavailable (ENOSYS, EPERM)
  Walk,  // always the walk: openat() one component at a time (the fallback, callable for tests)
};

// A read-only, non-blocking, close-on-exec fd of `relative` beneath the directory `rootFd`, or -1
// with `err` set to an errno value: EXDEV when resolution would leave the directory (a `..` above
// it, an absolute symlink, a relative one that climbs out), ELOOP for too many symlinks or a
// /proc magic link, otherwise what open(2) says (ENOENT, ENOTDIR, EACCES, ...). Symlinks that
// stay beneath the directory are followed. Non-blocking, so a FIFO does not hang the open.
int openBeneath(int rootFd, const std::string& relative, BeneathMethod method, int& err);

}  // namespace specula::api
