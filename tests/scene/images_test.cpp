// Images in scenes: the OIIO reader, Texture "imagemap", and infinite lights with an image.
// Test images are written with OIIO into a temp dir, so each test shows the texels it expects.
#include "scene/image.h"
#include "scene/scene.h"
#include "scene/spectrum.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include "image_files.h"
#include "scene_error_matchers.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace kettle {
namespace {

namespace fs = std::filesystem;
using test::writeTestImage;
fs::path tempDir(const std::string& name) { return test::freshTempDir(name); }
constexpr float kPi = 3.14159265358979f;
const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

// A w x h image of one colour (3 channels).
std::vector<float> constant(int w, int h, glm::vec3 c) {
    std::vector<float> v;
    for (int i = 0; i < w * h; ++i) v.insert(v.end(), {c.r, c.g, c.b});
    return v;
}

void writeFile(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

Scene parseIn(const fs::path& dir, const std::string& text) { return parseSceneString(text, "i.pbrt", dir.string()); }

// Succeeds if parsing `text` (as "i.pbrt" in `dir`) throws a SceneError at `where` whose message
// contains `part`.
::testing::AssertionResult failsAt(const fs::path& dir, const std::string& text, const std::string& where,
                                   const std::string& part) {
    return test::throwsSceneErrorAt([&] { parseIn(dir, text); }, where, part);
}

const std::string W = "WorldBegin\n";  // line 1 of every scene below

// The sRGB EOTF of an 8-bit 128: ((128/255 + 0.055) / 1.055)^2.4.
const float kSrgb128 = 0.2158605f;

// --- The reader ----------------------------------------------------------------------------------

TEST(Image, SrgbToLinear) {
    EXPECT_FLOAT_EQ(srgbToLinear(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(srgbToLinear(1.0f), 1.0f);
    EXPECT_FLOAT_EQ(srgbToLinear(0.04f), 0.04f / 12.92f);  // the linear toe
    EXPECT_NEAR(srgbToLinear(128.0f / 255.0f), kSrgb128, 1e-6f);
}

TEST(Image, EightBitIsDecodedAsAskedAndRowsStayTopFirst) {
    fs::path d = tempDir("images_png");
    // Top row: 128 grey and white; bottom row: black and red.
    writeTestImage(d / "a.png", 2, 2, 3, {128 / 255.0f, 128 / 255.0f, 128 / 255.0f, 1, 1, 1, 0, 0, 0, 1, 0, 0},
               OIIO::TypeDesc::UINT8);
    RgbImage s = readRgbImage((d / "a.png").string(), ImageEncoding::SRGB, {});
    EXPECT_EQ(s.width, 2);
    EXPECT_EQ(s.height, 2);
    EXPECT_FALSE(s.isFloat);
    ASSERT_EQ(s.rgb.size(), 12u);
    EXPECT_NEAR(s.rgb[0], kSrgb128, 1e-6f);
    EXPECT_FLOAT_EQ(s.rgb[3], 1.0f);
    EXPECT_FLOAT_EQ(s.rgb[9], 1.0f);  // red, bottom right
    EXPECT_FLOAT_EQ(s.rgb[10], 0.0f);
    RgbImage l = readRgbImage((d / "a.png").string(), ImageEncoding::Linear, {});
    EXPECT_NEAR(l.rgb[0], 128.0f / 255.0f, 1e-6f);
}

TEST(Image, SixteenBitIsDecodedToo) {
    fs::path d = tempDir("images_png16");
    writeTestImage(d / "a.png", 1, 1, 3, {0.5f, 0.5f, 0.5f}, OIIO::TypeDesc::UINT16);
    RgbImage s = readRgbImage((d / "a.png").string(), ImageEncoding::SRGB, {});
    EXPECT_NEAR(s.rgb[0], srgbToLinear(32768.0f / 65535.0f), 1e-5f);
}

TEST(Image, FloatImagesAreLinearWhateverTheEncoding) {
    fs::path d = tempDir("images_exr");
    writeTestImage(d / "a.exr", 1, 1, 3, {0.5f, 2.0f, -1.0f});
    RgbImage s = readRgbImage((d / "a.exr").string(), ImageEncoding::SRGB, {});
    EXPECT_TRUE(s.isFloat);
    EXPECT_EQ(s.rgb, (std::vector<float>{0.5f, 2.0f, -1.0f}));
    writeTestImage(d / "h.exr", 1, 1, 3, {0.25f, 0.5f, 4.0f}, OIIO::TypeDesc::HALF);
    EXPECT_EQ(readRgbImage((d / "h.exr").string(), ImageEncoding::SRGB, {}).rgb,
              (std::vector<float>{0.25f, 0.5f, 4.0f}));
}

TEST(Image, GreyIsReplicatedAndAlphaDropped) {
    fs::path d = tempDir("images_channels");
    writeTestImage(d / "g.exr", 2, 1, 1, {0.25f, 0.75f});
    EXPECT_EQ(readRgbImage((d / "g.exr").string(), ImageEncoding::SRGB, {}).rgb,
              (std::vector<float>{0.25f, 0.25f, 0.25f, 0.75f, 0.75f, 0.75f}));
    writeTestImage(d / "ga.exr", 1, 1, 2, {0.5f, 0.1f});
    EXPECT_EQ(readRgbImage((d / "ga.exr").string(), ImageEncoding::SRGB, {}).rgb,
              (std::vector<float>{0.5f, 0.5f, 0.5f}));
    writeTestImage(d / "rgba.png", 1, 1, 4, {1.0f, 0.0f, 128 / 255.0f, 0.0f}, OIIO::TypeDesc::UINT8);
    RgbImage rgba = readRgbImage((d / "rgba.png").string(), ImageEncoding::SRGB, {});
    ASSERT_EQ(rgba.rgb.size(), 3u);
    EXPECT_FLOAT_EQ(rgba.rgb[0], 1.0f);
    EXPECT_FLOAT_EQ(rgba.rgb[1], 0.0f);
    EXPECT_NEAR(rgba.rgb[2], kSrgb128, 1e-6f);  // not premultiplied by the zero alpha
}

TEST(Image, Errors) {
    fs::path d = tempDir("images_errors");
    const SourceLoc at{"s.pbrt", 3, 5};
    auto fails = [&](const fs::path& p, const std::string& part) -> ::testing::AssertionResult {
        try {
            readRgbImage(p.string(), ImageEncoding::SRGB, at);
        } catch (const SceneError& e) {
            if (e.loc().str() != "s.pbrt:3:5") return ::testing::AssertionFailure() << "at " << e.loc().str();
            if (e.message().find(part) == std::string::npos)
                return ::testing::AssertionFailure() << "\"" << e.message() << "\" lacks \"" << part << "\"";
            return ::testing::AssertionSuccess();
        }
        return ::testing::AssertionFailure() << "no SceneError";
    };
    EXPECT_TRUE(fails(d / "none.png", "cannot read image \"" + (d / "none.png").string() + "\": no such file"));
    EXPECT_TRUE(fails(d, "not a regular file"));
    writeFile(d / "text.png", "this is not a PNG\n");
    EXPECT_TRUE(fails(d / "text.png", "cannot read image \"" + (d / "text.png").string() + "\": "));
    writeFile(d / "empty.ppm", "P6\n0 0\n255\n");
    EXPECT_TRUE(fails(d / "empty.ppm", "is empty (0x0, 3 channels)"));
    // Sizes are checked before anything is allocated; a header is enough.
    writeFile(d / "huge.ppm", "P6\n70000 70000\n255\n");
    EXPECT_TRUE(fails(d / "huge.ppm", "is too large (70000x70000)"));
    writeFile(d / "short.ppm", "P6\n4 4\n255\nabc");
    EXPECT_TRUE(fails(d / "short.ppm", "cannot read image \"" + (d / "short.ppm").string() + "\": the pixels cannot be read"));
}

// --- Texture "imagemap" --------------------------------------------------------------------------

TEST(Texture, DefaultsAndDecodedTexels) {
    fs::path d = tempDir("images_tex");
    writeTestImage(d / "t.png", 2, 1, 3, {128 / 255.0f, 0, 1, 0, 1, 0}, OIIO::TypeDesc::UINT8);
    Scene s = parseIn(d, W + "Texture \"checks\" \"spectrum\" \"imagemap\" \"string filename\" \"t.png\"\n"
                             "Material \"diffuse\" \"texture reflectance\" \"checks\"\n");
    ASSERT_EQ(s.textures.size(), 1u);
    const SceneTexture& t = s.textures[0];
    EXPECT_EQ(t.name, "checks");
    EXPECT_EQ(t.filename, (d / "t.png").string());  // relative to Scene::directory
    EXPECT_EQ(t.width, 2);
    EXPECT_EQ(t.height, 1);
    ASSERT_EQ(t.rgb.size(), 6u);
    EXPECT_NEAR(t.rgb[0], kSrgb128, 1e-6f);  // sRGB by default for 8-bit images
    EXPECT_FLOAT_EQ(t.rgb[2], 1.0f);
    EXPECT_EQ(t.uscale, 1.0f);
    EXPECT_EQ(t.vscale, 1.0f);
    EXPECT_EQ(t.udelta, 0.0f);
    EXPECT_EQ(t.vdelta, 0.0f);
    EXPECT_EQ(t.loc.str(), "i.pbrt:2:1");
    EXPECT_EQ(s.materials[1].reflectanceTexture, 0);
    EXPECT_EQ(s.materials[0].reflectanceTexture, -1);
}

TEST(Texture, AllParameters) {
    fs::path d = tempDir("images_texparams");
    writeTestImage(d / "t.png", 1, 1, 3, {128 / 255.0f, 0, 0}, OIIO::TypeDesc::UINT8);
    Scene s = parseIn(d, W + "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"t.png\" "
                             "\"string encoding\" \"linear\" \"float uscale\" 4 \"float vscale\" 2 \"float udelta\" 0.5 "
                             "\"float vdelta\" -0.25 \"string wrap\" \"repeat\" \"string filter\" \"bilinear\" "
                             "\"string mapping\" \"uv\"\n");
    const SceneTexture& t = s.textures[0];
    EXPECT_NEAR(t.rgb[0], 128.0f / 255.0f, 1e-6f);
    EXPECT_EQ(t.uscale, 4.0f);
    EXPECT_EQ(t.vscale, 2.0f);
    EXPECT_EQ(t.udelta, 0.5f);
    EXPECT_EQ(t.vdelta, -0.25f);
}

TEST(Texture, MayBeDefinedAfterTheMaterialAndIsSharedByName) {
    fs::path d = tempDir("images_texlater");
    writeTestImage(d / "a.exr", 1, 1, 3, {0.1f, 0.2f, 0.3f});
    writeTestImage(d / "b.exr", 1, 1, 3, {0.3f, 0.2f, 0.1f});
    Scene s = parseIn(d, W + "MakeNamedMaterial \"m\" \"string type\" \"diffuse\" \"texture reflectance\" \"b\"\n"
                             "Texture \"a\" \"spectrum\" \"imagemap\" \"string filename\" \"a.exr\"\n"
                             "Texture \"b\" \"spectrum\" \"imagemap\" \"string filename\" \"b.exr\"\n"
                             "Material \"diffuse\" \"texture reflectance\" \"b\"\n");
    EXPECT_EQ(s.materials[1].name, "m");
    EXPECT_EQ(s.materials[1].reflectanceTexture, 1);
    EXPECT_EQ(s.materials[2].reflectanceTexture, 1);
    EXPECT_EQ(s.textures[1].rgb, (std::vector<float>{0.3f, 0.2f, 0.1f}));
}

TEST(Texture, Errors) {
    fs::path d = tempDir("images_texerrors");
    writeTestImage(d / "ok.png", 1, 1, 3, {1, 1, 1}, OIIO::TypeDesc::UINT8);
    writeTestImage(d / "nan.exr", 3, 2, 3, {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, kNaN, 0, 0, 0, 0});
    writeTestImage(d / "inf.exr", 1, 1, 3, {0, 0, kInf});
    writeFile(d / "text.png", "not an image\n");
    writeFile(d / "empty.ppm", "P6\n0 0\n255\n");
    const std::string T = "Texture \"t\" \"spectrum\" \"imagemap\" ";
    const std::string ok = "\"string filename\" \"ok.png\" ";
    // Directive arguments.
    EXPECT_TRUE(failsAt(d, W + "Texture \"t\" \"float\" \"imagemap\"", "i.pbrt:2:13",
                        "unsupported texture type \"float\" (supported: spectrum)"));
    EXPECT_TRUE(failsAt(d, W + "Texture \"t\" \"color\" \"imagemap\"", "i.pbrt:2:13", "unknown texture type \"color\""));
    EXPECT_TRUE(failsAt(d, W + "Texture \"t\" \"spectrum\" \"checkerboard\"", "i.pbrt:2:24",
                        "unsupported texture class \"checkerboard\" (supported: imagemap)"));
    EXPECT_TRUE(failsAt(d, W + "Texture \"t\" \"spectrum\" \"image\"", "i.pbrt:2:24", "unknown texture class \"image\""));
    EXPECT_TRUE(failsAt(d, W + "Texture \"t\" \"spectrum\"\nShape \"sphere\"", "i.pbrt:3:1", "needs a texture class"));
    // Parameters.
    EXPECT_TRUE(failsAt(d, W + " " + T, "i.pbrt:2:2", "Texture \"t\" needs a \"string filename\" parameter"));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\"string wrap\" \"clamp\"", "i.pbrt:2:76",
                        "unsupported wrap mode \"clamp\" (supported: repeat)"));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\"string wrap\" \"mirror\"", "i.pbrt:2:76", "unknown wrap mode \"mirror\""));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\"string filter\" \"ewa\"", "i.pbrt:2:78",
                        "unsupported filter \"ewa\" (supported: bilinear)"));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\"string encoding\" \"gamma 2.2\"", "i.pbrt:2:80",
                        "unsupported encoding \"gamma 2.2\" (supported: sRGB, linear)"));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\"string encoding\" \"srgb\"", "i.pbrt:2:80", "unknown encoding \"srgb\""));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\"string mapping\" \"planar\"", "i.pbrt:2:79",
                        "unsupported texture mapping \"planar\""));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\"bool invert\" true", "i.pbrt:2:62", "unknown parameter \"invert\" for Texture \"t\""));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\"rgb uscale\" [1 1 1]", "i.pbrt:2:62", "must be float, got rgb"));
    // The image, reported at the directive.
    EXPECT_TRUE(failsAt(d, W + "  " + T + "\"string filename\" \"none.png\"", "i.pbrt:2:3",
                        "cannot read image \"" + (d / "none.png").string() + "\": no such file"));
    EXPECT_TRUE(failsAt(d, W + T + "\"string filename\" \"text.png\"", "i.pbrt:2:1",
                        "cannot read image \"" + (d / "text.png").string() + "\""));
    EXPECT_TRUE(failsAt(d, W + T + "\"string filename\" \"empty.ppm\"", "i.pbrt:2:1", "is empty (0x0"));
    EXPECT_TRUE(failsAt(d, W + T + "\"string filename\" \"nan.exr\"", "i.pbrt:2:1",
                        "of texture \"t\" has NaN or infinite texels (the first at x 1, y 1)"));
    EXPECT_TRUE(failsAt(d, W + T + "\"string filename\" \"inf.exr\"", "i.pbrt:2:1", "has NaN or infinite texels"));
    // Names.
    EXPECT_TRUE(failsAt(d, W + T + ok + "\n" + "Texture  \"t\" \"spectrum\" \"imagemap\" " + ok, "i.pbrt:3:10",
                        "texture \"t\" is already defined at i.pbrt:2:1"));
    EXPECT_TRUE(failsAt(d, W + T + ok + "\nMaterial \"diffuse\" \"texture reflectance\" \"T\"", "i.pbrt:3:42",
                        "undefined texture \"T\""));
    EXPECT_TRUE(failsAt(d, "Texture \"t\" \"spectrum\" \"imagemap\"", "i.pbrt:1:1", "only allowed after WorldBegin"));
}

TEST(Texture, CommittedSceneFile) {
    // tests/data/scenes/textured.pbrt uses the committed tests/data/images/ files.
    Scene s = parseSceneFile(std::string(KETTLE_TEST_DATA_DIR) + "/scenes/textured.pbrt");
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].width, 4);
    EXPECT_EQ(s.textures[0].height, 4);
    EXPECT_EQ(s.textures[0].uscale, 2.0f);
    EXPECT_FLOAT_EQ(s.textures[0].rgb[0], 1.0f);  // white top-left
    EXPECT_FLOAT_EQ(s.textures[0].rgb[3], 0.0f);  // black beside it
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].mapping, SceneLight::Mapping::LatLong);
    EXPECT_EQ(s.lights[0].width, 16);
    EXPECT_TRUE(s.warnings.empty());
    ASSERT_EQ(s.meshes.size(), 2u);
    EXPECT_EQ(s.materials[size_t(s.meshes[0].material)].reflectanceTexture, 0);
    EXPECT_EQ(s.meshes[1].emission, glm::vec3(4.0f));
}

// --- LightSource "infinite" with an image --------------------------------------------------------

TEST(EnvironmentMap, SquareIsEqualAreaAndKeepsTexels) {
    fs::path d = tempDir("images_envsquare");
    std::vector<float> px = constant(8, 8, glm::vec3(0.5f, 1.0f, 2.0f));
    px[0] = 7.0f;
    writeTestImage(d / "sky.exr", 8, 8, 3, px);
    Scene s = parseIn(d, W + "Rotate 90 1 0 0\nLightSource \"infinite\" \"string filename\" \"sky.exr\" \"float scale\" 3");
    ASSERT_EQ(s.lights.size(), 1u);
    const SceneLight& l = s.lights[0];
    EXPECT_EQ(l.type, SceneLight::Type::Infinite);
    EXPECT_EQ(l.mapping, SceneLight::Mapping::EqualAreaSquare);
    EXPECT_EQ(l.filename, (d / "sky.exr").string());
    EXPECT_EQ(l.width, 8);
    EXPECT_EQ(l.height, 8);
    EXPECT_EQ(l.rgb, px);                       // unscaled ...
    EXPECT_EQ(l.emission, glm::vec3(3.0f));     // ... and scale is the multiplier
    glm::vec4 up = l.worldFromLight * glm::vec4(0, 0, 1, 0);  // the CTM at the directive
    EXPECT_NEAR(up.y, -1.0f, 1e-6f);
    EXPECT_TRUE(s.warnings.empty());
    EXPECT_EQ(l.loc.str(), "i.pbrt:3:1");
}

TEST(EnvironmentMap, TwoToOneIsLatLong) {
    fs::path d = tempDir("images_envlatlong");
    writeTestImage(d / "sky.exr", 16, 8, 3, constant(16, 8, glm::vec3(1.0f)));
    Scene s = parseIn(d, W + "LightSource \"infinite\" \"string filename\" \"sky.exr\"");
    EXPECT_EQ(s.lights[0].mapping, SceneLight::Mapping::LatLong);
    EXPECT_EQ(s.lights[0].emission, glm::vec3(1.0f));
    EXPECT_EQ(s.lights[0].rgb.size(), 16u * 8u * 3u);
}

TEST(EnvironmentMap, PngIsSrgbDecodedAndGreyReplicated) {
    fs::path d = tempDir("images_envpng");
    writeTestImage(d / "sky.png", 2, 1, 1, {128 / 255.0f, 1.0f}, OIIO::TypeDesc::UINT8);
    Scene s = parseIn(d, W + "LightSource \"infinite\" \"string filename\" \"sky.png\"");
    const SceneLight& l = s.lights[0];
    EXPECT_EQ(l.mapping, SceneLight::Mapping::LatLong);
    ASSERT_EQ(l.rgb.size(), 6u);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(l.rgb[size_t(c)], kSrgb128, 1e-6f);
    EXPECT_FLOAT_EQ(l.rgb[5], 1.0f);
}

TEST(EnvironmentMap, IlluminanceOfAConstantMapIsPiL) {
    // E = integral of L cos(theta) over the upper hemisphere = pi * Y(L) for a constant map, so
    // "illuminance" 10 must give a multiplier k with k * pi * Y(L) = 10 (times scale).
    fs::path d = tempDir("images_envillum");
    const glm::vec3 L(0.5f, 1.0f, 2.0f);
    writeTestImage(d / "ll.exr", 16, 8, 3, constant(16, 8, L));
    writeTestImage(d / "ll_odd.exr", 14, 7, 3, constant(14, 7, L));  // a row straddles the horizon
    writeTestImage(d / "sq.exr", 64, 64, 3, constant(64, 64, L));
    for (const char* f : {"ll.exr", "ll_odd.exr"}) {
        Scene s = parseIn(d, W + "LightSource \"infinite\" \"string filename\" \"" + f + "\" \"float illuminance\" 10");
        EXPECT_NEAR(s.lights[0].emission.r * kPi * luminance(L), 10.0f, 1e-4f) << f;  // exact per row
        EXPECT_EQ(s.lights[0].emission.r, s.lights[0].emission.b);
    }
    Scene sq = parseIn(d, W + "LightSource \"infinite\" \"string filename\" \"sq.exr\" \"float illuminance\" 10 "
                              "\"float scale\" 2");
    // Midpoint rule over equal-area texels: within 0.1% at 64x64; scale multiplies the target.
    EXPECT_NEAR(sq.lights[0].emission.g * kPi * luminance(L), 20.0f, 20.0f * 1e-3f);
}

TEST(EnvironmentMap, IlluminanceCountsOnlyTheUpperHemisphere) {
    // Lat-long, top half (+z) 1, bottom half 100: only the top counts.
    fs::path d = tempDir("images_envupper");
    std::vector<float> px = constant(8, 4, glm::vec3(1.0f));
    for (size_t i = px.size() / 2; i < px.size(); ++i) px[i] = 100.0f;
    writeTestImage(d / "sky.exr", 8, 4, 3, px);
    Scene s = parseIn(d, W + "LightSource \"infinite\" \"string filename\" \"sky.exr\" \"float illuminance\" 1");
    EXPECT_NEAR(s.lights[0].emission.r * kPi, 1.0f, 1e-5f);
}

TEST(EnvironmentMap, BadTexelsBecomeZeroWithAWarning) {
    fs::path d = tempDir("images_envbad");
    std::vector<float> px = constant(8, 8, glm::vec3(1.0f));
    px[3 * 5 + 1] = kNaN;  // texel 5, green
    px[3 * 9 + 0] = -2.0f; // texel 9, red
    px[3 * 9 + 2] = kInf;  // texel 9 again, blue: still one texel
    px[3 * 63 + 2] = -kInf;
    writeTestImage(d / "x.exr", 8, 8, 3, px);
    Scene s = parseIn(d, W + "  LightSource \"infinite\" \"string filename\" \"x.exr\"");
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_EQ(s.warnings[0], "i.pbrt:2:3: environment map \"" + (d / "x.exr").string() +
                                 "\": replaced 3 texels that were negative, NaN or Inf by 0");
    const std::vector<float>& t = s.lights[0].rgb;
    EXPECT_EQ(t[3 * 5 + 0], 1.0f);  // only the offending channels
    EXPECT_EQ(t[3 * 5 + 1], 0.0f);
    EXPECT_EQ(t[3 * 9 + 0], 0.0f);
    EXPECT_EQ(t[3 * 9 + 1], 1.0f);
    EXPECT_EQ(t[3 * 9 + 2], 0.0f);
    EXPECT_EQ(t[3 * 63 + 2], 0.0f);
}

TEST(EnvironmentMap, Errors) {
    fs::path d = tempDir("images_enverrors");
    writeTestImage(d / "wide.exr", 12, 8, 3, constant(12, 8, glm::vec3(1.0f)));
    writeTestImage(d / "ok.exr", 2, 1, 3, constant(2, 1, glm::vec3(1.0f)));
    writeTestImage(d / "black_top.exr", 2, 2, 3, {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
    writeFile(d / "text.png", "not a png");
    const std::string I = "LightSource \"infinite\" ";
    EXPECT_TRUE(failsAt(d, W + I + "\"string filename\" \"wide.exr\"", "i.pbrt:2:1",
                        "environment map \"" + (d / "wide.exr").string() +
                            "\" is 12x8: it must be square (equal-area) or twice as wide as high (lat-long)"));
    EXPECT_TRUE(failsAt(d, W + I + "\"string filename\" \"text.png\"", "i.pbrt:2:1", "cannot read image"));
    EXPECT_TRUE(failsAt(d, W + I + "\"string filename\" \"ok.exr\" \"rgb L\" [1 1 1]", "i.pbrt:2:51",
                        "parameter \"L\" of LightSource \"infinite\": give either L or filename, not both"));
    EXPECT_TRUE(failsAt(d, W + I + "\"string filename\" \"black_top.exr\" \"float illuminance\" 1", "i.pbrt:2:58",
                        "cannot be met: the emission has zero luminance"));
    EXPECT_TRUE(failsAt(d, W + I + "\"point3 portal\" [0 0 0 1 0 0 1 1 0 0 1 0]", "i.pbrt:2:24",
                        "unsupported parameter \"portal\" of LightSource \"infinite\" (portal lights are not supported)"));
}

}  // namespace
}  // namespace kettle
