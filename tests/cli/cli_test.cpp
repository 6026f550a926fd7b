// The `specula` command as a user runs it: real process, real files, exit codes and messages.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/image/image_io.h"

namespace specula {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string output;  // stdout and stderr
};

Result run(const std::string& args) {
  const std::string cmd = std::string(SPECULA_BINARY) + " " + args + " 2>&1";
  Result r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string scene(const std::string& name) { return std::string(SPECULA_SOURCE_DIR) + "/scenes/" + name; }

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("specula_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(CliTest, RendersABundledSceneToPngWithSummary) {
  const fs::path out = tempDir() / "mirrors.png";
  const Result r = run("render " + scene("two_mirrors.json") + " -o " + out.string() + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("Mrays/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tiles"), std::string::npos) << r.output;
  const FloatImage img = decodeImageFile(out.string());
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 480);
}

TEST(CliTest, RendersExrWhenTheOutputNameSaysSo) {
  const fs::path out = tempDir() / "soft.exr";
  const Result r = run("render " + scene("soft_shadows.json") + " -o " + out.string() + " --spp 1 --seed 3 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const FloatImage img = decodeImageFile(out.string());
  EXPECT_EQ(img.width, 640);
}

TEST(CliTest, BadSceneExitsWithCodeTwoAndNamesThePointer) {
  const fs::path bad = tempDir() / "bad.json";
  std::ofstream(bad) << R"({"image": {"width": 8, "height": 8}, "camera": {"position": [0,0,5], "look_at": [0,0,0]},
    "objects": [{"type": "sphere", "center": [0,0,0], "radius": -1, "material": {"color": 0.5}}]})";
  const Result r = run("render " + bad.string() + " -o " + (tempDir() / "x.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("/objects/0/radius"), std::string::npos) << r.output;
  const Result v = run("validate " + bad.string());
  EXPECT_EQ(v.code, 2);
  EXPECT_NE(v.output.find("/objects/0/radius"), std::string::npos) << v.output;
}

TEST(CliTest, ValidateAcceptsEveryBundledScene) {
  for (const auto& e : fs::directory_iterator(std::string(SPECULA_SOURCE_DIR) + "/scenes")) {
    if (e.path().extension() != ".json") continue;
    const Result r = run("validate " + e.path().string());
    EXPECT_EQ(r.code, 0) << e.path() << ": " << r.output;
  }
}

TEST(CliTest, UsageErrorsExitWithCodeTwo) {
  EXPECT_EQ(run("render " + scene("two_mirrors.json") + " -o out.jpg").code, 2);
  EXPECT_EQ(run("render " + scene("two_mirrors.json")).code, 2);
  EXPECT_EQ(run("render " + scene("two_mirrors.json") + " -o x.png --spp zero").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("render /nonexistent/scene.json -o x.png").code, 2);
}

}  // namespace
}  // namespace specula
