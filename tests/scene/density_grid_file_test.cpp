// The density-grid reader (media/density_grid_file): small grids written with the OpenVDB API into a
// temp dir and read back, each error message, and the committed steam plume (data/volumes/).
#include "media/density_grid_file.h"

#include <gtest/gtest.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include "image_files.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace kettle {
namespace {

namespace fs = std::filesystem;
constexpr size_t kBig = size_t(1) << 26;
const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

fs::path tempDir(const std::string& name) {
    openvdb::initialize();
    return test::freshTempDir("density_" + name);
}

openvdb::FloatGrid::Ptr floatGrid(const std::string& name, float background = 0.0f) {
    openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(background);
    g->setName(name);
    return g;
}

std::string writeGrids(const fs::path& path, const openvdb::GridPtrVec& grids) {
    openvdb::io::File(path.string()).write(grids);
    return path.string();
}

size_t at(const DensityGridData& d, int i, int j, int k) { return (size_t(k) * d.ny + j) * d.nx + i; }

// Succeeds if reading `path` throws a std::runtime_error whose message starts with "path: " and
// contains every one of `parts`.
::testing::AssertionResult readFails(const std::string& path, const std::vector<std::string>& parts,
                                     size_t maxVoxels = kBig) {
    try {
        readDensityGridFile(path, maxVoxels);
    } catch (const std::runtime_error& e) {
        const std::string m = e.what();
        if (m.rfind(path + ": ", 0) != 0)
            return ::testing::AssertionFailure() << "\"" << m << "\" does not start with the path";
        for (const std::string& p : parts)
            if (m.find(p) == std::string::npos) return ::testing::AssertionFailure() << "\"" << m << "\" lacks \"" << p << "\"";
        return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << "no std::runtime_error";
}

TEST(DensityGridFile, ValuesComeXFastestFromTheActiveBoundingBox) {
    fs::path dir = tempDir("values");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    auto acc = g->getAccessor();
    // A 4 x 2 x 3 box at index (-2, 3, 5), every voxel a different value.
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 4; ++i) acc.setValue(openvdb::Coord(-2 + i, 3 + j, 5 + k), float(100 * k + 10 * j + i + 1));
    DensityGridData d = readDensityGridFile(writeGrids(dir / "g.vdb", {g}), kBig);
    EXPECT_EQ(d.nx, 4);
    EXPECT_EQ(d.ny, 2);
    EXPECT_EQ(d.nz, 3);
    EXPECT_EQ(d.indexMin, glm::ivec3(-2, 3, 5));
    ASSERT_EQ(d.density.size(), 24u);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 4; ++i) EXPECT_EQ(d.density[at(d, i, j, k)], float(100 * k + 10 * j + i + 1)) << i << j << k;
    EXPECT_EQ(d.density[1], 2.0f);   // x fastest ...
    EXPECT_EQ(d.density[4], 11.0f);  // ... then y ...
    EXPECT_EQ(d.density[8], 101.0f); // ... then z
    EXPECT_EQ(d.nonFinite, 0u);
    EXPECT_EQ(d.negative, 0u);
    EXPECT_EQ(d.worldFromIndex, glm::mat4(1.0f));  // OpenVDB's default transform: identity
}

TEST(DensityGridFile, InactiveVoxelsInsideTheBoxReadAsTheBackground) {
    fs::path dir = tempDir("background");
    openvdb::FloatGrid::Ptr g = floatGrid("density", 0.25f);
    auto acc = g->getAccessor();
    acc.setValue(openvdb::Coord(0, 0, 0), 1.0f);
    acc.setValue(openvdb::Coord(2, 3, 4), 2.0f);
    acc.setValueOff(openvdb::Coord(1, 1, 1), 7.0f);  // stored but inactive: means the background
    DensityGridData d = readDensityGridFile(writeGrids(dir / "g.vdb", {g}), kBig);
    ASSERT_EQ(d.nx * d.ny * d.nz, 3 * 4 * 5);
    EXPECT_EQ(d.density[at(d, 0, 0, 0)], 1.0f);
    EXPECT_EQ(d.density[at(d, 2, 3, 4)], 2.0f);
    EXPECT_EQ(d.density[at(d, 1, 1, 1)], 0.25f);
    size_t background = 0;
    for (float v : d.density) background += v == 0.25f;
    EXPECT_EQ(background, 58u);
}

TEST(DensityGridFile, ActiveTilesAreFilledVoxelByVoxel) {
    fs::path dir = tempDir("tile");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    g->tree().addTile(1, openvdb::Coord(8, 0, 0), 0.5f, true);  // an active 8^3 tile at x in [8, 15]
    g->getAccessor().setValue(openvdb::Coord(0, 0, 0), 3.0f);
    DensityGridData d = readDensityGridFile(writeGrids(dir / "g.vdb", {g}), kBig);
    ASSERT_EQ(d.nx, 16);
    ASSERT_EQ(d.ny, 8);
    ASSERT_EQ(d.nz, 8);
    EXPECT_EQ(d.density[at(d, 0, 0, 0)], 3.0f);
    EXPECT_EQ(d.density[at(d, 7, 7, 7)], 0.0f);
    EXPECT_EQ(d.density[at(d, 8, 0, 0)], 0.5f);
    EXPECT_EQ(d.density[at(d, 15, 7, 7)], 0.5f);
}

TEST(DensityGridFile, ScaledAndTranslatedTransformMapsIndexToVoxelCentre) {
    fs::path dir = tempDir("transform");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(0.5);
    xf->postTranslate(openvdb::Vec3d(1.0, -2.0, 3.0));
    g->setTransform(xf);
    g->getAccessor().setValue(openvdb::Coord(4, 6, 8), 1.0f);
    g->getAccessor().setValue(openvdb::Coord(5, 7, 9), 1.0f);
    DensityGridData d = readDensityGridFile(writeGrids(dir / "g.vdb", {g}), kBig);
    ASSERT_EQ(d.indexMin, glm::ivec3(4, 6, 8));
    // Voxel (0,0,0) of the box is index (4, 6, 8): centre 0.5 * index + (1, -2, 3).
    glm::vec4 w0 = d.worldFromIndex * glm::vec4(glm::vec3(d.indexMin), 1.0f);
    EXPECT_EQ(glm::vec3(w0), glm::vec3(3.0f, 1.0f, 7.0f));
    glm::vec4 w1 = d.worldFromIndex * glm::vec4(glm::vec3(d.indexMin + glm::ivec3(1, 1, 1)), 1.0f);
    EXPECT_EQ(glm::vec3(w1), glm::vec3(3.5f, 1.5f, 7.5f));
}

TEST(DensityGridFile, GeneralAffineTransformIsCopiedWhole) {
    fs::path dir = tempDir("affine");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    // Rotation about z by 90 degrees, non-uniform scale, shear-free translation: every element of
    // the matrix differs, so a transposed or partial copy shows.
    openvdb::math::Mat4d m(0.0, 2.0, 0.0, 0.0,    // index x -> world +2 y
                           -3.0, 0.0, 0.0, 0.0,   // index y -> world -3 x
                           0.0, 0.0, 4.0, 0.0,    // index z -> world +4 z
                           10.0, 20.0, 30.0, 1.0);
    g->setTransform(openvdb::math::Transform::createLinearTransform(m));
    g->getAccessor().setValue(openvdb::Coord(1, 2, 3), 1.0f);
    DensityGridData d = readDensityGridFile(writeGrids(dir / "g.vdb", {g}), kBig);
    for (const openvdb::Coord& c : {openvdb::Coord(0, 0, 0), openvdb::Coord(1, 2, 3), openvdb::Coord(-5, 7, 2)}) {
        openvdb::Vec3d want = g->transform().indexToWorld(c);
        glm::vec4 got = d.worldFromIndex * glm::vec4(float(c.x()), float(c.y()), float(c.z()), 1.0f);
        EXPECT_NEAR(got.x, want.x(), 1e-5) << c;
        EXPECT_NEAR(got.y, want.y(), 1e-5) << c;
        EXPECT_NEAR(got.z, want.z(), 1e-5) << c;
        EXPECT_EQ(got.w, 1.0f);
    }
    // (1, 2, 3) -> (10 - 6, 20 + 2, 30 + 12)
    EXPECT_EQ(glm::vec3(d.worldFromIndex * glm::vec4(1, 2, 3, 1)), glm::vec3(4.0f, 22.0f, 42.0f));
}

TEST(DensityGridFile, FrustumTransformIsRefused) {
    fs::path dir = tempDir("frustum");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    g->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0, 0, 0), openvdb::Vec3d(10, 10, 10)), 0.5, 2.0, 1.0));
    g->getAccessor().setValue(openvdb::Coord(1, 1, 1), 1.0f);
    EXPECT_TRUE(readFails(writeGrids(dir / "g.vdb", {g}), {"non-linear", "Frustum"}));
}

TEST(DensityGridFile, CountsNonFiniteAndNegativeValuesAndKeepsThem) {
    fs::path dir = tempDir("nan");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    auto acc = g->getAccessor();
    const float values[] = {kNaN, kInf, -1.0f, -0.5f, 2.0f, -kInf};
    for (int i = 0; i < 6; ++i) acc.setValue(openvdb::Coord(i, 0, 0), values[i]);
    DensityGridData d = readDensityGridFile(writeGrids(dir / "g.vdb", {g}), kBig);
    ASSERT_EQ(d.density.size(), 6u);
    EXPECT_EQ(d.nonFinite, 3u);  // NaN, +inf, -inf
    EXPECT_EQ(d.negative, 2u);   // finite negatives only
    EXPECT_TRUE(std::isnan(d.density[0]));
    EXPECT_EQ(d.density[1], kInf);
    EXPECT_EQ(d.density[2], -1.0f);
    EXPECT_EQ(d.density[5], -kInf);
}

TEST(DensityGridFile, PicksTheGridNamedDensityAmongOthers) {
    fs::path dir = tempDir("pick");
    openvdb::FloatGrid::Ptr heat = floatGrid("temperature"), dens = floatGrid("density");
    heat->getAccessor().setValue(openvdb::Coord(0, 0, 0), 9.0f);
    dens->getAccessor().setValue(openvdb::Coord(5, 5, 5), 0.75f);
    DensityGridData d = readDensityGridFile(writeGrids(dir / "g.vdb", {heat, dens}), kBig);
    EXPECT_EQ(d.indexMin, glm::ivec3(5, 5, 5));
    ASSERT_EQ(d.density.size(), 1u);
    EXPECT_EQ(d.density[0], 0.75f);
}

TEST(DensityGridFile, ErrorMissingOrNotAVdbFile) {
    fs::path dir = tempDir("missing");
    EXPECT_TRUE(readFails((dir / "nope.vdb").string(), {"no such file"}));
    EXPECT_TRUE(readFails(dir.string(), {"not a regular file"}));
    std::ofstream(dir / "text.vdb") << "this is not a VDB file\n";
    EXPECT_TRUE(readFails((dir / "text.vdb").string(), {"not an OpenVDB"}));
    std::ofstream(dir / "empty.vdb");
    EXPECT_TRUE(readFails((dir / "empty.vdb").string(), {"not an OpenVDB"}));
}

TEST(DensityGridFile, ErrorTruncatedFileNamesThePath) {
    fs::path dir = tempDir("truncated");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    for (int i = 0; i < 64; ++i) g->getAccessor().setValue(openvdb::Coord(i, i, i), float(i));
    const std::string whole = writeGrids(dir / "g.vdb", {g});
    const auto size = fs::file_size(whole);
    // Every cut from just past the header to one byte short: where the cut lands decides what
    // OpenVDB reads as a size, and a garbage size once surfaced as std::bad_alloc on CI.
    const std::string path = (dir / "cut.vdb").string();
    // OpenVDB's own reader returns a grid cut a few bytes short with its last values zeroed.
    std::vector<uintmax_t> cuts = {size - 1, size - 29};
    for (uintmax_t keep = 16; keep < size; keep += std::max<uintmax_t>(1, size / 97)) cuts.push_back(keep);
    for (uintmax_t keep : cuts) {
        fs::copy_file(whole, path, fs::copy_options::overwrite_existing);
        fs::resize_file(path, keep);
        EXPECT_TRUE(readFails(path, {"OpenVDB could not read it"})) << "cut at " << keep << " of " << size << " bytes";
    }
}

// A file written as a stream (openvdb::io::Stream) has no grid index: it reads whole, and cut
// short it is refused rather than read with its last values zeroed.
TEST(DensityGridFile, StreamWrittenFileReadsWholeAndIsRefusedTruncated) {
    fs::path dir = tempDir("stream");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    for (int i = 0; i < 64; ++i) g->getAccessor().setValue(openvdb::Coord(i, i, i), float(i));
    const std::string path = (dir / "s.vdb").string();
    {
        std::ofstream out(path, std::ios::binary);
        openvdb::io::Stream(out).write(openvdb::GridCPtrVec{g});
    }
    DensityGridData whole = readDensityGridFile(path, kBig);
    double sum = 0.0;
    for (float v : whole.density) sum += v;
    EXPECT_EQ(sum, 63.0 * 64.0 / 2.0);
    const auto size = fs::file_size(path);
    for (uintmax_t cut : {size - 1, size - 29, size / 2}) {
        const std::string cutPath = (dir / "cut.vdb").string();
        fs::copy_file(path, cutPath, fs::copy_options::overwrite_existing);
        fs::resize_file(cutPath, cut);
        EXPECT_TRUE(readFails(cutPath, {"OpenVDB could not read it"})) << "cut at " << cut << " of " << size;
    }
}

TEST(DensityGridFile, ErrorNoDensityGridListsTheOthers) {
    fs::path dir = tempDir("nodensity");
    openvdb::FloatGrid::Ptr heat = floatGrid("temperature");
    openvdb::Vec3SGrid::Ptr vel = openvdb::Vec3SGrid::create();
    vel->setName("velocity");
    heat->getAccessor().setValue(openvdb::Coord(0, 0, 0), 1.0f);
    EXPECT_TRUE(readFails(writeGrids(dir / "g.vdb", {heat, vel}), {"no grid named \"density\"", "\"temperature\"", "\"velocity\""}));
    EXPECT_TRUE(readFails(writeGrids(dir / "none.vdb", {}), {"no grid named \"density\"", "holds no grids"}));
}

TEST(DensityGridFile, ErrorDensityNotAFloatGrid) {
    fs::path dir = tempDir("double");
    openvdb::DoubleGrid::Ptr g = openvdb::DoubleGrid::create();
    g->setName("density");
    g->getAccessor().setValue(openvdb::Coord(0, 0, 0), 1.0);
    EXPECT_TRUE(readFails(writeGrids(dir / "g.vdb", {g}), {"double", "a float grid is needed"}));
}

TEST(DensityGridFile, ErrorEmptyGrid) {
    fs::path dir = tempDir("empty");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    g->getAccessor().setValueOff(openvdb::Coord(3, 3, 3), 1.0f);  // a value, but not active
    EXPECT_TRUE(readFails(writeGrids(dir / "g.vdb", {g}), {"empty", "no active voxels"}));
}

TEST(DensityGridFile, ErrorDenseBoxOverTheLimit) {
    fs::path dir = tempDir("limit");
    openvdb::FloatGrid::Ptr g = floatGrid("density");
    g->getAccessor().setValue(openvdb::Coord(0, 0, 0), 1.0f);
    g->getAccessor().setValue(openvdb::Coord(9, 4, 1), 1.0f);  // 10 x 5 x 2 = 100 voxels dense
    std::string path = writeGrids(dir / "g.vdb", {g});
    EXPECT_TRUE(readFails(path, {"10 x 5 x 2", "limit of 99 voxels"}, 99));
    EXPECT_EQ(readDensityGridFile(path, 100).density.size(), 100u);
    // Far-apart voxels: the product overflows 32 bits but is caught, not allocated.
    g->getAccessor().setValue(openvdb::Coord(2000000, 2000000, 2000000), 1.0f);
    path = writeGrids(dir / "far.vdb", {g});
    EXPECT_TRUE(readFails(path, {"2000001 x 2000001 x 2000001", "limit of"}, kBig));
}

TEST(DensityGridFile, ErrorNanoVdbIsNotSupported) {
    fs::path dir = tempDir("nvdb");
    std::ofstream(dir / "g.nvdb") << "whatever";
    EXPECT_TRUE(readFails((dir / "g.nvdb").string(), {"NanoVDB", "not supported", ".vdb"}));
}

// The committed steam plume (data/volumes/README.md): Blender's Mantaflow cache of frame 40,
// 32 x 32 x 64 cells of 1/32 unit; the active box leaves out the one-cell domain boundary.
TEST(DensityGridFile, CommittedPlumeReadsAsDocumented) {
    const std::string path = std::string(KETTLE_SCENES_DIR) + "/../data/volumes/plume-64.vdb";
    DensityGridData d = readDensityGridFile(path, kBig);
    EXPECT_EQ(d.nx, 30);
    EXPECT_EQ(d.ny, 30);
    EXPECT_EQ(d.nz, 58);
    EXPECT_EQ(d.indexMin, glm::ivec3(1, 1, 1));
    EXPECT_EQ(d.nonFinite, 0u);
    EXPECT_EQ(d.negative, 0u);
    glm::mat4 want(1.0f / 32.0f);
    want[3][3] = 1.0f;
    EXPECT_EQ(d.worldFromIndex, want);
    float maxValue = 0.0f;
    size_t visible = 0;
    double lower = 0.0, upper = 0.0;  // mass below and above the middle of the box
    for (int k = 0; k < d.nz; ++k)
        for (int j = 0; j < d.ny; ++j)
            for (int i = 0; i < d.nx; ++i) {
                float v = d.density[at(d, i, j, k)];
                maxValue = std::max(maxValue, v);
                visible += v > 0.01f;
                (k < d.nz / 2 ? lower : upper) += v;
            }
    EXPECT_GT(maxValue, 0.9f);
    EXPECT_LE(maxValue, 1.0f);
    EXPECT_GT(visible, size_t(d.nx) * d.ny * d.nz / 4);  // fills a good part of the box
    EXPECT_GT(upper, 0.2 * lower);                        // it has risen, not only pooled at the emitter
}

}  // namespace
}  // namespace kettle
