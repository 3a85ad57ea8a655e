// The brushed and scratched normal-map generators (src/host/glints/normalmap_generator.h): seeded
// determinism, unit normals, the tangent-frame sign conventions, seamless tiling (with a negative
// control that a cropped, non-periodic map fails the same check), the statistics each map is meant
// to have, the 16-bit PNG round trip through the scene reader, the committed maps in
// data/normalmaps/ and `kettle make-normalmap`'s entry point.
#include "glints/normalmap_generator.h"
#include "scene/image.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

namespace kettle::glints {
namespace {

namespace fs = std::filesystem;

constexpr uint32_t kCommittedSeed = 1;  // data/normalmaps/*-1024.png (README there)
const GeneratedMap kKinds[] = {GeneratedMap::Brushed, GeneratedMap::Scratched};

fs::path tempPath(const std::string& name) {
    return fs::temp_directory_path() / ("kettle_glint_nm_" + std::to_string(getpid()) + "_" + name);
}

std::string fileBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

struct Normal {
    double x, y, z;
};
Normal normalAt(const NormalmapImage& img, int c, int r) {
    const float* p = &img.rgb[(size_t(r) * img.width + c) * 3];
    return {2.0 * p[0] - 1.0, 2.0 * p[1] - 1.0, 2.0 * p[2] - 1.0};
}
double dist2(const Normal& a, const Normal& b) {
    return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
}

// Mean squared normal change across each column boundary (c, c+1) and each row boundary (r, r+1),
// the last one being the wrap-around seam.
struct SeamStats {
    std::vector<double> columns, rows;
};
SeamStats seamStats(const NormalmapImage& img) {
    const int n = img.width;
    SeamStats s{std::vector<double>(size_t(n), 0.0), std::vector<double>(size_t(n), 0.0)};
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
            Normal a = normalAt(img, c, r);
            s.columns[size_t(c)] += dist2(a, normalAt(img, (c + 1) % n, r)) / n;
            s.rows[size_t(r)] += dist2(a, normalAt(img, c, (r + 1) % n)) / n;
        }
    return s;
}

// For heights: the correlation between the two texel lines on either side of each column
// boundary (over rows) and each row boundary (over columns). A seam between unrelated heights
// drops it to about 0, where neighbours inside correlate strongly.
SeamStats heightSeamStats(const Heightfield& f) {
    const int n = f.size;
    SeamStats s{std::vector<double>(size_t(n)), std::vector<double>(size_t(n))};
    auto h = [&](int c, int r) { return f.h[size_t(r % n) * n + size_t(c % n)]; };
    for (int axis = 0; axis < 2; ++axis)
        for (int b = 0; b < n; ++b) {
            double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
            for (int k = 0; k < n; ++k) {
                double x = axis == 0 ? h(b, k) : h(k, b), y = axis == 0 ? h(b + 1, k) : h(k, b + 1);
                sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y;
            }
            double cov = sab / n - (sa / n) * (sb / n);
            double rho = cov / std::sqrt((saa / n - (sa / n) * (sa / n)) * (sbb / n - (sb / n) * (sb / n)));
            (axis == 0 ? s.columns : s.rows)[size_t(b)] = rho;
        }
    return s;
}

// How many interior standard deviations the seam (last entry) lies from the interior mean.
double seamZScore(const std::vector<double>& v) {
    const size_t m = v.size() - 1;
    double mean = 0, var = 0;
    for (size_t i = 0; i < m; ++i) mean += v[i] / double(m);
    for (size_t i = 0; i < m; ++i) var += (v[i] - mean) * (v[i] - mean) / double(m - 1);
    return std::abs(v[m] - mean) / std::sqrt(var);
}

double slopeMagnitude(const NormalmapImage& img, size_t texel) {
    double nx = 2.0 * img.rgb[3 * texel] - 1.0, ny = 2.0 * img.rgb[3 * texel + 1] - 1.0,
           nz = 2.0 * img.rgb[3 * texel + 2] - 1.0;
    return std::sqrt(nx * nx + ny * ny) / nz;
}

TEST(GlintNormalmap, SameSeedSameBytesOtherSeedOtherMap) {
    for (GeneratedMap kind : kKinds) {
        SCOPED_TRACE(generatedMapName(kind));
        NormalmapImage a = generateNormalmap(kind, 128, 7), b = generateNormalmap(kind, 128, 7);
        ASSERT_EQ(a.rgb.size(), size_t(128 * 128 * 3));
        ASSERT_EQ(b.rgb.size(), a.rgb.size());
        EXPECT_EQ(0, std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)));

        fs::path pa = tempPath("a.png"), pb = tempPath("b.png");
        writeNormalmapPng16(pa.string(), a);
        writeNormalmapPng16(pb.string(), b);
        EXPECT_EQ(fileBytes(pa), fileBytes(pb));
        fs::remove(pa);
        fs::remove(pb);

        NormalmapImage c = generateNormalmap(kind, 128, 8);
        size_t differ = 0;
        for (size_t i = 0; i < a.rgb.size(); ++i) differ += quantize16(a.rgb[i]) != quantize16(c.rgb[i]);
        EXPECT_GT(differ, a.rgb.size() / 2) << "seed 8 should give another map than seed 7";
    }
}

TEST(GlintNormalmap, UnitNormalsPointingOut) {
    for (GeneratedMap kind : kKinds)
        for (int size : {64, 96, 256}) {  // 96: not a power of two, still fine
            SCOPED_TRACE(std::string(generatedMapName(kind)) + " " + std::to_string(size));
            NormalmapImage img = generateNormalmap(kind, size, 3);
            ASSERT_EQ(img.width, size);
            ASSERT_EQ(img.height, size);
            ASSERT_EQ(img.rgb.size(), size_t(size) * size * 3);
            double worstLength = 0, minZ = 1;
            for (int r = 0; r < size; ++r)
                for (int c = 0; c < size; ++c) {
                    Normal n = normalAt(img, c, r);
                    worstLength = std::max(worstLength, std::abs(std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z) - 1.0));
                    minZ = std::min(minZ, n.z);
                }
            EXPECT_LT(worstLength, 2e-6);
            EXPECT_GT(minZ, 0.5);  // slopes stay well below 45 degrees
        }
}

// x along +U (columns increasing), y along +V (rows DEcreasing), heights by central differences.
TEST(GlintNormalmap, TangentFrameConventions) {
    const int n = 16, c0 = 8, r0 = 8;
    Heightfield f{n, std::vector<double>(size_t(n) * n, 0.0)};
    f.h[size_t(r0) * n + c0] = 0.2;  // a single raised texel
    NormalmapImage img = normalmapFromHeights(f);
    auto expectNormal = [&](int c, int r, double gu, double gv) {
        double inv = 1.0 / std::sqrt(gu * gu + gv * gv + 1.0);
        Normal got = normalAt(img, c, r);
        EXPECT_NEAR(got.x, -gu * inv, 1e-6) << c << "," << r;
        EXPECT_NEAR(got.y, -gv * inv, 1e-6) << c << "," << r;
        EXPECT_NEAR(got.z, inv, 1e-6) << c << "," << r;
    };
    // Right of the bump (+U) the surface falls away in +U: dh/dU = -0.1, the normal leans to +x.
    expectNormal(c0 + 1, r0, -0.1, 0.0);
    expectNormal(c0 - 1, r0, 0.1, 0.0);
    // The row above in the image (r0 - 1) is +V of the bump: dh/dV = -0.1, the normal leans to +y.
    expectNormal(c0, r0 - 1, 0.0, -0.1);
    expectNormal(c0, r0 + 1, 0.0, 0.1);
    expectNormal(c0, r0, 0.0, 0.0);  // central differences skip the texel itself
    EXPECT_GT(normalAt(img, c0 + 1, r0).x, 0.0);
    EXPECT_GT(normalAt(img, c0, r0 - 1).y, 0.0);

    // Differences wrap: a bump in the corner tilts texels on the far edges.
    Heightfield g{n, std::vector<double>(size_t(n) * n, 0.0)};
    g.h[0] = 0.2;
    NormalmapImage wrapped = normalmapFromHeights(g);
    EXPECT_NEAR(normalAt(wrapped, n - 1, 0).x, -0.1 / std::sqrt(1.01), 1e-6);  // last column: left of it
    EXPECT_NEAR(normalAt(wrapped, 0, n - 1).y, 0.1 / std::sqrt(1.01), 1e-6);   // bottom row: above it (+V)
}

// The wrap-around seam (last column to first, bottom row to top) must look like any interior
// boundary, in the heights and in the normals the renderer sees.
TEST(GlintNormalmap, TilesSeamlessly) {
    for (GeneratedMap kind : kKinds)
        for (uint32_t seed : {1u, 2u}) {
            SCOPED_TRACE(std::string(generatedMapName(kind)) + " seed " + std::to_string(seed));
            Heightfield f = generateHeightfield(kind, 256, seed);
            SeamStats h = heightSeamStats(f), n = seamStats(normalmapFromHeights(f));
            EXPECT_LT(seamZScore(h.columns), 3.5) << "the U seam stands out in the height correlation";
            EXPECT_LT(seamZScore(h.rows), 3.5) << "the V seam stands out in the height correlation";
            EXPECT_LT(seamZScore(n.columns), 3.5) << "the U seam stands out in the normals";
            EXPECT_LT(seamZScore(n.rows), 3.5) << "the V seam stands out in the normals";
        }

    // Negative control: a 256 crop of a 512 map is not periodic, and the height correlation sees
    // its seams (brushed about 2000 sd off along U, scratched 7 and 10). Not brushed across V:
    // there neighbouring rows correlate anywhere from -0.8 to 0.9 anyway, so no seam statistic has
    // the power; the normals statistic above still checks that axis for the generated maps.
    for (GeneratedMap kind : kKinds) {
        SCOPED_TRACE(std::string("cropped ") + generatedMapName(kind));
        Heightfield big = generateHeightfield(kind, 512, 1);
        Heightfield crop{256, std::vector<double>(256 * 256)};
        for (int r = 0; r < 256; ++r)
            for (int c = 0; c < 256; ++c) crop.h[size_t(r) * 256 + c] = big.h[size_t(r) * 512 + c];
        SeamStats h = heightSeamStats(crop);
        EXPECT_GT(seamZScore(h.columns), 5.0);
        if (kind == GeneratedMap::Scratched) EXPECT_GT(seamZScore(h.rows), 5.0);
    }
}

TEST(GlintNormalmap, BrushedSlopesMostlyAcrossTheGrooves) {
    for (int size : {256, 1024}) {
        SCOPED_TRACE(size);
        SlopeStatistics st = slopeStatistics(generateNormalmap(GeneratedMap::Brushed, size, kCommittedSeed));
        EXPECT_GT(st.rmsY, 0.05);  // across the grooves (dh/dV)
        EXPECT_LT(st.rmsY, 0.15);
        EXPECT_LT(st.rmsX, st.rmsY / 10.0);  // along them (dh/dU)
        EXPECT_GT(st.rmsX, 0.0);             // not perfectly straight: micro-roughness
    }
}

TEST(GlintNormalmap, ScratchedMostlyFlatWithSteepScratches) {
    for (int size : {256, 1024}) {
        SCOPED_TRACE(size);
        NormalmapImage img = generateNormalmap(GeneratedMap::Scratched, size, kCommittedSeed);
        SlopeStatistics st = slopeStatistics(img);
        EXPECT_GT(st.fractionAbove002, 0.03);  // scratches cover a few percent to a quarter
        EXPECT_LT(st.fractionAbove002, 0.25);
        EXPECT_GT(st.fractionAbove01, 0.005);  // and their walls are steep
        EXPECT_GT(st.maxSlope, 0.2);
        EXPECT_NEAR(st.rmsX, st.rmsY, 0.3 * st.rmsY);  // random directions: isotropic on average
        std::vector<double> m(size_t(size) * size);
        for (size_t i = 0; i < m.size(); ++i) m[i] = slopeMagnitude(img, i);
        std::nth_element(m.begin(), m.begin() + m.size() / 2, m.end());
        EXPECT_LT(m[m.size() / 2], 0.01) << "the median texel should be the nearly flat polished surface";
    }
}

TEST(GlintNormalmap, Png16RoundTripThroughTheSceneReader) {
    for (GeneratedMap kind : kKinds) {
        SCOPED_TRACE(generatedMapName(kind));
        NormalmapImage img = generateNormalmap(kind, 128, 5);
        fs::path p = tempPath(std::string(generatedMapName(kind)) + ".png");
        writeNormalmapPng16(p.string(), img);
        RgbImage back = readRgbImage(p.string(), ImageEncoding::Linear, {});
        fs::remove(p);
        ASSERT_EQ(back.width, img.width);
        ASSERT_EQ(back.height, img.height);
        EXPECT_FALSE(back.isFloat);
        ASSERT_EQ(back.rgb.size(), img.rgb.size());
        double worst = 0;
        size_t codeMismatches = 0;
        for (size_t i = 0; i < img.rgb.size(); ++i) {
            worst = std::max(worst, std::abs(double(back.rgb[i]) - double(img.rgb[i])));
            codeMismatches += quantize16(back.rgb[i]) != quantize16(img.rgb[i]);
        }
        EXPECT_LE(worst, 0.5 / 65535.0 + 1e-7);  // 16-bit rounding, nothing more (no sRGB, no 8-bit)
        EXPECT_EQ(codeMismatches, 0u);
    }
}

TEST(GlintNormalmap, CommittedMapsMatchTheGenerator) {
    const fs::path dir = fs::path(KETTLE_SCENES_DIR).parent_path() / "data" / "normalmaps";
    for (GeneratedMap kind : kKinds) {
        const fs::path p = dir / (std::string(generatedMapName(kind)) + "-1024.png");
        SCOPED_TRACE(p.string());
        ASSERT_TRUE(fs::exists(p)) << "regenerate with scripts/make-normalmaps.sh";
        RgbImage committed = readRgbImage(p.string(), ImageEncoding::Linear, {});
        NormalmapImage now = generateNormalmap(kind, 1024, kCommittedSeed);
        ASSERT_EQ(committed.width, 1024);
        ASSERT_EQ(committed.height, 1024);
        ASSERT_EQ(committed.rgb.size(), now.rgb.size());
        size_t mismatches = 0;
        for (size_t i = 0; i < now.rgb.size(); ++i) mismatches += quantize16(committed.rgb[i]) != quantize16(now.rgb[i]);
        EXPECT_EQ(mismatches, 0u) << "the generator changed: regenerate the maps (scripts/make-normalmaps.sh) "
                                     "and update data/normalmaps/README.md";
    }
}

TEST(GlintNormalmap, MakeNormalmapCommandAndErrors) {
    fs::path out = tempPath("cli.png");
    testing::internal::CaptureStdout();
    int rc = runMakeNormalmap("scratched", 64, 9, out.string());
    std::string printed = testing::internal::GetCapturedStdout();
    EXPECT_EQ(rc, 0);
    EXPECT_EQ(printed.rfind("wrote " + out.string() + " (64 x 64, scratched, seed 9, RMS slope x/y ", 0), 0u) << printed;
    EXPECT_EQ(std::count(printed.begin(), printed.end(), '\n'), 1);
    ASSERT_TRUE(fs::exists(out));
    RgbImage back = readRgbImage(out.string(), ImageEncoding::Linear, {});
    NormalmapImage direct = generateNormalmap(GeneratedMap::Scratched, 64, 9);
    ASSERT_EQ(back.rgb.size(), direct.rgb.size());
    for (size_t i = 0; i < back.rgb.size(); ++i) ASSERT_EQ(quantize16(back.rgb[i]), quantize16(direct.rgb[i])) << i;
    fs::remove(out);

    testing::internal::CaptureStderr();
    EXPECT_EQ(runMakeNormalmap("plaid", 64, 1, out.string()), 1);
    EXPECT_NE(testing::internal::GetCapturedStderr().find("unknown kind \"plaid\""), std::string::npos);
    testing::internal::CaptureStderr();
    EXPECT_EQ(runMakeNormalmap("brushed", 8, 1, out.string()), 1);  // too small
    EXPECT_NE(testing::internal::GetCapturedStderr().find("out of range"), std::string::npos);
    testing::internal::CaptureStderr();
    EXPECT_EQ(runMakeNormalmap("brushed", 64, 1, "/nonexistent-kettle-dir/x.png"), 1);
    EXPECT_NE(testing::internal::GetCapturedStderr().find("/nonexistent-kettle-dir/x.png"), std::string::npos);
    EXPECT_FALSE(fs::exists(out));

    NormalmapImage img = generateNormalmap(GeneratedMap::Brushed, 16, 1);
    try {
        writeNormalmapPng16("/tmp/kettle-normalmap.exr", img);
        ADD_FAILURE() << "an .exr path should be refused";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/tmp/kettle-normalmap.exr"), std::string::npos) << e.what();
    }
    EXPECT_THROW(generateHeightfield(GeneratedMap::Scratched, kMaxNormalmapSize + 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace kettle::glints
