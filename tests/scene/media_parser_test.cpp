// MakeNamedMedium and MediumInterface: pbrt-v4's meanings (defaults, scale, the camera's medium,
// inside/outside per shape, the uniformgrid's cell-centred voxels) and every bad input with its
// file:line:col.
#include "scene/scene.h"

#include <gtest/gtest.h>

#include "scene_error_matchers.h"

#include <glm/glm.hpp>

#include <string>

namespace kettle {
namespace {

::testing::AssertionResult failsAt(const std::string& text, const std::string& where, const std::string& part) {
    return test::throwsSceneErrorAt([&] { parseSceneString(text, "e.pbrt"); }, where, part);
}

const std::string kFog = "MakeNamedMedium \"fog\" \"string type\" \"homogeneous\" ";

TEST(MediaParser, HomogeneousDefaultsScaleAndG) {
    Scene s = parseSceneString(kFog + "\"float scale\" 2 \"rgb sigma_s\" [0.1 0.2 0.3] \"float g\" 0.7\n"
                               "MakeNamedMedium \"plain\" \"string type\" \"homogeneous\"\nWorldBegin\n",
                               "m.pbrt");
    ASSERT_EQ(s.media.size(), 2u);
    const SceneMedium& m = s.media[0];
    EXPECT_EQ(m.type, SceneMedium::Type::Homogeneous);
    EXPECT_EQ(m.name, "fog");
    EXPECT_FLOAT_EQ(m.sigmaS.y, 0.4f);
    EXPECT_FLOAT_EQ(m.sigmaA.x, 2.0f);  // pbrt-v4's default sigma_a = 1, times scale
    EXPECT_FLOAT_EQ(m.g, 0.7f);
    EXPECT_FLOAT_EQ(s.media[1].sigmaS.z, 1.0f);
    EXPECT_EQ(s.cameraMedium, -1);
}

TEST(MediaParser, InterfaceSetsCameraAndShapeMedia) {
    Scene s = parseSceneString(kFog + "\nMakeNamedMedium \"tea\" \"string type\" \"homogeneous\"\n"
                               "MediumInterface \"\" \"fog\"\nCamera \"perspective\"\nWorldBegin\n"
                               "AttributeBegin\nMediumInterface \"tea\" \"fog\"\nShape \"sphere\"\nAttributeEnd\n"
                               "Shape \"sphere\"\n"
                               "MediumInterface \"tea\"\nShape \"sphere\"\n",
                               "m.pbrt");
    EXPECT_EQ(s.cameraMedium, 0);
    ASSERT_EQ(s.meshes.size(), 3u);
    EXPECT_EQ(s.meshes[0].mediumInside, 1);
    EXPECT_EQ(s.meshes[0].mediumOutside, 0);
    EXPECT_EQ(s.meshes[1].mediumInside, -1);  // restored by AttributeEnd: "" = vacuum
    EXPECT_EQ(s.meshes[1].mediumOutside, 0);
    EXPECT_EQ(s.meshes[2].mediumInside, 1);   // one name: both sides
    EXPECT_EQ(s.meshes[2].mediumOutside, 1);
    EXPECT_TRUE(s.integrator.volumetric);
}

TEST(MediaParser, UniformGridIsCellCentredInItsBox) {
    Scene s = parseSceneString("Translate 10 0 0\nMakeNamedMedium \"g\" \"string type\" \"uniformgrid\" "
                               "\"integer nx\" 4 \"integer ny\" 2 \"integer nz\" 1 \"point3 p0\" [0 0 0] \"point3 p1\" [2 1 1] "
                               "\"float density\" [0 1 2 3 4 5 6 7]\nWorldBegin\n",
                               "g.pbrt");
    ASSERT_EQ(s.media.size(), 1u);
    const SceneMedium& m = s.media[0];
    EXPECT_EQ(m.type, SceneMedium::Type::Grid);
    EXPECT_EQ(m.nx, 4);
    EXPECT_EQ(m.ny, 2);
    EXPECT_EQ(m.nz, 1);
    EXPECT_FLOAT_EQ(m.density[5], 5.0f);
    // Sample (i, j, k) sits at p0 + (i + 1/2, j + 1/2, k + 1/2) (p1 - p0) / n, moved by the CTM.
    glm::vec4 g = m.gridFromWorld * glm::vec4(10.0f + 0.25f, 0.25f, 0.5f, 1.0f);
    EXPECT_NEAR(g.x, 0.0f, 1e-5f);
    EXPECT_NEAR(g.y, 0.0f, 1e-5f);
    EXPECT_NEAR(g.z, 0.0f, 1e-5f);
    g = m.gridFromWorld * glm::vec4(10.0f + 1.75f, 0.75f, 0.5f, 1.0f);
    EXPECT_NEAR(g.x, 3.0f, 1e-5f);
    EXPECT_NEAR(g.y, 1.0f, 1e-5f);
    EXPECT_EQ(m.gridLo, glm::vec3(-0.5f));          // the box [p0, p1]
    EXPECT_EQ(m.gridHi, glm::vec3(3.5f, 1.5f, 0.5f));
}

TEST(MediaParser, NegativeDensitiesAreClampedWithAWarning) {
    Scene s = parseSceneString("MakeNamedMedium \"g\" \"string type\" \"uniformgrid\" \"integer nx\" 3 "
                               "\"float density\" [1 -2 -0.5]\nWorldBegin\n",
                               "g.pbrt");
    EXPECT_EQ(s.media[0].density[1], 0.0f);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("g.pbrt:1:35: medium \"g\" has 2 negative densities"), std::string::npos) << s.warnings[0];
}

TEST(MediaParser, PathIntegratorWarnsThatItIgnoresMedia) {
    Scene s = parseSceneString("Integrator \"path\"\n" + kFog + "\nWorldBegin\n", "p.pbrt");
    EXPECT_FALSE(s.integrator.volumetric);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("p.pbrt:1:12: Integrator \"path\" ignores the scene's media"), std::string::npos);
}

TEST(MediaParser, GridFileIsReadWithItsTransform) {
    Scene s = parseSceneString("Scale 2 2 2\nMakeNamedMedium \"plume\" \"string type\" \"nanovdb\" "
                               "\"string filename\" \"plume-64.vdb\"\nWorldBegin\n",
                               "p.pbrt", KETTLE_TEST_DATA_DIR "/../../data/volumes");
    ASSERT_EQ(s.media.size(), 1u);
    const SceneMedium& m = s.media[0];
    EXPECT_EQ(m.type, SceneMedium::Type::Grid);
    EXPECT_GT(m.nx * m.ny * m.nz, 1000);
    EXPECT_EQ(m.gridLo, glm::vec3(-1.0f));
    EXPECT_EQ(m.gridHi, glm::vec3(m.nx, m.ny, m.nz));
    float maxDensity = 0.0f;
    for (float d : m.density) maxDensity = std::max(maxDensity, d);
    EXPECT_GT(maxDensity, 0.0f);
}

TEST(MediaParser, BadMediaNameFileLineAndWhat) {
    const std::string W = "WorldBegin\n";
    EXPECT_TRUE(failsAt("MakeNamedMedium \"m\" \"string type\" \"fog\"", "e.pbrt:1:35", "unknown medium type \"fog\""));
    EXPECT_TRUE(failsAt("MakeNamedMedium \"m\" \"string type\" \"rgbgrid\"", "e.pbrt:1:35", "unsupported medium type"));
    EXPECT_TRUE(failsAt("MakeNamedMedium \"m\" \"float g\" 0", "e.pbrt:1:17", "needs a \"string type\""));
    EXPECT_TRUE(failsAt("MakeNamedMedium \"\" \"string type\" \"homogeneous\"", "e.pbrt:1:17", "needs a name"));
    EXPECT_TRUE(failsAt(kFog + "\n" + kFog, "e.pbrt:2:17", "defined twice (first at e.pbrt:1:37)"));
    EXPECT_TRUE(failsAt(kFog + "\"float g\" 1", "e.pbrt:1:51", "must be in (-1, 1)"));
    EXPECT_TRUE(failsAt(kFog + "\"float g\" -1.5", "e.pbrt:1:51", "must be in (-1, 1)"));
    EXPECT_TRUE(failsAt(kFog + "\"float scale\" -1", "e.pbrt:1:51", "must be >= 0"));
    EXPECT_TRUE(failsAt(kFog + "\"rgb sigma_a\" [1 -1 0]", "e.pbrt:1:68", "negative value"));
    EXPECT_TRUE(failsAt(kFog + "\"rgb Le\" [1 1 1]", "e.pbrt:1:51", "emitting media are not supported"));
    EXPECT_TRUE(failsAt(kFog + "\"float sigma\" 1", "e.pbrt:1:51", "unknown parameter \"sigma\""));
    EXPECT_TRUE(failsAt(W + "MediumInterface \"nowhere\"", "e.pbrt:2:17", "undefined medium \"nowhere\""));
    EXPECT_TRUE(failsAt(W + "MediumInterface", "e.pbrt:2:1", "needs the inside medium's name"));
    const std::string grid = "MakeNamedMedium \"g\" \"string type\" \"uniformgrid\" ";
    EXPECT_TRUE(failsAt(grid + "\"integer nx\" 2 \"float density\" [1 2 3]", "e.pbrt:1:64", "has 3 values but nx * ny * nz = 2"));
    EXPECT_TRUE(failsAt(grid + "\"integer nx\" 0 \"float density\" [1]", "e.pbrt:1:49", "must be >= 1"));
    EXPECT_TRUE(failsAt(grid + "\"integer nx\" 2", "e.pbrt:1:35", "needs a \"float density\""));
    EXPECT_TRUE(failsAt(grid + "\"float density\" [0]", "e.pbrt:1:35", "is empty: every density is 0"));
    EXPECT_TRUE(failsAt(grid + "\"integer nx\" 100000 \"integer ny\" 100000 \"float density\" [1]", "e.pbrt:1:35",
                        "100000x100000x1 voxels; kettle takes at most"));
    // A product that wraps around 2^64 to 1024 (found in review: it parsed, then the kernel read
    // far outside the buffer).
    EXPECT_TRUE(failsAt(grid + "\"integer nx\" 9110917 \"integer ny\" 1977232205 \"integer nz\" 1024 \"float density\" [1]",
                        "e.pbrt:1:35", "9110917x1977232205x1024 voxels; kettle takes at most"));
    EXPECT_TRUE(failsAt(grid + "\"float density\" [1] \"point3 p1\" [0 1 1]", "e.pbrt:1:35", "the grid's box is empty"));
    const std::string vdb = "MakeNamedMedium \"v\" \"string type\" \"nanovdb\" ";
    EXPECT_TRUE(failsAt(vdb, "e.pbrt:1:35", "needs a \"string filename\""));
    EXPECT_TRUE(failsAt(vdb + "\"string filename\" \"missing.vdb\"", "e.pbrt:1:45", "missing.vdb"));
}

}  // namespace
}  // namespace kettle
