// Scene parser: every supported directive, with its values and defaults.
#include "scene/scene.h"
#include "scene/shapes.h"
#include "scene/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace kettle {
namespace {

Scene parse(const std::string& text) { return parseSceneString(text, "t.pbrt"); }

// Applies a transform to a point.
glm::vec3 xf(const glm::mat4& m, glm::vec3 p) { return glm::vec3(m * glm::vec4(p, 1.0f)); }

void expectNear(glm::vec3 a, glm::vec3 b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps) << "x";
    EXPECT_NEAR(a.y, b.y, eps) << "y";
    EXPECT_NEAR(a.z, b.z, eps) << "z";
}

// One triangle at the given points, in the world block after `prefix`.
std::string triangle(const std::string& prefix = "") {
    return "WorldBegin\n" + prefix + "\nShape \"trianglemesh\" \"point3 P\" [1 0 0  0 1 0  0 0 1]\n";
}

// A fresh directory under the test temp dir.
std::filesystem::path tempDir(const std::string& name) {
    std::filesystem::path d = std::filesystem::path(::testing::TempDir()) / ("kettle_parser_" + name);
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

void writeFile(const std::filesystem::path& p, const std::string& text) {
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
}

// --- Defaults and options ------------------------------------------------------------------------

TEST(Parser, EmptySceneHasPbrtDefaults) {
    Scene s = parse("");
    EXPECT_EQ(s.sourceFile, "t.pbrt");
    EXPECT_EQ(s.directory, ".");
    EXPECT_EQ(s.camera.fovDegrees, 90.0f);
    EXPECT_EQ(s.camera.lensRadius, 0.0f);
    EXPECT_EQ(s.camera.focalDistance, 1e6f);
    EXPECT_EQ(s.camera.cameraFromWorld, glm::mat4(1.0f));
    EXPECT_EQ(s.film.xResolution, 1280);
    EXPECT_EQ(s.film.yResolution, 720);
    EXPECT_EQ(s.film.filename, "pbrt.exr");
    EXPECT_EQ(s.filter.type, SceneFilter::Type::Gaussian);
    EXPECT_EQ(s.filter.xRadius, 1.5f);
    EXPECT_EQ(s.sampler.type, "zsobol");
    EXPECT_EQ(s.sampler.pixelSamples, 16);
    EXPECT_EQ(s.integrator.maxDepth, 5);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].type, SceneMaterial::Type::Diffuse);
    EXPECT_EQ(s.materials[0].reflectance, glm::vec3(0.5f));
    EXPECT_TRUE(s.meshes.empty());
    EXPECT_TRUE(s.lights.empty());
    EXPECT_EQ(s.triangleCount(), 0u);
}

TEST(Parser, CameraPerspective) {
    Scene s = parse("Camera \"perspective\" \"float fov\" 45 \"float lensradius\" 0.1 \"float focaldistance\" 7");
    EXPECT_EQ(s.camera.fovDegrees, 45.0f);
    EXPECT_EQ(s.camera.lensRadius, 0.1f);
    EXPECT_EQ(s.camera.focalDistance, 7.0f);
}

TEST(Parser, CameraDefaults) {
    Scene s = parse("Camera \"perspective\"");
    EXPECT_EQ(s.camera.fovDegrees, 90.0f);
    EXPECT_EQ(s.camera.lensRadius, 0.0f);
    EXPECT_EQ(s.camera.focalDistance, 1e6f);
}

TEST(Parser, CameraTakesCurrentTransformAndWorldBeginResetsIt) {
    Scene s = parse("Translate 1 2 3\nCamera \"perspective\"\n" + triangle());
    expectNear(xf(s.camera.cameraFromWorld, glm::vec3(0)), glm::vec3(1, 2, 3));
    // The world block starts from identity: the triangle is where it was written.
    expectNear(s.meshes[0].positions[0], glm::vec3(1, 0, 0));
}

TEST(Parser, TransformsAfterCameraDoNotChangeIt) {
    Scene s = parse("Camera \"perspective\"\nTranslate 5 0 0\nWorldBegin");
    EXPECT_EQ(s.camera.cameraFromWorld, glm::mat4(1.0f));
}

TEST(Parser, Film) {
    Scene s = parse("Film \"rgb\" \"integer xresolution\" 640 \"integer yresolution\" [480] \"string filename\" \"out.exr\"");
    EXPECT_EQ(s.film.xResolution, 640);
    EXPECT_EQ(s.film.yResolution, 480);
    EXPECT_EQ(s.film.filename, "out.exr");
    Scene d = parse("Film \"rgb\"");
    EXPECT_EQ(d.film.xResolution, 1280);
    EXPECT_EQ(d.film.yResolution, 720);
    EXPECT_EQ(d.film.filename, "pbrt.exr");
}

TEST(Parser, SamplerTypesAndPixelSamples) {
    for (const char* t : {"independent", "halton", "sobol", "zsobol", "paddedsobol", "pmj02bn"}) {
        Scene s = parse(std::string("Sampler \"") + t + "\" \"integer pixelsamples\" 64");
        EXPECT_EQ(s.sampler.type, t);
        EXPECT_EQ(s.sampler.pixelSamples, 64);
    }
    EXPECT_EQ(parse("Sampler \"halton\"").sampler.pixelSamples, 16);
}

TEST(Parser, StratifiedSamplerCountsXTimesY) {
    Scene s = parse("Sampler \"stratified\" \"integer xsamples\" 3 \"integer ysamples\" 5 \"bool jitter\" false");
    EXPECT_EQ(s.sampler.type, "stratified");
    EXPECT_EQ(s.sampler.pixelSamples, 15);
    EXPECT_EQ(parse("Sampler \"stratified\"").sampler.pixelSamples, 16);  // 4 x 4
}

TEST(Parser, Integrator) {
    EXPECT_EQ(parse("Integrator \"volpath\" \"integer maxdepth\" 12").integrator.maxDepth, 12);
    EXPECT_EQ(parse("Integrator \"path\" \"integer maxdepth\" 0").integrator.maxDepth, 0);
    EXPECT_EQ(parse("Integrator \"volpath\"").integrator.maxDepth, 5);
}

TEST(Parser, PixelFilterBox) {
    Scene s = parse("PixelFilter \"box\"");
    EXPECT_EQ(s.filter.type, SceneFilter::Type::Box);
    EXPECT_EQ(s.filter.xRadius, 0.5f);
    EXPECT_EQ(s.filter.yRadius, 0.5f);
    Scene t = parse("PixelFilter \"box\" \"float xradius\" 1 \"float yradius\" 2");
    EXPECT_EQ(t.filter.xRadius, 1.0f);
    EXPECT_EQ(t.filter.yRadius, 2.0f);
}

TEST(Parser, PixelFilterGaussian) {
    Scene s = parse("PixelFilter \"gaussian\"");
    EXPECT_EQ(s.filter.type, SceneFilter::Type::Gaussian);
    EXPECT_EQ(s.filter.xRadius, 1.5f);
    EXPECT_EQ(s.filter.yRadius, 1.5f);
    EXPECT_EQ(s.filter.sigma, 0.5f);
    Scene t = parse("PixelFilter \"gaussian\" \"float sigma\" 0.25 \"float xradius\" 2");
    EXPECT_EQ(t.filter.sigma, 0.25f);
    EXPECT_EQ(t.filter.xRadius, 2.0f);
    EXPECT_EQ(t.filter.yRadius, 1.5f);
}

TEST(Parser, CommentsAndLayoutDoNotMatter) {
    Scene s = parse("# header\nFilm\n\"rgb\"   # the film\n  \"integer xresolution\"\n[\n320\n]\n");
    EXPECT_EQ(s.film.xResolution, 320);
}

// --- Transforms ----------------------------------------------------------------------------------

TEST(Parser, TransformsPostMultiplyInOrder) {
    // CTM = T(1,0,0) * S(2): the scale applies to the object first.
    Scene s = parse(triangle("Translate 1 0 0\nScale 2 2 2"));
    expectNear(s.meshes[0].positions[0], glm::vec3(3, 0, 0));
    expectNear(s.meshes[0].positions[1], glm::vec3(1, 2, 0));
    expectNear(s.meshes[0].positions[2], glm::vec3(1, 0, 2));
}

TEST(Parser, RotateIsCounterClockwiseInDegrees) {
    Scene s = parse(triangle("Rotate 90 0 0 1"));
    expectNear(s.meshes[0].positions[0], glm::vec3(0, 1, 0));  // x -> y
    expectNear(s.meshes[0].positions[1], glm::vec3(-1, 0, 0));
    Scene t = parse(triangle("Rotate 90 0 0 5"));  // axis need not be unit length
    expectNear(t.meshes[0].positions[0], glm::vec3(0, 1, 0));
    Scene u = parse(triangle("Rotate 90 1 0 0"));
    expectNear(u.meshes[0].positions[1], glm::vec3(0, 0, 1));  // y -> z
}

TEST(Parser, LookAtGivesPbrtLeftHandedCamera) {
    // Looking down +x with +z up: image right = up x dir = z x x = +y.
    Scene s = parse("LookAt 0 0 0  1 0 0  0 0 1\nCamera \"perspective\"");
    const glm::mat4& m = s.camera.cameraFromWorld;
    expectNear(glm::vec3(m * glm::vec4(0, 1, 0, 0)), glm::vec3(1, 0, 0));  // right
    expectNear(glm::vec3(m * glm::vec4(0, 0, 1, 0)), glm::vec3(0, 1, 0));  // up
    expectNear(glm::vec3(m * glm::vec4(1, 0, 0, 0)), glm::vec3(0, 0, 1));  // view direction
}

TEST(Parser, LookAtMapsEyeToOriginAndLookToPlusZ) {
    Scene s = parse("LookAt 1 2 3  1 2 8  0 1 0\nCamera \"perspective\"");
    const glm::mat4& m = s.camera.cameraFromWorld;
    expectNear(xf(m, glm::vec3(1, 2, 3)), glm::vec3(0));
    expectNear(xf(m, glm::vec3(1, 2, 8)), glm::vec3(0, 0, 5));
    // up = +y, dir = +z: right = y x z = +x, so world +x is image right.
    expectNear(xf(m, glm::vec3(2, 2, 3)), glm::vec3(1, 0, 0));
}

TEST(Parser, LookAtWithSlantedUpIsOrthonormalised) {
    Scene s = parse("LookAt 0 0 0  0 0 1  0.3 1 0.5\nCamera \"perspective\"");
    glm::mat3 r(s.camera.cameraFromWorld);
    glm::mat3 rrt = r * glm::transpose(r);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(rrt[i][j], i == j ? 1.0f : 0.0f, 1e-6f);
    EXPECT_NEAR(glm::determinant(r), 1.0f, 1e-6f);
}

TEST(Parser, LookAtComposesWithScale) {
    // The common pbrt idiom: Scale -1 1 1 before LookAt mirrors the image.
    Scene s = parse("Scale -1 1 1\nLookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\"");
    expectNear(xf(s.camera.cameraFromWorld, glm::vec3(1, 0, 0)), glm::vec3(-1, 0, 0));
}

TEST(Parser, TransformIsColumnMajor) {
    // The last four numbers hold the translation.
    Scene s = parse(triangle("Transform [1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1]"));
    expectNear(s.meshes[0].positions[0], glm::vec3(6, 6, 7));
    // The first four numbers are the image of the x axis: here +y.
    Scene t = parse(triangle("Transform [0 1 0 0  -1 0 0 0  0 0 1 0  0 0 0 1]"));
    expectNear(t.meshes[0].positions[0], glm::vec3(0, 1, 0));
    expectNear(t.meshes[0].positions[1], glm::vec3(-1, 0, 0));
}

TEST(Parser, TransformReplacesAndConcatTransformPostMultiplies) {
    Scene s = parse(triangle("Translate 9 9 9\nTransform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]"));
    expectNear(s.meshes[0].positions[0], glm::vec3(1, 0, 0));
    Scene t = parse(triangle("Translate 1 0 0\nConcatTransform [2 0 0 0 0 2 0 0 0 0 2 0 0 0 0 1]"));
    expectNear(t.meshes[0].positions[0], glm::vec3(3, 0, 0));
}

TEST(Parser, Identity) {
    Scene s = parse(triangle("Translate 4 4 4\nIdentity"));
    expectNear(s.meshes[0].positions[0], glm::vec3(1, 0, 0));
}

// --- Attributes ----------------------------------------------------------------------------------

TEST(Parser, AttributeEndRestoresTransformAndMaterial) {
    Scene s = parse(
        "WorldBegin\n"
        "Material \"diffuse\" \"rgb reflectance\" [0.1 0.1 0.1]\n"
        "AttributeBegin\n"
        "  Translate 10 0 0\n"
        "  Material \"conductor\"\n"
        "  AttributeBegin\n"
        "    Scale 2 2 2\n"
        "    Shape \"trianglemesh\" \"point3 P\" [1 0 0  0 1 0  0 0 1]\n"
        "  AttributeEnd\n"
        "  Shape \"trianglemesh\" \"point3 P\" [1 0 0  0 1 0  0 0 1]\n"
        "AttributeEnd\n"
        "Shape \"trianglemesh\" \"point3 P\" [1 0 0  0 1 0  0 0 1]\n");
    ASSERT_EQ(s.meshes.size(), 3u);
    ASSERT_EQ(s.materials.size(), 3u);
    expectNear(s.meshes[0].positions[0], glm::vec3(12, 0, 0));
    expectNear(s.meshes[1].positions[0], glm::vec3(11, 0, 0));
    expectNear(s.meshes[2].positions[0], glm::vec3(1, 0, 0));
    EXPECT_EQ(s.meshes[0].material, 2);
    EXPECT_EQ(s.meshes[1].material, 2);
    EXPECT_EQ(s.meshes[2].material, 1);
    EXPECT_EQ(s.materials[2].type, SceneMaterial::Type::Conductor);
}

TEST(Parser, ShapesStartWithTheDefaultMaterial) {
    Scene s = parse(triangle());
    EXPECT_EQ(s.meshes[0].material, 0);
}

// --- Include -------------------------------------------------------------------------------------

TEST(Parser, IncludeIsRelativeToTheMainFilesDirectory) {
    // tests/data/scenes/include_main.pbrt includes sub/include_a.pbrt, which includes
    // sub/include_b.pbrt: written relative to the main file's directory (pbrt-v4), not to
    // include_a.pbrt's.
    const std::string main = std::string(KETTLE_TEST_DATA_DIR) + "/scenes/include_main.pbrt";
    Scene s = parseSceneFile(main);
    EXPECT_EQ(s.sourceFile, main);
    EXPECT_EQ(s.directory, std::string(KETTLE_TEST_DATA_DIR) + "/scenes");
    EXPECT_EQ(s.film.xResolution, 64);  // set in include_a, before WorldBegin
    ASSERT_EQ(s.meshes.size(), 3u);
    // Shapes in included files carry their own file and line.
    EXPECT_EQ(s.meshes[0].loc.file, std::string(KETTLE_TEST_DATA_DIR) + "/scenes/sub/include_b.pbrt");
    EXPECT_EQ(s.meshes[0].loc.line, 2);
    EXPECT_EQ(s.meshes[0].loc.col, 1);
    EXPECT_EQ(s.meshes[1].loc.file, std::string(KETTLE_TEST_DATA_DIR) + "/scenes/sub/include_a.pbrt");
    EXPECT_EQ(s.meshes[2].loc.file, main);
    // include_b's material and transform stay in effect afterwards (Include is textual).
    EXPECT_EQ(s.meshes[1].material, s.meshes[0].material);
    expectNear(s.meshes[2].positions[0], glm::vec3(3, 0, 0));
}

TEST(Parser, IncludeFromStringUsesTheGivenDirectory) {
    std::filesystem::path d = tempDir("include");
    writeFile(d / "parts" / "tri.pbrt", "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]\n");
    Scene s = parseSceneString("WorldBegin\nInclude \"parts/tri.pbrt\"\n", "mem.pbrt", d.string());
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].loc.str(), (d / "parts" / "tri.pbrt").string() + ":1:1");
}

TEST(Parser, IncludeAbsolutePath) {
    std::filesystem::path d = tempDir("include_abs");
    writeFile(d / "a.pbrt", "Film \"rgb\" \"integer xresolution\" 99\n");
    Scene s = parseSceneString("Include \"" + (d / "a.pbrt").string() + "\"", "mem.pbrt", "/nonexistent");
    EXPECT_EQ(s.film.xResolution, 99);
}

TEST(Parser, ParseSceneFileInCurrentDirectoryHasDotDirectory) {
    std::filesystem::path d = tempDir("cwd");
    writeFile(d / "s.pbrt", "Film \"rgb\" \"integer yresolution\" 77\n");
    struct CwdGuard {
        std::filesystem::path old = std::filesystem::current_path();
        ~CwdGuard() { std::filesystem::current_path(old); }
    } guard;
    std::filesystem::current_path(d);
    Scene s = parseSceneFile("s.pbrt");
    EXPECT_EQ(s.directory, ".");
    EXPECT_EQ(s.film.yResolution, 77);
}

// --- Materials -----------------------------------------------------------------------------------

TEST(Parser, DiffuseMaterial) {
    Scene s = parse("WorldBegin\nMaterial \"diffuse\" \"rgb reflectance\" [0.2 0.4 0.6]\nMaterial \"diffuse\"\n"
                    "Material \"diffuse\" \"spectrum reflectance\" [300 0.3 800 0.3]\n");
    ASSERT_EQ(s.materials.size(), 4u);  // one entry per Material directive
    EXPECT_EQ(s.materials[1].reflectance, glm::vec3(0.2f, 0.4f, 0.6f));
    EXPECT_EQ(s.materials[2].reflectance, glm::vec3(0.5f));
    expectNear(s.materials[3].reflectance, glm::vec3(0.3f));
    EXPECT_EQ(s.materials[1].name, "");
}

TEST(Parser, ConductorDefaultsToCopper) {
    Scene s = parse("WorldBegin\nMaterial \"conductor\"");
    const SceneMaterial& m = s.materials[1];
    EXPECT_EQ(m.type, SceneMaterial::Type::Conductor);
    EXPECT_EQ(m.eta, glm::vec3(0.200438f, 0.924033f, 1.10221f));
    EXPECT_EQ(m.k, glm::vec3(3.91295f, 2.45285f, 2.14219f));
    EXPECT_EQ(m.alphaX, 0.0f);
    EXPECT_EQ(m.alphaY, 0.0f);
}

TEST(Parser, ConductorNamedSpectraAndRgb) {
    Scene s = parse("WorldBegin\nMaterial \"conductor\" \"spectrum eta\" \"metal-Au-eta\" \"spectrum k\" \"metal-Au-k\"\n"
                    "Material \"conductor\" \"rgb eta\" [0.2 0.3 0.4] \"rgb k\" [3 2 1]\n"
                    "Material \"conductor\" \"spectrum eta\" \"metal-Al-eta\" \"spectrum k\" \"metal-Al-k\"\n"
                    "Material \"conductor\" \"spectrum eta\" \"metal-Ag-eta\" \"spectrum k\" \"metal-Ag-k\"\n");
    EXPECT_EQ(s.materials[1].eta, glm::vec3(0.143119f, 0.374957f, 1.44248f));
    EXPECT_EQ(s.materials[1].k, glm::vec3(3.98316f, 2.38572f, 1.60322f));
    EXPECT_EQ(s.materials[2].eta, glm::vec3(0.2f, 0.3f, 0.4f));
    EXPECT_EQ(s.materials[2].k, glm::vec3(3, 2, 1));
    EXPECT_EQ(s.materials[3].k, glm::vec3(9.22387f, 6.26952f, 4.837f));
    EXPECT_EQ(s.materials[4].eta, glm::vec3(0.155265f, 0.116723f, 0.138342f));
}

TEST(Parser, ConductorRoughnessIsRemappedBySqrt) {
    Scene s = parse("WorldBegin\nMaterial \"conductor\" \"float roughness\" 0.25\n");
    EXPECT_FLOAT_EQ(s.materials[1].alphaX, 0.5f);
    EXPECT_FLOAT_EQ(s.materials[1].alphaY, 0.5f);
}

TEST(Parser, ConductorRemapRoughnessFalseUsesAlphaDirectly) {
    Scene s = parse("WorldBegin\nMaterial \"conductor\" \"float roughness\" 0.25 \"bool remaproughness\" false\n");
    EXPECT_FLOAT_EQ(s.materials[1].alphaX, 0.25f);
    EXPECT_FLOAT_EQ(s.materials[1].alphaY, 0.25f);
}

TEST(Parser, ConductorAnisotropicRoughness) {
    Scene s = parse("WorldBegin\n"
                    "Material \"conductor\" \"float uroughness\" 0.04 \"float vroughness\" 0.16\n"
                    "Material \"conductor\" \"float roughness\" 0.09 \"float vroughness\" 0.36\n"
                    "Material \"conductor\" \"float uroughness\" 0.1 \"bool remaproughness\" false\n");
    EXPECT_FLOAT_EQ(s.materials[1].alphaX, 0.2f);
    EXPECT_FLOAT_EQ(s.materials[1].alphaY, 0.4f);
    EXPECT_FLOAT_EQ(s.materials[2].alphaX, 0.3f);  // u falls back to roughness
    EXPECT_FLOAT_EQ(s.materials[2].alphaY, 0.6f);
    EXPECT_FLOAT_EQ(s.materials[3].alphaX, 0.1f);
    EXPECT_FLOAT_EQ(s.materials[3].alphaY, 0.0f);  // v falls back to roughness = 0
}

TEST(Parser, ConductorReflectanceGivesEtaOneAndK) {
    Scene s = parse("WorldBegin\nMaterial \"conductor\" \"rgb reflectance\" [0.5 0.9 0]\n"
                    "Material \"conductor\" \"rgb reflectance\" [1 1 1]\n");
    const SceneMaterial& m = s.materials[1];
    EXPECT_EQ(m.eta, glm::vec3(1.0f));
    EXPECT_FLOAT_EQ(m.k.r, 2.0f * std::sqrt(0.5f) / std::sqrt(0.5f));
    EXPECT_FLOAT_EQ(m.k.g, 2.0f * std::sqrt(0.9f) / std::sqrt(1.0f - 0.9f));
    EXPECT_FLOAT_EQ(m.k.b, 0.0f);
    // Fresnel at normal incidence for eta = 1: k^2 / (4 + k^2) gives back r.
    for (int c = 0; c < 2; ++c) {
        float k2 = m.k[c] * m.k[c];
        EXPECT_NEAR(k2 / (4.0f + k2), c == 0 ? 0.5f : 0.9f, 1e-5f);
    }
    // r = 1 is clamped below 1 so k stays finite.
    EXPECT_TRUE(std::isfinite(s.materials[2].k.r));
    EXPECT_GT(s.materials[2].k.r, 100.0f);
}

TEST(Parser, DielectricDefaults) {
    Scene s = parse("WorldBegin\nMaterial \"dielectric\"");
    const SceneMaterial& m = s.materials[1];
    EXPECT_EQ(m.type, SceneMaterial::Type::Dielectric);
    EXPECT_EQ(m.dielectricEta, 1.5f);
    EXPECT_EQ(m.alphaX, 0.0f);
    EXPECT_EQ(m.alphaY, 0.0f);
}

TEST(Parser, DielectricEtaAndRoughnessAsTheConductor) {
    Scene s = parse("WorldBegin\nMaterial \"dielectric\" \"float eta\" 1.33 \"float roughness\" 0.25\n"
                    "Material \"dielectric\" \"float uroughness\" 0.04 \"float vroughness\" 0.16\n"
                    "Material \"dielectric\" \"float roughness\" 0.3 \"bool remaproughness\" false\n"
                    "Material \"dielectric\" \"float uroughness\" 0.09\n");
    EXPECT_EQ(s.materials[1].dielectricEta, 1.33f);
    EXPECT_FLOAT_EQ(s.materials[1].alphaX, 0.5f);  // sqrt(roughness)
    EXPECT_FLOAT_EQ(s.materials[1].alphaY, 0.5f);
    EXPECT_FLOAT_EQ(s.materials[2].alphaX, 0.2f);
    EXPECT_FLOAT_EQ(s.materials[2].alphaY, 0.4f);
    EXPECT_FLOAT_EQ(s.materials[3].alphaX, 0.3f);
    EXPECT_FLOAT_EQ(s.materials[3].alphaY, 0.3f);
    EXPECT_FLOAT_EQ(s.materials[4].alphaX, 0.3f);  // vroughness falls back to roughness = 0
    EXPECT_FLOAT_EQ(s.materials[4].alphaY, 0.0f);
}

TEST(Parser, InterfaceMaterial) {
    Scene s = parse("WorldBegin\nMakeNamedMaterial \"gap\" \"string type\" \"interface\"\nMaterial \"interface\"");
    EXPECT_EQ(s.materials[1].type, SceneMaterial::Type::Interface);
    EXPECT_EQ(s.materials[1].name, "gap");
    EXPECT_EQ(s.materials[2].type, SceneMaterial::Type::Interface);
}

TEST(Parser, NamedMaterials) {
    Scene s = parse("WorldBegin\n"
                    "MakeNamedMaterial \"gold\" \"string type\" \"conductor\" \"spectrum eta\" \"metal-Au-eta\"\n"
                    "  \"spectrum k\" \"metal-Au-k\" \"float roughness\" 0.01\n"
                    "MakeNamedMaterial \"white\" \"string type\" \"diffuse\" \"rgb reflectance\" [0.9 0.9 0.9]\n" +
                    std::string("Shape \"sphere\"\n") +  // MakeNamedMaterial does not select it
                    "NamedMaterial \"gold\"\nShape \"sphere\"\n"
                    "NamedMaterial \"white\"\nShape \"sphere\"\n");
    ASSERT_EQ(s.materials.size(), 3u);
    EXPECT_EQ(s.materials[1].name, "gold");
    EXPECT_EQ(s.materials[1].type, SceneMaterial::Type::Conductor);
    EXPECT_FLOAT_EQ(s.materials[1].alphaX, 0.1f);
    EXPECT_EQ(s.materials[2].name, "white");
    EXPECT_EQ(s.materials[2].reflectance, glm::vec3(0.9f));
    EXPECT_EQ(s.meshes[0].material, 0);
    EXPECT_EQ(s.meshes[1].material, 1);
    EXPECT_EQ(s.meshes[2].material, 2);
}

TEST(Parser, NamedMaterialMayBeDefinedLater) {
    // pbrt-v4 resolves material names when it builds the scene, so forward uses work.
    Scene s = parse("WorldBegin\nAttributeBegin\nNamedMaterial \"late\"\nShape \"sphere\"\nAttributeEnd\n"
                    "Shape \"sphere\"\n"
                    "MakeNamedMaterial \"late\" \"string type\" \"diffuse\" \"rgb reflectance\" [0.1 0.2 0.3]\n");
    EXPECT_EQ(s.meshes[0].material, 1);
    EXPECT_EQ(s.meshes[1].material, 0);
}

TEST(Parser, NamedMaterialThenMaterialOverrides) {
    Scene s = parse("WorldBegin\nNamedMaterial \"x\"\nMaterial \"diffuse\"\nShape \"sphere\"\n"
                    "MakeNamedMaterial \"x\" \"string type\" \"diffuse\"\n");
    EXPECT_EQ(s.meshes[0].material, 1);
}

// --- Shapes --------------------------------------------------------------------------------------

TEST(Parser, TriangleMeshFull) {
    Scene s = parse("WorldBegin\n"
                    "Material \"conductor\"\n"
                    "  Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3]\n"
                    "  \"point3 P\" [0 0 0  1 0 0  1 1 0  0 1 0]\n"
                    "  \"normal N\" [0 0 2  0 0 1  0 0 1  0 0 1]\n"
                    "  \"point2 uv\" [0 0  1 0  1 1  0 1]\n");
    ASSERT_EQ(s.meshes.size(), 1u);
    const SceneMesh& m = s.meshes[0];
    EXPECT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(m.normals[0], glm::vec3(0, 0, 1));  // renormalised
    EXPECT_EQ(m.uvs[2], glm::vec2(1, 1));
    EXPECT_EQ(m.material, 1);
    EXPECT_EQ(m.loc.str(), "t.pbrt:3:3");
    EXPECT_EQ(s.triangleCount(), 2u);
}

TEST(Parser, TriangleMeshIndicesOptionalForThreeVertices) {
    Scene s = parse(triangle());
    EXPECT_EQ(s.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_TRUE(s.meshes[0].normals.empty());
    EXPECT_TRUE(s.meshes[0].uvs.empty());
}

TEST(Parser, NormalsUseInverseTranspose) {
    // Under Scale 1 2 1 a 45-degree normal (1,1,0) becomes (1, 1/2, 0), renormalised.
    Scene s = parse("WorldBegin\nScale 1 2 1\nShape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]\n"
                    "\"normal N\" [1 1 0  1 1 0  1 1 0]\n");
    expectNear(s.meshes[0].normals[0], glm::normalize(glm::vec3(1, 0.5f, 0)));
    expectNear(s.meshes[0].positions[2], glm::vec3(0, 2, 0));
}

TEST(Parser, MirroringTransformReversesWinding) {
    // pbrt-v4 flips a triangle's geometric normal when the transform swaps handedness; we
    // reverse the winding so that cross(p1 - p0, p2 - p0) in world space is that normal.
    Scene s = parse(triangle("Scale -1 1 1"));
    const SceneMesh& m = s.meshes[0];
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 2, 1}));
    glm::vec3 p0 = m.positions[m.indices[0]], p1 = m.positions[m.indices[1]], p2 = m.positions[m.indices[2]];
    glm::vec3 n = glm::cross(p1 - p0, p2 - p0);
    // Unmirrored, the triangle (1,0,0) (0,1,0) (0,0,1) faces (1,1,1); mirrored in x, pbrt's normal
    // is the mirror image (-1,1,1): the front stays the front.
    EXPECT_GT(glm::dot(n, glm::vec3(-1, 1, 1)), 0.0f);
}

TEST(Parser, ReverseOrientationReversesWindingAndNormals) {
    Scene s = parse("WorldBegin\nAttributeBegin\nReverseOrientation\n"
                    "Shape \"trianglemesh\" \"point3 P\" [1 0 0  0 1 0  0 0 1] \"normal N\" [1 1 1  1 1 1  1 1 1]\n"
                    "AttributeEnd\n"
                    "Shape \"trianglemesh\" \"point3 P\" [1 0 0  0 1 0  0 0 1]\n");
    EXPECT_EQ(s.meshes[0].indices, (std::vector<uint32_t>{0, 2, 1}));
    expectNear(s.meshes[0].normals[0], -glm::normalize(glm::vec3(1, 1, 1)));  // pbrt-v4 flips them too
    EXPECT_EQ(s.meshes[1].indices, (std::vector<uint32_t>{0, 1, 2}));       // restored by AttributeEnd
}

TEST(Parser, ReverseOrientationAndMirroringCancel) {
    // The winding encodes reverseOrientation XOR swapsHandedness, as pbrt-v4's normal flip.
    EXPECT_EQ(parse(triangle("ReverseOrientation\nScale -1 1 1")).meshes[0].indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(parse(triangle("ReverseOrientation\nReverseOrientation")).meshes[0].indices,
              (std::vector<uint32_t>{0, 1, 2}));
    // A reversed sphere's normals point inward.
    Scene s = parse("WorldBegin\nReverseOrientation\nShape \"sphere\"");
    expectNear(s.meshes[0].normals[0], -s.meshes[0].positions[0]);
}

TEST(Parser, Sphere) {
    Scene s = parse("WorldBegin\nTranslate 0 0 5\nShape \"sphere\" \"float radius\" 2\n");
    ASSERT_EQ(s.meshes.size(), 1u);
    const SceneMesh& m = s.meshes[0];
    EXPECT_EQ(m.indices.size() / 3, size_t(kSphereTriangles));
    for (size_t i = 0; i < m.positions.size(); i += 97) {
        EXPECT_NEAR(glm::length(m.positions[i] - glm::vec3(0, 0, 5)), 2.0f, 1e-5f);
        expectNear(m.normals[i], (m.positions[i] - glm::vec3(0, 0, 5)) / 2.0f, 1e-5f);
    }
    EXPECT_EQ(m.loc.str(), "t.pbrt:3:1");
    EXPECT_EQ(parse("WorldBegin\nShape \"sphere\"").meshes[0].positions[0], glm::vec3(0, 0, 1));  // radius 1
}

TEST(Parser, PlyMeshRelativeToSceneDirectory) {
    Scene s = parseSceneFile(std::string(KETTLE_TEST_DATA_DIR) + "/scenes/plymesh.pbrt");
    ASSERT_EQ(s.meshes.size(), 1u);
    const SceneMesh& m = s.meshes[0];
    EXPECT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.indices.size(), 6u);  // one quad, split
    expectNear(m.positions[1], glm::vec3(2, 0, 0) + glm::vec3(0, 0, 10));  // Translate 0 0 10
    EXPECT_EQ(m.material, 1);
    EXPECT_EQ(m.loc.line, 4);
}

// --- Lights --------------------------------------------------------------------------------------

TEST(Parser, PointLightDefaults) {
    Scene s = parse("WorldBegin\nLightSource \"point\"");
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, SceneLight::Type::Point);
    EXPECT_EQ(s.lights[0].emission, glm::vec3(1.0f));
    EXPECT_EQ(s.lights[0].position, glm::vec3(0.0f));
    EXPECT_EQ(s.lights[0].loc.str(), "t.pbrt:2:1");
}

TEST(Parser, PointLightScaleAndFromUnderTransform) {
    Scene s = parse("WorldBegin\nTranslate 1 0 0\nLightSource \"point\" \"rgb I\" [1 2 3] \"float scale\" 2 "
                    "\"point3 from\" [0 5 0]");
    EXPECT_EQ(s.lights[0].emission, glm::vec3(2, 4, 6));
    expectNear(s.lights[0].position, glm::vec3(1, 5, 0));
}

TEST(Parser, PointLightPower) {
    // power = 4 pi Y(emission): with rgb I [1 0.5 0.25] and power 100.
    Scene s = parse("WorldBegin\nLightSource \"point\" \"rgb I\" [1 0.5 0.25] \"float power\" 100");
    glm::vec3 e = s.lights[0].emission;
    float y = 0.2126f * e.r + 0.7152f * e.g + 0.0722f * e.b;
    EXPECT_NEAR(4.0f * 3.14159265f * y, 100.0f, 1e-3f);
    EXPECT_NEAR(e.g / e.r, 0.5f, 1e-6f);  // colour kept
    // pbrt-v4 keeps scale as a factor on top of the power target.
    Scene t = parse("WorldBegin\nLightSource \"point\" \"float power\" 100 \"float scale\" 3");
    EXPECT_NEAR(4.0f * 3.14159265f * t.lights[0].emission.g, 300.0f, 1e-3f);
}

TEST(Parser, PointLightBlackbodyAndSpectrum) {
    Scene s = parse("WorldBegin\nLightSource \"point\" \"blackbody I\" [3000] \"float scale\" 10\n"
                    "LightSource \"point\" \"spectrum I\" [300 2 800 2]\n");
    EXPECT_FLOAT_EQ(s.lights[0].emission.r, 10.0f);  // normalised to max 1, then scaled
    EXPECT_LT(s.lights[0].emission.b, s.lights[0].emission.g);
    expectNear(s.lights[1].emission, glm::vec3(2.0f));
}

TEST(Parser, DistantLight) {
    Scene s = parse("WorldBegin\nLightSource \"distant\"");
    EXPECT_EQ(s.lights[0].type, SceneLight::Type::Distant);
    expectNear(s.lights[0].direction, glm::vec3(0, 0, -1));  // from - to = (0,0,0) - (0,0,1)
    EXPECT_EQ(s.lights[0].emission, glm::vec3(1.0f));
    Scene t = parse("WorldBegin\nTranslate 5 5 5\nRotate 90 0 0 1\nLightSource \"distant\" \"point3 from\" [2 0 0] "
                    "\"point3 to\" [0 0 0] \"rgb L\" [3 3 3] \"float scale\" 0.5");
    expectNear(t.lights[0].direction, glm::vec3(0, 1, 0));  // toward the light, rotated, not translated
    expectNear(t.lights[0].emission, glm::vec3(1.5f));
}

TEST(Parser, DistantLightIlluminance) {
    Scene s = parse("WorldBegin\nLightSource \"distant\" \"rgb L\" [1 2 1] \"float illuminance\" 10");
    glm::vec3 e = s.lights[0].emission;
    EXPECT_NEAR(0.2126f * e.r + 0.7152f * e.g + 0.0722f * e.b, 10.0f, 1e-4f);
    EXPECT_NEAR(e.g / e.r, 2.0f, 1e-5f);
}

TEST(Parser, InfiniteLight) {
    Scene s = parse("WorldBegin\nLightSource \"infinite\" \"rgb L\" [0.2 0.3 0.4] \"float scale\" 2");
    EXPECT_EQ(s.lights[0].type, SceneLight::Type::Infinite);
    expectNear(s.lights[0].emission, glm::vec3(0.4f, 0.6f, 0.8f));
    EXPECT_EQ(parse("WorldBegin\nLightSource \"infinite\"").lights[0].emission, glm::vec3(1.0f));
}

TEST(Parser, InfiniteLightIlluminance) {
    // A constant L gives an upward surface pi * Y(L).
    Scene s = parse("WorldBegin\nLightSource \"infinite\" \"float illuminance\" 5");
    EXPECT_NEAR(3.14159265f * luminance(s.lights[0].emission), 5.0f, 1e-4f);
}

TEST(Parser, InfiniteLightTakesTheCurrentTransform) {
    Scene s = parse("WorldBegin\nTranslate 1 2 3\nLightSource \"infinite\"");
    expectNear(glm::vec3(s.lights[0].worldFromLight[3]), glm::vec3(1, 2, 3));
    EXPECT_TRUE(s.lights[0].filename.empty());
    EXPECT_TRUE(s.lights[0].rgb.empty());
}

// --- Area lights ---------------------------------------------------------------------------------

TEST(Parser, AreaLightDefaultsAndGraphicsState) {
    Scene s = parse("WorldBegin\n"
                    "Shape \"sphere\"\n"
                    "AttributeBegin\n"
                    "  AreaLightSource \"diffuse\"\n"
                    "  Shape \"sphere\"\n"
                    "  AttributeBegin\n"
                    "    AreaLightSource \"diffuse\" \"rgb L\" [1 2 3] \"float scale\" 2 \"bool twosided\" true\n"
                    "    Shape \"trianglemesh\" \"point3 P\" [1 0 0  0 1 0  0 0 1]\n"
                    "  AttributeEnd\n"
                    "  Shape \"sphere\"\n"
                    "AttributeEnd\n"
                    "Shape \"sphere\"\n");
    ASSERT_EQ(s.meshes.size(), 5u);
    EXPECT_EQ(s.meshes[0].emission, glm::vec3(0.0f));  // before any area light
    EXPECT_EQ(s.meshes[1].emission, glm::vec3(1.0f));  // L defaults to 1
    EXPECT_FALSE(s.meshes[1].twoSided);
    EXPECT_EQ(s.meshes[2].emission, glm::vec3(2, 4, 6));
    EXPECT_TRUE(s.meshes[2].twoSided);
    EXPECT_EQ(s.meshes[3].emission, glm::vec3(1.0f));  // the outer one again
    EXPECT_FALSE(s.meshes[3].twoSided);
    EXPECT_EQ(s.meshes[4].emission, glm::vec3(0.0f));
    EXPECT_TRUE(s.lights.empty());  // area lights live on their meshes
    EXPECT_TRUE(s.warnings.empty());
}

TEST(Parser, AreaLightSpectraAndZero) {
    Scene s = parse("WorldBegin\nAreaLightSource \"diffuse\" \"blackbody L\" 3000 \"float scale\" 5\nShape \"sphere\"\n"
                    "AreaLightSource \"diffuse\" \"spectrum L\" [300 2 800 2]\nShape \"sphere\"\n"
                    "AreaLightSource \"diffuse\" \"rgb L\" [0 0 0]\nShape \"sphere\"\n");
    EXPECT_FLOAT_EQ(s.meshes[0].emission.r, 5.0f);  // blackbody normalised to max 1, then scaled
    expectNear(s.meshes[1].emission, glm::vec3(2.0f));
    EXPECT_EQ(s.meshes[2].emission, glm::vec3(0.0f));  // allowed: not a light
}

TEST(Parser, AreaLightWithReverseOrientationEmitsTheOtherWay) {
    // One-sided emission leaves on the side of cross(p1 - p0, p2 - p0).
    Scene s = parse(triangle("AreaLightSource \"diffuse\"\nReverseOrientation"));
    const SceneMesh& m = s.meshes[0];
    glm::vec3 p0 = m.positions[m.indices[0]], p1 = m.positions[m.indices[1]], p2 = m.positions[m.indices[2]];
    EXPECT_LT(glm::dot(glm::cross(p1 - p0, p2 - p0), glm::vec3(1, 1, 1)), 0.0f);
    EXPECT_EQ(m.emission, glm::vec3(1.0f));
}

TEST(Parser, AreaLightOnAnInterfaceIsDroppedWithAWarning) {
    // pbrt-v4 makes no area light for a shape with the interface material; named ones too.
    Scene s = parse("WorldBegin\nAreaLightSource \"diffuse\"\nMaterial \"interface\"\n Shape \"sphere\"\n"
                    "NamedMaterial \"later\"\nShape \"sphere\"\n"
                    "MakeNamedMaterial \"later\" \"string type\" \"interface\"\n");
    EXPECT_EQ(s.meshes[0].emission, glm::vec3(0.0f));
    EXPECT_EQ(s.meshes[1].emission, glm::vec3(0.0f));
    ASSERT_EQ(s.warnings.size(), 2u);
    EXPECT_EQ(s.warnings[0], "t.pbrt:4:2: area light ignored: the shape's material is \"interface\"");
    EXPECT_EQ(s.warnings[1].rfind("t.pbrt:6:1: ", 0), 0u);
}

// --- Everything together -------------------------------------------------------------------------

TEST(Parser, FullScene) {
    Scene s = parseSceneFile(std::string(KETTLE_TEST_DATA_DIR) + "/scenes/full.pbrt");
    EXPECT_EQ(s.camera.fovDegrees, 40.0f);
    expectNear(xf(s.camera.cameraFromWorld, glm::vec3(0, 1, -5)), glm::vec3(0));
    EXPECT_EQ(s.film.xResolution, 64);
    EXPECT_EQ(s.film.yResolution, 48);
    EXPECT_EQ(s.film.filename, "x.exr");
    EXPECT_EQ(s.sampler.pixelSamples, 4);
    EXPECT_EQ(s.integrator.maxDepth, 3);
    EXPECT_EQ(s.filter.sigma, 0.4f);
    ASSERT_EQ(s.lights.size(), 3u);
    EXPECT_NEAR(4.0f * 3.14159265f * luminance(s.lights[0].emission), 10.0f, 1e-3f);
    expectNear(s.lights[0].position, glm::vec3(0, 4, 0));
    EXPECT_NEAR(luminance(s.lights[1].emission), 3.0f, 1e-5f);
    expectNear(s.lights[2].emission, glm::vec3(1.0f + 5.0f / 6.0f, 1.5f, 1.0f + 1.0f / 6.0f));
    ASSERT_EQ(s.materials.size(), 5u);
    ASSERT_EQ(s.meshes.size(), 5u);
    EXPECT_EQ(s.materials[size_t(s.meshes[0].material)].name, "gold");
    EXPECT_EQ(s.meshes[0].indices.size() / 3, size_t(kSphereTriangles));
    EXPECT_EQ(s.materials[size_t(s.meshes[1].material)].type, SceneMaterial::Type::Conductor);
    EXPECT_EQ(s.meshes[2].material, 3);
    expectNear(s.meshes[2].positions[1], glm::vec3(3, 2, 3));  // ConcatTransform: 2x, then +(1,2,3)
    EXPECT_EQ(s.meshes[3].indices.size(), 6u);                 // the PLY quad
    EXPECT_EQ(s.meshes[4].material, 4);                        // include_b's own material
    EXPECT_EQ(s.triangleCount(), size_t(kSphereTriangles) + 2 + 1 + 2 + 1);
}

}  // namespace
}  // namespace kettle
