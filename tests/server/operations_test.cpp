// Running the server: configuration errors, the healthcheck subcommand, metrics, the access log,
// the OpenAPI document, CORS, and a clean exit on SIGTERM.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <regex>
#include <sstream>

#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

using nlohmann::json;

TEST(ServerOperations, BadSettingsAreAStartupErrorWithExitCode2) {
  const CommandResult flag = runSpecula({"serve", "--workers", "-1"});
  EXPECT_EQ(flag.code, 2);
  EXPECT_NE(flag.output.find("--workers must be an integer in [0, 256], got \"-1\""), std::string::npos) << flag.output;
  // No workers at all is for a cluster replica that serves the API only.
  const CommandResult none = runSpecula({"serve", "--workers", "0"});
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.output.find("--workers 0 is for a cluster replica"), std::string::npos) << none.output;
  const CommandResult both = runSpecula({"serve", "--cluster", "postgresql://x@127.0.0.1:1/x", "--data-dir", "/tmp"});
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.output.find("--data-dir and --cluster exclude each other"), std::string::npos) << both.output;
  const CommandResult notUrl = runSpecula({"serve", "--cluster", "host=db"});
  EXPECT_EQ(notUrl.code, 2);
  EXPECT_NE(notUrl.output.find("--cluster must be a postgresql:// URL"), std::string::npos) << notUrl.output;
  const CommandResult env = runSpecula({"serve"}, {{"SPECULA_PORT", "http"}});
  EXPECT_EQ(env.code, 2);
  EXPECT_NE(env.output.find("SPECULA_PORT must be an integer"), std::string::npos) << env.output;
  const CommandResult time = runSpecula({"serve", "--job-time-limit", "-3"});
  EXPECT_EQ(time.code, 2);
  EXPECT_NE(time.output.find("--job-time-limit"), std::string::npos) << time.output;
  const CommandResult unknown = runSpecula({"serve", "--wrokers", "2"});
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.output.find("unknown option --wrokers"), std::string::npos) << unknown.output;
  const CommandResult assets = runSpecula({"serve", "--assets-dir", "/no/such/dir"});
  EXPECT_EQ(assets.code, 2);
  const CommandResult help = runSpecula({"serve", "--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.output.find("SPECULA_MAX_PIXELS"), std::string::npos);
}

TEST(ServerOperations, EmptyVariablesCountAsUnset) {
  // As compose files and templates leave them: the defaults apply (and no token is required).
  ServerProcess server({{}, {{"SPECULA_WORKERS", ""}, {"SPECULA_API_TOKEN", ""}, {"SPECULA_QUEUE", ""}}});
  auto c = server.client();
  postJob(*c, backgroundScene(8, 8));
}

TEST(ServerOperations, HealthcheckSubcommandAndCleanStop) {
  ServerProcess server;
  const CommandResult ok = runSpecula({"healthcheck", "--port", std::to_string(server.port())});
  EXPECT_EQ(ok.code, 0) << ok.output;
  const CommandResult viaEnv = runSpecula({"healthcheck"}, {{"SPECULA_PORT", std::to_string(server.port())}});
  EXPECT_EQ(viaEnv.code, 0) << viaEnv.output;
  const std::string url = "http://127.0.0.1:" + std::to_string(server.port());
  const CommandResult viaUrl = runSpecula({"healthcheck", url});
  EXPECT_EQ(viaUrl.code, 0) << viaUrl.output;
  EXPECT_EQ(runSpecula({"healthcheck", url + "/no-such-route"}).code, 1);
  EXPECT_EQ(runSpecula({"healthcheck", "ftp://x"}).code, 2);
  const int port = server.port();
  EXPECT_EQ(server.stop(), 0) << server.log();
  EXPECT_NE(server.log().find("stopped"), std::string::npos);
  const CommandResult down = runSpecula({"healthcheck", "--port", std::to_string(port), "--timeout", "2"});
  EXPECT_EQ(down.code, 1) << down.output;
}

TEST(ServerOperations, MetricsCountJobsRaysAndRequestsByRoute) {
  ServerProcess server;
  auto c = server.client();
  const std::string id = postJob(*c, backgroundScene(8, 8))["id"];
  waitForState(*c, id, "succeeded");
  c->Get("/v1/jobs/" + id);
  c->Get("/v1/jobs/0123456789abcdef0123456789abcdef");
  // A request is counted right after its response is sent, so the scrape may come first: poll.
  const std::string counted404 =
      "specula_http_requests_total{route=\"/v1/jobs/{id}\",method=\"GET\",status=\"404\"} 1\n";
  std::string m;
  for (const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
       m.find(counted404) == std::string::npos && std::chrono::steady_clock::now() < deadline;) {
    const auto res = c->Get("/metrics");
    ASSERT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("Content-Type").rfind("text/plain; version=0.0.4", 0), 0u);
    m = res->body;
  }
  EXPECT_NE(m.find("specula_jobs{state=\"succeeded\"} 1\n"), std::string::npos) << m;
  EXPECT_NE(m.find("specula_jobs{state=\"running\"} 0\n"), std::string::npos) << m;
  EXPECT_NE(m.find("specula_queue_depth 0\n"), std::string::npos) << m;
  EXPECT_NE(m.find("specula_http_requests_total{route=\"/v1/jobs\",method=\"POST\",status=\"202\"} 1\n"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find(counted404), std::string::npos) << m;
  std::smatch rays;
  ASSERT_TRUE(std::regex_search(m, rays, std::regex("specula_rays_traced_total (\\d+)"))) << m;
  EXPECT_EQ(std::stoll(rays[1]), 64);  // one camera ray per pixel, all missing
  EXPECT_NE(m.find("# TYPE specula_render_seconds_total counter"), std::string::npos);
}

TEST(ServerOperations, AccessLogHasOneJsonLinePerRequest) {
  ServerProcess server;
  auto c = server.client();
  const auto missing = c->Get("/v1/jobs/0123456789abcdef0123456789abcdef", {{"X-Request-Id", "log-404"}});
  ASSERT_TRUE(missing);
  c->Get("/healthz", {{"X-Request-Id", "log-healthz"}});
  const auto created = c->Post("/v1/jobs", {{"X-Request-Id", "log-post"}}, backgroundScene(8, 8), "application/json");
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 202) << created->body;
  const std::string jobId = json::parse(created->body)["id"];
  const auto rendered =
      c->Post("/v1/render", {{"X-Request-Id", "log-render"}}, backgroundScene(8, 8), "application/json");
  ASSERT_TRUE(rendered);
  ASSERT_EQ(rendered->status, 200);
  ASSERT_EQ(server.stop(), 0);

  std::map<std::string, json> byId;  // request_id -> its access line
  std::istringstream lines(server.log());
  for (std::string line; std::getline(lines, line);) {
    const json j = json::parse(line, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "not a JSON line: " << line;
    ASSERT_TRUE(j.contains("ts") && j.contains("msg")) << line;
    EXPECT_TRUE(std::regex_match(j["ts"].get<std::string>(),
                                 std::regex(R"(20\d\d-[01]\d-[0-3]\dT[0-2]\d:[0-5]\d:[0-6]\d\.\d{3}Z)")))
        << line;
    if (j["msg"] == "access") byId[j.value("request_id", "")] = j;
  }
  ASSERT_EQ(byId.count("log-404"), 1u) << server.log();
  const json& a = byId["log-404"];
  EXPECT_EQ(a["method"], "GET");
  EXPECT_EQ(a["path"], "/v1/jobs/0123456789abcdef0123456789abcdef");
  EXPECT_EQ(a["route"], "/v1/jobs/{id}");
  EXPECT_EQ(a["status"], 404);
  EXPECT_EQ(a["bytes"], missing->body.size());
  EXPECT_TRUE(a["ms"].is_number() && a["ms"].get<double>() >= 0) << a;
  EXPECT_EQ(a["remote"], "127.0.0.1");
  EXPECT_EQ(a["job_id"], "0123456789abcdef0123456789abcdef");  // the {id} of the path
  std::set<std::string> keys;
  for (const auto& item : a.items()) keys.insert(item.key());
  EXPECT_EQ(keys, (std::set<std::string>{"ts", "msg", "request_id", "method", "path", "route", "status", "bytes", "ms",
                                         "remote", "job_id"}));

  ASSERT_EQ(byId.count("log-healthz"), 1u);
  EXPECT_EQ(byId["log-healthz"]["status"], 200);
  EXPECT_EQ(byId["log-healthz"]["route"], "/healthz");
  EXPECT_FALSE(byId["log-healthz"].contains("job_id"));
  ASSERT_EQ(byId.count("log-post"), 1u);
  EXPECT_EQ(byId["log-post"]["job_id"], jobId);  // the job it created (Location)
  ASSERT_EQ(byId.count("log-render"), 1u);
  EXPECT_EQ(byId["log-render"]["job_id"], rendered->get_header_value("X-Specula-Job-Id"));
  EXPECT_EQ(byId["log-render"]["bytes"], rendered->body.size());
}

TEST(ServerOperations, LivezAndValidate) {
  ServerProcess server;
  auto c = server.client();
  const auto live = c->Get("/livez");
  ASSERT_TRUE(live);
  EXPECT_EQ(live->status, 200);
  const auto ok = c->Post("/v1/validate", test::backgroundScene(8, 8), "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 204);
  EXPECT_TRUE(ok->body.empty());
  const auto bad = c->Post("/v1/validate", R"({"image": {"width": 0, "height": 4}})", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(bad->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_EQ(nlohmann::json::parse(bad->body)["pointer"], "/image/width");
  const auto wrongType = c->Post("/v1/validate", "{}", "text/plain");
  ASSERT_TRUE(wrongType);
  EXPECT_EQ(wrongType->status, 415);
  // Nothing was rendered or queued.
  EXPECT_EQ(nlohmann::json::parse(c->Get("/v1/jobs")->body)["jobs"].size(), 0u);
}

TEST(ServerOperations, ServesItsOpenApiDocument) {
  ServerProcess server;
  auto c = server.client();
  const auto res = c->Get("/v1/openapi.yaml");
  ASSERT_EQ(res->status, 200);
  std::ifstream in(std::string(SPECULA_SOURCE_DIR) + "/api/openapi.yaml");
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(res->body, file.str());  // one source: the file in the repository
  for (const char* path : {"/v1/jobs:", "/v1/jobs/{id}:", "/v1/jobs/{id}/cancel:", "/v1/jobs/{id}/image:",
                           "/v1/jobs/{id}/events:", "/v1/render:", "/healthz:", "/readyz:", "/metrics:", "JobStatus:",
                           "Problem:"})
    EXPECT_NE(res->body.find(path), std::string::npos) << path;
}

TEST(ServerOperations, ServesTheSceneJsonSchema) {
  ServerProcess server;
  auto c = server.client();
  const auto res = c->Get("/v1/scene.schema.json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/schema+json");
  std::ifstream in(std::string(SPECULA_SOURCE_DIR) + "/api/scene.schema.json");
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(res->body, file.str());  // one source: the file in the repository
  const auto schema = nlohmann::json::parse(res->body);
  EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(schema["$id"], "https://specula.dev/schemas/scene.schema.json");
  const auto index = nlohmann::json::parse(c->Get("/")->body);
  EXPECT_EQ(index["links"]["scene_schema"], "/v1/scene.schema.json");
}

TEST(ServerOperations, CorsHeadersWhenConfigured) {
  ServerProcess server({{"--cors-origin", "https://app.example"}});
  auto c = server.client();
  const auto pre = c->Options("/v1/jobs", {{"Origin", "https://app.example"}, {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(pre);
  EXPECT_EQ(pre->status, 204);
  EXPECT_EQ(pre->get_header_value("Access-Control-Allow-Origin"), "https://app.example");
  EXPECT_NE(pre->get_header_value("Access-Control-Allow-Headers").find("Authorization"), std::string::npos);
  const auto get = c->Get("/v1/jobs", {{"Origin", "https://app.example"}});
  EXPECT_EQ(get->get_header_value("Access-Control-Allow-Origin"), "https://app.example");

  ServerProcess plain;
  EXPECT_FALSE(plain.client()->Get("/v1/jobs")->has_header("Access-Control-Allow-Origin"));
}

}  // namespace
}  // namespace specula::test
