#pragma once
// Loads OBJ (tinyobjloader) and PLY (ascii, binary little/big endian) meshes.
// Throws std::runtime_error with a message that names the file and what is wrong.
#include <string>

#include "core/geometry/triangle_mesh.h"

namespace specula {

TriangleMesh loadMeshFile(const std::string& path);
TriangleMesh loadObj(const std::string& path);
TriangleMesh loadPly(const std::string& path);

// The same from the file's bytes, already read; `name` (whose extension picks the format for
// loadMeshMemory) is what error messages call the file. Nothing is opened.
TriangleMesh loadMeshMemory(const std::string& bytes, const std::string& name);
TriangleMesh loadObjMemory(const std::string& bytes, const std::string& name);
TriangleMesh loadPlyMemory(const std::string& bytes, const std::string& name);

}  // namespace specula
