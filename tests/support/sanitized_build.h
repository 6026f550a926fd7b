#pragma once
// Whether this test (and so the server it starts, built the same way) runs under ASan or TSan
// (scripts/sanitize.sh): such builds run several to tens of times slower and keep shadow memory,
// so timing and memory bounds allow for them; the normal build checks the figures as stated.
namespace specula::test {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitizedBuild = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kSanitizedBuild = true;
#else
inline constexpr bool kSanitizedBuild = false;
#endif
#else
inline constexpr bool kSanitizedBuild = false;
#endif

}  // namespace specula::test
