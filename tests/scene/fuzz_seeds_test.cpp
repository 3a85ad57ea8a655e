// The fuzzers' own seeds (tests/fuzz/seeds) must be valid input, or the fuzzers start from error
// paths only.
#include "scene/ply.h"
#include "scene/scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace kettle {
namespace {

namespace fs = std::filesystem;
const fs::path kSeeds = fs::path(KETTLE_TEST_DATA_DIR) / ".." / "fuzz" / "seeds";

std::string readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

TEST(FuzzSeeds, ScenesParseInTheHarnessDirectory) {
    int n = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(kSeeds / "scene")) {
        // The scene harness resolves relative paths in tests/data/scenes.
        Scene s = parseSceneString(readAll(e.path()), e.path().filename().string(),
                                   std::string(KETTLE_TEST_DATA_DIR) + "/scenes");
        EXPECT_FALSE(s.meshes.empty()) << e.path();
        ++n;
    }
    EXPECT_GE(n, 1);
}

TEST(FuzzSeeds, PlysRead) {
    int n = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(kSeeds / "ply")) {
        SceneMesh m = readPlyData(readAll(e.path()), e.path().filename().string());
        EXPECT_FALSE(m.indices.empty()) << e.path();
        ++n;
    }
    EXPECT_GE(n, 3);
}

}  // namespace
}  // namespace kettle
