#pragma once
// X-Request-Id: every response carries one, the client's when it sent a sane one (1 to 128
// printable ASCII characters, no space), else a new one (16 random bytes in hex). The response
// header is where the rest of the server (problem documents, the access log) finds it.
#include <string>
#include <string_view>

#include <httplib.h>

namespace specula::server {

inline constexpr const char* kRequestIdHeader = "X-Request-Id";

bool isSaneRequestId(std::string_view id);
std::string newRequestId();  // 32 lowercase hex digits

// The id of the request `res` answers: the one already on `res`, else the client's or a new one,
// which is then set on `res`.
std::string assignRequestId(const httplib::Request& req, httplib::Response& res);

}  // namespace specula::server
