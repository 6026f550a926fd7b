// Mesh objects: an OBJ/PLY file or inline arrays, with an optional transform. Inline arrays can
// hold millions of numbers, so well-formed entries take a fast path that builds no JSON Pointer.
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <climits>
#include <cmath>
#include <exception>

#include "api/asset_file.h"
#include "api/json_values.h"
#include "api/load_context.h"
#include "api/shape_checks.h"
#include "core/geometry/mesh_io.h"

namespace specula::api {
namespace {

using json = nlohmann::json;

bool fastFloat(const json& v, float& out) {
  if (!v.is_number()) return false;
  const double d = v.get<double>();
  if (!(std::fabs(d) <= double(FLT_MAX))) return false;  // also rejects nan
  out = float(d);
  return true;
}

bool fastVec3(const json& v, Vec3& out) {
  return v.is_array() && v.size() == 3 && fastFloat(v[0], out.x) && fastFloat(v[1], out.y) &&
         fastFloat(v[2], out.z);
}

// An array of [x, y, z] entries: `fast` converts a well-formed entry without building a JSON
// Pointer (false: it is not one); any other entry goes to `slow`, which reports what is wrong.
// False after reporting.
template <class Fast, class Slow>
bool readTriples(const JsonNode& node, std::vector<Vec3>& out, Fast fast, Slow slow) {
  if (!node.value().is_array()) {
    node.expected("an array of [x, y, z] triples");
    return false;
  }
  bool ok = true;
  out.reserve(node.value().size());
  for (size_t i = 0; i < node.value().size(); ++i) {
    Vec3 v;
    if (fast(node.value()[i], v)) {
      out.push_back(v);
      continue;
    }
    const std::optional<Vec3> checked = slow(node.element(i));
    out.push_back(checked.value_or(Vec3()));
    ok = ok && checked.has_value();
  }
  return ok;
}

// An array of vec3 (nonzero when `nonzero`).
bool readVec3Array(const JsonNode& node, bool nonzero, std::vector<Vec3>& out) {
  return readTriples(
      node, out, [&](const json& v, Vec3& f) { return fastVec3(v, f) && (!nonzero || f != Vec3(0.0f)); },
      [&](const JsonNode& e) { return nonzero ? readNonzeroVec3(e) : readVec3(e); });
}

// An array of positions, each returned relative to `origin` as readPoint does.
bool readPointArray(const JsonNode& node, DVec3 origin, std::vector<Vec3>& out) {
  const auto fast = [&](const json& v, Vec3& f) {
    if (!(v.is_array() && v.size() == 3 && v[0].is_number() && v[1].is_number() && v[2].is_number())) return false;
    const DVec3 rel = DVec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()) - origin;
    if (!withinFloatRange(rel)) return false;
    f = rel.toFloat();
    return true;
  };
  return readTriples(node, out, fast, [&](const JsonNode& e) { return readPoint(e, origin); });
}

bool readUvArray(const JsonNode& node, std::vector<Vec2>& out) {
  if (!node.value().is_array()) {
    node.expected("an array of [u, v] pairs");
    return false;
  }
  bool ok = true;
  out.reserve(node.value().size());
  for (size_t i = 0; i < node.value().size(); ++i) {
    const json& v = node.value()[i];
    Vec2 uv;
    if (v.is_array() && v.size() == 2 && fastFloat(v[0], uv.x) && fastFloat(v[1], uv.y)) {
      out.push_back(uv);
      continue;
    }
    auto slow = readVec2(node.element(i));
    out.push_back(slow.value_or(Vec2()));
    ok = ok && slow.has_value();
  }
  return ok;
}

// Triangles of vertex indices; `vertexCount` < 0 when unknown (then ranges are not checked).
bool readIndices(const JsonNode& node, long long vertexCount, std::vector<std::array<uint32_t, 3>>& out) {
  const json& a = node.value();
  bool ok = true;
  out.reserve(a.size());
  for (size_t t = 0; t < a.size(); ++t) {
    const json& tri = a[t];
    if (!tri.is_array() || tri.size() != 3) {
      node.element(t).expected("an array of 3 vertex indices");
      ok = false;
      continue;
    }
    std::array<uint32_t, 3> idx{};
    for (size_t k = 0; k < 3; ++k) {
      const json& v = tri[k];
      if (v.is_number_unsigned() && (vertexCount < 0 || v.get<uint64_t>() < uint64_t(vertexCount)) &&
          v.get<uint64_t>() <= UINT32_MAX) {
        idx[k] = uint32_t(v.get<uint64_t>());
        continue;
      }
      const JsonNode e = node.element(t).element(k);
      auto i = readInteger(e, LLONG_MIN, LLONG_MAX);
      if (i && (*i < 0 || (vertexCount >= 0 && *i >= vertexCount) || *i > UINT32_MAX)) {
        e.fail(vertexCount >= 0 ? "vertex index out of range: must be in [0, " + std::to_string(vertexCount - 1) +
                                      "] (the mesh has " + std::to_string(vertexCount) + " vertices), got " +
                                      describeJson(v)
                                : "vertex index out of range, got " + describeJson(v));
        i.reset();
      }
      if (i) idx[k] = uint32_t(*i);
      else ok = false;
    }
    out.push_back(idx);
  }
  return ok;
}

bool checkTriangleBudget(LoadContext& ctx, const JsonNode& node, size_t triangles) {
  const long long total = ctx.triangles + (long long)triangles;
  if (total > ctx.options.limits.maxTriangles) {
    node.fail("the scene's meshes would have " + std::to_string(total) + " triangles, over the limit of " +
              std::to_string(ctx.options.limits.maxTriangles));
    return false;
  }
  return true;
}

bool readMeshFile(LoadContext& ctx, const JsonNode& node, TriangleMesh& mesh) {
  auto name = readString(node);
  if (!name) return false;
  std::string ext = std::filesystem::path(*name).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".obj" && ext != ".ply") {
    node.fail("must name an .obj or .ply file, got " + describeJson(node.value()));
    return false;
  }
  if (!ctx.options.loadAssets) {
    auto problem = checkAsset(ctx, *name);
    if (problem) node.fail(*problem);
    return !problem;
  }
  auto bytes = readAsset(ctx, *name);
  if (auto* problem = std::get_if<std::string>(&bytes)) {
    node.fail(*problem);
    return false;
  }
  try {
    const AssetBytes& b = std::get<AssetBytes>(bytes);
    mesh = loadMeshMemory(std::string(b.begin(), b.end()), *name);
  } catch (const std::exception& e) {
    node.fail(std::string("cannot load the mesh: ") + e.what());
    return false;
  }
  if (mesh.indices.empty()) {
    node.fail("the mesh file has no triangles");
    return false;
  }
  return checkTriangleBudget(ctx, node, mesh.indices.size());
}

// Vertices in object space when the mesh has a transform (placed by it afterwards), else in the
// scene's space: then read as positions, relative to the camera (ctx.origin).
bool readInlineMesh(LoadContext& ctx, ObjectReader& r, bool hasTransform, TriangleMesh& mesh) {
  bool ok = true;
  long long vertexCount = -1;
  if (auto n = r.require("vertices")) {
    ok = (hasTransform ? readVec3Array(*n, false, mesh.positions) : readPointArray(*n, ctx.origin, mesh.positions)) &&
         ok;
    if (n->value().is_array()) vertexCount = (long long)n->value().size();
  } else {
    ok = false;
  }
  if (auto n = r.require("indices")) {
    if (!n->value().is_array()) {
      n->expected("an array of [i, j, k] vertex index triples");
      ok = false;
    } else if (n->value().empty()) {
      n->fail("must contain at least one triangle");
      ok = false;
    } else if (!checkTriangleBudget(ctx, *n, n->value().size())) {
      ok = false;
    } else {
      ok = readIndices(*n, vertexCount, mesh.indices) && ok;
    }
  } else {
    ok = false;
  }
  auto checkCount = [&](const JsonNode& n, size_t count) {
    if (vertexCount >= 0 && (long long)count != vertexCount) {
      n.fail("must have one entry per vertex (" + std::to_string(vertexCount) + "), got " + std::to_string(count));
      ok = false;
    }
  };
  if (auto n = r.get("normals")) {
    if (readVec3Array(*n, true, mesh.normals)) checkCount(*n, mesh.normals.size());
    else ok = false;
  }
  if (auto n = r.get("uvs")) {
    if (readUvArray(*n, mesh.uvs)) checkCount(*n, mesh.uvs.size());
    else ok = false;
  }
  return ok;
}

// The rotation and scale, and the translation apart, in double: the mesh is placed relative to the
// camera, so a translation of 1e12 is as exact as one of 1.
struct MeshTransform {
  Affine linear;    // rotate * scale, no offset
  DVec3 translate;  // as written
};

std::optional<MeshTransform> readTransform(const JsonNode& node) {
  ObjectReader t(node);
  if (!t.valid()) return std::nullopt;
  bool ok = true;
  DVec3 translate;
  Vec3 rotate(0.0f), scale(1.0f);
  if (auto n = t.get("translate")) {
    if (auto v = readDVec3(*n)) translate = *v;
    else ok = false;
  }
  if (auto n = t.get("rotate_deg")) {
    if (auto v = readVec3(*n)) rotate = *v;
    else ok = false;
  }
  if (auto n = t.get("scale")) {
    if (n->value().is_number()) {
      auto s = readFloat(*n);
      if (s && *s == 0.0f) n->expected("nonzero");
      if (s && *s != 0.0f) scale = Vec3(*s);
      else ok = false;
    } else if (n->value().is_array()) {
      if (auto v = readVec3(*n)) {
        for (int k = 0; k < 3; ++k)
          if ((*v)[k] == 0.0f) {
            n->element(size_t(k)).expected("nonzero");
            ok = false;
          }
        scale = *v;
      } else {
        ok = false;
      }
    } else {
      n->expected("a number or an array of 3 numbers (nonzero)");
      ok = false;
    }
  }
  t.reportUnknownKeys();
  if (!ok) return std::nullopt;
  return MeshTransform{Affine::trs(Vec3(0.0f), rotate, scale), translate};
}

}  // namespace

std::optional<MeshDesc> parseMesh(ObjectReader& r, LoadContext& ctx) {
  for (const char* key : {"file", "vertices", "indices", "normals", "uvs", "transform"}) r.allow(key);
  const bool hasInline = r.has("vertices") || r.has("indices") || r.has("normals") || r.has("uvs");
  auto fileNode = r.get("file");
  MeshDesc out;
  bool ok = true;
  if (fileNode && hasInline) {
    r.node().fail("a mesh takes either \"file\" or inline \"vertices\" and \"indices\", not both");
    ok = false;
  } else if (fileNode) {
    ok = readMeshFile(ctx, *fileNode, out.mesh);
  } else if (!hasInline) {
    r.node().fail("a mesh needs \"file\" (an .obj or .ply path) or inline \"vertices\" and \"indices\"");
    ok = false;
  } else {
    ok = readInlineMesh(ctx, r, r.has("transform"), out.mesh);
  }
  std::optional<MeshTransform> transform;
  auto transformNode = r.get("transform");
  if (transformNode) {
    transform = readTransform(*transformNode);
    ok = ok && transform.has_value();
  }
  if (!ok) return std::nullopt;
  if (out.mesh.indices.empty()) return out;  // a file not loaded (validation only)
  if (transform) {
    const DVec3 shift = transform->translate - ctx.origin;
    if (!withinFloatRange(shift)) {
      const bool written = transformNode->value().contains("translate");
      const JsonNode at = written ? transformNode->child("translate") : *transformNode;
      at.fail(std::string(written ? "" : "the mesh's translation [0, 0, 0] ") + kPointRangeRule +
              (written ? ", got " + describeJson(at.value()) : std::string()));
      return std::nullopt;
    }
    transformMesh(out.mesh, transform->linear, shift);
  } else if (fileNode) {
    shiftMesh(out.mesh, DVec3() - ctx.origin);  // the file's vertices are in the scene's space
  }
  const std::string problem = validateMesh(out.mesh);
  if (!problem.empty()) {
    // Inline data was checked entry by entry, so this is mostly what the transform did (overflow).
    (fileNode ? *fileNode : r.node()).fail("invalid mesh" + std::string(transform ? " after the transform" : "") +
                                           ": " + problem);
    return std::nullopt;
  }
  ctx.triangles += (long long)out.mesh.indices.size();
  return out;
}

}  // namespace specula::api
