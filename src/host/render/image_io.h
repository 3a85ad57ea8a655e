// Writes rendered images: .exr as linear float RGB (with the spp in the metadata, and optionally
// the variance of each pixel estimate as channels variance.R/G/B), .png as sRGB-encoded 8-bit
// after clamping (the tonemap "clamp"). Reads EXRs back, with their variance channels if any.
#pragma once

#include "render/renderer.h"

#include <string>

namespace kettle {

// Throws std::runtime_error naming the file if it cannot be written as an image: an extension
// other than .exr/.png, or a directory that does not exist. Call before rendering.
void checkOutputPath(const std::string& path);

// Throws std::runtime_error naming the file on failure or an unknown extension.
void writeImage(const std::string& path, const Image& img, bool withVariance = false);
Image readImageRgb(const std::string& path);

}  // namespace kettle
