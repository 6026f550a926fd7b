// readAssetFile: files beneath the asset root and every way out of it, by openat2 and by the
// fallback walk (both run on this kernel: the walk is asked for directly).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "api/asset_file.h"
#include "api/asset_path.h"

namespace fs = std::filesystem;
using namespace specula::api;

namespace {

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / ("specula_asset_file_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  void write(const std::string& rel, const std::string& content) const {
    fs::create_directories((path / rel).parent_path());
    std::ofstream(path / rel, std::ios::binary) << content;
  }
};

class AssetFile : public ::testing::TestWithParam<BeneathMethod> {
 protected:
  // The bytes as text, or "ERROR: message".
  std::string read(const fs::path& root, const std::string& rel, long long maxBytes = 1 << 20) const {
    auto r = readAssetFile(root, rel, maxBytes, GetParam());
    if (auto* e = std::get_if<std::string>(&r)) return "ERROR: " + *e;
    const AssetBytes& b = std::get<AssetBytes>(r);
    return {b.begin(), b.end()};
  }
  void expectError(const fs::path& root, const std::string& rel, const std::string& part) const {
    const std::string got = read(root, rel);
    EXPECT_EQ(got.rfind("ERROR: ", 0), 0u) << rel << " was read: " << got;
    EXPECT_NE(got.find(part), std::string::npos) << rel << ": " << got;
    const std::string where = root.parent_path().string();
    if (!where.empty() && rel.find(where) == std::string::npos) {  // unless the name itself says it
      EXPECT_EQ(got.find(where), std::string::npos) << "the message reveals the root: " << got;
    }
    // The check without reading agrees.
    auto checked = checkAssetFile(root, rel, 1 << 20, GetParam());
    ASSERT_TRUE(checked) << rel;
    EXPECT_EQ("ERROR: " + *checked, got);
  }
};

TEST_P(AssetFile, ReadsFilesInsideTheRoot) {
  TempDir dir("inside");
  dir.write("root/tex/a.png", "inside bytes");
  const fs::path root = dir.path / "root";
  EXPECT_EQ(read(root, "tex/a.png"), "inside bytes");
  EXPECT_EQ(read(root, "tex/../tex/./a.png"), "inside bytes");  // `..` that stays inside
  EXPECT_EQ(read(root, "./tex//a.png"), "inside bytes");
  EXPECT_FALSE(checkAssetFile(root, "tex/a.png", 100, GetParam()));
  dir.write("root/empty.obj", "");
  EXPECT_EQ(read(root, "empty.obj"), "");
}

TEST_P(AssetFile, RefusesEscapesAbsolutePathsAndMissingFiles) {
  TempDir dir("escape");
  dir.write("root/a.png", "a");
  dir.write("outside.png", "SECRET");
  fs::create_directories(dir.path / "root/sub");
  const fs::path root = dir.path / "root";
  expectError(root, "../outside.png", "path \"../outside.png\" leaves the asset root");
  expectError(root, "a/../../outside.png", "leaves the asset root");    // "a" does not exist
  expectError(root, "sub/../../outside.png", "leaves the asset root");  // "sub" does
  expectError(root, "../no-such-file.png", "leaves the asset root");
  expectError(root, (dir.path / "outside.png").string(), "absolute paths are not allowed");
  expectError(root, "missing.png", "file not found: \"missing.png\" (relative to the asset root)");
  expectError(root, "sub/missing.png", "file not found: \"sub/missing.png\"");
  expectError(root, "a.png/x.png", "file not found");  // through a file
  expectError(root, ".", "not a regular file: \".\"");
  expectError(root, "sub", "not a regular file: \"sub\"");
  expectError(root, "sub/", "not a regular file");
  expectError(root, "", "relative to the asset root, got \"\"");
  expectError(root, std::string("a.png\0/../x", 11), "NUL");
  expectError({}, "a.png", "no asset root");
}

TEST_P(AssetFile, RefusesSymlinksOutOfTheRootAndFollowsThoseThatStayInside) {
  TempDir dir("symlink");
  dir.write("root/inner.png", "inner");
  dir.write("root/sub/deep.png", "deep");
  dir.write("secret/key.png", "SECRET");
  dir.write("root2/b.png", "SECRET");
  const fs::path root = dir.path / "root";
  fs::create_symlink(dir.path / "secret" / "key.png", root / "link.png");   // absolute, out
  fs::create_symlink("../secret/key.png", root / "rel_link.png");           // relative, out
  fs::create_directory_symlink(dir.path / "secret", root / "linkdir");     // folder, out
  fs::create_directory_symlink("../secret", root / "rel_linkdir");
  fs::create_symlink("/dev/zero", root / "zero.png");
  fs::create_symlink(root / "inner.png", root / "abs_inside.png");  // absolute, even if inside
  fs::create_symlink("inner.png", root / "ok.png");
  fs::create_symlink("../inner.png", root / "sub/up.png");
  fs::create_directory_symlink("sub", root / "subdir_link");
  fs::create_symlink("loop_b", root / "loop_a");
  fs::create_symlink("loop_a", root / "loop_b");
  expectError(root, "link.png", "path \"link.png\" leaves the asset root");
  expectError(root, "rel_link.png", "leaves the asset root");
  expectError(root, "linkdir/key.png", "leaves the asset root");
  expectError(root, "linkdir/nothing.png", "leaves the asset root");  // the same whether or not it exists
  expectError(root, "rel_linkdir/key.png", "leaves the asset root");
  expectError(root, "zero.png", "leaves the asset root");
  expectError(root, "abs_inside.png", "leaves the asset root");  // absolute links are refused outright
  expectError(root, "../root2/b.png", "leaves the asset root");
  expectError(root, "loop_a", "cannot open \"loop_a\"");
  EXPECT_EQ(read(root, "ok.png"), "inner");
  EXPECT_EQ(read(root, "sub/up.png"), "inner");
  EXPECT_EQ(read(root, "subdir_link/deep.png"), "deep");
  EXPECT_EQ(read(root, "subdir_link/../inner.png"), "inner");
}

TEST_P(AssetFile, RefusesAFifoWithoutBlockingAndFilesOverTheLimit) {
  TempDir dir("special");
  const fs::path root = dir.path / "root";
  fs::create_directories(root);
  ASSERT_EQ(::mkfifo((root / "fifo.png").c_str(), 0600), 0);
  expectError(root, "fifo.png", "not a regular file: \"fifo.png\"");  // would hang if it blocked
  dir.write("root/big.obj", std::string(1000, 'v'));
  EXPECT_EQ(read(root, "big.obj", 1000).size(), 1000u);
  EXPECT_EQ(read(root, "big.obj", 999), "ERROR: file \"big.obj\" is 1000 bytes, over the limit of 999");
  auto checked = checkAssetFile(root, "big.obj", 999, GetParam());
  ASSERT_TRUE(checked);
  EXPECT_NE(checked->find("over the limit of 999"), std::string::npos) << *checked;
}

INSTANTIATE_TEST_SUITE_P(Methods, AssetFile, ::testing::Values(BeneathMethod::Auto, BeneathMethod::Walk),
                         [](const auto& info) { return info.param == BeneathMethod::Auto ? "Openat2" : "Walk"; });

TEST(AssetFileName, DotDotAboveTheRootIsRefusedAsWritten) {
  EXPECT_FALSE(assetNameProblem("/r", "a/b/../c"));
  EXPECT_FALSE(assetNameProblem("/r", "a/.."));
  ASSERT_TRUE(assetNameProblem("/r", "a/../.."));
  EXPECT_EQ(*assetNameProblem("/r", "a/../../x"), "path \"a/../../x\" leaves the asset root (files must stay inside it)");
  EXPECT_TRUE(assetNameProblem("/r", "//etc/passwd"));
  EXPECT_TRUE(assetNameProblem({}, "a"));
}

}  // namespace
