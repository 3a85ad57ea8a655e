// libFuzzer harness: the PLY reader (ascii and binary) on arbitrary bytes. A SceneError is the
// expected answer to bad input; anything else is a bug.
#include "scene/ply.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        kettle::readPlyData(std::string(reinterpret_cast<const char*>(data), size), "fuzz.ply");
    } catch (const kettle::SceneError&) {
    }
    return 0;
}
