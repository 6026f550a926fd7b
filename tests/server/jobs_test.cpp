// Jobs end to end: submit, poll, fetch and decode the image; the synchronous render; idempotent
// resubmits; listing and deleting; many clients at once.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <regex>
#include <thread>

#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

using nlohmann::json;

TEST(ServerJobs, SubmitPollAndFetchThePng) {
  ServerProcess server;
  auto c = server.client();
  const auto res = c->Post("/v1/jobs", backgroundScene(24, 16, 0.5), "application/json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 202) << res->body;
  const json accepted = json::parse(res->body);
  const std::string id = accepted["id"];
  EXPECT_TRUE(std::regex_match(id, std::regex("[0-9a-f]{32}"))) << id;
  EXPECT_EQ(res->get_header_value("Location"), "/v1/jobs/" + id);
  EXPECT_EQ(accepted["image"], json({{"width", 24}, {"height", 16}, {"format", "png"}}));

  const json done = waitForState(*c, id, "succeeded");
  ASSERT_EQ(done["state"], "succeeded") << done.dump();
  EXPECT_EQ(done["progress"]["fraction"], 1.0);
  EXPECT_EQ(done["result"]["render_status"], "completed");
  EXPECT_TRUE(done.contains("finished_at"));

  const auto image = c->Get("/v1/jobs/" + id + "/image");
  ASSERT_TRUE(image);
  ASSERT_EQ(image->status, 200);
  EXPECT_EQ(image->get_header_value("Content-Type"), "image/png");
  const FloatImage img = decodeBody(image->body);
  ASSERT_EQ(img.width, 24);
  ASSERT_EQ(img.height, 16);
  EXPECT_EQ(srgb8(0.5), 188);
  for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(pixel8(img, 7, 9, ch), 188);
  EXPECT_EQ(done["result"]["image_bytes"], image->body.size());
  // The stored image is PNG: asking for EXR only is 406, not a silent PNG.
  EXPECT_EQ(c->Get("/v1/jobs/" + id + "/image", {{"Accept", "image/x-exr"}})->status, 406);
  EXPECT_EQ(c->Get("/v1/jobs/" + id + "/image", {{"Accept", "image/*"}})->status, 200);
}

TEST(ServerJobs, SceneFilesResolveAgainstTheAssetsDirOnly) {
  std::ifstream in(std::string(SPECULA_SOURCE_DIR) + "/scenes/meshes.json");
  json scene = json::parse(in);
  scene["image"] = {{"width", 32}, {"height", 24}};
  scene["render"]["spp"] = 1;
  ServerProcess withAssets({{"--assets-dir", std::string(SPECULA_SOURCE_DIR) + "/scenes"}});
  const auto ok = withAssets.client()->Post("/v1/render", scene.dump(), "application/json");
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 200) << ok->body;
  EXPECT_EQ(decodeBody(ok->body).width, 32);

  ServerProcess without;  // its working folder has no scenes/: no file may be referenced
  const auto refused = without.client()->Post("/v1/render", scene.dump(), "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 400);
  const json p = json::parse(refused->body);
  EXPECT_EQ(p["type"], "https://specula.dev/problems/invalid-scene");
  EXPECT_EQ(p["pointer"].get<std::string>().rfind("/objects/", 0), 0u) << p.dump();
}

TEST(ServerJobs, SyncRenderAnswersWithTheImageInTheAcceptedFormat) {
  ServerProcess server;
  auto c = server.client();
  const auto png = c->Post("/v1/render", backgroundScene(16, 16, 0.5), "application/json");
  ASSERT_TRUE(png);
  ASSERT_EQ(png->status, 200) << png->body;
  EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
  const FloatImage img = decodeBody(png->body);
  ASSERT_EQ(img.width, 16);
  EXPECT_EQ(pixel8(img, 3, 3), 188);
  // The synchronous job is a job like any other: listed, with its image.
  const std::string id = png->get_header_value("X-Specula-Job-Id");
  EXPECT_EQ(getStatus(*c, id)["state"], "succeeded");

  const auto exr = c->Post("/v1/render", {{"Accept", "image/x-exr"}}, backgroundScene(16, 8, 0.25), "application/json");
  ASSERT_TRUE(exr);
  ASSERT_EQ(exr->status, 200) << exr->body;
  EXPECT_EQ(exr->get_header_value("Content-Type"), "image/x-exr");
  const FloatImage linear = decodeBody(exr->body);
  ASSERT_EQ(linear.height, 8);
  EXPECT_FLOAT_EQ(linear.at(5, 5).y, 0.25f);  // EXR is linear radiance, exact in half float

  const auto refused = c->Post("/v1/render", {{"Accept", "image/jpeg"}}, backgroundScene(4, 4), "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 406);
}

TEST(ServerJobs, IdempotentResubmitGivesTheSameJob) {
  ServerProcess server;
  auto c = server.client();
  const std::string scene = backgroundScene(8, 8, 0.5);
  const json first = postJob(*c, scene, 202, {{"Idempotency-Key", "order-17"}});
  const auto again = c->Post("/v1/jobs", {{"Idempotency-Key", "order-17"}}, scene, "application/json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(again->get_header_value("Idempotent-Replayed"), "true");
  EXPECT_EQ(json::parse(again->body)["id"], first["id"]);

  const auto other = c->Post("/v1/jobs", {{"Idempotency-Key", "order-17"}}, backgroundScene(8, 8, 0.7), "application/json");
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 422);
  EXPECT_EQ(json::parse(other->body)["type"], "https://specula.dev/problems/idempotency-key-reused");

  const json fresh = postJob(*c, scene);  // no key: a new job
  EXPECT_NE(fresh["id"], first["id"]);
  const auto list = c->Get("/v1/jobs");
  ASSERT_TRUE(list);
  EXPECT_EQ(json::parse(list->body)["jobs"].size(), 2u);
}

TEST(ServerJobs, ListFilterAndDelete) {
  ServerProcess server;
  auto c = server.client();
  const std::string id = postJob(*c, backgroundScene(8, 8))["id"];
  waitForState(*c, id, "succeeded");
  const auto list = c->Get("/v1/jobs?state=succeeded");
  ASSERT_TRUE(list);
  ASSERT_EQ(list->status, 200);
  EXPECT_EQ(json::parse(list->body)["jobs"][0]["id"], id);
  EXPECT_EQ(json::parse(c->Get("/v1/jobs?state=running")->body)["jobs"].size(), 0u);
  EXPECT_EQ(c->Get("/v1/jobs?state=sleeping")->status, 400);

  const auto del = c->Delete("/v1/jobs/" + id);
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 204);
  EXPECT_EQ(c->Get("/v1/jobs/" + id)->status, 404);
  EXPECT_EQ(c->Get("/v1/jobs/" + id + "/image")->status, 404);
}

TEST(ServerJobs, ConcurrentSubmitsFromManyClientsLoseNoJob) {
  ServerProcess server({{"--workers", "2", "--queue", "64"}});
  constexpr int kThreads = 8, kPerThread = 5;
  std::vector<std::string> ids(kThreads * kPerThread);
  std::atomic<int> failures{0};
  auto background = [](int k) { return 0.05 + 0.9 * k / double(kThreads * kPerThread); };
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      auto c = server.client();
      for (int i = 0; i < kPerThread; ++i) {
        const int k = t * kPerThread + i;
        const auto res = c->Post("/v1/jobs", backgroundScene(16 + k % 5, 16, background(k)), "application/json");
        if (!res || res->status != 202) {
          ++failures;
          continue;
        }
        ids[k] = json::parse(res->body)["id"];
      }
    });
  for (auto& th : threads) th.join();
  ASSERT_EQ(failures, 0);

  auto c = server.client();
  for (int k = 0; k < kThreads * kPerThread; ++k) {
    const json s = waitForState(*c, ids[k], "succeeded");
    ASSERT_EQ(s["state"], "succeeded") << s.dump();
    const auto image = c->Get("/v1/jobs/" + ids[k] + "/image");
    ASSERT_TRUE(image);
    ASSERT_EQ(image->status, 200);
    const FloatImage img = decodeBody(image->body);
    EXPECT_EQ(img.width, 16 + k % 5);
    EXPECT_EQ(pixel8(img, 2, 2, 1), srgb8(background(k))) << "job " << k;
  }
  const auto list = c->Get("/v1/jobs?state=succeeded");
  EXPECT_EQ(json::parse(list->body)["jobs"].size(), size_t(kThreads * kPerThread));
  EXPECT_EQ(server.stop(), 0);
}

}  // namespace
}  // namespace specula::test
