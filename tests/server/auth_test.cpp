// Bearer authentication: off by default; when a token is configured every /v1 route but the
// OpenAPI document needs it, and the probes and metrics stay open.
#include <gtest/gtest.h>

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

TEST(ServerAuth, TheFlagOverridesTheEnvironment) {
  ServerProcess server({{"--api-token", "from-flag"}, {{"SPECULA_API_TOKEN", "from-env"}}});
  auto c = server.client();
  EXPECT_EQ(c->Get("/v1/jobs", {{"Authorization", "Bearer from-env"}})->status, 401);
  EXPECT_EQ(c->Get("/v1/jobs", {{"Authorization", "Bearer from-flag"}})->status, 200);
}

}  // namespace
}  // namespace specula::test
