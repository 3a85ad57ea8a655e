// Tangent-space normal maps ("string normalmap" on diffuse, conductor and glint materials).
#pragma once

#include "scene/scene.h"

#include <string>

namespace kettle {

// Reads `path` as a normal map (see SceneNormalMap). Throws SceneError at `loc` for a missing or
// unreadable file and for an image that is not RGB (1, 2 or more than 4 channels: a grey image is
// a height map or a mistake, not normals). Normals that are NaN/Inf, zero-length or not above the
// surface (z <= 0 after normalising) are replaced by (0, 0, 1) and counted in `repaired`.
SceneNormalMap readNormalMap(const std::string& path, const SourceLoc& loc);

}  // namespace kettle
