// `kettle bench-bvh`: the same primary and one-bounce diffuse rays through one mesh, traced by
// the BVH kernel (trace_closest) and by Embree's rtcIntersect1 on the same cores; prints both
// rays/s, their ratio, and how often the two agree.
#pragma once

#include <string>

namespace kettle {

struct BenchBvhArgs {
    std::string meshPath;  // empty: the generated knot mesh
    int resolution = 512;
    int threads = 0;       // 0: hardware threads
    int repeat = 7;  // best of: fewer let background noise through (seen: Embree 33% slow in one of 3)
    std::string device;
};

int runBenchBvh(const BenchBvhArgs& args);

}  // namespace kettle
