// Bearer authentication: off by default; when a token is configured every /v1 route but the
// OpenAPI document needs it, and the probes and metrics stay open.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

using nlohmann::json;

TEST(ServerAuth, WithoutATokenAnyoneMaySubmit) {
  ServerProcess server;
  auto c = server.client();
  postJob(*c, backgroundScene(8, 8));
  EXPECT_EQ(c->Get("/v1/jobs")->status, 200);
}

TEST(ServerAuth, WithATokenEveryJobRouteNeedsIt) {
  ServerProcess server({{}, {{"SPECULA_API_TOKEN", "s3cret-token"}}});
  auto c = server.client();
  for (const auto& res : {c->Post("/v1/jobs", backgroundScene(8, 8), "application/json"), c->Get("/v1/jobs"),
                          c->Get("/v1/jobs/0123456789abcdef0123456789abcdef"), c->Get("/v1/nothing-here")}) {
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 401) << res->body;
    EXPECT_EQ(res->get_header_value("WWW-Authenticate"), "Bearer realm=\"specula\"");
    EXPECT_EQ(json::parse(res->body)["type"], "https://specula.dev/problems/unauthorized");
  }
  const httplib::Headers wrong{{"Authorization", "Bearer s3cret-tokeN"}};
  const httplib::Headers shorter{{"Authorization", "Bearer s3cret"}};
  const httplib::Headers basic{{"Authorization", "Basic s3cret-token"}};
  for (const auto& h : {wrong, shorter, basic}) EXPECT_EQ(c->Get("/v1/jobs", h)->status, 401);

  const httplib::Headers right{{"Authorization", "Bearer s3cret-token"}};
  const std::string id = postJob(*c, backgroundScene(8, 8), 202, right)["id"];
  EXPECT_EQ(c->Get("/v1/jobs/" + id, right)->status, 200);

  for (const char* open : {"/healthz", "/readyz", "/metrics", "/v1/openapi.yaml", "/v1/scene.schema.json"})
    EXPECT_EQ(c->Get(open)->status, 200) << open;
}

// Sends the head, then after a pause the body (as a client does that writes them separately), and
// returns all the server wrote until it closed or 5 s passed.
std::string exchangeHeadThenBody(int port, const std::string& head, const std::string& body) {
  const int fd = connectLoopback(port);
  std::string reply;
  if (fd >= 0 &&
      ::send(fd, head.data(), head.size(), MSG_NOSIGNAL) == ssize_t(head.size())) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (::send(fd, body.data(), body.size(), MSG_NOSIGNAL) == ssize_t(body.size()))
      reply = readUntilClosed(fd, std::chrono::seconds(5));
  }
  if (fd >= 0) ::close(fd);
  return reply;
}

// A refused request's body is never read, so the connection must end with the answer: kept open, the
// body would be taken for the next request (a keep-alive client such as Python's requests got a 400
// for its next call, and a body shaped as a request was answered, unauthenticated).
TEST(ServerAuth, ARefusedBodyIsNotReadAsTheNextRequest) {
  ServerProcess server({{}, {{"SPECULA_API_TOKEN", "s3cret-token"}}});
  const std::string smuggled = "GET /v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer wrong\r\n\r\n";
  const std::string reply = exchangeHeadThenBody(
      server.port(),
      "POST /v1/validate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: " +
          std::to_string(smuggled.size()) + "\r\n\r\n",
      smuggled);
  EXPECT_EQ(reply.rfind("HTTP/1.1 401", 0), 0u) << reply;
  EXPECT_NE(reply.find("Connection: close"), std::string::npos) << reply;
  EXPECT_EQ(reply.find("HTTP/1.1 ", 1), std::string::npos) << "a second response:\n" << reply;
}

TEST(ServerAuth, TheFlagOverridesTheEnvironment) {
  ServerProcess server({{"--api-token", "from-flag"}, {{"SPECULA_API_TOKEN", "from-env"}}});
  auto c = server.client();
  EXPECT_EQ(c->Get("/v1/jobs", {{"Authorization", "Bearer from-env"}})->status, 401);
  EXPECT_EQ(c->Get("/v1/jobs", {{"Authorization", "Bearer from-flag"}})->status, 200);
}

}  // namespace
}  // namespace specula::test
