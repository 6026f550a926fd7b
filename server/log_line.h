#pragma once
// The server's log on stderr: one JSON object per line, each with `ts` (RFC 3339, UTC, ms) and
// `msg`, then the line's own members. Lines are written whole (one fwrite), so that lines from
// different threads never interleave.
#include <chrono>
#include <string>

#include <nlohmann/json.hpp>

namespace specula::server {

std::string rfc3339Utc(std::chrono::system_clock::time_point t);  // 2024-05-01T12:34:56.789Z

// {"ts":..., "msg": msg, ...fields}: fields must be an object (or null).
std::string logLine(std::chrono::system_clock::time_point t, const std::string& msg, const nlohmann::ordered_json& fields);
void writeLog(const std::string& msg, const nlohmann::ordered_json& fields = nullptr);  // now, to stderr

}  // namespace specula::server
