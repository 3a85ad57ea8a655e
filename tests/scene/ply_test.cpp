// PLY reader: ascii and binary (both byte orders), attributes, skipping, and malformed input.
#include "scene/ply.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

namespace kettle {
namespace {

enum class Fmt { Ascii, LE, BE };

const char* formatName(Fmt f) {
    return f == Fmt::Ascii ? "ascii" : f == Fmt::LE ? "binary_little_endian" : "binary_big_endian";
}

// Appends `v` to `out` in the given byte order.
template <typename T>
void put(std::string& out, T v, Fmt f) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (f == Fmt::BE) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
}

// The reference mesh: 5 vertices with normals, uvs named s/t and a colour to skip; a triangle
// and a quad with a trailing per-face property; then an element with a list to skip.
std::string referencePly(Fmt f) {
    std::string s = "ply\nformat " + std::string(formatName(f)) + " 1.0\n";
    s += "comment kettle test mesh\nobj_info generated\n";
    s += "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n";
    s += "property uchar red\n";
    s += "property float nx\nproperty float ny\nproperty float nz\n";
    s += "property double s\nproperty double t\n";
    s += "element face 2\nproperty list uchar int vertex_indices\nproperty int flags\n";
    s += "element extra 2\nproperty list ushort float values\nproperty short id\n";
    s += "end_header\n";
    const float P[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
    const float N[5][3] = {{0, 0, 2}, {0, 0, 1}, {0, 0, 1}, {0, 1, 0}, {0, 0, 1}};
    const double UV[5][2] = {{0, 0}, {0.5, 0}, {0, 1}, {1, 0}, {1, 1}};
    if (f == Fmt::Ascii) {
        char line[256];
        for (int i = 0; i < 5; ++i) {
            std::snprintf(line, sizeof line, "%g %g %g 255 %g %g %g %g %g\n", P[i][0], P[i][1], P[i][2], N[i][0],
                          N[i][1], N[i][2], UV[i][0], UV[i][1]);
            s += line;
        }
        s += "3 0 1 2 7\n4 1 3 4 2 8\n";
        s += "2 0.5 0.25 1\n0 2\n";
        return s;
    }
    for (int i = 0; i < 5; ++i) {
        for (int k = 0; k < 3; ++k) put(s, P[i][k], f);
        put(s, uint8_t(255), f);
        for (int k = 0; k < 3; ++k) put(s, N[i][k], f);
        put(s, UV[i][0], f);
        put(s, UV[i][1], f);
    }
    put(s, uint8_t(3), f);
    for (int v : {0, 1, 2}) put(s, int32_t(v), f);
    put(s, int32_t(7), f);
    put(s, uint8_t(4), f);
    for (int v : {1, 3, 4, 2}) put(s, int32_t(v), f);
    put(s, int32_t(8), f);
    put(s, uint16_t(2), f);
    put(s, 0.5f, f);
    put(s, 0.25f, f);
    put(s, int16_t(1), f);
    put(s, uint16_t(0), f);
    put(s, int16_t(2), f);
    return s;
}

void expectReferenceMesh(const SceneMesh& m) {
    ASSERT_EQ(m.positions.size(), 5u);
    EXPECT_EQ(m.positions[3], glm::vec3(2, 0, 0));
    EXPECT_EQ(m.positions[4], glm::vec3(2, 1, 0));
    ASSERT_EQ(m.normals.size(), 5u);
    EXPECT_EQ(m.normals[0], glm::vec3(0, 0, 1));  // normalised on reading
    EXPECT_EQ(m.normals[3], glm::vec3(0, 1, 0));
    ASSERT_EQ(m.uvs.size(), 5u);
    EXPECT_EQ(m.uvs[1], glm::vec2(0.5f, 0.0f));
    EXPECT_EQ(m.uvs[4], glm::vec2(1.0f, 1.0f));
    // The quad (1 3 4 2) becomes (1 3 4) and (1 4 2).
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 4, 1, 4, 2}));
}

// Succeeds if reading `bytes` throws a SceneError whose what() contains `part`.
::testing::AssertionResult plyFails(const std::string& bytes, const std::string& part, int line = -1) {
    try {
        readPlyData(bytes, "m.ply");
    } catch (const SceneError& e) {
        if (e.loc().file != "m.ply") return ::testing::AssertionFailure() << "located at " << e.loc().str();
        if (line >= 0 && e.loc().line != line)
            return ::testing::AssertionFailure() << "line " << e.loc().line << ", wanted " << line << ": " << e.what();
        if (std::string(e.what()).find(part) == std::string::npos)
            return ::testing::AssertionFailure() << "\"" << e.what() << "\" lacks \"" << part << "\"";
        return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << "no SceneError";
}

// A minimal header (float xyz, uchar/int face list) with the given counts, then `body`.
std::string simpleHeader(Fmt f, int vertices, int faces, const std::string& indexType = "int") {
    return "ply\nformat " + std::string(formatName(f)) + " 1.0\nelement vertex " + std::to_string(vertices) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(faces) +
           "\nproperty list uchar " + indexType + " vertex_indices\nend_header\n";
}

const std::string kTriangleAscii = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";

// --- Valid files ---------------------------------------------------------------------------------

TEST(Ply, AsciiReference) { expectReferenceMesh(readPlyData(referencePly(Fmt::Ascii), "m.ply")); }
TEST(Ply, BinaryLittleEndianReference) { expectReferenceMesh(readPlyData(referencePly(Fmt::LE), "m.ply")); }
TEST(Ply, BinaryBigEndianReference) { expectReferenceMesh(readPlyData(referencePly(Fmt::BE), "m.ply")); }

TEST(Ply, ReadsFileFromDisk) {
    std::filesystem::path p = std::filesystem::path(::testing::TempDir()) / "kettle_ply_le.ply";
    std::ofstream(p, std::ios::binary) << referencePly(Fmt::LE);
    expectReferenceMesh(readPly(p.string()));
}

TEST(Ply, CommittedAsciiQuad) {
    SceneMesh m = readPly(std::string(KETTLE_TEST_DATA_DIR) + "/ply/quad_ascii.ply");
    EXPECT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.normals.size(), 4u);
    EXPECT_EQ(m.uvs[2], glm::vec2(1, 1));
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
}

TEST(Ply, NoOptionalAttributes) {
    SceneMesh m = readPlyData(simpleHeader(Fmt::Ascii, 3, 1) + kTriangleAscii, "m.ply");
    EXPECT_EQ(m.positions.size(), 3u);
    EXPECT_TRUE(m.normals.empty());
    EXPECT_TRUE(m.uvs.empty());
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(Ply, AlternativeNamesAndTypes) {
    // double positions, texture_u/texture_v, vertex_index, uint count and ushort indices, CRLF.
    std::string s = "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 3\r\nproperty double x\r\n"
                    "property double y\r\nproperty double z\r\nproperty float texture_u\r\nproperty float texture_v\r\n"
                    "element face 1\r\nproperty list uint ushort vertex_index\r\nend_header\r\n";
    const double P[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) put(s, P[i][k], Fmt::LE);
        put(s, float(i), Fmt::LE);
        put(s, float(-i), Fmt::LE);
    }
    put(s, uint32_t(3), Fmt::LE);
    for (uint16_t v : {2, 1, 0}) put(s, v, Fmt::LE);
    SceneMesh m = readPlyData(s, "m.ply");
    EXPECT_EQ(m.positions[1], glm::vec3(1, 0, 0));
    EXPECT_EQ(m.uvs[2], glm::vec2(2, -2));
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{2, 1, 0}));
}

TEST(Ply, UVNamesUAndV) {
    std::string s = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "property float u\nproperty float v\nelement face 1\nproperty list uchar uint vertex_indices\n"
                    "end_header\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n";
    EXPECT_EQ(readPlyData(s, "m.ply").uvs[2], glm::vec2(0, 1));
}

TEST(Ply, AsciiEntriesMaySpanLines) {
    SceneMesh m = readPlyData(simpleHeader(Fmt::Ascii, 3, 1) + "0 0\n0 1 0 0 0\n1\n0 3 0\n1\n2\n", "m.ply");
    EXPECT_EQ(m.positions[2], glm::vec3(0, 1, 0));
    EXPECT_EQ(m.indices.size(), 3u);
}

TEST(Ply, ElementsWithoutPropertiesAreIgnoredWhateverTheirCount) {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement junk 999999999999\n" +
                    simpleHeader(Fmt::LE, 3, 1).substr(std::string("ply\nformat binary_little_endian 1.0\n").size());
    for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(s, v, Fmt::LE);
    put(s, uint8_t(3), Fmt::LE);
    for (int32_t v : {0, 1, 2}) put(s, v, Fmt::LE);
    EXPECT_EQ(readPlyData(s, "m.ply").indices.size(), 3u);
}

TEST(Ply, FacesBeforeVertices) {
    std::string s = "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                    "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
                    "3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n";
    SceneMesh m = readPlyData(s, "m.ply");
    EXPECT_EQ(m.positions.size(), 3u);
    EXPECT_EQ(m.indices.size(), 3u);
}

// --- Malformed files -----------------------------------------------------------------------------

TEST(Ply, NotAPlyFile) {
    EXPECT_TRUE(plyFails("hello world\n", "not a PLY file"));
    EXPECT_TRUE(plyFails("", "not a PLY file"));
}

TEST(Ply, UnsupportedFormat) {
    EXPECT_TRUE(plyFails("ply\nformat binary_middle_endian 1.0\nend_header\n", "unsupported PLY format", 2));
}

TEST(Ply, MissingFormat) {
    EXPECT_TRUE(plyFails("ply\nelement vertex 1\nproperty float x\nend_header\n", "no format line"));
}

TEST(Ply, TruncatedHeader) {
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex 3\n", "no \"end_header\""));
}

TEST(Ply, BadHeaderLines) {
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element", 3));
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
                         "unknown PLY property type \"quad\"", 4));
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex -1\nend_header\n", "bad element count", 3));
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\nend_header\n",
                         "bad element count", 3));
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nbanana\nend_header\n", "unknown PLY header line", 3));
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex 1\nelement vertex 1\nend_header\n", "declared twice"));
}

TEST(Ply, MissingVertexOrFaceData) {
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
                         "no faces"));
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 3, 0) + "0 0 0\n1 0 0\n0 1 0\n", "no faces"));
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 0, 1) + "3 0 1 2\n", "no vertices"));
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "element face 1\nproperty list uchar int vertex_indices\nend_header\n",
                         "no x, y and z"));
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                         "element face 1\nproperty int vertex_indices\nend_header\n",
                         "is not a list"));
    EXPECT_TRUE(plyFails("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                         "property float nx\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
                         "only some of nx, ny, nz"));
}

TEST(Ply, TruncatedBinaryData) {
    std::string full = referencePly(Fmt::LE);
    // Lose the last bytes: the data of the final element runs out mid-entry.
    EXPECT_TRUE(plyFails(full.substr(0, full.size() - 1), "unexpected end of file in element \"extra\" 1"));
    // Lose everything after the vertices: the bound on the face count catches it before any
    // face is read. A vertex here is 3 floats, a uchar, 3 floats and 2 doubles: 41 bytes.
    size_t facesAt = full.find("end_header\n") + 11 + 5 * 41;
    EXPECT_TRUE(plyFails(full.substr(0, facesAt),
                         "element \"face\" declares 2 entries, but only 0 bytes of data remain: the file is truncated"));
}

TEST(Ply, HeaderCountsLargerThanTheData) {
    std::string s = simpleHeader(Fmt::LE, 1000000, 1);
    for (float v : {0.f, 0.f, 0.f}) put(s, v, Fmt::LE);
    EXPECT_TRUE(plyFails(s, "element \"vertex\" declares 1000000 entries, but only 12 bytes of data remain"));
}

TEST(Ply, AsciiFewerElementsThanHeader) {
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 3, 2) + kTriangleAscii + "\n", "fewer face entries", 0));
}

TEST(Ply, IndexOutOfRange) {
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 3, 2) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n",
                         "face 1: vertex index 3 is out of range (the file has 3 vertices)", 14));
    std::string s = simpleHeader(Fmt::BE, 3, 1);
    for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(s, v, Fmt::BE);
    put(s, uint8_t(3), Fmt::BE);
    for (int32_t v : {0, -1, 2}) put(s, v, Fmt::BE);
    EXPECT_TRUE(plyFails(s, "face 0: vertex index -1 is out of range"));
}

TEST(Ply, NonFinitePositions) {
    std::string s = simpleHeader(Fmt::LE, 3, 1);
    for (float v : {0.f, 0.f, 0.f, std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f, 0.f, 1.f, 0.f})
        put(s, v, Fmt::LE);
    put(s, uint8_t(3), Fmt::LE);
    for (int32_t v : {0, 1, 2}) put(s, v, Fmt::LE);
    EXPECT_TRUE(plyFails(s, "vertex 1 has a non-finite position"));

    std::string d = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                    "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    for (double v : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1e300, 0.0}) put(d, v, Fmt::LE);  // beyond float
    put(d, uint8_t(3), Fmt::LE);
    for (int32_t v : {0, 1, 2}) put(d, v, Fmt::LE);
    EXPECT_TRUE(plyFails(d, "vertex 2 has a non-finite position"));
}

TEST(Ply, AsciiNanAndHugeNumbers) {
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 3, 1) + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "bad number \"nan\"", 11));
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 3, 1) + "0 0 0\n1e999 0 0\n0 1 0\n3 0 1 2\n", "non-finite position", 11));
}

TEST(Ply, BadAsciiIntegers) {
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", "bad integer \"1.5\"", 13));
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 3, 1) + "0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n", "bad integer \"300\""));
}

TEST(Ply, PolygonSizes) {
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 5, 1) + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 2 0\n5 0 1 2 3 4\n",
                         "face 0 has 5 vertices; only triangles and quads are supported", 15));
    EXPECT_TRUE(plyFails(simpleHeader(Fmt::Ascii, 3, 1) + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "face 0 has 2 vertices"));
}

TEST(Ply, NegativeListLength) {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list char int vertex_indices\nend_header\n";
    for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(s, v, Fmt::LE);
    put(s, int8_t(-3), Fmt::LE);
    for (int32_t v : {0, 1, 2}) put(s, v, Fmt::LE);
    EXPECT_TRUE(plyFails(s, "bad list length"));
}

TEST(Ply, HugeListLengthInSkippedElement) {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nproperty list uint double junk\nelement face 1\n"
                    "property list uchar int vertex_indices\nend_header\n";
    for (float v : {0.f, 0.f, 0.f}) put(s, v, Fmt::LE);
    put(s, uint32_t(4000000000u), Fmt::LE);
    s += std::string(200, '\0');
    EXPECT_TRUE(plyFails(s, "unexpected end of file in element \"vertex\" 0"));
}

TEST(Ply, ZeroLengthNormal) {
    std::string s = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "property float nx\nproperty float ny\nproperty float nz\nelement face 1\n"
                    "property list uchar int vertex_indices\nend_header\n0 0 0 0 0 1\n1 0 0 0 0 0\n0 1 0 0 0 1\n3 0 1 2\n";
    EXPECT_TRUE(plyFails(s, "vertex 1 has a zero-length normal", 14));
}

TEST(Ply, MissingFileReportedAtReferencingShape) {
    try {
        readPly("/nonexistent/mesh.ply", SourceLoc{"scene.pbrt", 4, 1});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().str(), "scene.pbrt:4:1");
        EXPECT_NE(e.message().find("cannot read PLY file \"/nonexistent/mesh.ply\""), std::string::npos);
    }
    try {
        readPly("/nonexistent/mesh.ply");
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().str(), "/nonexistent/mesh.ply");
    }
}

TEST(Ply, ErrorsNameTheReferencingShape) {
    try {
        readPlyData("junk", "m.ply", SourceLoc{"scene.pbrt", 7, 3});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().str(), "m.ply");
        EXPECT_NE(e.message().find("(PLY file used by scene.pbrt:7:3)"), std::string::npos) << e.what();
    }
}

// Every prefix and many random corruptions of valid files either read or throw SceneError:
// nothing else escapes, and (under the sanitizer build) nothing reads out of bounds.
TEST(Ply, SurvivesTruncationAndCorruption) {
    std::mt19937 rng(12345);
    for (Fmt f : {Fmt::Ascii, Fmt::LE, Fmt::BE}) {
        const std::string full = referencePly(f);
        for (size_t n = 0; n < full.size(); ++n) {
            try {
                readPlyData(full.substr(0, n), "m.ply");
            } catch (const SceneError&) {
            }
        }
        for (int trial = 0; trial < 3000; ++trial) {
            std::string s = full;
            int flips = 1 + int(rng() % 4);
            for (int k = 0; k < flips; ++k) s[rng() % s.size()] = char(rng() & 0xff);
            try {
                readPlyData(s, "m.ply");
            } catch (const SceneError&) {
            }
        }
    }
}

}  // namespace
}  // namespace kettle
