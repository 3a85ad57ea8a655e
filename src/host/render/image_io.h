// Writes rendered images: .exr as linear float RGB (with the spp in the metadata, and optionally
// the variance of each pixel estimate as channels variance.R/G/B), .png as sRGB-encoded 8-bit
// after clamping (the tonemap "clamp"). Reads EXRs back, with their variance channels if any.
#pragma once

#include "render/renderer.h"

#include <string>

namespace kettle {

// The file name's extension after the last dot, lower case ("exr", "png"), or "".
std::string extensionOf(const std::string& path);

// Throws std::runtime_error naming the file if it cannot be written as an image: an extension
// other than .exr/.png, or a directory that does not exist. Call before rendering.
void checkOutputPath(const std::string& path);

// How linear radiance becomes an 8-bit PNG: multiply by 2^exposure, tonemap, sRGB-encode.
//   clamp:    min(x, 1) per channel (what pbrt writes to PNG)
//   reinhard: x / (1 + x) on luminance, colour ratios kept (highlights roll off)
//   aces:     Narkowicz's fit of the ACES filmic curve, per channel
struct ToneMap {
    enum class Curve { Clamp, Reinhard, Aces };
    Curve curve = Curve::Clamp;
    float exposure = 0.0f;  // stops
};
// "clamp" | "reinhard" | "aces"; throws std::invalid_argument otherwise.
ToneMap::Curve parseToneCurve(const std::string& name);

// Throws std::runtime_error naming the file on failure or an unknown extension. EXR ignores the
// tone map (it stays linear). Written to a hidden temporary beside it and renamed into place.
void writeImage(const std::string& path, const Image& img, bool withVariance = false, const ToneMap& tone = {});
Image readImageRgb(const std::string& path);

// Checkpoints and shard partials: the film's running sums as an 8-channel float EXR (sum.R/G/B/W,
// m2.R/G/B/N) with the sample range, seed and provenance in the metadata (kettle:spp,
// kettle:sample_begin, kettle:seed, kettle:scene_fingerprint, kettle:version, kettle:estimator,
// kettle:device). Written to a hidden temporary beside it and renamed, so a kill during the write
// leaves the previous checkpoint intact. withSums = false reads the metadata only.
void writeCheckpoint(const std::string& path, const FilmState& film);
FilmState readCheckpoint(const std::string& path, bool withSums = true);

// "out.png" -> "out.checkpoint.exr": where `kettle render` keeps the checkpoint of an output.
std::string checkpointPathFor(const std::string& outputPath);

}  // namespace kettle
