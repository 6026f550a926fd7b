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

#include "api/json_reader.h"
#include "api/problem.h"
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

// fuzz_http_request, tests/data/fuzz/http_request/invalid_utf8_in_syntax_error: a body with a
// byte that is not UTF-8 outside any string got 500 instead of 400 invalid-json. nlohmann's
// syntax error quotes the bytes it read ("last read: '...'"), the message went into the problem
// document, and dumping that threw type_error 316. Messages are now valid UTF-8, and so is every
// string of a problem document (headers and decoded paths are quoted in details too).
TEST(FuzzFindings, SyntaxErrorAfterInvalidUtf8GivesAValidUtf8Message) {
  const std::string body = "{\"image\": \x8c{\"width\": 1}}";
  try {
    (void)api::parseSceneText(body, api::LoadOptions{});
    FAIL() << "accepted";
  } catch (const api::SceneError& e) {
    ASSERT_EQ(e.issues().size(), 1u);
    EXPECT_EQ(e.issues()[0].message.rfind("invalid JSON at line 1, column ", 0), 0u) << e.issues()[0].message;
    EXPECT_EQ(api::validUtf8(e.issues()[0].message), e.issues()[0].message);
    std::string dumped;
    EXPECT_NO_THROW(dumped = api::problems::invalidJson(e).toJson().dump());
    EXPECT_NE(dumped.find("\xEF\xBF\xBD"), std::string::npos) << dumped;  // U+FFFD
  }
}

TEST(FuzzFindings, ProblemDocumentsDumpWhateverBytesTheyQuote) {
  const std::string bytes = "text/\xff\xfe; x=\xc3";
  api::Problem p = api::problems::unsupportedMediaType(bytes);
  p.extensions["errors"] = nlohmann::json::array({{{"message", bytes}}});
  std::string dumped;
  ASSERT_NO_THROW(dumped = p.toJson().dump());
  const auto doc = nlohmann::json::parse(dumped);
  EXPECT_EQ(doc["detail"], "the body must be application/json, got text/\xEF\xBF\xBD\xEF\xBF\xBD; x=\xEF\xBF\xBD");
  EXPECT_EQ(doc["errors"][0]["message"], "text/\xEF\xBF\xBD\xEF\xBF\xBD; x=\xEF\xBF\xBD");
}

TEST(FuzzFindings, ValidUtf8KeepsWellFormedTextAndReplacesEachBadByte) {
  EXPECT_EQ(api::validUtf8(""), "");
  EXPECT_EQ(api::validUtf8("plain ~/ text"), "plain ~/ text");
  const std::string good = "\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80 \xF4\x8F\xBF\xBF";  // e-acute, euro, emoji, U+10FFFF
  EXPECT_EQ(api::validUtf8(good), good);
  const std::string fffd = "\xEF\xBF\xBD";
  EXPECT_EQ(api::validUtf8("\x80"), fffd);                       // lone continuation byte
  EXPECT_EQ(api::validUtf8("a\xC3"), "a" + fffd);                // truncated sequence
  EXPECT_EQ(api::validUtf8("\xC0\xAF"), fffd + fffd);           // overlong '/'
  EXPECT_EQ(api::validUtf8("\xED\xA0\x80"), fffd + fffd + fffd);  // UTF-16 surrogate
  EXPECT_EQ(api::validUtf8("\xF4\x90\x80\x80"), fffd + fffd + fffd + fffd);  // above U+10FFFF
  EXPECT_EQ(api::validUtf8(std::string("a\0b", 3)), std::string("a\0b", 3));
}

// The harness itself: the bundled scenes pass it (else every finding above would be noise).
TEST(FuzzHarness, BundledScenesPass) {
  for (const auto& entry : fs::directory_iterator(fs::path(SPECULA_SOURCE_DIR) / "scenes")) {
    if (entry.path().extension() != ".json") continue;
    EXPECT_NO_THROW(fuzz::sceneLoaderInput(readBytes(entry.path().string()))) << entry.path();
  }
}

}  // namespace
}  // namespace specula
