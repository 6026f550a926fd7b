// --data-dir: finished jobs survive a restart byte for byte; a job the server lost to a crash
// comes back failed ("interrupted"); finished jobs expire after --keep-finished.
#include <gtest/gtest.h>

#include <thread>

#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

using nlohmann::json;
using std::chrono::seconds;

TEST(ServerPersistence, RestartKeepsFinishedJobsAndTheirImages) {
  const TempDir data("persist");
  const auto& dir = data.path();
  std::vector<std::string> ids;
  std::vector<std::string> images;
  {
    ServerProcess server({{}, {}, dir});
    auto c = server.client();
    ids.push_back(postJob(*c, backgroundScene(12, 10, 0.5), 202, {{"Idempotency-Key", "k1"}})["id"]);
    ids.push_back(postJob(*c, backgroundScene(10, 12, 0.2))["id"]);
    for (const auto& id : ids) {
      ASSERT_EQ(waitForState(*c, id, "succeeded")["state"], "succeeded");
      images.push_back(c->Get("/v1/jobs/" + id + "/image")->body);
    }
    ASSERT_EQ(server.stop(), 0) << server.log();
  }
  ServerProcess again({{}, {}, dir});
  auto c = again.client();
  for (size_t i = 0; i < ids.size(); ++i) {
    const json s = getStatus(*c, ids[i]);
    EXPECT_EQ(s["state"], "succeeded") << s.dump();
    const auto image = c->Get("/v1/jobs/" + ids[i] + "/image");
    ASSERT_EQ(image->status, 200);
    EXPECT_EQ(image->body, images[i]) << "job " << ids[i];
  }
  // The Idempotency-Key survives too.
  const auto replay = c->Post("/v1/jobs", {{"Idempotency-Key", "k1"}}, backgroundScene(12, 10, 0.5), "application/json");
  EXPECT_EQ(replay->status, 200);
  EXPECT_EQ(json::parse(replay->body)["id"], ids[0]);
}

TEST(ServerPersistence, KillDuringARunningJobGivesFailedInterruptedAfterRestart) {
  const TempDir data("crash");
  const auto& dir = data.path();
  std::string running, waiting, finished;
  {
    ServerProcess server({{"--max-spp", "65536"}, {}, dir});
    auto c = server.client();
    finished = postJob(*c, backgroundScene(8, 8))["id"];
    waitForState(*c, finished, "succeeded");
    running = postJob(*c, heavyScene())["id"];
    waiting = postJob(*c, heavyScene())["id"];
    waitForState(*c, running, "running");
    server.kill9();
  }
  ServerProcess again({{}, {}, dir});
  auto c = again.client();
  for (const auto& id : {running, waiting}) {
    const json s = getStatus(*c, id);
    EXPECT_EQ(s["state"], "failed") << s.dump();
    EXPECT_EQ(s["error"]["reason"], "interrupted") << s.dump();
    EXPECT_EQ(c->Get("/v1/jobs/" + id + "/image")->status, 409);
  }
  EXPECT_EQ(getStatus(*c, finished)["state"], "succeeded");
  EXPECT_EQ(json::parse(c->Get("/v1/jobs")->body)["jobs"].size(), 3u);
}

TEST(ServerPersistence, FinishedJobsExpireAfterKeepFinished) {
  ServerProcess server({{"--keep-finished", "1"}});
  auto c = server.client();
  const std::string id = postJob(*c, backgroundScene(8, 8))["id"];
  waitForState(*c, id, "succeeded");
  const auto deadline = std::chrono::steady_clock::now() + seconds(20);
  while (c->Get("/v1/jobs/" + id)->status == 200 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(c->Get("/v1/jobs/" + id)->status, 404);
  EXPECT_FALSE(std::filesystem::exists(server.dataDir() / "jobs" / (id + ".json")));
  EXPECT_FALSE(std::filesystem::exists(server.dataDir() / "jobs" / (id + ".png")));
}

}  // namespace
}  // namespace specula::test
