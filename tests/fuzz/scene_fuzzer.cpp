// libFuzzer harness: the pbrt-v4 scene parser on arbitrary text. A SceneError is the expected
// answer to bad input; anything else that escapes (another exception, a sanitizer report, a
// hang) is a bug.
#include "scene/scene.h"

#include <cstddef>
#include <cstdint>
#include <string>

#ifndef KETTLE_FUZZ_SCENE_DIR
#define KETTLE_FUZZ_SCENE_DIR "."
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // Relative paths resolve in tests/data/scenes, so the seeds' Include, plymesh and image
    // references reach real files and the fuzzer explores past them.
    try {
        kettle::parseSceneString(std::string(reinterpret_cast<const char*>(data), size), "fuzz.pbrt",
                                 KETTLE_FUZZ_SCENE_DIR);
    } catch (const kettle::SceneError&) {
    }
    return 0;
}
