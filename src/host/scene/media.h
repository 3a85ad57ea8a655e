// MakeNamedMedium: pbrt-v4's medium types that the scenes use ("homogeneous", "uniformgrid",
// "nanovdb" with a NanoVDB or OpenVDB file), read into a SceneMedium with pbrt-v4's meanings.
#pragma once

#include "scene/params.h"
#include "scene/scene.h"

#include <functional>
#include <string>
#include <vector>

namespace kettle {

// Densities beyond this many voxels are refused (1 GiB of floats; a device would rarely hold
// more beside the scene). The renderer checks the device's own memory as well.
inline constexpr size_t kMaxMediumVoxels = size_t(1) << 28;

// `type` is the "string type" parameter's value (located at typeLoc), `ctm` the transform at
// the directive (medium space to world), `resolve` turns a scene path into a file path.
// Throws SceneError (file:line:col) for anything wrong; negative densities are clamped to 0 with
// a warning in `warnings`, non-finite ones are refused.
SceneMedium parseMedium(const std::string& name, const std::string& type, const SourceLoc& typeLoc, ParamList& ps,
                        const glm::mat4& ctm, const std::function<std::string(const std::string&)>& resolve,
                        std::vector<std::string>& warnings);

}  // namespace kettle
