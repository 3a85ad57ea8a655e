// One OpenCL context for the whole device test binary (kernel builds are cached per context).
// The device is the default choice, or KETTLE_DEVICE; it is named once on stderr, so a run with
// KETTLE_DEVICE shows which device the results are for.
#pragma once

#include "cl/runtime.h"

#include <cstdio>
#include <cstdlib>
#include <memory>

namespace kettle::test {

inline ocl::Context& deviceContext() {
    static std::unique_ptr<ocl::Context> ctx = [] {
        const char* choice = std::getenv("KETTLE_DEVICE");
        ocl::DeviceInfo d = ocl::selectDevice(choice ? choice : "");
        std::fprintf(stderr, "device tests on [%d] %s / %s\n", d.index, d.platformName.c_str(), d.deviceName.c_str());
        return std::make_unique<ocl::Context>(d);
    }();
    return *ctx;
}

}  // namespace kettle::test
