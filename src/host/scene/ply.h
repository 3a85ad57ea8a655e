// PLY triangle meshes (ascii, binary_little_endian, binary_big_endian), as pbrt-v4's plymesh reads.
//
// Reads vertex x y z (any numeric type), optional nx ny nz and u v (or s t, texture_u texture_v,
// texture_s texture_t), and the face list vertex_indices (or vertex_index) with any count/index
// types. Quads are split into two triangles (0,1,2) (0,2,3); larger polygons are refused. Other
// properties and elements are skipped. Built to survive hostile input: every count is bounded by
// the bytes left in the file before anything is allocated, and every read is bounds-checked.
#pragma once

#include "scene/scene.h"

#include <string>

namespace kettle {

// Reads the PLY file at `path` into an object-space mesh (positions, normals if present, uvs if
// present, indices; material and loc left default). Throws SceneError located in the PLY file
// (with its line for ascii data); `referencedFrom`, when given, is named in every message so the
// user can tell which Shape asked for the file. A file that cannot be opened is reported at
// `referencedFrom` if given.
SceneMesh readPly(const std::string& path, const SourceLoc& referencedFrom = SourceLoc{});

// Same, from the file's bytes in memory; `name` stands for the file in messages.
SceneMesh readPlyData(const std::string& bytes, const std::string& name,
                      const SourceLoc& referencedFrom = SourceLoc{});

}  // namespace kettle
