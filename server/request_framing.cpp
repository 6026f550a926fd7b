#include "server/request_framing.h"

#include <algorithm>
#include <cctype>

namespace specula::server {
namespace {

namespace problems = api::problems;

std::string trimmedLower(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
  std::string out = s.substr(b, e - b);
  for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool allDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

std::optional<api::Problem> framingProblem(const httplib::Request& req, size_t maxBodyBytes) {
  const size_t lengths = req.get_header_value_count("Content-Length");
  const std::string length = trimmedLower(req.get_header_value("Content-Length"));
  for (size_t i = 0; i < lengths; ++i) {
    const std::string v = trimmedLower(req.get_header_value("Content-Length", "", i));
    if (!allDigits(v)) return problems::invalidParameter("Content-Length must be a decimal number of bytes");
    if (v != length) return problems::invalidParameter("the request has several different Content-Length values");
  }
  // Declared far too large: answered before a byte of it is read (19 digits fit 64 bits).
  const std::string digits = lengths ? length.substr(std::min(length.find_first_not_of('0'), length.size() - 1)) : "";
  if (lengths && (digits.size() > 19 || std::stoull(digits) > maxBodyBytes + kDrainBytes))
    return problems::payloadTooLarge(maxBodyBytes);
  // httplib leaves the body of a GET unread, to be parsed as the next request: refused.
  const bool bodiless = req.method == "GET" || req.method == "HEAD" || req.method == "OPTIONS";
  if (bodiless && (req.has_header("Transfer-Encoding") || (lengths && digits != "0")))
    return problems::invalidParameter("a " + req.method + " request must not have a body");
  if (req.has_header("Transfer-Encoding")) {
    if (req.get_header_value_count("Transfer-Encoding") != 1 ||
        trimmedLower(req.get_header_value("Transfer-Encoding")) != "chunked")
      return problems::invalidParameter("the only Transfer-Encoding accepted is \"chunked\"");
    if (lengths) return problems::invalidParameter("a request must not have both Transfer-Encoding and Content-Length");
  }
  if (req.is_multipart_form_data()) return problems::unsupportedMediaType(req.get_header_value("Content-Type"));
  return std::nullopt;
}

}  // namespace specula::server
