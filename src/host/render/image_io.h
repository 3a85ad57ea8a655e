// Writes rendered images: .exr as linear float RGB (with the spp in the metadata), .png as
// sRGB-encoded 8-bit after clamping (the tonemap "clamp"). Reading EXRs back for tests.
#pragma once

#include "render/renderer.h"

#include <string>

namespace kettle {

// Throws std::runtime_error naming the file on failure or an unknown extension.
void writeImage(const std::string& path, const Image& img);
Image readImageRgb(const std::string& path);

}  // namespace kettle
