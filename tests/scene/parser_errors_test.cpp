// Scene parser errors: one test per error path, each checking the exact file:line:col and the
// gist of the message.
#include "scene/scene.h"

#include <gtest/gtest.h>
#include "scene_error_matchers.h"

#include <filesystem>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

namespace kettle {
namespace {

// Succeeds if parsing `text` (as "e.pbrt") throws a SceneError at `where` whose message contains
// `part`.
::testing::AssertionResult failsAt(const std::string& text, const std::string& where, const std::string& part) {
    return test::throwsSceneErrorAt([&] { parseSceneString(text, "e.pbrt"); }, where, part);
}

const std::string W = "WorldBegin\n";  // line 1 of world-block tests

// --- Directives ----------------------------------------------------------------------------------

TEST(ParserErrors, UnknownDirective) {
    EXPECT_TRUE(failsAt("Film \"rgb\"\n  Foo 1 2", "e.pbrt:2:3", "unknown directive \"Foo\""));
}

TEST(ParserErrors, UnsupportedDirectives) {
    for (const char* d : {"ObjectBegin", "ObjectEnd", "ObjectInstance",
                          "CoordinateSystem", "CoordSysTransform", "TransformBegin", "TransformEnd", "ColorSpace", "Option",
                          "Attribute", "TransformTimes", "ActiveTransform", "Accelerator", "Import"}) {
        EXPECT_TRUE(failsAt(W + "   " + d + " \"x\"", "e.pbrt:2:4", std::string("unsupported directive \"") + d + "\""))
            << d;
    }
}

TEST(ParserErrors, WorldEndIsPbrtV3) {
    EXPECT_TRUE(failsAt(W + "WorldEnd", "e.pbrt:2:1", "pbrt-v3"));
}

TEST(ParserErrors, StringWhereDirectiveExpected) {
    EXPECT_TRUE(failsAt("\n\"float fov\" 45", "e.pbrt:2:1", "expected a directive, got string \"float fov\""));
}

TEST(ParserErrors, NumberWhereDirectiveExpected) {
    EXPECT_TRUE(failsAt("Translate 1 2 3 4", "e.pbrt:1:17", "unexpected number 4"));
}

TEST(ParserErrors, BracketWhereDirectiveExpected) {
    EXPECT_TRUE(failsAt("Film \"rgb\" [1]", "e.pbrt:1:12", "unexpected \"[\""));
}

TEST(ParserErrors, OptionsAfterWorldBegin) {
    for (const char* d : {"Camera \"perspective\"", "Film \"rgb\"", "Sampler \"halton\"", "Integrator \"path\"",
                          "PixelFilter \"box\""})
        EXPECT_TRUE(failsAt(W + d, "e.pbrt:2:1", "is not allowed after WorldBegin")) << d;
}

TEST(ParserErrors, WorldDirectivesBeforeWorldBegin) {
    for (const char* d : {"Shape \"sphere\"", "Material \"diffuse\"", "LightSource \"point\"", "AttributeBegin",
                          "AttributeEnd", "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"",
                          "NamedMaterial \"a\""})
        EXPECT_TRUE(failsAt(std::string("\n ") + d, "e.pbrt:2:2", "is only allowed after WorldBegin")) << d;
}

TEST(ParserErrors, WorldBeginTwice) {
    EXPECT_TRUE(failsAt(W + "WorldBegin", "e.pbrt:2:1", "WorldBegin given twice (first at e.pbrt:1:1)"));
}

TEST(ParserErrors, MissingTypeString) {
    EXPECT_TRUE(failsAt(W + "Shape Translate 1 2 3", "e.pbrt:2:7", "Shape needs a shape type (a quoted string)"));
    EXPECT_TRUE(failsAt(W + "Shape", "e.pbrt:2:1", "got end of file"));
}

TEST(ParserErrors, TooFewNumbers) {
    EXPECT_TRUE(failsAt("Translate 1 2\nScale 1 1 1", "e.pbrt:2:1", "Translate (3 numbers) expects a number, got \"Scale\""));
    EXPECT_TRUE(failsAt("  Rotate 90 0 0", "e.pbrt:1:3", "got end of file"));
}

TEST(ParserErrors, NonNumberArgument) {
    EXPECT_TRUE(failsAt("Scale 1 \"2\" 3", "e.pbrt:1:9", "expects a number, got string \"2\""));
}

TEST(ParserErrors, MalformedAndHugeNumbers) {
    EXPECT_TRUE(failsAt("Translate 1 2 3.4.5", "e.pbrt:1:15", "malformed number \"3.4.5\""));
    EXPECT_TRUE(failsAt("Translate 1 1e39 0", "e.pbrt:1:13", "out of range"));
}

TEST(ParserErrors, RotateZeroAxis) {
    EXPECT_TRUE(failsAt("Rotate 30 0 0 0", "e.pbrt:1:1", "Rotate axis has zero length"));
}

TEST(ParserErrors, LookAtUpParallelToView) {
    EXPECT_TRUE(failsAt("\nLookAt 0 0 0  0 5 0  0 2 0", "e.pbrt:2:1", "parallel to the viewing direction"));
    EXPECT_TRUE(failsAt("LookAt 0 0 0  0 0 1  0 0 -3", "e.pbrt:1:1", "parallel"));
}

TEST(ParserErrors, LookAtEyeEqualsLook) {
    EXPECT_TRUE(failsAt("LookAt 1 1 1  1 1 1  0 1 0", "e.pbrt:1:1", "eye and look-at points are the same"));
}

TEST(ParserErrors, LookAtZeroUp) {
    EXPECT_TRUE(failsAt("LookAt 0 0 0  0 0 1  0 0 0", "e.pbrt:1:1", "up vector has zero length"));
}

TEST(ParserErrors, TransformNeedsBrackets) {
    EXPECT_TRUE(failsAt("Transform 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1", "e.pbrt:1:11", "expects \"[\""));
}

TEST(ParserErrors, TransformNeedsSixteenNumbers) {
    EXPECT_TRUE(failsAt("Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0]", "e.pbrt:1:11", "exactly 16 numbers, got 15"));
    EXPECT_TRUE(failsAt("\nConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 1]", "e.pbrt:2:17",
                        "exactly 16 numbers, got 17"));
}

TEST(ParserErrors, TransformUnterminated) {
    EXPECT_TRUE(failsAt("Transform [1 0 0 0", "e.pbrt:1:11", "unterminated \"[\""));
}

TEST(ParserErrors, TransformNonNumber) {
    EXPECT_TRUE(failsAt("Transform [1 0 x 0]", "e.pbrt:1:16", "expects a number, got \"x\""));
}

// --- Camera --------------------------------------------------------------------------------------

TEST(ParserErrors, UnknownAndUnsupportedCamera) {
    EXPECT_TRUE(failsAt("Camera \"pinhole\"", "e.pbrt:1:8", "unknown camera \"pinhole\" (supported: perspective)"));
    EXPECT_TRUE(failsAt("Camera \"orthographic\"", "e.pbrt:1:8", "unsupported camera \"orthographic\""));
}

TEST(ParserErrors, CameraFovRange) {
    EXPECT_TRUE(failsAt("Camera \"perspective\" \"float fov\" 180", "e.pbrt:1:22",
                        "parameter \"fov\" of Camera \"perspective\" must be between 0 and 180"));
    EXPECT_TRUE(failsAt("Camera \"perspective\" \"float fov\" 0", "e.pbrt:1:22", "between 0 and 180"));
    EXPECT_TRUE(failsAt("Camera \"perspective\" \"float fov\" -10", "e.pbrt:1:22", "between 0 and 180"));
}

TEST(ParserErrors, CameraFovWrongType) {
    // The brief's example: the message names parameter, directive and both types.
    EXPECT_TRUE(failsAt("Camera \"perspective\"\n       \"string fov\" \"wide\"", "e.pbrt:2:8",
                        "parameter \"fov\" of Camera \"perspective\" must be float, got string"));
}

TEST(ParserErrors, CameraLensRadiusAndFocalDistance) {
    EXPECT_TRUE(failsAt("Camera \"perspective\" \"float lensradius\" -1", "e.pbrt:1:22", "must be >= 0"));
    EXPECT_TRUE(failsAt("Camera \"perspective\" \"float focaldistance\" 0", "e.pbrt:1:22", "must be > 0"));
}

TEST(ParserErrors, CameraUnknownParameter) {
    EXPECT_TRUE(failsAt("Camera \"perspective\" \"float frameaspectratio\" 1", "e.pbrt:1:22",
                        "unknown parameter \"frameaspectratio\" for Camera \"perspective\""));
}

TEST(ParserErrors, CameraSingularTransform) {
    EXPECT_TRUE(failsAt("Scale 0 1 1\nCamera \"perspective\"", "e.pbrt:2:1", "camera transform is singular"));
}

// --- Film, Sampler, Integrator, PixelFilter -------------------------------------------------------

TEST(ParserErrors, FilmTypes) {
    EXPECT_TRUE(failsAt("Film \"gbuffer\"", "e.pbrt:1:6", "unsupported film \"gbuffer\""));
    EXPECT_TRUE(failsAt("Film \"image\"", "e.pbrt:1:6", "unknown film \"image\""));
}

TEST(ParserErrors, FilmResolutionRange) {
    EXPECT_TRUE(failsAt("Film \"rgb\" \"integer xresolution\" -640", "e.pbrt:1:12",
                        "parameter \"xresolution\" of Film \"rgb\" must be in [1, 65536], got -640"));
    EXPECT_TRUE(failsAt("Film \"rgb\" \"integer yresolution\" 0", "e.pbrt:1:12", "must be in [1, 65536], got 0"));
    EXPECT_TRUE(failsAt("Film \"rgb\" \"integer yresolution\" 65537", "e.pbrt:1:12", "must be in [1, 65536]"));
}

TEST(ParserErrors, FilmResolutionOverflowAndNonInteger) {
    EXPECT_TRUE(failsAt("Film \"rgb\" \"integer xresolution\" [1e30]", "e.pbrt:1:35", "\"1e30\" is not an integer"));
    EXPECT_TRUE(failsAt("Film \"rgb\" \"integer xresolution\" 99999999999", "e.pbrt:1:34", "out of range"));
    EXPECT_TRUE(failsAt("Film \"rgb\" \"integer xresolution\" 1.5", "e.pbrt:1:34", "\"1.5\" is not an integer"));
}

TEST(ParserErrors, FilmFloatResolutionIsWrongType) {
    EXPECT_TRUE(failsAt("Film \"rgb\" \"float xresolution\" 640", "e.pbrt:1:12", "must be integer, got float"));
}

TEST(ParserErrors, FilmEmptyFilename) {
    EXPECT_TRUE(failsAt("Film \"rgb\" \"string filename\" \"\"", "e.pbrt:1:12", "is empty"));
}

TEST(ParserErrors, SamplerUnknown) {
    EXPECT_TRUE(failsAt("Sampler \"random\"", "e.pbrt:1:9", "unknown sampler \"random\""));
}

TEST(ParserErrors, SamplerPixelSamples) {
    EXPECT_TRUE(failsAt("Sampler \"halton\" \"integer pixelsamples\" 0", "e.pbrt:1:18", "must be >= 1, got 0"));
    EXPECT_TRUE(failsAt("Sampler \"halton\" \"integer pixelsamples\" -4", "e.pbrt:1:18", "must be >= 1"));
    EXPECT_TRUE(failsAt("Sampler \"stratified\" \"integer xsamples\" 0", "e.pbrt:1:22", "must be >= 1"));
}

TEST(ParserErrors, SamplerOtherParametersRejected) {
    EXPECT_TRUE(failsAt("Sampler \"sobol\" \"integer seed\" 3", "e.pbrt:1:17", "unknown parameter \"seed\" for Sampler \"sobol\""));
    EXPECT_TRUE(failsAt("Sampler \"stratified\" \"integer pixelsamples\" 3", "e.pbrt:1:22", "unknown parameter"));
}

TEST(ParserErrors, IntegratorTypes) {
    EXPECT_TRUE(failsAt("Integrator \"bdpt\"", "e.pbrt:1:12", "unsupported integrator \"bdpt\" (supported: volpath, path)"));
    EXPECT_TRUE(failsAt("Integrator \"whitted\"", "e.pbrt:1:12", "unknown integrator"));
}

TEST(ParserErrors, IntegratorMaxDepth) {
    EXPECT_TRUE(failsAt("Integrator \"volpath\" \"integer maxdepth\" -1", "e.pbrt:1:22", "must be >= 0"));
}

TEST(ParserErrors, PixelFilterTypes) {
    EXPECT_TRUE(failsAt("PixelFilter \"mitchell\"", "e.pbrt:1:13", "unsupported filter \"mitchell\""));
    EXPECT_TRUE(failsAt("PixelFilter \"lanczos\"", "e.pbrt:1:13", "unknown filter"));
}

TEST(ParserErrors, PixelFilterValues) {
    EXPECT_TRUE(failsAt("PixelFilter \"box\" \"float xradius\" 0", "e.pbrt:1:19", "must be > 0"));
    EXPECT_TRUE(failsAt("PixelFilter \"gaussian\" \"float sigma\" -1", "e.pbrt:1:24", "must be > 0"));
    EXPECT_TRUE(failsAt("PixelFilter \"box\" \"float sigma\" 1", "e.pbrt:1:19", "unknown parameter \"sigma\" for PixelFilter \"box\""));
}

// --- Attributes and Include ----------------------------------------------------------------------

TEST(ParserErrors, UnmatchedAttributeEnd) {
    EXPECT_TRUE(failsAt(W + "AttributeBegin\nAttributeEnd\n  AttributeEnd", "e.pbrt:4:3",
                        "AttributeEnd without a matching AttributeBegin"));
}

TEST(ParserErrors, UnclosedAttributeBegin) {
    EXPECT_TRUE(failsAt(W + "AttributeBegin\n AttributeBegin\n AttributeEnd\n", "e.pbrt:2:1",
                        "AttributeBegin has no matching AttributeEnd"));
}

TEST(ParserErrors, IncludeMissingFile) {
    EXPECT_TRUE(failsAt("Film \"rgb\"\n  Include \"does/not/exist.pbrt\"", "e.pbrt:2:3",
                        "cannot read included file \"does/not/exist.pbrt\""));
}

TEST(ParserErrors, IncludeNeedsFileName) {
    EXPECT_TRUE(failsAt("Include WorldBegin", "e.pbrt:1:9", "Include needs a file name"));
}

TEST(ParserErrors, IncludeCycleStops) {
    const std::string dir = std::string(KETTLE_TEST_DATA_DIR) + "/scenes";
    const std::string cycle = dir + "/include_cycle.pbrt";
    try {
        parseSceneFile(cycle);
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().str(), cycle + ":2:1");
        EXPECT_NE(e.message().find("nested more than 32 deep"), std::string::npos) << e.what();
    }
}

TEST(ParserErrors, ErrorsInIncludedFilesNameThatFile) {
    std::filesystem::path d = std::filesystem::path(::testing::TempDir()) / "kettle_errors_include";
    std::filesystem::create_directories(d);
    std::ofstream(d / "bad.pbrt") << "# bad\n  Shape \"sphere\" \"float radius\" -1\n";
    try {
        parseSceneString("WorldBegin\nInclude \"bad.pbrt\"\n", "main.pbrt", d.string());
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().str(), (d / "bad.pbrt").string() + ":2:18");
    }
}

TEST(ParserErrors, MissingSceneFile) {
    try {
        parseSceneFile("/nonexistent/scene.pbrt");
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().str(), "/nonexistent/scene.pbrt");
        EXPECT_NE(e.message().find("cannot read scene file"), std::string::npos);
    }
}

// --- Materials -----------------------------------------------------------------------------------

TEST(ParserErrors, MaterialTypes) {
    EXPECT_TRUE(failsAt(W + "Material \"plastic\"", "e.pbrt:2:10",
                        "unknown material \"plastic\" (supported: diffuse, conductor, dielectric, interface, glint)"));
    EXPECT_TRUE(failsAt(W + "Material \"thindielectric\" \"float eta\" 1.5", "e.pbrt:2:10",
                        "unsupported material \"thindielectric\""));
}

TEST(ParserErrors, MaterialUnknownParameter) {
    // The brief's example.
    EXPECT_TRUE(failsAt(W + "Material \"conductor\" \"float roughness\" 0.1\n                   \"float roughnes\" 0.2",
                        "e.pbrt:3:20", "unknown parameter \"roughnes\" for Material \"conductor\""));
}

TEST(ParserErrors, NormalMapOnlyWhereSupported) {
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"string normalmap\" \"n.png\"", "e.pbrt:2:23",
                        "normal maps are supported on diffuse, conductor and glint materials"));
    // Where it is supported, the file is read (at the value): a missing one is the error.
    EXPECT_TRUE(failsAt(W + "Material \"conductor\" \"string normalmap\" \"n.png\"", "e.pbrt:2:41",
                        "cannot read image \"n.png\": no such file"));
}

TEST(ParserErrors, TextureOnlyForDiffuseReflectance) {
    EXPECT_TRUE(failsAt(W + "Material \"conductor\" \"texture reflectance\" \"checks\"", "e.pbrt:2:22",
                        "textures are only supported for diffuse reflectance (parameter \"reflectance\" of Material \"conductor\")"));
    EXPECT_TRUE(failsAt(W + "Material \"diffuse\" \"texture roughness\" \"checks\"", "e.pbrt:2:20",
                        "textures are only supported for diffuse reflectance"));
    EXPECT_TRUE(failsAt(W + "MakeNamedMaterial \"m\" \"string type\" \"dielectric\" \"texture eta\" \"t\"", "e.pbrt:2:50",
                        "textures are only supported for diffuse reflectance"));
}

TEST(ParserErrors, UndefinedTexture) {
    // Located at the name; reported once the whole file is read (it may be defined later).
    EXPECT_TRUE(failsAt(W + "Material \"diffuse\" \"texture reflectance\" \"checks\"\nShape \"sphere\"", "e.pbrt:2:42",
                        "undefined texture \"checks\""));
}

TEST(ParserErrors, DielectricEtaMustBeAPositiveFloat) {
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"spectrum eta\" \"glass-BK7\"", "e.pbrt:2:23",
                        "parameter \"eta\" of Material \"dielectric\" is spectrum: kettle renders RGB and needs a float eta"));
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"rgb eta\" [1.5 1.5 1.5]", "e.pbrt:2:23", "is rgb: kettle renders RGB"));
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"float eta\" 0", "e.pbrt:2:23", "must be > 0"));
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"float eta\" -1.5", "e.pbrt:2:23", "must be > 0"));
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"float eta\" 1e-60", "e.pbrt:2:23", "must be > 0"));  // 0 as float
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"float eta\" [1.5 1.6]", "e.pbrt:2:23", "takes 1 value, got 2"));
}

TEST(ParserErrors, DielectricRoughnessChecks) {
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"float roughness\" -1", "e.pbrt:2:23", "must be >= 0"));
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"float uroughness\" 0.1 \"float vroughness\" 0.1 \"float roughness\" 0.1",
                        "e.pbrt:2:69", "uroughness and vroughness override it"));
    EXPECT_TRUE(failsAt(W + "Material \"dielectric\" \"rgb reflectance\" [1 1 1]", "e.pbrt:2:23",
                        "unknown parameter \"reflectance\" for Material \"dielectric\""));
}

TEST(ParserErrors, InterfaceTakesNoParameters) {
    EXPECT_TRUE(failsAt(W + "Material \"interface\" \"float eta\" 1", "e.pbrt:2:22",
                        "unknown parameter \"eta\" for Material \"interface\""));
}

TEST(ParserErrors, ConductorReflectanceAndEta) {
    EXPECT_TRUE(failsAt(W + "Material \"conductor\" \"spectrum eta\" \"metal-Au-eta\" \"rgb reflectance\" [0.5 0.5 0.5]",
                        "e.pbrt:2:52", "give either reflectance or eta and k, not both"));
    EXPECT_TRUE(failsAt(W + "Material \"conductor\" \"rgb reflectance\" [0.5 0.5 0.5] \"rgb k\" [1 1 1]", "e.pbrt:2:22",
                        "not both"));
}

TEST(ParserErrors, ConductorNegativeRoughness) {
    EXPECT_TRUE(failsAt(W + "Material \"conductor\" \"float vroughness\" -0.1", "e.pbrt:2:22", "must be >= 0"));
}

TEST(ParserErrors, ConductorRoughnessOverridden) {
    EXPECT_TRUE(failsAt(W + "Material \"conductor\" \"float uroughness\" 0.1 \"float vroughness\" 0.1 \"float roughness\" 0.1",
                        "e.pbrt:2:68", "uroughness and vroughness override it"));
}

TEST(ParserErrors, DiffuseReflectanceAboveOne) {
    EXPECT_TRUE(failsAt(W + "Material \"diffuse\" \"rgb reflectance\" [1 2 1]", "e.pbrt:2:41", "has a value > 1"));
}

TEST(ParserErrors, UnknownNamedSpectrum) {
    EXPECT_TRUE(failsAt(W + "Material \"conductor\" \"spectrum eta\" \"metal-Zn-eta\"", "e.pbrt:2:37",
                        "unknown named spectrum \"metal-Zn-eta\""));
}

TEST(ParserErrors, MakeNamedMaterialNeedsType) {
    EXPECT_TRUE(failsAt(W + "MakeNamedMaterial \"m\" \"rgb reflectance\" [1 1 1]", "e.pbrt:2:19",
                        "needs a \"string type\" parameter"));
}

TEST(ParserErrors, MakeNamedMaterialUnknownTypeAtTypeValue) {
    EXPECT_TRUE(failsAt(W + "MakeNamedMaterial \"m\" \"string type\" \"glass\"", "e.pbrt:2:37", "unknown material \"glass\""));
}

TEST(ParserErrors, MakeNamedMaterialRedefined) {
    EXPECT_TRUE(failsAt(W + "MakeNamedMaterial \"m\" \"string type\" \"diffuse\"\nMakeNamedMaterial \"m\" \"string type\" \"diffuse\"",
                        "e.pbrt:3:19", "named material \"m\" is already defined at e.pbrt:2:19"));
}

TEST(ParserErrors, NamedMaterialUndefined) {
    EXPECT_TRUE(failsAt(W + "NamedMaterial \"nope\"\nShape \"sphere\"", "e.pbrt:2:15", "undefined named material \"nope\""));
}

// --- Shapes --------------------------------------------------------------------------------------

TEST(ParserErrors, ShapeTypes) {
    EXPECT_TRUE(failsAt(W + "Shape \"disk\"", "e.pbrt:2:7", "unsupported shape \"disk\""));
    EXPECT_TRUE(failsAt(W + "Shape \"cube\"", "e.pbrt:2:7", "unknown shape \"cube\" (supported: trianglemesh, plymesh, sphere)"));
}

TEST(ParserErrors, TriangleMeshNeedsP) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"integer indices\" [0 1 2]", "e.pbrt:2:1", "needs a \"point3 P\""));
}

TEST(ParserErrors, TriangleMeshIndicesRequiredBeyondThreeVertices) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0]", "e.pbrt:2:22",
                        "may be omitted only for exactly 3 vertices"));
}

TEST(ParserErrors, TriangleMeshIndexCount) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0] \"integer indices\" [0 1 2 0]",
                        "e.pbrt:2:53", "needs a multiple of 3 values, got 4"));
}

TEST(ParserErrors, TriangleMeshIndexOutOfRange) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0]\n\"integer indices\" [0 1 3]",
                        "e.pbrt:3:24", "index 3 in \"indices\" is out of range: the mesh has 3 vertices"));
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0]\n\"integer indices\" [0 -1 2]",
                        "e.pbrt:3:22", "index -1"));
}

TEST(ParserErrors, TriangleMeshIndicesWrongType) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0] \"float indices\" [0 1 2]",
                        "e.pbrt:2:53", "must be integer, got float"));
}

TEST(ParserErrors, TriangleMeshNormalCount) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0] \"normal N\" [0 0 1]",
                        "e.pbrt:2:53", "has 1 normals but \"P\" has 3 points"));
}

TEST(ParserErrors, TriangleMeshUvCount) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0] \"point2 uv\" [0 0 1 1]",
                        "e.pbrt:2:53", "has 2 uvs but \"P\" has 3 points"));
}

TEST(ParserErrors, TriangleMeshZeroNormal) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0]\n\"normal N\" [0 0 1 0 0 0 0 0 1]",
                        "e.pbrt:3:19", "normal 1 in \"N\" has zero length"));
}

TEST(ParserErrors, TriangleMeshUnknownParameter) {
    EXPECT_TRUE(failsAt(W + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0] \"vector3 S\" [1 0 0 1 0 0 1 0 0]",
                        "e.pbrt:2:53", "unknown parameter \"S\" for Shape \"trianglemesh\""));
}

TEST(ParserErrors, PlyMeshNeedsFilename) {
    EXPECT_TRUE(failsAt(W + "Shape \"plymesh\"", "e.pbrt:2:1", "needs a \"string filename\""));
}

TEST(ParserErrors, PlyMeshMissingFileReportedAtShape) {
    EXPECT_TRUE(failsAt(W + " Shape \"plymesh\" \"string filename\" \"missing.ply\"", "e.pbrt:2:2",
                        "cannot read PLY file \"missing.ply\""));
}

TEST(ParserErrors, SphereRadius) {
    EXPECT_TRUE(failsAt(W + "Shape \"sphere\" \"float radius\" 0", "e.pbrt:2:16", "must be > 0"));
}

TEST(ParserErrors, PartialSphereRejected) {
    EXPECT_TRUE(failsAt(W + "Shape \"sphere\" \"float zmax\" 0.5", "e.pbrt:2:16", "partial spheres are not supported"));
}

TEST(ParserErrors, SingularShapeTransform) {
    EXPECT_TRUE(failsAt(W + "Scale 1 0 1\nShape \"sphere\"", "e.pbrt:3:1", "the current transform is singular"));
}

TEST(ParserErrors, ShapeTransformOverflow) {
    EXPECT_TRUE(failsAt(W + "Scale 1e30 1e30 1e30\nShape \"trianglemesh\" \"point3 P\" [1e30 0 0 0 1 0 0 0 1]",
                        "e.pbrt:3:1", "not finite"));
}

// --- Lights --------------------------------------------------------------------------------------

TEST(ParserErrors, LightTypes) {
    EXPECT_TRUE(failsAt(W + "LightSource \"spot\"", "e.pbrt:2:13", "unsupported light \"spot\""));
    EXPECT_TRUE(failsAt(W + "LightSource \"sun\"", "e.pbrt:2:13", "unknown light \"sun\" (supported: point, distant, infinite)"));
}

TEST(ParserErrors, InfiniteLightImageMissing) {
    EXPECT_TRUE(failsAt(W + "  LightSource \"infinite\" \"string filename\" \"sky.exr\"", "e.pbrt:2:3",
                        "cannot read image \"sky.exr\": no such file"));
}

TEST(ParserErrors, AreaLight) {
    const std::string A = "AreaLightSource \"diffuse\" ";
    EXPECT_TRUE(failsAt(W + "AreaLightSource \"spot\"", "e.pbrt:2:17", "unknown area light \"spot\" (supported: diffuse)"));
    EXPECT_TRUE(failsAt(W + A + "\"float power\" 10", "e.pbrt:2:27",
                        "unsupported parameter \"power\" of AreaLightSource \"diffuse\" (give L and scale)"));
    EXPECT_TRUE(failsAt(W + A + "\"string filename\" \"e.png\"", "e.pbrt:2:27",
                        "unsupported parameter \"filename\" of AreaLightSource \"diffuse\""));
    EXPECT_TRUE(failsAt(W + A + "\"rgb L\" [1 -1 1]", "e.pbrt:2:38", "negative value"));
    EXPECT_TRUE(failsAt(W + A + "\"float scale\" -1", "e.pbrt:2:27", "must be >= 0"));
    EXPECT_TRUE(failsAt(W + A + "\"float twosided\" 1", "e.pbrt:2:27", "must be bool, got float"));
    EXPECT_TRUE(failsAt(W + A + "\"rgb Le\" [1 1 1]", "e.pbrt:2:27", "unknown parameter \"Le\" for AreaLightSource \"diffuse\""));
    EXPECT_TRUE(failsAt(W + " " + A + "\"rgb L\" [1e30 1 1] \"float scale\" 1e30", "e.pbrt:2:2", "emission is not finite"));
    EXPECT_TRUE(failsAt("AreaLightSource \"diffuse\"", "e.pbrt:1:1", "only allowed after WorldBegin"));
    EXPECT_TRUE(failsAt("ReverseOrientation", "e.pbrt:1:1", "only allowed after WorldBegin"));
    EXPECT_TRUE(failsAt(W + "ReverseOrientation \"x\"", "e.pbrt:2:20", "expected a directive, got string \"x\""));
}

TEST(ParserErrors, LightPowerMustBePositive) {
    EXPECT_TRUE(failsAt(W + "LightSource \"point\" \"float power\" 0", "e.pbrt:2:21", "must be > 0"));
}

TEST(ParserErrors, LightPowerNeedsLuminance) {
    EXPECT_TRUE(failsAt(W + "LightSource \"point\" \"rgb I\" [0 0 0] \"float power\" 10", "e.pbrt:2:37",
                        "zero luminance"));
    EXPECT_TRUE(failsAt(W + "LightSource \"infinite\" \"rgb L\" [0 0 0] \"float illuminance\" 10", "e.pbrt:2:40",
                        "zero luminance"));
}

TEST(ParserErrors, LightNegativeScale) {
    EXPECT_TRUE(failsAt(W + "LightSource \"distant\" \"float scale\" -2", "e.pbrt:2:23", "must be >= 0"));
}

TEST(ParserErrors, LightNegativeColour) {
    EXPECT_TRUE(failsAt(W + "LightSource \"point\" \"rgb I\" [1 -1 1]", "e.pbrt:2:32", "negative value"));
}

TEST(ParserErrors, DistantLightDegenerateDirection) {
    EXPECT_TRUE(failsAt(W + "LightSource \"distant\" \"point3 from\" [1 1 1] \"point3 to\" [1 1 1]", "e.pbrt:2:1",
                        "direction (from - to) is degenerate"));
}

TEST(ParserErrors, LightEmissionOverflow) {
    EXPECT_TRUE(failsAt(W + "LightSource \"point\" \"rgb I\" [3e38 3e38 3e38] \"float scale\" 1e10", "e.pbrt:2:1",
                        "emission is not finite"));
}

TEST(ParserErrors, LightUnknownParameter) {
    EXPECT_TRUE(failsAt(W + "LightSource \"point\" \"rgb L\" [1 1 1]", "e.pbrt:2:21",
                        "unknown parameter \"L\" for LightSource \"point\""));
}

// --- Robustness ----------------------------------------------------------------------------------

// Every prefix and many random corruptions of a valid scene either parse or throw SceneError:
// no other exception, no crash (and, in the sanitizer build, no undefined behaviour).
TEST(ParserErrors, SurvivesTruncationAndCorruption) {
    const std::string scene =
        "LookAt 0 1 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
        "Film \"rgb\" \"integer xresolution\" 64 \"string filename\" \"x.exr\"\n"
        "Sampler \"stratified\" \"integer xsamples\" 2\nPixelFilter \"box\"\n"
        "WorldBegin\nLightSource \"point\" \"blackbody I\" 3000 \"float power\" 10\n"
        "LightSource \"distant\" \"rgb L\" [1 1 1] \"float illuminance\" 3\n"
        "MakeNamedMaterial \"g\" \"string type\" \"conductor\" \"spectrum eta\" \"metal-Au-eta\"\n"
        "AttributeBegin\nNamedMaterial \"g\"\nRotate 30 0 1 0\nScale 1 -1 1\n"
        "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] \"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n"
        "  \"normal N\" [0 0 1 0 0 1 0 0 1 0 0 1] \"point2 uv\" [0 0 1 0 1 1 0 1]\nAttributeEnd\n"
        "Material \"conductor\" \"rgb reflectance\" [0.9 0.5 0.2] \"float uroughness\" 0.1\n"
        "ConcatTransform [2 0 0 0 0 2 0 0 0 0 2 0 1 2 3 1]\n"
        "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]\n";
    ASSERT_NO_THROW(parseSceneString(scene, "ok.pbrt"));
    auto attempt = [](const std::string& text) {
        try {
            parseSceneString(text, "f.pbrt", "/nonexistent");
        } catch (const SceneError&) {
        }
    };
    for (size_t n = 0; n < scene.size(); ++n) attempt(scene.substr(0, n));
    std::mt19937 rng(2024);
    const char* alphabet = " \n\"[]#\\0123456789.-+eE";
    for (int trial = 0; trial < 3000; ++trial) {
        std::string s = scene;
        int edits = 1 + int(rng() % 3);
        for (int k = 0; k < edits; ++k) {
            size_t at = rng() % s.size();
            switch (rng() % 3) {
            case 0: s[at] = alphabet[rng() % std::strlen(alphabet)]; break;
            case 1: s.erase(at, 1 + rng() % 8); break;
            default: s.insert(at, s.substr(rng() % s.size(), 1 + rng() % 12)); break;
            }
            if (s.empty()) s = " ";
        }
        attempt(s);
    }
}

}  // namespace
}  // namespace kettle
