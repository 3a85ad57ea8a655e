// `kettle bench-glints`: what the glint P-NDF query (glints/glint_ndf.cl) costs and how accurate
// it is in float, as tables on stdout and CSV + PNG charts in --out-dir:
//   cost:      queries/s and elements per query against map resolution (512^2 .. 4096^2, brushed
//              and scratched) and against footprint size (0.5 .. 16 texels); device bytes per
//              texel of the glint arrays.
//   stability: relative error of the float kernel, and of a naive float form of the element term
//              (kernels/bench_glints.cl), against double precision over sigma_r x footprint x view
//              angle on a brushed map, including footprint centres near 1e6 texels (tiling).
// Timings are only meaningful on a quiet machine.
#pragma once

#include <string>

namespace kettle {

struct BenchGlintsArgs {
    std::string what = "all";            // "cost", "stability" or "all"
    std::string device;                  // OpenCL device, as ocl::selectDevice takes it
    std::string outDir = "docs/glints";  // CSV tables and PNG charts; created if missing
    bool quick = false;                  // smoke run (about a minute): fewer sizes, cells, points
    int threads = 0;                     // host threads for the double references (0: hardware)
};

// Returns 0; 1 (with a message on stderr) for a bad --what.
int runBenchGlints(const BenchGlintsArgs& args);

}  // namespace kettle
