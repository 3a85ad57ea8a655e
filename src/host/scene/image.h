// Images a scene refers to (image textures, environment maps), read through OpenImageIO and
// decoded to linear RGB.
#pragma once

#include "scene/scene.h"

#include <cstddef>
#include <string>
#include <vector>

namespace kettle {

// How integer-valued (8- or 16-bit) pixels encode light; float pixels (EXR, HDR) are linear
// whatever this says.
enum class ImageEncoding { SRGB, Linear };

struct RgbImage {
    int width = 0, height = 0;
    std::vector<float> rgb;  // row-major from the top row as stored, 3 floats per texel
    bool isFloat = false;    // the file held float pixels (so `encoding` did not apply)
    int channels = 0;        // channels in the file (grey, grey + alpha, RGB, RGBA, ...)
};

// More texels than this is a typo or an attack (2^28 texels is already 3 GiB of floats).
constexpr size_t kMaxImageTexels = size_t(1) << 28;

// The sRGB EOTF: an encoded value in [0, 1] to linear.
float srgbToLinear(float v);

// Reads `path` (subimage 0, mip level 0): the first three channels as RGB; one or two channels
// (grey, grey + alpha) give grey replicated to RGB; alpha and any further channels are dropped.
// Throws SceneError at `loc` for a missing or unreadable file, one OpenImageIO cannot read as an
// image, a zero-sized, volumetric or oversized image. The values are not checked (callers decide
// what NaN, Inf or negative texels mean for them).
RgbImage readRgbImage(const std::string& path, ImageEncoding encoding, const SourceLoc& loc);

}  // namespace kettle
