#include "server/request_id.h"

#include <cstdint>
#include <cstdio>
#include <random>

namespace specula::server {

bool isSaneRequestId(std::string_view id) {
  if (id.empty() || id.size() > 128) return false;
  for (unsigned char c : id)
    if (c < 0x21 || c > 0x7e) return false;
  return true;
}

std::string newRequestId() {
  thread_local std::mt19937_64 rng = [] {
    std::random_device device;
    std::seed_seq seed{device(), device(), device(), device()};
    return std::mt19937_64(seed);
  }();
  char hex[33];
  std::snprintf(hex, sizeof hex, "%016llx%016llx", (unsigned long long)rng(), (unsigned long long)rng());
  return hex;
}

std::string assignRequestId(const httplib::Request& req, httplib::Response& res) {
  if (res.has_header(kRequestIdHeader)) return res.get_header_value(kRequestIdHeader);
  const std::string given = req.get_header_value(kRequestIdHeader);
  std::string id = isSaneRequestId(given) ? given : newRequestId();
  res.set_header(kRequestIdHeader, id);
  return id;
}

}  // namespace specula::server
