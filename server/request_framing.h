#pragma once
// Checks on a request's head that must pass before its body is read (RFC 9112, 6.3): one
// Content-Length of digits only, a Transfer-Encoding of exactly "chunked" and never beside a
// Content-Length, no body on GET, HEAD or OPTIONS, no multipart body (httplib would parse it itself), and a
// declared length the server is willing to read: a body a little over the limit (up to
// kDrainBytes more) is read and dropped so that its client sees the 413; one declared larger is
// answered 413 at once instead of being read to its end.
// A request that fails cannot be framed reliably, so its connection is closed after the answer.
#include <optional>

#include <httplib.h>

#include "api/problem.h"

namespace specula::server {

inline constexpr size_t kDrainBytes = 4u << 20;        // read and dropped past the body limit

std::optional<api::Problem> framingProblem(const httplib::Request& req, size_t maxBodyBytes);

}  // namespace specula::server
