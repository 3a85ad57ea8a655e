#include "scene/normal_map.h"

#include "scene/image.h"

#include <cmath>

namespace kettle {

SceneNormalMap readNormalMap(const std::string& path, const SourceLoc& loc) {
    RgbImage img = readRgbImage(path, ImageEncoding::Linear, loc);
    if (img.channels != 3 && img.channels != 4)
        throw SceneError(loc, "normal map \"" + path + "\" has " + std::to_string(img.channels) +
                                  " channels: it needs RGB (n = 2 rgb - 1), 3 or 4 channels");
    SceneNormalMap m;
    m.filename = path;
    m.width = img.width;
    m.height = img.height;
    m.loc = loc;
    m.normals.resize(img.rgb.size());
    for (size_t i = 0; i < img.rgb.size(); i += 3) {
        float n[3];
        for (int c = 0; c < 3; ++c) n[c] = 2.0f * img.rgb[i + c] - 1.0f;
        float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        bool ok = std::isfinite(len) && len > 1e-6f && n[2] / len > 0.0f;
        for (int c = 0; c < 3; ++c) m.normals[i + c] = ok ? n[c] / len : (c == 2 ? 1.0f : 0.0f);
        if (!ok) ++m.repaired;
    }
    return m;
}

}  // namespace kettle
