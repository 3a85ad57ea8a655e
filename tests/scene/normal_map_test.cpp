// Normal maps in scenes: "string normalmap" on diffuse and conductor (pbrt-v4) and the glint
// material, read through OIIO; bad maps and bad glint parameters are one clear error each.
#include "scene/normal_map.h"
#include "scene/scene.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include "image_files.h"
#include "scene_error_matchers.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace kettle {
namespace {

namespace fs = std::filesystem;
using test::writeTestImage;
fs::path tempDir(const std::string& name) { return test::freshTempDir(name); }

// 2 x 2: top row (0.6, 0.5, 0.9) and flat, bottom row flat and (0.5, 0.3, 0.95), as rgb.
std::vector<float> smallMap() {
    return {0.8f, 0.75f, 0.95f, 0.5f, 0.5f, 1.0f, 0.5f, 0.5f, 1.0f, 0.75f, 0.65f, 0.975f};
}

Scene parseIn(const fs::path& dir, const std::string& text) { return parseSceneString(text, "n.pbrt", dir.string()); }

::testing::AssertionResult failsAt(const fs::path& dir, const std::string& text, const std::string& where,
                                   const std::string& part) {
    return test::throwsSceneErrorAt([&] { parseIn(dir, text); }, where, part);
}

const std::string W = "WorldBegin\n";
const std::string Quad =
    "\nShape \"trianglemesh\" \"integer indices\" [0 1 2] \"point3 P\" [0 0 0 1 0 0 1 1 0] \"point2 uv\" [0 0 1 0 1 1]";

}  // namespace

TEST(NormalMap, DecodedNormalisedAndTopRowFirst) {
    fs::path d = tempDir("normalmaps_decode");
    writeTestImage(d / "n.png", 2, 2, 3, smallMap(), OIIO::TypeDesc::UINT16);
    SceneNormalMap m = readNormalMap((d / "n.png").string(), {});
    ASSERT_EQ(m.width, 2);
    ASSERT_EQ(m.height, 2);
    ASSERT_EQ(m.normals.size(), 12u);
    // Texel 0 (top left): 2 rgb - 1 = (0.6, 0.5, 0.9), normalised.
    float len = std::sqrt(0.36f + 0.25f + 0.81f);
    EXPECT_NEAR(m.normals[0], 0.6f / len, 1e-4f);
    EXPECT_NEAR(m.normals[1], 0.5f / len, 1e-4f);
    EXPECT_NEAR(m.normals[2], 0.9f / len, 1e-4f);
    EXPECT_NEAR(m.normals[5], 1.0f, 1e-4f);
    EXPECT_EQ(m.repaired, 0u);
}

TEST(NormalMap, MaterialsShareOneMapPerFile) {
    fs::path d = tempDir("normalmaps_share");
    writeTestImage(d / "n.png", 2, 2, 3, smallMap(), OIIO::TypeDesc::UINT16);
    Scene s = parseIn(d, W + "Material \"conductor\" \"string normalmap\" \"n.png\"\n"
                             "Material \"diffuse\" \"string normalmap\" \"n.png\"\n"
                             "Material \"glint\" \"string normalmap\" \"./n.png\"" + Quad);
    ASSERT_EQ(s.normalMaps.size(), 1u);
    ASSERT_EQ(s.materials.size(), 4u);
    for (int i = 1; i < 4; ++i) EXPECT_EQ(s.materials[size_t(i)].normalMap, 0);
    EXPECT_EQ(s.materials[0].normalMap, -1);
    const SceneMaterial& g = s.materials[3];
    EXPECT_EQ(g.type, SceneMaterial::Type::Glint);
    EXPECT_FLOAT_EQ(g.sigmaR, 0.005f);  // default
    EXPECT_TRUE(g.smithFromMap);        // no roughness given
    EXPECT_FLOAT_EQ(g.eta.x, s.materials[1].eta.x);  // conductor's default Fresnel (copper)
}

TEST(NormalMap, GlintParameters) {
    fs::path d = tempDir("normalmaps_params");
    writeTestImage(d / "n.png", 2, 2, 3, smallMap(), OIIO::TypeDesc::UINT16);
    Scene s = parseIn(d, W + "Material \"glint\" \"string normalmap\" \"n.png\" \"float sigma_r\" 0.002 "
                             "\"float uroughness\" 0.04 \"float vroughness\" 0.09 \"rgb reflectance\" [0.9 0.8 0.7]" + Quad);
    const SceneMaterial& g = s.materials[1];
    EXPECT_FLOAT_EQ(g.sigmaR, 0.002f);
    EXPECT_FALSE(g.smithFromMap);
    EXPECT_NEAR(g.alphaX, 0.2f, 1e-6f);  // remapped as conductor: sqrt(roughness)
    EXPECT_NEAR(g.alphaY, 0.3f, 1e-6f);
    EXPECT_FLOAT_EQ(g.eta.x, 1.0f);      // reflectance: pbrt's eta = 1 conductor
}

TEST(NormalMap, BadNormalsAreRepairedAndCounted) {
    fs::path d = tempDir("normalmaps_repair");
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    // NaN, Inf, zero length (rgb 0.5 = n 0), below the surface (z < 0), and one good texel.
    std::vector<float> px = {nan, 0.5f, 1.0f, 0.5f, inf, 1.0f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.1f, 0.5f, 0.5f, 1.0f, 0.5f, 0.5f, 1.0f};
    writeTestImage(d / "bad.exr", 3, 2, 3, px, OIIO::TypeDesc::FLOAT);
    Scene s = parseIn(d, W + "Material \"glint\" \"string normalmap\" \"bad.exr\"" + Quad);
    ASSERT_EQ(s.normalMaps.size(), 1u);
    EXPECT_EQ(s.normalMaps[0].repaired, 4u);
    for (size_t i = 0; i < 6; ++i) {
        EXPECT_TRUE(std::isfinite(s.normalMaps[0].normals[3 * i + 2]));
        EXPECT_GT(s.normalMaps[0].normals[3 * i + 2], 0.0f);
    }
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("n.pbrt:2:37: normal map"), std::string::npos) << s.warnings[0];
    EXPECT_NE(s.warnings[0].find("4 of 6 texels"), std::string::npos) << s.warnings[0];
}

TEST(NormalMap, Errors) {
    fs::path d = tempDir("normalmaps_errors");
    writeTestImage(d / "n.png", 2, 2, 3, smallMap(), OIIO::TypeDesc::UINT16);
    writeTestImage(d / "grey.png", 2, 2, 1, {0.5f, 0.5f, 0.5f, 0.5f}, OIIO::TypeDesc::UINT8);
    writeTestImage(d / "ga.png", 2, 2, 2, {0.5f, 1, 0.5f, 1, 0.5f, 1, 0.5f, 1}, OIIO::TypeDesc::UINT8);
    const std::string G = "Material \"glint\" \"string normalmap\" ";
    EXPECT_TRUE(failsAt(d, W + G + "\"none.png\"" + Quad, "n.pbrt:2:37",
                        "cannot read image \"" + (d / "none.png").string() + "\": no such file"));
    EXPECT_TRUE(failsAt(d, W + G + "\"grey.png\"" + Quad, "n.pbrt:2:37", "has 1 channels: it needs RGB"));
    EXPECT_TRUE(failsAt(d, W + G + "\"ga.png\"" + Quad, "n.pbrt:2:37", "has 2 channels"));
    EXPECT_TRUE(failsAt(d, W + "Material \"glint\" \"float sigma_r\" 0.01" + Quad, "n.pbrt:2:10",
                        "material \"glint\" needs a \"string normalmap\" parameter"));
    for (const char* bad : {"0", "-0.01", "1.5", "1e-7"})
        EXPECT_TRUE(failsAt(d, W + G + "\"n.png\" \"float sigma_r\" " + bad + Quad, "n.pbrt:2:45", "must be in [1e-6, 1]"))
            << bad;
    EXPECT_TRUE(failsAt(d, W + G + "\"n.png\" \"string sigma_r\" \"small\"" + Quad, "n.pbrt:2:45", "must be float"));
    EXPECT_TRUE(failsAt(d, W + "Material \"glint\" \"float normalmap\" 1" + Quad, "n.pbrt:2:18", "must be string"));
    // Glints live in texture space: a shape without uv is refused, at the shape, naming the material.
    EXPECT_TRUE(failsAt(d, W + G + "\"n.png\"\n  Shape \"sphere\"\nShape \"trianglemesh\" \"integer indices\" [0 1 2] "
                                   "\"point3 P\" [0 0 0 1 0 0 1 1 0]",
                        "n.pbrt:4:1", "the shape has no \"uv\" but its material (n.pbrt:2:10) is \"glint\""));
    // The same through a named material defined after its use.
    EXPECT_TRUE(failsAt(d, W + "NamedMaterial \"m\"\nShape \"trianglemesh\" \"integer indices\" [0 1 2] "
                               "\"point3 P\" [0 0 0 1 0 0 1 1 0]\nMakeNamedMaterial \"m\" \"string type\" \"glint\" "
                               "\"string normalmap\" \"n.png\"",
                        "n.pbrt:3:1", "is \"glint\": glints need texture coordinates"));
}

}  // namespace kettle
