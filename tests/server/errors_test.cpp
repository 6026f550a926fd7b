// Every error status the API answers, each an RFC 9457 problem document with a stable type.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <thread>

#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

using nlohmann::json;
using std::chrono::seconds;

constexpr const char* kProblems = "https://specula.dev/problems/";

// The response is a problem document of this status and type; returns its body.
json expectProblem(const httplib::Result& res, int status, const std::string& slug) {
  if (!res) {
    ADD_FAILURE() << "no response: " << httplib::to_string(res.error());
    return json::object();
  }
  EXPECT_EQ(res->status, status) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json") << res->body;
  json body = json::parse(res->body, nullptr, false);
  EXPECT_EQ(body.value("type", ""), kProblems + slug) << res->body;
  EXPECT_EQ(body.value("status", 0), status);
  EXPECT_FALSE(body.value("title", "").empty());
  return body;
}

TEST(ServerErrors, MalformedJsonIs400) {
  ServerProcess server;
  auto c = server.client();
  const json p = expectProblem(c->Post("/v1/jobs", "{\"image\": {", "application/json"), 400, "invalid-json");
  ASSERT_TRUE(p["errors"].is_array());
  EXPECT_NE(p["errors"][0]["message"].get<std::string>().find("invalid JSON"), std::string::npos) << p.dump();
  expectProblem(c->Post("/v1/render", "", "application/json"), 400, "invalid-json");
}

TEST(ServerErrors, InvalidSceneIs400WithTheJsonPointer) {
  ServerProcess server;
  auto c = server.client();
  json scene = json::parse(backgroundScene(8, 8));
  scene["objects"] = {{{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", -1}, {"material", {{"color", 0.5}}}}};
  scene["render"]["sampels"] = 4;
  const json p = expectProblem(c->Post("/v1/jobs", scene.dump(), "application/json"), 400, "invalid-scene");
  ASSERT_EQ(p["errors"].size(), 2u) << p.dump();
  std::vector<std::string> pointers;
  for (const json& e : p["errors"]) pointers.push_back(e["pointer"]);
  EXPECT_NE(std::find(pointers.begin(), pointers.end(), "/objects/0/radius"), pointers.end()) << p.dump();
  EXPECT_NE(std::find(pointers.begin(), pointers.end(), "/render/sampels"), pointers.end()) << p.dump();
  EXPECT_EQ(p["pointer"], p["errors"][0]["pointer"]);
  EXPECT_EQ(json::parse(c->Get("/v1/jobs")->body)["jobs"].size(), 0u);  // nothing was queued

  // Limits of the deployment are scene errors too.
  ServerProcess strict({{"--max-spp", "8"}});
  auto s = strict.client();
  const json q = expectProblem(s->Post("/v1/jobs", backgroundScene(8, 8, 0.5, 64), "application/json"), 400, "invalid-scene");
  EXPECT_EQ(q["pointer"], "/render/spp");
}

TEST(ServerErrors, UnknownJobsAndRoutesAre404) {
  ServerProcess server;
  auto c = server.client();
  expectProblem(c->Get("/v1/jobs/0123456789abcdef0123456789abcdef"), 404, "not-found");
  expectProblem(c->Get("/v1/jobs/not-an-id/image"), 404, "not-found");
  expectProblem(c->Post("/v1/jobs/0123456789abcdef0123456789abcdef/cancel"), 404, "not-found");
  expectProblem(c->Get("/v2/anything"), 404, "not-found");
  const auto wrongMethod = c->Put("/v1/jobs", "{}", "application/json");
  expectProblem(wrongMethod, 405, "method-not-allowed");
  EXPECT_EQ(wrongMethod->get_header_value("Allow"), "GET, HEAD, POST");  // GET answers HEAD too
}

// RFC 9110: a method the path does not have is 405 with Allow, whatever the method, even ones
// httplib cannot parse, and before anything about the request's body.
TEST(ServerErrors, EveryMethodAPathLacksIs405WithAllow) {
  ServerProcess server;
  for (const char* method : {"TRACE", "OPTIONS", "QUERY", "PUT"}) {
    const std::string reply =
        rawExchange(server.port(), std::string(method) + " /v1/render HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(reply.rfind("HTTP/1.1 405", 0), 0u) << method << ": " << reply;
    EXPECT_NE(reply.find("Allow: POST\r\n"), std::string::npos) << method << ": " << reply;
    EXPECT_NE(reply.find("problems/method-not-allowed"), std::string::npos) << method << ": " << reply;
  }
  // A GET with a body on a POST-only path: the method is what is wrong.
  const std::string get = rawExchange(
      server.port(), "GET /v1/validate HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\n\r\n{}");
  EXPECT_EQ(get.rfind("HTTP/1.1 405", 0), 0u) << get;
  // Unknown paths stay 404 whatever the method.
  for (const char* method : {"TRACE", "QUERY"}) {
    const std::string unknown =
        rawExchange(server.port(), std::string(method) + " /v2/x HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(unknown.rfind("HTTP/1.1 404", 0), 0u) << unknown;
  }
}

TEST(ServerErrors, ImageOfAnUnfinishedJobIs409) {
  ServerProcess server({{"--max-spp", "65536"}});
  auto c = server.client();
  const std::string id = postJob(*c, heavyScene())["id"];
  const json p = expectProblem(c->Get("/v1/jobs/" + id + "/image"), 409, "image-not-ready");
  EXPECT_EQ(p["job_id"], id);
  c->Post("/v1/jobs/" + id + "/cancel");
}

TEST(ServerErrors, BodyOverTheLimitIs413) {
  ServerProcess server({{"--max-body-bytes", "1000"}});
  auto c = server.client();
  json scene = json::parse(backgroundScene(8, 8));
  scene["padding_key_that_is_long"] = std::string(2000, 'x');
  const json p = expectProblem(c->Post("/v1/jobs", scene.dump(), "application/json"), 413, "payload-too-large");
  EXPECT_EQ(p["limit"], 1000);
}

// Sent raw: httplib's client stops writing (and drops the answer) once it sees the server close
// its side after an early 413, which would make this a race between its chunks and the answer.
TEST(ServerErrors, ChunkedBodyOverTheLimitIs413Too) {
  ServerProcess server({{"--max-body-bytes", "1000"}});
  const std::string big = std::string(3000, ' ') + backgroundScene(8, 8);
  std::string request = "POST /v1/jobs HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
                        "Transfer-Encoding: chunked\r\n\r\n";  // no length given
  for (size_t at = 0; at < big.size(); at += 500) {
    const std::string chunk = big.substr(at, 500);
    char size[16];
    std::snprintf(size, sizeof size, "%zx\r\n", chunk.size());
    request += size + chunk + "\r\n";
  }
  request += "0\r\n\r\n";
  const std::string reply = rawExchange(server.port(), request);
  EXPECT_EQ(reply.rfind("HTTP/1.1 413", 0), 0u) << reply;
  EXPECT_NE(reply.find(std::string(kProblems) + "payload-too-large"), std::string::npos) << reply;
  EXPECT_EQ(server.client()->Get("/healthz")->status, 200);  // the server goes on
}

TEST(ServerErrors, PostWithoutContentLengthHasNoBodyAndIsAnsweredAtOnce) {
  ServerProcess server;
  // What `curl -X POST URL` sends: no Content-Length, no body. httplib on its own would wait
  // for the connection to close and answer 400.
  const auto start = std::chrono::steady_clock::now();
  const std::string reply =
      rawExchange(server.port(), "POST /v1/jobs/0123456789abcdef0123456789abcdef/cancel HTTP/1.1\r\n"
                                 "Host: localhost\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(reply.rfind("HTTP/1.1 404", 0), 0u) << reply;
  EXPECT_LT(std::chrono::steady_clock::now() - start, seconds(4));  // well inside the 5 s read timeout
  const std::string submit = rawExchange(server.port(), "POST /v1/jobs HTTP/1.1\r\nHost: localhost\r\n"
                                                        "Content-Type: application/json\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(submit.rfind("HTTP/1.1 400", 0), 0u) << submit;
  EXPECT_NE(submit.find("invalid-json"), std::string::npos) << submit;
}

TEST(ServerErrors, ImageOverThePixelLimitIs413) {
  ServerProcess server({{"--max-pixels", "1000"}});
  auto c = server.client();
  const json p = expectProblem(c->Post("/v1/jobs", backgroundScene(64, 64), "application/json"), 413, "image-too-large");
  EXPECT_EQ(p["pointer"], "/image");
  expectProblem(c->Post("/v1/render", backgroundScene(40, 40), "application/json"), 413, "image-too-large");
  postJob(*c, backgroundScene(40, 25));  // exactly at the limit
}

TEST(ServerErrors, BodyThatIsNotJsonMediaTypeIs415) {
  ServerProcess server;
  auto c = server.client();
  expectProblem(c->Post("/v1/jobs", backgroundScene(8, 8), "text/plain"), 415, "unsupported-media-type");
  expectProblem(c->Post("/v1/render", backgroundScene(8, 8), "application/x-www-form-urlencoded"), 415,
                "unsupported-media-type");
  postJob(*c, backgroundScene(8, 8), 202, {{"Content-Type", "application/json; charset=utf-8"}});
}

TEST(ServerErrors, FullQueueIs429WithRetryAfter) {
  ServerProcess server({{"--max-spp", "65536", "--workers", "1", "--queue", "1"}});
  auto c = server.client();
  const std::string running = postJob(*c, heavyScene())["id"];
  const std::string waiting = postJob(*c, heavyScene())["id"];
  for (const char* path : {"/v1/jobs", "/v1/render"}) {
    const auto res = c->Post(path, backgroundScene(8, 8), "application/json");
    expectProblem(res, 429, "queue-full");
    ASSERT_TRUE(res->has_header("Retry-After"));
    EXPECT_GE(std::stoi(res->get_header_value("Retry-After")), 1);
  }
  c->Post("/v1/jobs/" + waiting + "/cancel");
  postJob(*c, backgroundScene(8, 8));  // room again
  c->Post("/v1/jobs/" + running + "/cancel");
}

TEST(ServerErrors, DrainingServerAnswers503ThenExitsCleanly) {
  ServerProcess server({{"--max-spp", "65536", "--grace-seconds", "60"}});
  auto c = server.client();
  const std::string id = postJob(*c, heavyScene())["id"];
  waitForState(*c, id, "running");
  server.signal(SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + seconds(20);
  while (c->Get("/readyz")->status != 503 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  expectProblem(c->Get("/readyz"), 503, "shutting-down");
  const auto refused = c->Post("/v1/jobs", backgroundScene(8, 8), "application/json");
  expectProblem(refused, 503, "shutting-down");
  EXPECT_TRUE(refused->has_header("Retry-After"));
  expectProblem(c->Post("/v1/render", backgroundScene(8, 8), "application/json"), 503, "shutting-down");
  EXPECT_EQ(getStatus(*c, id)["state"], "running");  // status is still served while draining
  // The running job has its grace period; canceling it lets the server exit now.
  c->Post("/v1/jobs/" + id + "/cancel");
  EXPECT_EQ(server.wait(seconds(30)), 0) << server.log();
}

}  // namespace
}  // namespace specula::test
