// Small out-of-line members of the scene interface (scene.h).
#include "scene/scene.h"

namespace kettle {

std::string SourceLoc::str() const {
    std::string s = file;
    if (line > 0) {
        s += ":" + std::to_string(line);
        if (col > 0) s += ":" + std::to_string(col);
    }
    return s;
}

SceneError::SceneError(const SourceLoc& loc, const std::string& message)
    : std::runtime_error(loc.str() + ": " + message), loc_(loc), message_(message) {}

size_t Scene::triangleCount() const {
    size_t n = 0;
    for (const SceneMesh& m : meshes) n += m.indices.size() / 3;
    return n;
}

}  // namespace kettle
