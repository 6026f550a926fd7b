// Mesh files: dispatch on the extension, and the OBJ loader (tinyobjloader). PLY is in ply_loader.cpp.
#include "core/geometry/mesh_io.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace specula {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

struct CornerKey {
  int v, vn, vt;
  bool operator==(const CornerKey& o) const { return v == o.v && vn == o.vn && vt == o.vt; }
};
struct CornerHash {
  size_t operator()(const CornerKey& k) const {
    uint64_t h = uint64_t(uint32_t(k.v)) * 0x9e3779b97f4a7c15ULL;
    h ^= uint64_t(uint32_t(k.vn)) * 0xc2b2ae3d27d4eb4fULL + (h << 6) + (h >> 2);
    h ^= uint64_t(uint32_t(k.vt)) * 0x165667b19e3779f9ULL + (h << 6) + (h >> 2);
    return size_t(h);
  }
};

std::string firstLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == '.')) s.pop_back();
  const size_t nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

TriangleMesh loadObjStream(std::istream& in, const std::string& path);

}  // namespace

TriangleMesh loadMeshFile(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".obj") return loadObj(path);
  if (ext == ".ply") return loadPly(path);
  fail(path, "unsupported mesh format '" + ext + "' (supported: .obj, .ply)");
}

TriangleMesh loadMeshMemory(const std::string& bytes, const std::string& name) {
  const std::string ext = lowerExtension(name);
  if (ext == ".obj") return loadObjMemory(bytes, name);
  if (ext == ".ply") return loadPlyMemory(bytes, name);
  fail(name, "unsupported mesh format '" + ext + "' (supported: .obj, .ply)");
}

TriangleMesh loadObj(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "cannot open file (not found or not a regular file)");
  std::ifstream in(path);
  if (!in) fail(path, "cannot open file");
  return loadObjStream(in, path);
}

TriangleMesh loadObjMemory(const std::string& bytes, const std::string& name) {
  std::istringstream in(bytes);
  return loadObjStream(in, name);
}

namespace {

// The stream overload without a material reader ignores `mtllib`: materials come from the scene,
// and a file must not make us open other paths (which could lie outside the asset root).
TriangleMesh loadObjStream(std::istream& in, const std::string& path) {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr, /*triangulate=*/true,
                        /*default_vcols_fallback=*/false)) {
    const std::string first = firstLine(err);
    fail(path, "malformed OBJ: " + (first.empty() ? std::string("parse error") : first));
  }
  // tinyobjloader only warns about (and may silently drop faces with) out-of-range indices.
  for (const char* bad : {"out of bounds", "invalid vertex index"}) {
    const size_t at = warn.find(bad);
    if (at != std::string::npos) {
      const size_t begin = warn.rfind('\n', at);
      fail(path, "malformed OBJ: " + firstLine(warn.substr(begin == std::string::npos ? 0 : begin + 1)));
    }
  }

  const int nv = int(attrib.vertices.size() / 3);
  const int nn = int(attrib.normals.size() / 3);
  const int nt = int(attrib.texcoords.size() / 2);

  // Gather triangle corners; normals / uvs are kept only if every corner has one.
  std::vector<CornerKey> corners;
  bool allNormals = true, allUVs = true;
  for (const tinyobj::shape_t& shape : shapes) {
    const auto& idx = shape.mesh.indices;
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      const size_t fv = shape.mesh.num_face_vertices[f];
      if (offset + fv > idx.size()) fail(path, "malformed OBJ: inconsistent face data");
      for (size_t k = 1; fv >= 3 && k + 1 < fv; ++k) {  // fan (already triangles when triangulated)
        for (size_t c : {size_t(0), k, k + 1}) {
          const tinyobj::index_t& i = idx[offset + c];
          if (i.vertex_index < 0 || i.vertex_index >= nv)
            fail(path, "face " + std::to_string(f) + " has a vertex index out of range (" + std::to_string(nv) +
                           " vertices)");
          if (i.normal_index >= nn)
            fail(path, "face " + std::to_string(f) + " uses normal " + std::to_string(i.normal_index + 1) +
                           ", out of range (" + std::to_string(nn) + " normals)");
          if (i.texcoord_index >= nt)
            fail(path, "face " + std::to_string(f) + " uses texture coordinate " +
                           std::to_string(i.texcoord_index + 1) + ", out of range (" + std::to_string(nt) + ")");
          if (i.normal_index < 0) allNormals = false;
          if (i.texcoord_index < 0) allUVs = false;
          corners.push_back({i.vertex_index, i.normal_index, i.texcoord_index});
        }
      }
      offset += fv;
    }
  }
  if (corners.empty()) fail(path, "OBJ contains no triangle faces");

  // Weld identical (v, vn, vt) corners into one vertex.
  TriangleMesh mesh;
  std::unordered_map<CornerKey, uint32_t, CornerHash> welded;
  std::vector<uint32_t> flat;
  flat.reserve(corners.size());
  for (CornerKey key : corners) {
    if (!allNormals) key.vn = -1;
    if (!allUVs) key.vt = -1;
    auto [it, inserted] = welded.try_emplace(key, uint32_t(mesh.positions.size()));
    if (inserted) {
      const size_t v = size_t(key.v);
      mesh.positions.emplace_back(attrib.vertices[3 * v], attrib.vertices[3 * v + 1], attrib.vertices[3 * v + 2]);
      if (allNormals) {
        const size_t n = size_t(key.vn);
        mesh.normals.emplace_back(attrib.normals[3 * n], attrib.normals[3 * n + 1], attrib.normals[3 * n + 2]);
      }
      if (allUVs) {
        const size_t t = size_t(key.vt);
        mesh.uvs.emplace_back(attrib.texcoords[2 * t], attrib.texcoords[2 * t + 1]);
      }
    }
    flat.push_back(it->second);
  }
  mesh.indices.reserve(flat.size() / 3);
  for (size_t i = 0; i + 2 < flat.size(); i += 3) mesh.indices.push_back({flat[i], flat[i + 1], flat[i + 2]});

  const std::string problem = validateMesh(mesh);
  if (!problem.empty()) fail(path, problem);
  return mesh;
}

}  // namespace

}  // namespace specula
