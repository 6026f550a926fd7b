#pragma once
// What an Idempotency-Key replay compares: the request body's SHA-256 (OpenSSL's libcrypto), so
// that no one can craft a second body that passes for the first. Job records written before kept a
// 64-bit FNV-1a of the body instead; a request is still compared with those by that.
#include <string>
#include <string_view>

namespace specula::server {

struct BodyDigest {
  std::string sha256;  // 64 lowercase hex digits; empty for a record that only has the old digest
  std::string fnv1a;   // 16 lowercase hex digits; empty for a record written with SHA-256
};

BodyDigest digestBody(std::string_view body);  // both
std::string sha256Hex(std::string_view data);
// The digest as a job record stores it, and back (by its length).
std::string storedDigest(const BodyDigest& d);
BodyDigest digestFromStore(const std::string& text);
// True when both stand for the same body: by SHA-256 where both have it, else by FNV-1a.
bool sameBody(const BodyDigest& a, const BodyDigest& b);

}  // namespace specula::server
