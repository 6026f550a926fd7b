// The `specula` command as a user runs it: real process, real files, exit codes and messages.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/image/image_io.h"

namespace specula {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string output;  // stdout and stderr
};

// A shell command line, stdout and stderr captured together.
Result runCommand(const std::string& cmd) {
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

Result run(const std::string& args) { return runCommand(std::string(SPECULA_BINARY) + " " + args + " 2>&1"); }

// `prefix` goes before the command (e.g. "env NAME=value ").
Result runWith(const std::string& prefix, const std::string& args) {
  return runCommand(prefix + std::string(SPECULA_BINARY) + " " + args + " 2>&1");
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

// The shared objects an ELF file names (readelf -d's NEEDED entries).
std::vector<std::string> neededLibraries(const std::string& file) {
  std::vector<std::string> libs;
  FILE* p = popen(("readelf -d " + file + " 2>&1").c_str(), "r");
  if (!p) return libs;
  std::string text;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) text.append(buf.data(), n);
  pclose(p);
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t open = line.find("(NEEDED)");
    const size_t lb = line.find('[', open == std::string::npos ? 0 : open);
    if (open != std::string::npos && lb != std::string::npos) libs.push_back(line.substr(lb + 1, line.find(']', lb) - lb - 1));
  }
  return libs;
}

bool namesOpenImageIo(const std::vector<std::string>& libs) {
  for (const std::string& l : libs)
    if (l.find("OpenImageIO") != std::string::npos) return true;
  return false;
}

std::string moduleNextToBinary() { return (fs::path(SPECULA_BINARY).parent_path() / "libspecula_imageio.so").string(); }

// Start-up (docs/performance.md, "Start-up"): the executable does not link OpenImageIO and its ~260
// shared objects; only the image I/O module does, loaded when an image is decoded or an EXR written.
TEST(CliTest, ExecutableDoesNotLinkOpenImageIo) {
#ifdef SPECULA_IMAGEIO_PRELOADED
  GTEST_SKIP() << "this GCC ASan build links the module at start-up (core/CMakeLists.txt)";
#endif
  const std::vector<std::string> libs = neededLibraries(SPECULA_BINARY);
  ASSERT_FALSE(libs.empty()) << "readelf -d " << SPECULA_BINARY << " named no libraries";
  EXPECT_FALSE(namesOpenImageIo(libs));
  bool png = false;
  for (const std::string& l : libs) png = png || l.rfind("libpng", 0) == 0;
  EXPECT_TRUE(png) << "PNGs are written with libpng";
  ASSERT_TRUE(fs::exists(moduleNextToBinary())) << moduleNextToBinary();
  EXPECT_TRUE(namesOpenImageIo(neededLibraries(moduleNextToBinary())));
}

bool mentions(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

TEST(CliTest, CommandsThatEncodeNoImageNeverLoadTheImageModule) {
#ifdef SPECULA_IMAGEIO_PRELOADED
  GTEST_SKIP() << "this GCC ASan build links the module at start-up (core/CMakeLists.txt)";
#endif
  // LD_DEBUG=files lists every shared object the process loads (dlopen included) on stderr.
  const std::string debug = "env LD_DEBUG=files ";
  const fs::path dir = tempDir();
  for (const std::string& args : {std::string("--help"), "validate " + scene("two_mirrors.json"),
                                  "render " + scene("two_mirrors.json") + " -o " + (dir / "a.png").string() +
                                      " --spp 1 --quiet"}) {
    const Result r = runWith(debug, args);
    EXPECT_EQ(r.code, 0) << args << ": " << r.output;
    EXPECT_TRUE(mentions(r.output, "file=libembree3")) << args << ": LD_DEBUG output expected";
    EXPECT_FALSE(mentions(r.output, "libspecula_imageio")) << args;
    EXPECT_FALSE(mentions(r.output, "libOpenImageIO")) << args;
  }
  // An EXR needs it: loaded then, with OpenImageIO.
  const Result e = runWith(debug, "render " + scene("two_mirrors.json") + " -o " + (dir / "a.exr").string() +
                                      " --spp 1 --quiet");
  EXPECT_EQ(e.code, 0) << e.output;
  EXPECT_TRUE(mentions(e.output, "libspecula_imageio.so"));
  EXPECT_TRUE(mentions(e.output, "libOpenImageIO"));
}

TEST(CliTest, InstalledLayoutFindsTheModuleInLibSpecula) {
  // PREFIX/bin/specula finds PREFIX/lib/specula/libspecula_imageio.so (before the build tree's).
  const fs::path prefix = tempDir() / "prefix";
  fs::remove_all(prefix);
  fs::create_directories(prefix / "bin");
  fs::create_directories(prefix / "lib" / "specula");
  fs::copy_file(SPECULA_BINARY, prefix / "bin" / "specula");
  fs::copy_file(moduleNextToBinary(), prefix / "lib" / "specula" / "libspecula_imageio.so");
  const fs::path exr = prefix / "out.exr";
  const Result r = runCommand("env LD_DEBUG=files " + (prefix / "bin" / "specula").string() + " render " +
                              scene("two_mirrors.json") + " -o " + exr.string() + " --spp 1 --quiet 2>&1");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(mentions(r.output, "file=" + (prefix / "bin" / ".." / "lib" / "specula" / "libspecula_imageio.so").string()) ||
              mentions(r.output, "file=" + (prefix / "lib" / "specula" / "libspecula_imageio.so").string()))
      << r.output.substr(0, 4000);
  EXPECT_EQ(decodeImageFile(exr.string()).width, 640);
  fs::remove_all(prefix);
}

TEST(CliTest, WithoutTheModulePngStillWorksAndExrNamesWhatWasTried) {
  const std::string missing = "/nonexistent/specula/libspecula_imageio.so";
  const std::string env = "env SPECULA_IMAGEIO_MODULE=" + missing + " ";
  const fs::path png = tempDir() / "nomodule.png";
  const Result v = runWith(env, "validate " + scene("two_mirrors.json"));
  EXPECT_EQ(v.code, 0) << v.output;
  const Result p = runWith(env, "render " + scene("two_mirrors.json") + " -o " + png.string() + " --spp 1 --quiet");
  EXPECT_EQ(p.code, 0) << p.output;
  EXPECT_EQ(decodeImageFile(png.string()).width, 640);
  const Result e = runWith(env, "render " + scene("two_mirrors.json") + " -o " + (tempDir() / "x.exr").string() +
                                    " --spp 1 --quiet");
  EXPECT_NE(e.code, 0);
  EXPECT_NE(e.output.find(missing), std::string::npos) << e.output;
  EXPECT_NE(e.output.find("SPECULA_IMAGEIO_MODULE"), std::string::npos) << e.output;
  // A scene with image textures needs the module to validate; the error names it.
  const Result t = runWith(env, "validate " + scene("normal_maps.json"));
  EXPECT_EQ(t.code, 2);
  EXPECT_NE(t.output.find("image I/O module"), std::string::npos) << t.output;
}

}  // namespace
}  // namespace specula
