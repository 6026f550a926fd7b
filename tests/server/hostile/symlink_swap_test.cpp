// A symlink swapped while requests run (TOCTOU): `tex.png` in the asset folder is renamed, again
// and again, between a link to a green image inside the folder and links to a red image outside
// it, while scenes using it are validated and rendered. Every answer must be a render with the
// green image or a 400 naming the path as leaving the root (or not found): never a red pixel.
// A server of its own, with two workers, so that its renders do not queue behind the corpus's.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <utility>
#include <thread>

#include "core/image/image_io.h"
#include "server/api_helpers.h"
#include "server/hostile/hostile_case.h"
#include "server/server_process.h"

namespace specula::test::hostile {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

void writePng(const fs::path& path, float r, float g, float b) {
  FloatImage img(1, 1);
  img.set(0, 0, Color(r, g, b));
  const auto bytes = encodeImage(img, ImageFormat::Png, 1.0f, Tonemap::Clamp);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// Makes `name` point at `target`, atomically: a fresh link renamed over it.
void pointAt(const fs::path& name, const std::string& target) {
  const fs::path fresh = name.string() + ".next";
  ::unlink(fresh.c_str());
  ASSERT_EQ(::symlink(target.c_str(), fresh.c_str()), 0);
  ASSERT_EQ(std::rename(fresh.c_str(), name.c_str()), 0);
}

json swapScene() {
  json s = validScene();
  s["background"] = 0.0;
  s["textures"] = {{"t", {{"type", "image"}, {"file", "tex.png"}, {"color_space", "linear"}}}};
  s["objects"][0]["material"]["color"] = "t";
  return s;
}

TEST(HostileAssets, SymlinkSwappedDuringRequestsNeverLeadsOutOfTheRoot) {
  TempDir dir("swap");
  const fs::path root = fs::canonical(dir.path());
  const fs::path assets = root / "assets", outside = root / "outside";
  fs::create_directories(assets);
  fs::create_directories(outside);
  writePng(assets / "green.png", 0, 1, 0);
  writePng(outside / "red.png", 1, 0, 0);
  for (const auto& [file, red] : {std::pair{assets / "green.png", 0.0f}, std::pair{outside / "red.png", 1.0f}}) {
    std::ifstream in(file, std::ios::binary);
    const std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const FloatImage img = decodeImageMemory(bytes);
    ASSERT_EQ(img.rgb, (std::vector<float>{red, 1.0f - red, 0.0f})) << file;
  }
  const fs::path link = assets / "tex.png";
  pointAt(link, "green.png");

  ServerProcess server(ServerOptions({"--api-token", kToken, "--assets-dir", assets.string(), "--workers", "2"}));
  auto c = server.client(std::chrono::seconds(30));
  c->set_bearer_token_auth(kToken);
  const std::string scene = swapScene().dump();

  // Known answer first: with the link inside, the sphere is green and nothing is red.
  {
    const auto res = c->Post("/v1/render", scene, "application/json");
    ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "no response");
    const FloatImage img = decodeBody(res->body);
    EXPECT_GT(pixel8(img, 4, 4, 1), 20);
    EXPECT_EQ(pixel8(img, 4, 4, 0), 0);
  }

  std::atomic<bool> stop{false};
  std::atomic<int> swaps{0};
  std::thread swapper([&] {
    const std::string targets[] = {"green.png", (outside / "red.png").string(), "green.png", "../outside/red.png"};
    for (size_t i = 0; !stop; ++i) {
      pointAt(link, targets[i % 4]);
      swaps++;
    }
  });

  int renders = 0, validations = 0, refused = 0;
  std::vector<std::string> failures;
  const auto end = Clock::now() + std::chrono::milliseconds(2500);
  for (int i = 0; Clock::now() < end && failures.size() < 5; ++i) {
    const bool render = i % 4 != 3;
    const auto res = c->Post(render ? "/v1/render" : "/v1/validate", scene, "application/json");
    if (!res) {
      failures.push_back("no response: " + httplib::to_string(res.error()));
      continue;
    }
    if (res->status == 400) {
      const std::string message = json::parse(res->body)["errors"][0].value("message", "");
      const bool named = message.find("\"tex.png\" leaves the asset root") != std::string::npos ||
                         message.find("file not found: \"tex.png\"") != std::string::npos;
      if (!named) failures.push_back("400 with " + res->body);
      if (res->body.find(outside.string()) != std::string::npos) failures.push_back("the outside path leaked");
      refused++;
      continue;
    }
    if (res->status != (render ? 200 : 204)) {  // a valid scene: an image, or validate's No Content
      failures.push_back(std::to_string(res->status) + " " + res->body);
      continue;
    }
    if (!render) {
      validations++;
      continue;
    }
    renders++;
    const FloatImage img = decodeBody(res->body);
    if (pixel8(img, 4, 4, 1) <= 20) failures.push_back("a render without the green texture");
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if (pixel8(img, x, y, 0) > pixel8(img, x, y, 1)) {
          failures.push_back("a render used the file outside the root (red at " + std::to_string(x) + "," +
                             std::to_string(y) + ")");
          y = img.height;
          break;
        }
  }
  stop = true;
  swapper.join();
  for (const std::string& f : failures) ADD_FAILURE() << f;
  std::printf("symlink swap: %d swaps, %d renders, %d validations, %d refused\n", swaps.load(), renders, validations,
              refused);
  EXPECT_GT(swaps.load(), 100);
  EXPECT_GT(renders + validations, 0) << "every request was refused: the inside link was never seen";
  EXPECT_GT(refused, 0) << "no request saw the outside link";
  EXPECT_EQ(server.stop(), 0) << server.log();
}

}  // namespace
}  // namespace specula::test::hostile
