// The small members of scene.h: SourceLoc::str, SceneError, Scene::triangleCount.
#include "scene/scene.h"

#include <gtest/gtest.h>

namespace kettle {
namespace {

TEST(SourceLoc, Str) {
    EXPECT_EQ((SourceLoc{"a.pbrt", 12, 20}).str(), "a.pbrt:12:20");
    EXPECT_EQ((SourceLoc{"a.pbrt", 12, 0}).str(), "a.pbrt:12");
    EXPECT_EQ((SourceLoc{"a.pbrt", 0, 0}).str(), "a.pbrt");
    EXPECT_EQ((SourceLoc{"a.pbrt", 0, 5}).str(), "a.pbrt");  // a column without a line means nothing
}

TEST(SceneError, WhatIsLocationThenMessage) {
    SceneError e(SourceLoc{"scene.pbrt", 3, 7}, "something is wrong");
    EXPECT_EQ(std::string(e.what()), "scene.pbrt:3:7: something is wrong");
    EXPECT_EQ(e.message(), "something is wrong");
    EXPECT_EQ(e.loc().line, 3);
    const std::runtime_error& base = e;  // catchable as a runtime_error
    EXPECT_EQ(std::string(base.what()), "scene.pbrt:3:7: something is wrong");
}

TEST(Scene, TriangleCount) {
    Scene s;
    EXPECT_EQ(s.triangleCount(), 0u);
    s.meshes.resize(2);
    s.meshes[0].indices = {0, 1, 2, 0, 2, 3};
    s.meshes[1].indices = {0, 1, 2};
    EXPECT_EQ(s.triangleCount(), 3u);
}

}  // namespace
}  // namespace kettle
