// The hostile-input corpus against one running server, while legitimate renders and health probes
// run beside it: every case gets its 4xx problem document, nothing leaks, nothing else suffers.
#include <gtest/gtest.h>

#include <map>

#include "server/hostile/hostile_env.h"
#include "support/sanitized_build.h"

namespace specula::test::hostile {
namespace {

// Under ASan/TSan the server runs several to tens of times slower (ASan's slow unwinder on every
// allocation: a 300k-vertex scene takes 70 s); there the time budgets are scaled.
constexpr int kTimeScale = kSanitizedBuild ? 15 : 1;

using nlohmann::json;
using std::chrono::milliseconds;

constexpr const char* kProblems = "https://specula.dev/problems/";

class Environment : public ::testing::Environment {
 public:
  void SetUp() override { HostileEnvironment::get().start(); }
  void TearDown() override { HostileEnvironment::get().stop(); }
};
[[maybe_unused]] const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new Environment);

std::string withJob(std::string path, const std::string& job) {
  for (size_t at = path.find("{job}"); at != std::string::npos; at = path.find("{job}"))
    path.replace(at, 5, job);
  return path;
}

struct Reply {
  int status = 0;
  std::string contentType, body, error;
  milliseconds elapsed{0};
};

Reply send(const HostileCase& hc, const CaseContext& ctx) {
  HostileEnvironment& env = HostileEnvironment::get();
  Reply out;
  const auto t0 = std::chrono::steady_clock::now();
  if (hc.raw) {
    const RawReply r = rawRequest(env.server().port(), hc.raw(ctx));
    out.status = r.status;
    out.contentType = headerValue(r.headers, "Content-Type");
    out.body = r.body;
    if (!r.status) out.error = "no response (closed: " + std::to_string(r.closed) + ")";
  } else {
    auto c = env.server().client(std::chrono::seconds(30));
    httplib::Request req;
    req.method = hc.method;
    req.path = withJob(hc.path, ctx.jobId);
    req.headers = hc.headers;
    if (hc.authorization) req.headers.emplace("Authorization", *hc.authorization);
    if (!hc.contentType.empty()) req.headers.emplace("Content-Type", hc.contentType);
    if (hc.body) req.body = hc.body(ctx);
    const auto res = c->send(req);
    if (res) {
      out.status = res->status;
      out.contentType = res->get_header_value("Content-Type");
      out.body = res->body;
    } else {
      out.error = httplib::to_string(res.error());
    }
  }
  out.elapsed = std::chrono::duration_cast<milliseconds>(std::chrono::steady_clock::now() - t0);
  return out;
}

bool namesPointer(const json& problem, const std::string& pointer) {
  if (problem.value("pointer", std::string("\x01")) == pointer) return true;
  if (problem.contains("errors") && problem["errors"].is_array())
    for (const json& e : problem["errors"])
      if (e.is_object() && e.value("pointer", std::string("\x01")) == pointer) return true;
  return false;
}

std::string shown(const std::string& body) { return body.size() > 600 ? body.substr(0, 600) + "..." : body; }

// The message for a path out of the asset folder is the same whether or not the file exists there:
// the server is no oracle for the rest of the file system.
TEST(HostileAssets, ErrorsDoNotRevealWhetherAFileOutsideExists) {
  HostileEnvironment& env = HostileEnvironment::get();
  auto c = env.client();
  auto message = [&](const std::string& file) {
    json s = validScene();
    s["textures"] = {{"t", {{"type", "image"}, {"file", file}}}};
    s["objects"][0]["material"]["color"] = "t";
    const auto res = c->Post("/v1/validate", s.dump(), "application/json");
    if (!res || res->status != 400) return std::string("no 400");
    std::string m = json::parse(res->body)["errors"][0].value("message", "");
    const size_t at = m.find(file);
    return at == std::string::npos ? m : m.replace(at, file.size(), "NAME");
  };
  const std::pair<const char*, const char*> pairs[] = {{"../secret.txt", "../no-such-file.txt"},
                                                       {"link_to_outside/secret.txt", "link_to_outside/nothing.txt"},
                                                       {"../outside", "../no-such-folder"}};
  for (const auto& [existing, missing] : pairs) {
    EXPECT_EQ(message(existing), message(missing)) << existing << " / " << missing;
    EXPECT_NE(message(existing).find("leaves the asset root"), std::string::npos) << message(existing);
  }
}

class HostileCorpus : public ::testing::TestWithParam<HostileCase> {};

TEST_P(HostileCorpus, GetsItsProblemDocument) {
  const HostileCase& hc = GetParam();
  HostileEnvironment& env = HostileEnvironment::get();
  const Reply r = send(hc, env.context());
  const std::string what = hc.name + " (" + hc.category + ", " + (hc.raw ? "raw" : hc.method + " " + hc.path) + ")";
  ASSERT_TRUE(r.error.empty()) << what << ": " << r.error;
  EXPECT_EQ(r.status, hc.status) << what << ": expected " << hc.status << ", got " << r.status << "; body "
                                 << shown(r.body);
  EXPECT_EQ(r.contentType, "application/problem+json") << what << ": body " << shown(r.body);
  const json p = json::parse(r.body, nullptr, false);
  ASSERT_TRUE(p.is_object()) << what << ": not a JSON object: " << shown(r.body);
  EXPECT_EQ(p.value("status", 0), r.status) << what << ": " << shown(r.body);
  EXPECT_EQ(p.value("type", "").rfind(kProblems, 0), 0u) << what << ": " << shown(r.body);
  EXPECT_FALSE(p.value("title", "").empty()) << what;
  if (!hc.slug.empty()) {
    EXPECT_EQ(p.value("type", ""), kProblems + hc.slug) << what << ": " << shown(r.body);
  }
  if (!hc.pointer.empty()) {
    EXPECT_TRUE(namesPointer(p, hc.pointer)) << what << ": expected the pointer " << shown(hc.pointer) << " in "
                                             << shown(r.body);
  }
  EXPECT_EQ(r.body.find(env.secret()), std::string::npos) << what << ": the secret leaked: " << shown(r.body);
  // Where the server keeps its assets is not the client's business, unless the client named it.
  const std::string sent = hc.raw ? hc.raw(env.context()) : (hc.body ? hc.body(env.context()) : "");
  if (sent.find(env.context().assetsDir) == std::string::npos) {
    EXPECT_EQ(r.body.find(env.context().assetsDir), std::string::npos) << what << ": " << shown(r.body);
  }
  EXPECT_LT(r.elapsed, milliseconds(hc.withinMs) * kTimeScale) << what;
}

std::string caseName(const ::testing::TestParamInfo<HostileCase>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Case, HostileCorpus, ::testing::ValuesIn(allCases()), caseName);

// Runs after the corpus (parameterised suites run in the order they are defined, after plain
// tests): the legitimate traffic never noticed, and no bad request left anything behind.
class AfterCorpus : public ::testing::TestWithParam<int> {};

TEST_P(AfterCorpus, ServerStayedHealthyAndLegitimateJobsWereUnaffected) {
  HostileEnvironment& env = HostileEnvironment::get();
  const TrafficReport t = env.stopTraffic();
  std::string failures;
  for (const std::string& f : t.failures) failures += "\n  " + f;
  std::printf("[ traffic  ] %d legitimate renders (slowest %lld ms), %d health probes (slowest %lld ms)\n", t.renders,
              (long long)t.maxRender.count(), t.probes, (long long)t.maxProbe.count());
  EXPECT_GE(t.renders, 2);
  EXPECT_EQ(t.rendersFailed, 0) << failures;
  EXPECT_EQ(t.rendersWrong, 0) << failures;
  EXPECT_GE(t.probes, 10);
  EXPECT_EQ(t.probesFailed, 0) << failures;
  EXPECT_LT(t.maxProbe, milliseconds(2000));

  auto c = env.client();
  for (const char* path : {"/healthz", "/livez", "/readyz"}) {
    const auto res = c->Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 200) << path;
  }
  // Only the legitimate jobs exist: no hostile request was queued, and every job succeeded.
  const auto list = c->Get("/v1/jobs");
  ASSERT_TRUE(list && list->status == 200);
  const json jobs = json::parse(list->body)["jobs"];
  EXPECT_EQ(int(jobs.size()), env.legitimateJobsSubmitted()) << list->body.substr(0, 2000);
  for (const json& j : jobs) EXPECT_EQ(j.value("state", ""), "succeeded") << j.dump();
  // No request was answered with a 5xx, nor did the server crash.
  const std::string log = env.server().log();
  EXPECT_EQ(log.find("\"status\":5"), std::string::npos) << log.substr(0, 4000);
  std::map<std::string, int> tally;
  for (const HostileCase& hc : allCases()) tally[hc.category]++;
  for (const auto& [category, n] : tally) std::printf("[ corpus   ] %-20s %d cases\n", category.c_str(), n);
}

INSTANTIATE_TEST_SUITE_P(Last, AfterCorpus, ::testing::Values(0));

}  // namespace
}  // namespace specula::test::hostile
