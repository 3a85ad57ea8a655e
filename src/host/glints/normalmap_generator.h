// Seeded, deterministic generators of tangent-space normal maps for glint rendering: a BRUSHED map
// (parallel grooves along U) and a SCRATCHED map (random line scratches over fine noise). The
// committed maps in data/normalmaps/ are made by these (`kettle make-normalmap`).
//
// Conventions (what the renderer reads): pbrt-v4 tangent-space normal map, linear RGB,
// n = 2 rgb - 1; x along +U (columns increasing), y along +V (rows DEcreasing: row 0 is the top
// row), z out of the surface. Every map tiles: heights live on the torus and all differences wrap.
//
// Same (kind, size, seed) gives the same floats and the same 16-bit texels on every IEEE-754
// platform: the generator has its own RNG and conversions, uses only + - * / and sqrt (correctly
// rounded), sums in a fixed order and is compiled without FMA contraction.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace kettle::glints {

enum class GeneratedMap { Brushed, Scratched };

// "brushed" / "scratched"; parseGeneratedMap returns nothing for any other name.
const char* generatedMapName(GeneratedMap kind);
std::optional<GeneratedMap> parseGeneratedMap(const std::string& name);

// Sizes the generators accept (any integer in range tiles; powers of two are what we commit).
constexpr int kMinNormalmapSize = 16;
constexpr int kMaxNormalmapSize = 8192;  // 8192^2 needs about 2 GiB while generating

// Heights in texel units (a height of 1 is one texel spacing), size x size, row-major from the
// top row, periodic in both axes.
struct Heightfield {
    int size = 0;
    std::vector<double> h;
};

struct NormalmapImage {
    int width = 0, height = 0;
    std::vector<float> rgb;  // (n + 1) / 2, row-major from the top row, 3 floats per texel
};

// The height field a map is made from. Throws std::invalid_argument for a size out of range.
Heightfield generateHeightfield(GeneratedMap kind, int size, uint32_t seed);

// Normals from heights by periodic central differences in texel units:
//   dh/dU = (h(c+1, r) - h(c-1, r)) / 2,  dh/dV = (h(c, r-1) - h(c, r+1)) / 2,
//   n = normalize(-dh/dU, -dh/dV, 1).
NormalmapImage normalmapFromHeights(const Heightfield& field);

// generateNormalmap(kind, size, seed) = normalmapFromHeights(generateHeightfield(...)).
NormalmapImage generateNormalmap(GeneratedMap kind, int size, uint32_t seed);

// Slopes of the surface a map describes: sx = dh/dU = -n.x / n.z, sy = dh/dV = -n.y / n.z.
struct SlopeStatistics {
    double rmsX = 0, rmsY = 0;       // RMS of sx and of sy over all texels
    double maxSlope = 0;             // largest |(sx, sy)|
    double fractionAbove002 = 0;     // fraction of texels with |(sx, sy)| > 0.02
    double fractionAbove01 = 0;      // ... > 0.1
};
SlopeStatistics slopeStatistics(const NormalmapImage& img);

// The 16-bit value a texel channel is stored as: round(clamp(v, 0, 1) * 65535).
uint16_t quantize16(float v);

// Writes `img` as a 16-bit RGB PNG (linear, tagged gamma 1.0) through OpenImageIO, so that
// kettle::readRgbImage(path, ImageEncoding::Linear, loc) gives back rgb to 16-bit precision.
// Throws std::runtime_error naming the path: not ".png", missing directory, or OIIO failing.
void writeNormalmapPng16(const std::string& path, const NormalmapImage& img);

// Implements `kettle make-normalmap brushed|scratched --size N --seed S --outfile F.png`: prints
// "wrote F (N x N, kind, seed S, RMS slope x/y ..., ...)" and returns 0; an unknown kind, a bad
// size or a failed write prints a message to stderr and returns 1.
int runMakeNormalmap(const std::string& kind, int size, uint32_t seed, const std::string& outfile);

}  // namespace kettle::glints
