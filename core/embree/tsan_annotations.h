#pragma once
// Happens-before edges that ThreadSanitizer cannot see (internal to core/embree). rtcCommitScene
// runs our bounds callbacks on TBB worker threads and hands the work to them and back inside TBB,
// whose synchronisation (futexes, atomics in an uninstrumented library) TSan does not observe: it
// would report the callbacks' reads of a ShapeGroup against the committing thread's writes before
// the commit and its frees after it (scripts/sanitize.sh, tsan). The callbacks acquire the group
// on entry and release it on exit; the committing thread releases every group before the commit
// and acquires them after it, which is exactly Embree's contract. No-ops unless built with TSan.
#if defined(__SANITIZE_THREAD__)
#define SPECULA_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SPECULA_TSAN 1
#endif
#endif

#ifdef SPECULA_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace specula::detail {

inline void tsanAcquire([[maybe_unused]] const void* addr) {
#ifdef SPECULA_TSAN
  __tsan_acquire(const_cast<void*>(addr));
#endif
}

inline void tsanRelease([[maybe_unused]] const void* addr) {
#ifdef SPECULA_TSAN
  __tsan_release(const_cast<void*>(addr));
#endif
}

}  // namespace specula::detail
