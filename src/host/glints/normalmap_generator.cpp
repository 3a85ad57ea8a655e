#include "glints/normalmap_generator.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

// Bit-identical maps on every platform need a*b+c to round twice everywhere: GCC contracts it into
// an FMA (-ffp-contract=fast under -std=gnu++17) wherever the target has one (aarch64, -march=native),
// clang within expressions. After the includes, so only this file's functions are affected.
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

namespace kettle::glints {
namespace {

// ---- Parameters (texel units; heights are in texel spacings) -----------------------------------

// Brushed: parallel grooves along U at random V positions, summed.
constexpr double kBrushedGroovesPerRow = 1.0;     // groove centres per texel row (Poisson in V)
constexpr double kBrushedWidthMin = 1.5;          // full groove width, texels, uniform in [min, max]
constexpr double kBrushedWidthMax = 4.0;
constexpr double kBrushedDepthSpread = 0.3;       // groove depth uniform in mean * [1 - s, 1 + s]
constexpr double kBrushedFadeMin = 0.0;           // depth along the groove: periodic spline of knots
constexpr double kBrushedKnotSpacingMin = 32.0;   //   uniform in [fadeMin, 1], knots every
constexpr double kBrushedKnotSpacingMax = 256.0;  //   [min, max] texels along U
constexpr double kBrushedRmsSlopeAcross = 0.10;   // grooves scaled to this RMS dh/dV
constexpr double kBrushedNoiseRmsSlope = 0.003;   // plus isotropic micro-roughness, RMS per axis

// Scratched: fine isotropic noise plus random straight scratches (deepest one wins).
constexpr double kScratchNoiseRmsSlope = 0.004;   // RMS per axis of the noise
constexpr double kScratchesPer1024 = 500.0;       // count scales with size (lengths do too)
constexpr double kScratchLengthMin = 0.01;        // length = size * (min + range * u^3): many short
constexpr double kScratchLengthRange = 0.30;      //   ones, a few long (0.31 size at most)
constexpr double kScratchWidthMin = 1.5;          // full width, texels, uniform; narrower grooves
constexpr double kScratchWidthMax = 4.0;          //   fall between texel centres and alias
constexpr double kScratchEdgeSlopeMin = 0.05;     // slope at the groove's edge (2 depth / half
constexpr double kScratchEdgeSlopeRange = 0.45;   //   width): min + range * u^2, mostly shallow
constexpr double kScratchTaper = 0.15;            // depth fades in/out over this fraction of length

// Fine noise: white noise blurred by the 5-tap binomial filter this many times per axis
// (Gaussian-like, sigma = sqrt(passes) texels), so its slopes are smooth on the element lattice.
constexpr int kNoiseBlurPasses = 2;

// ---- RNG: splitmix64 (Steele, Lea, Flood 2014), written here so the sequence is ours ----------

struct SplitMix64 {
    uint64_t state;
    explicit SplitMix64(uint64_t seed) : state(seed) {}
    uint64_t next() {
        uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    // [0, 1) with 53 random bits: exact, no library distribution (those are implementation-defined).
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
};

// Independent streams per (kind, size, seed, purpose): changing one part of a map (say the
// scratch count) leaves the others' random numbers alone.
SplitMix64 stream(GeneratedMap kind, int size, uint32_t seed, uint64_t purpose) {
    SplitMix64 mix((uint64_t(seed) << 32) ^ (uint64_t(uint32_t(size)) << 4) ^ (uint64_t(kind) + 1));
    uint64_t s = mix.next() ^ (purpose * 0xD1B54A32D192ED03ull);
    return SplitMix64(SplitMix64(s).next());
}

enum Purpose : uint64_t { kNoise = 1, kGrooves = 2, kScratches = 3 };

int wrap(long long i, int n) {
    long long m = i % n;
    return int(m < 0 ? m + n : m);
}

void checkSize(int size) {
    if (size < kMinNormalmapSize || size > kMaxNormalmapSize)
        throw std::invalid_argument("normal map size " + std::to_string(size) + " is out of range (" +
                                    std::to_string(kMinNormalmapSize) + " to " +
                                    std::to_string(kMaxNormalmapSize) + ")");
}

// RMS of the periodic central differences dh/dU and dh/dV (the slopes the map will have, to
// first order), summed in a fixed order.
void rmsSlopes(const std::vector<double>& h, int n, double& rmsU, double& rmsV) {
    double su = 0, sv = 0;
    for (int r = 0; r < n; ++r) {
        const double* up = &h[size_t(wrap(r - 1, n)) * n];
        const double* row = &h[size_t(r) * n];
        const double* down = &h[size_t(wrap(r + 1, n)) * n];
        for (int c = 0; c < n; ++c) {
            double gu = 0.5 * (row[wrap(c + 1, n)] - row[wrap(c - 1, n)]);
            double gv = 0.5 * (up[c] - down[c]);
            su += gu * gu;
            sv += gv * gv;
        }
    }
    double count = double(n) * double(n);
    rmsU = std::sqrt(su / count);
    rmsV = std::sqrt(sv / count);
}

// Periodic 5-tap binomial blur (1 4 6 4 1)/16 along rows then columns.
void binomialBlur(std::vector<double>& h, int n) {
    std::vector<double> tmp(h.size());
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
            const double* row = &h[size_t(r) * n];
            tmp[size_t(r) * n + c] = (row[wrap(c - 2, n)] + row[wrap(c + 2, n)] +
                                      4.0 * (row[wrap(c - 1, n)] + row[wrap(c + 1, n)]) + 6.0 * row[c]) /
                                     16.0;
        }
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
            auto at = [&](int dr) { return tmp[size_t(wrap(r + dr, n)) * n + c]; };
            h[size_t(r) * n + c] = (at(-2) + at(2) + 4.0 * (at(-1) + at(1)) + 6.0 * at(0)) / 16.0;
        }
}

// Isotropic fine noise, scaled so each axis has RMS slope `rmsSlope`.
std::vector<double> fineNoise(SplitMix64 rng, int n, double rmsSlope) {
    std::vector<double> h(size_t(n) * n);
    for (double& v : h) v = rng.uniform(-1.0, 1.0);
    for (int p = 0; p < kNoiseBlurPasses; ++p) binomialBlur(h, n);
    double ru, rv;
    rmsSlopes(h, n, ru, rv);
    double scale = rmsSlope / std::sqrt(0.5 * (ru * ru + rv * rv));
    for (double& v : h) v *= scale;
    return h;
}

// Brushed: the abrasive leaves parallel grooves of a fairly regular depth (uniform, not Gaussian,
// as in the seed's uniform noise) whose depth drifts slowly along their length. Straight along U,
// so they wrap in U trivially; V distances wrap on the torus. Summing many overlapping grooves
// keeps the surface covered, with no flat land between them.
std::vector<double> brushedHeights(GeneratedMap kind, int n, uint32_t seed) {
    SplitMix64 rng = stream(kind, n, seed, kGrooves);
    std::vector<double> h(size_t(n) * n, 0.0);
    const int grooves = std::max(1, int(kBrushedGroovesPerRow * n + 0.5));
    std::vector<double> depthAlong(static_cast<size_t>(n));
    std::vector<double> knots;
    for (int g = 0; g < grooves; ++g) {
        const double centre = rng.uniform(0.0, double(n));
        const double halfWidth = 0.5 * rng.uniform(kBrushedWidthMin, kBrushedWidthMax);
        const double depth = rng.uniform(1.0 - kBrushedDepthSpread, 1.0 + kBrushedDepthSpread);
        const double spacing = rng.uniform(kBrushedKnotSpacingMin, kBrushedKnotSpacingMax);
        const int k = std::max(1, int(double(n) / spacing + 0.5));
        knots.resize(size_t(k));
        for (double& v : knots) v = rng.uniform(kBrushedFadeMin, 1.0);
        // Periodic uniform cubic B-spline through the knots: C2, so the along-U slope is smooth.
        for (int c = 0; c < n; ++c) {
            double t = double(c) * double(k) / double(n);
            int i = int(t);
            double f = t - double(i), f2 = f * f, f3 = f2 * f;
            double b0 = (1.0 - f) * (1.0 - f) * (1.0 - f) / 6.0;
            double b1 = (3.0 * f3 - 6.0 * f2 + 4.0) / 6.0;
            double b2 = (-3.0 * f3 + 3.0 * f2 + 3.0 * f + 1.0) / 6.0;
            double b3 = f3 / 6.0;
            depthAlong[size_t(c)] = depth * (b0 * knots[size_t(wrap(i - 1, k))] + b1 * knots[size_t(i % k)] +
                                             b2 * knots[size_t((i + 1) % k)] + b3 * knots[size_t((i + 2) % k)]);
        }
        // Profile -(1 - t^2)^2 across: C1 at the edges, so the grooves do not alias into the sharp
        // slope steps of a V; slopes spread over the whole width.
        const int r0 = int(std::floor(centre - halfWidth)), r1 = int(std::ceil(centre + halfWidth));
        for (int r = r0; r <= r1; ++r) {
            double t = (double(r) - centre) / halfWidth;
            if (t <= -1.0 || t >= 1.0) continue;
            double p = (1.0 - t * t) * (1.0 - t * t);
            double* row = &h[size_t(wrap(r, n)) * n];
            for (int c = 0; c < n; ++c) row[c] -= p * depthAlong[size_t(c)];
        }
    }
    double ru, rv;
    rmsSlopes(h, n, ru, rv);
    double scale = rv > 0 ? kBrushedRmsSlopeAcross / rv : 0.0;
    std::vector<double> noise = fineNoise(stream(kind, n, seed, kNoise), n, kBrushedNoiseRmsSlope);
    for (size_t i = 0; i < h.size(); ++i) h[i] = h[i] * scale + noise[i];
    return h;
}

// Scratched: a nearly flat polished surface (fine noise) cut by random straight scratches. Each
// scratch is a parabolic groove (its slopes spread evenly over +-edge slope, so a scratch lights up
// where its direction suits the light, the circular-highlight look) that tapers to nothing at both
// ends. Where scratches cross, the deeper one wins, as material removed stays removed. Rasterised in
// unwrapped coordinates and written modulo size, so a scratch leaving one edge enters the opposite.
std::vector<double> scratchedHeights(GeneratedMap kind, int n, uint32_t seed) {
    std::vector<double> cut(size_t(n) * n, 0.0);
    SplitMix64 rng = stream(kind, n, seed, kScratches);
    const int count = std::max(8, int(kScratchesPer1024 * double(n) / 1024.0 + 0.5));
    for (int s = 0; s < count; ++s) {
        const double cx = rng.uniform(0.0, double(n)), cy = rng.uniform(0.0, double(n));
        double dx, dy, len2;
        do {  // uniform direction by rejection from the disk: no sin/cos, whose rounding varies
            dx = rng.uniform(-1.0, 1.0);
            dy = rng.uniform(-1.0, 1.0);
            len2 = dx * dx + dy * dy;
        } while (len2 > 1.0 || len2 < 1e-4);
        const double inv = 1.0 / std::sqrt(len2);
        dx *= inv;
        dy *= inv;
        const double u = rng.uniform();
        const double length = std::max(4.0, double(n) * (kScratchLengthMin + kScratchLengthRange * u * u * u));
        const double halfWidth = 0.5 * rng.uniform(kScratchWidthMin, kScratchWidthMax);
        const double v = rng.uniform();
        const double edgeSlope = kScratchEdgeSlopeMin + kScratchEdgeSlopeRange * v * v;
        const double depth = 0.5 * edgeSlope * halfWidth;
        const double ax = cx - 0.5 * length * dx, ay = cy - 0.5 * length * dy;

        // Visit texels chunk by chunk along the scratch (a bounding box of a long diagonal would be
        // mostly empty); boxes overlap, harmless under min.
        const int chunks = std::max(1, int(std::ceil(length / 16.0)));
        const double reach = halfWidth + 1.0;
        for (int k = 0; k < chunks; ++k) {
            double t0 = length * double(k) / chunks, t1 = length * double(k + 1) / chunks;
            double x0 = ax + t0 * dx, y0 = ay + t0 * dy, x1 = ax + t1 * dx, y1 = ay + t1 * dy;
            long long cMin = (long long)std::floor(std::min(x0, x1) - reach);
            long long cMax = (long long)std::ceil(std::max(x0, x1) + reach);
            long long rMin = (long long)std::floor(std::min(y0, y1) - reach);
            long long rMax = (long long)std::ceil(std::max(y0, y1) + reach);
            for (long long r = rMin; r <= rMax; ++r)
                for (long long c = cMin; c <= cMax; ++c) {
                    double px = double(c) - ax, py = double(r) - ay;
                    double along = std::clamp(px * dx + py * dy, 0.0, length);
                    double ex = px - along * dx, ey = py - along * dy;
                    double d2 = (ex * ex + ey * ey) / (halfWidth * halfWidth);
                    if (d2 >= 1.0) continue;
                    double e = std::min(along, length - along) / (kScratchTaper * length);
                    double taper = e >= 1.0 ? 1.0 : e * e * (3.0 - 2.0 * e);  // smoothstep
                    double z = -depth * taper * (1.0 - d2);
                    double& dst = cut[size_t(wrap(r, n)) * n + size_t(wrap(c, n))];
                    dst = std::min(dst, z);
                }
        }
    }
    std::vector<double> h = fineNoise(stream(kind, n, seed, kNoise), n, kScratchNoiseRmsSlope);
    for (size_t i = 0; i < h.size(); ++i) h[i] += cut[i];
    return h;
}

}  // namespace

const char* generatedMapName(GeneratedMap kind) {
    return kind == GeneratedMap::Brushed ? "brushed" : "scratched";
}

std::optional<GeneratedMap> parseGeneratedMap(const std::string& name) {
    if (name == "brushed") return GeneratedMap::Brushed;
    if (name == "scratched") return GeneratedMap::Scratched;
    return std::nullopt;
}

Heightfield generateHeightfield(GeneratedMap kind, int size, uint32_t seed) {
    checkSize(size);
    Heightfield f;
    f.size = size;
    f.h = kind == GeneratedMap::Brushed ? brushedHeights(kind, size, seed) : scratchedHeights(kind, size, seed);
    return f;
}

NormalmapImage normalmapFromHeights(const Heightfield& field) {
    const int n = field.size;
    if (n <= 0 || field.h.size() != size_t(n) * size_t(n))
        throw std::invalid_argument("height field is not size x size");
    NormalmapImage img;
    img.width = img.height = n;
    img.rgb.resize(size_t(n) * n * 3);
    for (int r = 0; r < n; ++r) {
        const double* up = &field.h[size_t(wrap(r - 1, n)) * n];  // row r-1 is +V
        const double* row = &field.h[size_t(r) * n];
        const double* down = &field.h[size_t(wrap(r + 1, n)) * n];
        for (int c = 0; c < n; ++c) {
            double gu = 0.5 * (row[wrap(c + 1, n)] - row[wrap(c - 1, n)]);
            double gv = 0.5 * (up[c] - down[c]);
            double inv = 1.0 / std::sqrt(gu * gu + gv * gv + 1.0);
            float* out = &img.rgb[(size_t(r) * n + c) * 3];
            out[0] = float(0.5 * (1.0 - gu * inv));
            out[1] = float(0.5 * (1.0 - gv * inv));
            out[2] = float(0.5 * (1.0 + inv));
        }
    }
    return img;
}

NormalmapImage generateNormalmap(GeneratedMap kind, int size, uint32_t seed) {
    return normalmapFromHeights(generateHeightfield(kind, size, seed));
}

SlopeStatistics slopeStatistics(const NormalmapImage& img) {
    SlopeStatistics st;
    const size_t texels = size_t(img.width) * size_t(img.height);
    if (texels == 0 || img.rgb.size() != texels * 3) return st;
    double sx2 = 0, sy2 = 0;
    size_t above002 = 0, above01 = 0;
    for (size_t i = 0; i < texels; ++i) {
        double nx = 2.0 * img.rgb[3 * i] - 1.0, ny = 2.0 * img.rgb[3 * i + 1] - 1.0,
               nz = 2.0 * img.rgb[3 * i + 2] - 1.0;
        double sx = -nx / nz, sy = -ny / nz;
        double m2 = sx * sx + sy * sy;
        sx2 += sx * sx;
        sy2 += sy * sy;
        st.maxSlope = std::max(st.maxSlope, m2);
        above002 += m2 > 0.02 * 0.02;
        above01 += m2 > 0.1 * 0.1;
    }
    st.rmsX = std::sqrt(sx2 / double(texels));
    st.rmsY = std::sqrt(sy2 / double(texels));
    st.maxSlope = std::sqrt(st.maxSlope);
    st.fractionAbove002 = double(above002) / double(texels);
    st.fractionAbove01 = double(above01) / double(texels);
    return st;
}

uint16_t quantize16(float v) {
    double x = std::isfinite(v) ? std::clamp(double(v), 0.0, 1.0) : 0.0;
    return uint16_t(x * 65535.0 + 0.5);
}

void writeNormalmapPng16(const std::string& path, const NormalmapImage& img) {
    namespace fs = std::filesystem;
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".png") throw std::runtime_error(path + ": a normal map is written as .png (16-bit)");
    fs::path dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir))
        throw std::runtime_error(path + ": output directory " + dir.string() + " does not exist");
    const size_t texels = size_t(img.width) * size_t(img.height);
    if (img.width <= 0 || img.height <= 0 || img.rgb.size() != texels * 3)
        throw std::runtime_error(path + ": normal map image is empty or its rgb has the wrong size");

    std::vector<uint16_t> texelsU16(img.rgb.size());
    for (size_t i = 0; i < img.rgb.size(); ++i) texelsU16[i] = quantize16(img.rgb[i]);

    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw std::runtime_error(path + ": cannot create image writer: " + OIIO::geterror());
    OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT16);
    // Data, not colour: "Linear" makes the PNG carry gAMA 1.0, so viewers and other tools do not
    // take it for sRGB. readRgbImage with ImageEncoding::Linear ignores the tag either way.
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("Software", "kettle make-normalmap");
    if (!out->open(path, spec)) throw std::runtime_error(path + ": cannot open for writing: " + out->geterror());
    if (!out->write_image(OIIO::TypeDesc::UINT16, texelsU16.data()))
        throw std::runtime_error(path + ": writing failed: " + out->geterror());
    if (!out->close()) throw std::runtime_error(path + ": closing failed: " + out->geterror());
}

int runMakeNormalmap(const std::string& kind, int size, uint32_t seed, const std::string& outfile) {
    std::optional<GeneratedMap> k = parseGeneratedMap(kind);
    if (!k) {
        std::fprintf(stderr, "make-normalmap: unknown kind \"%s\" (brushed or scratched)\n", kind.c_str());
        return 1;
    }
    try {
        NormalmapImage img = generateNormalmap(*k, size, seed);
        writeNormalmapPng16(outfile, img);
        SlopeStatistics st = slopeStatistics(img);
        std::printf("wrote %s (%d x %d, %s, seed %u, RMS slope x/y %.4f/%.4f, %.1f%% of texels steeper "
                    "than 0.02, %.1f%% than 0.1, max %.3f)\n",
                    outfile.c_str(), size, size, kind.c_str(), seed, st.rmsX, st.rmsY,
                    100.0 * st.fractionAbove002, 100.0 * st.fractionAbove01, st.maxSlope);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make-normalmap: %s\n", e.what());
        return 1;
    }
}

}  // namespace kettle::glints
