// PLY reader (ascii, binary_little_endian, binary_big_endian). Reads vertex x y z [nx ny nz]
// [u v | s t | texture_u texture_v | texture_s texture_t] and face lists vertex_indices /
// vertex_index of any count/index type; polygons are fan-triangulated; everything else is skipped.
// Any malformed or truncated file throws std::runtime_error("FILE: what is wrong").
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "core/geometry/mesh_io.h"

namespace specula {

namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  // item type for lists
  bool isList = false;
  PlyType countType = PlyType::UInt8;
};
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};

enum class PlyFormat { Ascii, BinaryLittle, BinaryBig };

size_t typeSize(PlyType t) {
  static const size_t kSizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return kSizes[int(t)];
}

bool isIntegerType(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

bool parseType(const std::string& s, PlyType& t) {
  static const char* const kNames[][2] = {{"char", "int8"}, {"uchar", "uint8"},   {"short", "int16"},
                                          {"ushort", "uint16"}, {"int", "int32"},  {"uint", "uint32"},
                                          {"float", "float32"}, {"double", "float64"}};  // PlyType order
  for (int i = 0; i < 8; ++i) {
    if (s == kNames[i][0] || s == kNames[i][1]) {
      t = PlyType(i);
      return true;
    }
  }
  return false;
}

bool hostIsLittleEndian() {
  const uint16_t one = 1;
  return *reinterpret_cast<const unsigned char*>(&one) == 1;
}

// Sequential reader over the body of the file, in either encoding. Every read is bounds-checked.
class PlyBody {
 public:
  PlyBody(const std::string& path, const std::string& data, size_t begin, PlyFormat format)
      : path_(path), data_(data), pos_(begin), format_(format),
        swap_(format != PlyFormat::Ascii && ((format == PlyFormat::BinaryLittle) != hostIsLittleEndian())) {}

  size_t remaining() const { return data_.size() - pos_; }
  bool ascii() const { return format_ == PlyFormat::Ascii; }
  void setContext(const std::string& element, uint64_t row) { element_ = element, row_ = row; }

  double read(PlyType t) { return ascii() ? readAscii(t) : readBinary(t); }

  [[noreturn]] void fail(const std::string& what) const {
    std::ostringstream m;
    m << path_ << ": " << what << " (element '" << element_ << "', row " << row_ << ")";
    throw std::runtime_error(m.str());
  }

 private:
  template <class T>
  T load() {
    unsigned char b[sizeof(T)];
    std::memcpy(b, data_.data() + pos_, sizeof(T));
    if (swap_) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }

  double readBinary(PlyType t) {
    if (remaining() < typeSize(t)) fail("unexpected end of file (truncated data)");
    switch (t) {
      case PlyType::Int8: return load<int8_t>();
      case PlyType::UInt8: return load<uint8_t>();
      case PlyType::Int16: return load<int16_t>();
      case PlyType::UInt16: return load<uint16_t>();
      case PlyType::Int32: return load<int32_t>();
      case PlyType::UInt32: return load<uint32_t>();
      case PlyType::Float32: return load<float>();
      case PlyType::Float64: return load<double>();
    }
    return 0.0;
  }

  double readAscii(PlyType t) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= data_.size()) fail("unexpected end of file (truncated data)");
    size_t end = pos_;
    while (end < data_.size() && !std::isspace(static_cast<unsigned char>(data_[end]))) ++end;
    const size_t len = end - pos_;
    const std::string token = data_.substr(pos_, std::min<size_t>(len, 64));
    pos_ = end;
    if (len > 64) fail("bad number '" + token + "...'");
    char* stop = nullptr;
    const double v = std::strtod(token.c_str(), &stop);
    if (stop != token.c_str() + token.size()) fail("bad number '" + token + "'");
    if (isIntegerType(t) && (v != std::floor(v) || !std::isfinite(v))) fail("expected an integer, got '" + token + "'");
    return v;
  }

  const std::string& path_;
  const std::string& data_;
  size_t pos_;
  PlyFormat format_;
  bool swap_;
  std::string element_;
  uint64_t row_ = 0;
};

[[noreturn]] void headerFail(const std::string& path, size_t line, const std::string& what) {
  throw std::runtime_error(path + ": bad PLY header (line " + std::to_string(line) + "): " + what);
}

bool parseCount(const std::string& s, uint64_t& out) {
  if (s.empty() || s.size() > 19 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  out = std::stoull(s);
  return true;
}

}  // namespace

TriangleMesh loadPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path + ": read error");
  return loadPlyMemory(data, path);
}

TriangleMesh loadPlyMemory(const std::string& data, const std::string& path) {
  if (data.empty()) throw std::runtime_error(path + ": empty file");

  // ---- Header ----
  std::vector<PlyElement> elements;
  bool haveFormat = false, ended = false;
  PlyFormat format = PlyFormat::Ascii;
  size_t pos = 0, lineNo = 0;
  while (pos < data.size()) {
    const size_t nl = std::min(data.find('\n', pos), data.size());
    std::string line = data.substr(pos, nl - pos);
    pos = std::min(nl + 1, data.size());
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::vector<std::string> tok((std::istream_iterator<std::string>(ls)), std::istream_iterator<std::string>());
    if (lineNo == 1) {
      if (tok.size() != 1 || tok[0] != "ply") throw std::runtime_error(path + ": not a PLY file (no 'ply' magic line)");
      continue;
    }
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") {
      ended = true;
      break;
    }
    if (tok[0] == "format") {
      if (tok.size() != 3) headerFail(path, lineNo, "expected 'format <encoding> 1.0'");
      if (tok[1] == "ascii") format = PlyFormat::Ascii;
      else if (tok[1] == "binary_little_endian") format = PlyFormat::BinaryLittle;
      else if (tok[1] == "binary_big_endian") format = PlyFormat::BinaryBig;
      else headerFail(path, lineNo, "unknown format '" + tok[1] + "'");
      if (tok[2] != "1.0" && tok[2] != "1") headerFail(path, lineNo, "unsupported version '" + tok[2] + "'");
      haveFormat = true;
    } else if (tok[0] == "element") {
      PlyElement e;
      if (tok.size() != 3 || !parseCount(tok[2], e.count)) headerFail(path, lineNo, "expected 'element <name> <count>'");
      e.name = tok[1];
      for (const PlyElement& o : elements)
        if (o.name == e.name) headerFail(path, lineNo, "duplicate element '" + e.name + "'");
      elements.push_back(e);
    } else if (tok[0] == "property") {
      if (elements.empty()) headerFail(path, lineNo, "property before any element");
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.isList = true;
        if (!parseType(tok[2], p.countType) || !isIntegerType(p.countType))
          headerFail(path, lineNo, "bad list count type '" + tok[2] + "'");
        if (!parseType(tok[3], p.type)) headerFail(path, lineNo, "unknown property type '" + tok[3] + "'");
        p.name = tok[4];
      } else if (tok.size() == 3 && tok[1] != "list") {
        if (!parseType(tok[1], p.type)) headerFail(path, lineNo, "unknown property type '" + tok[1] + "'");
        p.name = tok[2];
      } else {
        headerFail(path, lineNo, "expected 'property <type> <name>' or 'property list <count type> <type> <name>'");
      }
      elements.back().props.push_back(p);
    } else {
      headerFail(path, lineNo, "unknown keyword '" + tok[0] + "'");
    }
  }
  if (!ended) throw std::runtime_error(path + ": bad PLY header: no end_header (truncated file?)");
  if (!haveFormat) throw std::runtime_error(path + ": bad PLY header: no format line");

  // ---- Which properties we use ----
  const PlyElement* vertexEl = nullptr;
  const PlyElement* faceEl = nullptr;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex") vertexEl = &e;
    if (e.name == "face") faceEl = &e;
  }
  if (!vertexEl) throw std::runtime_error(path + ": PLY has no 'vertex' element");
  if (!faceEl) throw std::runtime_error(path + ": PLY has no 'face' element (point clouds are not meshes)");
  if (vertexEl->count > 0xffffffffull) throw std::runtime_error(path + ": too many vertices");

  auto findProp = [](const PlyElement& e, const std::vector<std::string>& names) -> int {
    for (const std::string& n : names)
      for (size_t i = 0; i < e.props.size(); ++i)
        if (e.props[i].name == n) return int(i);
    return -1;
  };
  enum Slot { X, Y, Z, NX, NY, NZ, U, V, kSlots };
  static const std::vector<std::string> kSlotNames[kSlots] = {
      {"x"}, {"y"}, {"z"}, {"nx"}, {"ny"}, {"nz"}, {"u", "s", "texture_u", "texture_s"},
      {"v", "t", "texture_v", "texture_t"}};
  int slot[kSlots];
  for (int s = 0; s < kSlots; ++s) slot[s] = findProp(*vertexEl, kSlotNames[s]);
  if (slot[X] < 0 || slot[Y] < 0 || slot[Z] < 0)
    throw std::runtime_error(path + ": PLY vertex element lacks x, y or z");
  for (int s = 0; s < kSlots; ++s)
    if (slot[s] >= 0 && vertexEl->props[size_t(slot[s])].isList)
      throw std::runtime_error(path + ": PLY vertex property '" + vertexEl->props[size_t(slot[s])].name + "' is a list");
  const bool hasNormals = slot[NX] >= 0 && slot[NY] >= 0 && slot[NZ] >= 0;
  const bool hasUVs = slot[U] >= 0 && slot[V] >= 0;
  const int indexProp = findProp(*faceEl, {"vertex_indices", "vertex_index"});
  if (indexProp < 0 || !faceEl->props[size_t(indexProp)].isList)
    throw std::runtime_error(path + ": PLY face element has no 'vertex_indices' list");

  // ---- Body ----
  PlyBody body(path, data, pos, format);
  TriangleMesh mesh;
  std::vector<double> row;
  std::vector<uint32_t> poly;
  for (const PlyElement& e : elements) {
    // Cheap plausibility check before reserving: every row takes at least this many bytes.
    size_t minRow = 0;
    for (const PlyProperty& p : e.props) minRow += body.ascii() ? 2 : typeSize(p.isList ? p.countType : p.type);
    if (e.props.empty()) continue;  // rows without properties occupy no bytes
    if (e.count > (body.remaining() + (body.ascii() ? 1 : 0)) / minRow) {
      body.setContext(e.name, 0);
      body.fail("file too short for " + std::to_string(e.count) + " rows (truncated?)");
    }
    const bool isVertex = &e == vertexEl, isFace = &e == faceEl;
    if (isVertex) mesh.positions.reserve(size_t(e.count));
    row.assign(e.props.size(), 0.0);
    for (uint64_t r = 0; r < e.count; ++r) {
      body.setContext(e.name, r);
      for (size_t pi = 0; pi < e.props.size(); ++pi) {
        const PlyProperty& p = e.props[pi];
        if (!p.isList) {
          row[pi] = body.read(p.type);
          continue;
        }
        const double n = body.read(p.countType);
        if (n < 0) body.fail("negative list length");
        if (n > 1e15) body.fail("implausible list length");
        const uint64_t count = uint64_t(n);
        if (!body.ascii() && count > body.remaining() / typeSize(p.type))
          body.fail("unexpected end of file (list longer than the data)");
        const bool keep = isFace && int(pi) == indexProp;
        poly.clear();
        for (uint64_t k = 0; k < count; ++k) {
          const double v = body.read(p.type);
          if (!keep) continue;
          if (!(v >= 0 && v < double(vertexEl->count)) || v != std::floor(v)) {
            std::ostringstream m;
            m << "vertex index " << v << " out of range (" << vertexEl->count << " vertices)";
            body.fail(m.str());
          }
          poly.push_back(uint32_t(v));
        }
        if (keep)
          for (size_t k = 1; k + 1 < poly.size(); ++k) mesh.indices.push_back({poly[0], poly[k], poly[k + 1]});
      }
      if (isVertex) {
        auto at = [&](int s) { return float(row[size_t(slot[s])]); };
        mesh.positions.emplace_back(at(X), at(Y), at(Z));
        if (hasNormals) mesh.normals.emplace_back(at(NX), at(NY), at(NZ));
        if (hasUVs) mesh.uvs.emplace_back(at(U), at(V));
      }
    }
  }
  if (mesh.indices.empty()) throw std::runtime_error(path + ": PLY contains no triangles");
  const std::string problem = validateMesh(mesh);
  if (!problem.empty()) throw std::runtime_error(path + ": " + problem);
  return mesh;
}

}  // namespace specula
