// The OpenCL sources under src/cl/, embedded at build time by cmake/embed_kernels.cmake.
#pragma once

#include <vector>

namespace kettle {

struct EmbeddedSource {
    const char* path;  // relative to src/cl/, e.g. "accel/bvh.cl"
    const char* text;
};

const std::vector<EmbeddedSource>& embeddedSources();

}  // namespace kettle
