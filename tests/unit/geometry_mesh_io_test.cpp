// OBJ and PLY loading: files written by the test into a temporary directory, known contents,
// every PLY encoding and list type, and malformed / truncated / corrupted files (must throw
// std::runtime_error naming the file, never crash).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/geometry/mesh_io.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

class MeshIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("specula_mesh_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    return path;
  }

  // Expects loading to throw std::runtime_error whose message names the file (and `needle`).
  template <class F>
  void expectError(const std::string& path, F load, const std::string& needle = "") {
    try {
      load(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << "message does not name the file: " << msg;
      if (!needle.empty()) {
        EXPECT_NE(msg.find(needle), std::string::npos) << msg;
      }
      if (verbose_) std::printf("  %s\n", msg.c_str());
    }
  }

  fs::path dir_;
  bool verbose_ = std::getenv("SPECULA_VERBOSE") != nullptr;  // print the messages
};

// ---------------- OBJ ----------------

TEST_F(MeshIoTest, ObjQuadAndTriangleWithNormalsAndUVs) {
  const std::string path = write("square.obj",
                                 "# unit square, a quad plus a triangle with relative indices\n"
                                 "o square\n"
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                 "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                 "vn 0 0 1\n"
                                 "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
                                 "f -4/-4/-1 -2/-2/-1 -1/-1/-1\n");
  const TriangleMesh m = loadMeshFile(path);
  EXPECT_EQ(validateMesh(m), "");
  EXPECT_EQ(m.indices.size(), 3u);
  EXPECT_EQ(m.positions.size(), 4u);  // identical (v, vt, vn) corners are welded
  ASSERT_EQ(m.normals.size(), m.positions.size());
  ASSERT_EQ(m.uvs.size(), m.positions.size());
  float area = 0;
  for (const auto& tri : m.indices) {
    const Vec3 a = m.positions[tri[0]], b = m.positions[tri[1]], c = m.positions[tri[2]];
    area += 0.5f * length(cross(b - a, c - a));
    EXPECT_GT(cross(b - a, c - a).z, 0.0f);  // winding kept (counter-clockwise seen from +z)
  }
  EXPECT_FLOAT_EQ(area, 1.5f);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    EXPECT_EQ(m.normals[i], Vec3(0, 0, 1));
    EXPECT_EQ(m.uvs[i].x, m.positions[i].x);  // this file's uv = xy
    EXPECT_EQ(m.uvs[i].y, m.positions[i].y);
  }
  // Same file, upper-case extension: dispatch is case-insensitive.
  // `mtllib` / `usemtl` are ignored (materials come from the scene; no other file is opened).
  const std::string upper =
      write("SQUARE.OBJ", "mtllib ../../outside.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const TriangleMesh u = loadMeshFile(upper);
  EXPECT_EQ(u.indices.size(), 1u);
  EXPECT_TRUE(u.normals.empty());
  EXPECT_TRUE(u.uvs.empty());
}

TEST_F(MeshIoTest, ObjAttributesKeptOnlyWhenEveryFaceHasThem) {
  const std::string path = write("mixed.obj",
                                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                 "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                                 "vn 0 0 1\n"
                                 "f 1/1/1 2/2/1 3/3/1\n"
                                 "f 2/2 4/4 3/3\n");  // no normals on this face
  const TriangleMesh m = loadObj(path);
  EXPECT_EQ(m.indices.size(), 2u);
  EXPECT_TRUE(m.normals.empty());
  ASSERT_EQ(m.uvs.size(), m.positions.size());
  EXPECT_EQ(m.positions.size(), 4u);
  for (size_t i = 0; i < m.positions.size(); ++i) EXPECT_EQ(m.uvs[i].x, m.positions[i].x);
  // Pentagon: triangulated into three triangles covering its area.
  const std::string pent = write("pentagon.obj", "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\nf 1 2 3 4 5\n");
  const TriangleMesh p = loadObj(pent);
  ASSERT_EQ(p.indices.size(), 3u);
  float area = 0;
  for (const auto& tri : p.indices) {
    const Vec3 a = p.positions[tri[0]], b = p.positions[tri[1]], c = p.positions[tri[2]];
    area += 0.5f * cross(b - a, c - a).z;
  }
  EXPECT_FLOAT_EQ(area, 5.0f);  // shoelace area of the pentagon
}

TEST_F(MeshIoTest, ObjErrorsNameTheFile) {
  expectError(write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), loadObj, "out of");
  expectError(write("rangequad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 7\n"), loadObj);
  expectError(write("negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -5\n"), loadObj);
  expectError(write("normal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//4\n"), loadObj);
  expectError(write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), loadObj);
  expectError(write("nofaces.obj", "v 0 0 0\nv 1 0 0\n"), loadObj, "no triangle");
  expectError(write("empty.obj", ""), loadObj);
  expectError((dir_ / "missing.obj").string(), loadObj);
  expectError((dir_ / "missing.obj").string(), loadMeshFile);
  expectError(write("mesh.stl", "solid x\n"), loadMeshFile, ".obj, .ply");
  expectError(write("noext", "v 0 0 0\n"), loadMeshFile, "supported");
  // Garbage must not crash (binary noise named .obj).
  std::mt19937 rng(3);
  std::string noise(4096, '\0');
  for (char& c : noise) c = char(rng());
  try {
    const TriangleMesh m = loadObj(write("noise.obj", noise));
    EXPECT_EQ(validateMesh(m), "");
  } catch (const std::runtime_error&) {
  }
}

// ---------------- PLY ----------------

enum class Enc { Ascii, Little, Big };

struct PlySpec {
  Enc enc = Enc::Ascii;
  std::string posType = "float";   // float or double
  std::string countType = "uchar";
  std::string indexType = "int";
  std::string uName = "u", vName = "v";
  std::string listName = "vertex_indices";
  bool normals = true, uvs = true, extras = true;
};

// Pyramid: square base (a quad, listed clockwise from below = outward) and four triangles.
const float kPyr[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}, {0.5f, 1, 0.5f}};
const std::vector<std::vector<int>> kPyrFaces = {{0, 1, 2, 3}, {0, 4, 1}, {1, 4, 2}, {2, 4, 3}, {3, 4, 0}};

class PlyWriter {
 public:
  explicit PlyWriter(Enc e) : enc_(e) {}
  template <class T>
  void put(T v) {
    if (enc_ == Enc::Ascii) {
      std::ostringstream s;
      if constexpr (sizeof(T) == 1) s << int(v);
      else s << v;
      body_ += (body_.empty() || body_.back() == '\n' ? "" : " ") + s.str();
      return;
    }
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (enc_ == Enc::Big) std::reverse(b, b + sizeof(T));  // the test machine is little endian
    body_.append(b, sizeof(T));
  }
  void putAs(const std::string& type, double v) {
    if (type == "char" || type == "int8") put<int8_t>(int8_t(v));
    else if (type == "uchar" || type == "uint8") put<uint8_t>(uint8_t(v));
    else if (type == "short" || type == "int16") put<int16_t>(int16_t(v));
    else if (type == "ushort" || type == "uint16") put<uint16_t>(uint16_t(v));
    else if (type == "int" || type == "int32") put<int32_t>(int32_t(v));
    else if (type == "uint" || type == "uint32") put<uint32_t>(uint32_t(v));
    else if (type == "float" || type == "float32") put<float>(float(v));
    else put<double>(v);
  }
  void endRow() {
    if (enc_ == Enc::Ascii) body_ += "\n";
  }
  const std::string& body() const { return body_; }

 private:
  Enc enc_;
  std::string body_;
};

std::string makePly(const PlySpec& s, const std::vector<std::vector<int>>& faces = kPyrFaces) {
  std::ostringstream h;
  h << "ply\n";
  h << "format " << (s.enc == Enc::Ascii ? "ascii" : s.enc == Enc::Little ? "binary_little_endian" : "binary_big_endian")
    << " 1.0\n";
  h << "comment written by geometry_mesh_io_test\n";
  h << "element vertex 5\n";
  h << "property " << s.posType << " x\nproperty " << s.posType << " y\nproperty " << s.posType << " z\n";
  if (s.extras) h << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (s.normals) h << "property float nx\nproperty float ny\nproperty float nz\n";
  if (s.uvs) h << "property float " << s.uName << "\nproperty float " << s.vName << "\n";
  if (s.extras) h << "property list uchar int vertex_ring\nproperty double intensity\n";
  if (s.extras) h << "element edge 2\nproperty int vertex1\nproperty int vertex2\nproperty list ushort float weights\n";
  h << "element face " << faces.size() << "\n";
  if (s.extras) h << "property int flags\n";
  h << "property list " << s.countType << " " << s.indexType << " " << s.listName << "\n";
  if (s.extras) h << "property float quality\n";
  if (s.extras) h << "element material 1\nproperty float shininess\n";
  h << "end_header\n";
  PlyWriter w(s.enc);
  for (int i = 0; i < 5; ++i) {
    for (int k = 0; k < 3; ++k) w.putAs(s.posType, kPyr[i][k]);
    if (s.extras) w.put<uint8_t>(200), w.put<uint8_t>(uint8_t(i)), w.put<uint8_t>(7);
    if (s.normals) w.put<float>(0.0f), w.put<float>(i == 4 ? 1.0f : -1.0f), w.put<float>(0.0f);
    if (s.uvs) w.put<float>(kPyr[i][0]), w.put<float>(kPyr[i][2]);
    if (s.extras) {
      w.put<uint8_t>(uint8_t(i % 3));
      for (int k = 0; k < i % 3; ++k) w.put<int32_t>(k);
      w.put<double>(0.25 * i);
    }
    w.endRow();
  }
  if (s.extras) {
    for (int e = 0; e < 2; ++e) {
      w.put<int32_t>(e), w.put<int32_t>(e + 1), w.put<uint16_t>(uint16_t(e + 1));
      for (int k = 0; k <= e; ++k) w.put<float>(0.5f);
      w.endRow();
    }
  }
  for (const auto& f : faces) {
    if (s.extras) w.put<int32_t>(-3);
    w.putAs(s.countType, double(f.size()));
    for (int idx : f) w.putAs(s.indexType, idx);
    if (s.extras) w.put<float>(1.5f);
    w.endRow();
  }
  if (s.extras) {
    w.put<float>(32.0f);
    w.endRow();
  }
  return h.str() + w.body();
}

void expectPyramid(const TriangleMesh& m, const PlySpec& s) {
  ASSERT_EQ(validateMesh(m), "");
  ASSERT_EQ(m.positions.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(m.positions[size_t(i)], Vec3(kPyr[i][0], kPyr[i][1], kPyr[i][2])) << i;
  ASSERT_EQ(m.indices.size(), 6u);  // quad fan-triangulated + four triangles
  EXPECT_EQ(m.indices[0], (std::array<uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.indices[1], (std::array<uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.indices[2], (std::array<uint32_t, 3>{0, 4, 1}));
  EXPECT_EQ(m.indices[5], (std::array<uint32_t, 3>{3, 4, 0}));
  if (s.normals) {
    ASSERT_EQ(m.normals.size(), 5u);
    EXPECT_EQ(m.normals[4], Vec3(0, 1, 0));
    EXPECT_EQ(m.normals[0], Vec3(0, -1, 0));
  } else {
    EXPECT_TRUE(m.normals.empty());
  }
  if (s.uvs) {
    ASSERT_EQ(m.uvs.size(), 5u);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(m.uvs[size_t(i)].x, kPyr[i][0]);
      EXPECT_EQ(m.uvs[size_t(i)].y, kPyr[i][2]);
    }
  } else {
    EXPECT_TRUE(m.uvs.empty());
  }
}

TEST_F(MeshIoTest, PlyAllEncodingsAndListTypes) {
  const struct { const char* count; const char* index; } lists[] = {
      {"uchar", "int"}, {"uint8", "uint32"}, {"ushort", "uint"}, {"int", "ushort"}, {"char", "short"},
      {"uint", "uchar"}, {"int32", "int32"}};
  int n = 0;
  for (Enc enc : {Enc::Ascii, Enc::Little, Enc::Big}) {
    for (const auto& l : lists) {
      for (const char* pos : {"float", "double"}) {
        PlySpec s;
        s.enc = enc;
        s.countType = l.count;
        s.indexType = l.index;
        s.posType = pos;
        s.extras = n % 2 == 0;
        s.normals = n % 3 != 1;
        s.uvs = n % 4 != 2;
        const char* uv[][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
        s.uName = uv[n % 4][0];
        s.vName = uv[n % 4][1];
        s.listName = n % 5 == 0 ? "vertex_index" : "vertex_indices";
        const std::string path = write("pyr" + std::to_string(n) + ".PLY", makePly(s));
        SCOPED_TRACE(path);
        expectPyramid(loadMeshFile(path), s);
        ++n;
      }
    }
  }
  // Windows line endings in an ascii file.
  std::string crlf;
  for (char c : makePly(PlySpec{})) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  expectPyramid(loadPly(write("crlf.ply", crlf)), PlySpec{});
}

TEST_F(MeshIoTest, PlyMalformedFilesThrow) {
  PlySpec bin;
  bin.enc = Enc::Little;
  const std::string good = makePly(bin);
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  expectError(write("magic.ply", replace(good, "ply\n", "plx\n")), loadPly, "PLY");
  expectError(write("format.ply", replace(good, "binary_little_endian", "binary_middle_endian")), loadPly, "format");
  expectError(write("noend.ply", good.substr(0, good.find("end_header"))), loadPly, "end_header");
  expectError(write("keyword.ply", replace(good, "comment", "bogus")), loadPly, "bogus");
  expectError(write("type.ply", replace(good, "property float nx", "property float3 nx")), loadPly, "float3");
  expectError(write("counttype.ply", replace(good, "list uchar int vertex_indices", "list float int vertex_indices")),
              loadPly, "count type");
  expectError(write("nox.ply", replace(good, "property float x\n", "property float w\n")), loadPly, "x, y or z");
  expectError(write("noface.ply", replace(good, "vertex_indices", "corner_indices")), loadPly, "vertex_indices");
  expectError(write("hugecount.ply", replace(good, "element vertex 5", "element vertex 4000000000")), loadPly, "short");
  expectError(write("badcount.ply", replace(good, "element vertex 5", "element vertex -5")), loadPly);
  expectError((dir_ / "absent.ply").string(), loadPly);
  expectError((dir_ / "absent.ply").string(), loadMeshFile);
  expectError(write("empty.ply", ""), loadPly, "empty");
  // Index out of range and negative index.
  expectError(write("range.ply", makePly(bin, {{0, 1, 7}})), loadPly, "out of range");
  expectError(write("negative.ply", makePly(bin, {{0, -1, 2}})), loadPly, "out of range");
  PlySpec asc;
  expectError(write("range_ascii.ply", makePly(asc, {{0, 1, 5}})), loadPly, "out of range");
  expectError(write("noface_tris.ply", makePly(asc, {{0, 1}})), loadPly, "no triangles");
  // Bad ascii numbers.
  std::string ascii = makePly(asc);
  const size_t body = ascii.find("end_header\n") + 11;
  std::string badNum = ascii;
  badNum.replace(badNum.find(' ', body), 1, "x ");
  expectError(write("badnum.ply", badNum), loadPly, "bad number");
  std::string fracIndex = makePly(asc, {{0, 1, 2}});
  fracIndex.replace(fracIndex.rfind("0 1 2"), 5, "0 1.5 2");
  expectError(write("fracindex.ply", fracIndex), loadPly, "integer");
  // Every truncation of the data, in all three encodings, throws (never crashes, never loads).
  int truncations = 0;
  for (Enc enc : {Enc::Ascii, Enc::Little, Enc::Big}) {
    PlySpec s;
    s.enc = enc;
    const std::string full = makePly(s);
    const size_t headerEnd = full.find("end_header\n") + 11;
    size_t cut = enc == Enc::Ascii ? full.rfind('\n', full.size() - 2) + 1 : full.size() - 1;
    // (ascii: dropping the last row's trailing newline alone is still a complete file)
    for (size_t len = headerEnd; len < cut; ++len) {
      const std::string path = write("trunc.ply", full.substr(0, len));
      ++truncations;
      try {
        loadPly(path);
        ADD_FAILURE() << "truncated at " << len << " of " << full.size() << " loaded";
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_GT(truncations, 500);
}

TEST_F(MeshIoTest, CorruptedFilesNeverCrash) {
  std::mt19937 rng(2718);
  int loaded = 0, rejected = 0;
  for (Enc enc : {Enc::Ascii, Enc::Little, Enc::Big}) {
    PlySpec s;
    s.enc = enc;
    const std::string good = makePly(s);
    for (int trial = 0; trial < 250; ++trial) {
      std::string bad = good;
      const int flips = 1 + int(rng() % 4);
      for (int f = 0; f < flips; ++f) bad[rng() % bad.size()] = char(rng());
      const std::string path = write("fuzz.ply", bad);
      try {
        const TriangleMesh m = loadPly(path);
        EXPECT_EQ(validateMesh(m), "");  // whatever loads is a valid mesh
        ++loaded;
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        ++rejected;
      }
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(loaded, 0);
}

// From bytes already read (how the scene loader gets asset files): the same meshes, and errors
// that name the file as given, not a path.
TEST(MeshIoMemory, LoadsObjAndPlyFromBytesAndNamesThemInErrors) {
  const TriangleMesh obj = loadMeshMemory("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n", "a/tri.OBJ");
  ASSERT_EQ(obj.indices.size(), 1u);
  ASSERT_EQ(obj.positions.size(), 3u);
  EXPECT_EQ(obj.positions[1].x, 1.0f);
  EXPECT_EQ(obj.uvs.size(), 3u);
  for (Enc enc : {Enc::Ascii, Enc::Little, Enc::Big}) {
    PlySpec spec;
    spec.enc = enc;
    expectPyramid(loadMeshMemory(makePly(spec), "pyr.ply"), spec);
  }
  auto message = [](const std::string& bytes, const std::string& name) {
    try {
      loadMeshMemory(bytes, name);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("", "m/empty.ply"), "m/empty.ply: empty file");
  EXPECT_EQ(message("v 0 0 0\n", "m/x.obj"), "m/x.obj: OBJ contains no triangle faces");
  EXPECT_EQ(message("v 0 0 0\n", "m/x.stl"), "m/x.stl: unsupported mesh format '.stl' (supported: .obj, .ply)");
}

}  // namespace
