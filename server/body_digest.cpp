#include "server/body_digest.h"

#include <openssl/evp.h>

#include <cstdint>
#include <cstdio>
#include <stdexcept>

namespace specula::server {
namespace {

std::string hex(const unsigned char* bytes, size_t n) {
  static const char* const kDigits = "0123456789abcdef";
  std::string out(2 * n, '0');
  for (size_t i = 0; i < n; ++i) {
    out[2 * i] = kDigits[bytes[i] >> 4];
    out[2 * i + 1] = kDigits[bytes[i] & 15];
  }
  return out;
}

// The FNV-1a of the earlier records, with the offset basis they were written with (a digit short
// of FNV's 14695981039346656037; kept so that they still match).
std::string fnv1aHex(std::string_view s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

std::string sha256Hex(std::string_view data) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (EVP_Digest(data.data(), data.size(), md, &n, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256 failed (libcrypto)");
  return hex(md, n);
}

BodyDigest digestBody(std::string_view body) { return {sha256Hex(body), fnv1aHex(body)}; }

std::string storedDigest(const BodyDigest& d) { return d.sha256.empty() ? d.fnv1a : d.sha256; }

BodyDigest digestFromStore(const std::string& text) {
  if (text.size() == 64) return {text, ""};
  if (text.size() == 16) return {"", text};
  return {};  // matches nothing
}

bool sameBody(const BodyDigest& a, const BodyDigest& b) {
  if (!a.sha256.empty() && !b.sha256.empty()) return a.sha256 == b.sha256;
  if (!a.fnv1a.empty() && !b.fnv1a.empty()) return a.fnv1a == b.fnv1a;
  return false;
}

}  // namespace specula::server
