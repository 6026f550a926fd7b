// Regression tests for what the fuzzers found (fuzz/, scripts/fuzz.sh). Every input a fuzz target
// crashed on is kept under tests/data/fuzz/TARGET/ and replayed here through the very code the
// target runs on an input (fuzz/fuzz_support.h): the scene loader and the engine on accepted
// scenes, the mesh readers and the engine on accepted meshes. (http_request inputs need the
// server's sources, which only the fuzz target links; scripts/fuzz.sh replays them as seeds.)
// The named tests below state what each fixed finding must do now.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.h"

namespace specula {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> savedInputs(const char* target) {
  std::vector<std::string> files;
  const fs::path dir = fs::path(SPECULA_SOURCE_DIR) / "tests" / "data" / "fuzz" / target;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file()) files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string testName(const testing::TestParamInfo<std::string>& info) {
  std::string name = fs::path(info.param).filename().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

class SceneLoaderFuzzInput : public testing::TestWithParam<std::string> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SceneLoaderFuzzInput);

TEST_P(SceneLoaderFuzzInput, LoadsOrRejectsAndRendersCleanly) {
  const std::string bytes = readBytes(GetParam());
  EXPECT_NO_THROW(fuzz::sceneLoaderInput(bytes)) << GetParam();
}
INSTANTIATE_TEST_SUITE_P(Saved, SceneLoaderFuzzInput, testing::ValuesIn(savedInputs("scene_loader")), testName);

class MeshFileFuzzInput : public testing::TestWithParam<std::string> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(MeshFileFuzzInput);

TEST_P(MeshFileFuzzInput, LoadsOrRejectsAndRendersCleanly) {
  const std::string bytes = readBytes(GetParam());
  EXPECT_NO_THROW(fuzz::meshFileInput(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()))
      << GetParam();
}
INSTANTIATE_TEST_SUITE_P(Saved, MeshFileFuzzInput, testing::ValuesIn(savedInputs("mesh_file")), testName);

// The harness itself: the bundled scenes pass it (else every finding above would be noise).
TEST(FuzzHarness, BundledScenesPass) {
  for (const auto& entry : fs::directory_iterator(fs::path(SPECULA_SOURCE_DIR) / "scenes")) {
    if (entry.path().extension() != ".json") continue;
    EXPECT_NO_THROW(fuzz::sceneLoaderInput(readBytes(entry.path().string()))) << entry.path();
  }
}

}  // namespace
}  // namespace specula
