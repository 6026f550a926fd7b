#pragma once
// The hostile-input corpus: one entry per bad request, each with the answer the server must give.
// Bodies are built when the case runs (some are tens of megabytes, some need the test's temporary
// paths or a job id), from a CaseContext the shared server environment fills in.
#include <functional>
#include <ostream>
#include <optional>
#include <string>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

namespace specula::test::hostile {

// The one API token of the server under test.
inline constexpr const char* kToken = "hostile-token-7f3a9c";

struct CaseContext {
  std::string assetsDir;   // absolute, canonical
  std::string secretPath;  // absolute: a file outside the assets dir that must never be read
  std::string jobId;       // a finished (succeeded) job, created with Idempotency-Key kReusedKey
};
inline constexpr const char* kReusedKey = "hostile-reused-key";

struct HostileCase {
  std::string name;      // [A-Za-z0-9_], the gtest parameter name
  std::string category;  // for the tally in docs/reliability.md, "Hostile input"
  // An HTTP request sent with httplib's client ...
  std::string method = "POST";
  std::string path = "/v1/validate";  // "{job}" is replaced by CaseContext::jobId
  std::string contentType = "application/json";  // empty: no Content-Type header
  std::optional<std::string> authorization = std::string("Bearer ") + kToken;  // nullopt: no header
  httplib::Headers headers;                                                    // extra headers
  std::function<std::string(const CaseContext&)> body;                         // null: empty body
  // ... or, when set, these bytes over a raw socket (for what httplib will not send).
  std::function<std::string(const CaseContext&)> raw;

  int status = 400;
  std::string slug;     // the problem type expected (kProblemTypeBase + slug); empty: any type
  std::string pointer;  // a JSON Pointer the problem must name (as `pointer` or in `errors`); empty: none
  int withinMs = 10'000;  // the answer must come sooner than this
};

// gtest prints a failing parameter with this: the name, not the bytes.
inline void PrintTo(const HostileCase& c, std::ostream* os) { *os << c.name; }

using Mutation = std::function<void(nlohmann::json&, const CaseContext&)>;

// A small valid scene (8x8, a sphere, a point light), the base every scene case mutates.
nlohmann::json validScene();
// POST of validScene() after `mutate`, to /v1/validate, /v1/jobs or /v1/render in turn (the three
// share one reader), expecting 400 invalid-scene with `pointer` unless told otherwise.
HostileCase sceneCase(std::string name, std::string category, Mutation mutate, std::string pointer,
                      int status = 400, std::string slug = "invalid-scene");
// POST of this exact text to the next endpoint in turn.
HostileCase textCase(std::string name, std::string category, std::function<std::string(const CaseContext&)> body,
                     int status, std::string slug, std::string pointer = "");

// The corpus, by family of input.
std::vector<HostileCase> jsonCases();     // broken, truncated, deep, huge, non-finite
std::vector<HostileCase> sceneCases();    // wrong types, bad values, zero/negative/huge sizes
std::vector<HostileCase> assetCases();    // file references and data URIs
std::vector<HostileCase> httpCases();     // content types, methods, routes, tokens, bodies, parameters
std::vector<HostileCase> rawCases();      // malformed HTTP on a raw socket
std::vector<HostileCase> allCases();

}  // namespace specula::test::hostile
