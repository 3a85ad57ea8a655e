// One OpenCL context for the whole device test binary (kernel builds are cached per context).
// The device is the default choice, or KETTLE_DEVICE.
#pragma once

#include "cl/runtime.h"

#include <cstdlib>
#include <memory>

namespace kettle::test {

inline ocl::Context& deviceContext() {
    static std::unique_ptr<ocl::Context> ctx = [] {
        const char* choice = std::getenv("KETTLE_DEVICE");
        return std::make_unique<ocl::Context>(ocl::selectDevice(choice ? choice : ""));
    }();
    return *ctx;
}

}  // namespace kettle::test
