// The OpenCL runtime layer: which device a --device choice picks (on made-up device lists, so
// every rule is tested whatever is installed), how a failed kernel build is reported (on PoCL's
// and Intel's log formats), and the work-group size a kernel launch uses (on the test device).
#include "device_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

namespace kettle {
namespace {

cl_platform_id fakePlatform(uintptr_t n) { return reinterpret_cast<cl_platform_id>(n); }

ocl::DeviceInfo fakeDevice(int index, uintptr_t platform, std::string platformName, std::string platformVendor,
                           std::string suffix, std::string deviceName, std::string deviceVendor, std::string type) {
    ocl::DeviceInfo d;
    d.index = index;
    d.platform = fakePlatform(platform);
    d.platformName = std::move(platformName);
    d.platformVendor = std::move(platformVendor);
    d.platformSuffix = std::move(suffix);
    d.deviceName = std::move(deviceName);
    d.deviceVendor = std::move(deviceVendor);
    d.type = std::move(type);
    return d;
}

// What this machine's Intel CPU runtime and PoCL report, plus a PoCL platform with two devices.
std::vector<ocl::DeviceInfo> intelAndPocl() {
    return {fakeDevice(0, 1, "Intel(R) OpenCL", "Intel(R) Corporation", "INTEL", "Intel(R) Xeon(R) Processor",
                       "Intel(R) Corporation", "CPU"),
            fakeDevice(1, 2, "Portable Computing Language", "The pocl project", "POCL",
                       "pthread-skylake-avx512-Intel(R) Xeon(R) Processor", "GenuineIntel", "CPU"),
            fakeDevice(2, 2, "Portable Computing Language", "The pocl project", "POCL", "cpu-minimal-skylake",
                       "GenuineIntel", "CPU")};
}

std::string errorOf(const std::vector<ocl::DeviceInfo>& devices, const std::string& choice) {
    try {
        ocl::DeviceInfo d = ocl::chooseDevice(devices, choice);
        return "chose [" + std::to_string(d.index) + "]";
    } catch (const ocl::Error& e) {
        return e.what();
    }
}

}  // namespace

TEST(Runtime, DeviceChoiceByIndexAndDefault) {
    std::vector<ocl::DeviceInfo> devices = intelAndPocl();
    EXPECT_EQ(ocl::chooseDevice(devices, "").index, 0) << "no GPU: the first device";
    EXPECT_EQ(ocl::chooseDevice(devices, "2").index, 2);
    devices.push_back(fakeDevice(3, 3, "NVIDIA CUDA", "NVIDIA Corporation", "NV", "NVIDIA H100", "NVIDIA Corporation", "GPU"));
    EXPECT_EQ(ocl::chooseDevice(devices, "").index, 3) << "the first GPU";
    std::string e = errorOf(devices, "4");
    EXPECT_NE(e.find("\"4\": no device has that index"), std::string::npos) << e;
    EXPECT_NE(e.find("[3] NVIDIA CUDA / NVIDIA H100 (GPU)"), std::string::npos) << e;
    EXPECT_NE(errorOf(devices, "99999999999999999999").find("no device has that index"), std::string::npos);
}

// Platform names, vendors and ICD suffixes come first: "intel" is Intel's runtime, not also PoCL
// running on an Intel CPU; "pocl" is found through the ICD suffix or the vendor.
TEST(Runtime, DeviceChoiceByPlatformName) {
    std::vector<ocl::DeviceInfo> devices = intelAndPocl();
    EXPECT_EQ(ocl::chooseDevice(devices, "intel").index, 0);
    EXPECT_EQ(ocl::chooseDevice(devices, "INTEL").index, 0);
    EXPECT_EQ(ocl::chooseDevice(devices, "pocl").index, 1) << "several devices on one platform: the first";
    EXPECT_EQ(ocl::chooseDevice(devices, "Portable").index, 1);
    EXPECT_EQ(ocl::chooseDevice(devices, "opencl").index, 0);
}

TEST(Runtime, DeviceChoiceByDeviceNameWhenNoPlatformMatches) {
    std::vector<ocl::DeviceInfo> devices = intelAndPocl();
    EXPECT_EQ(ocl::chooseDevice(devices, "minimal").index, 2);
    EXPECT_EQ(ocl::chooseDevice(devices, "SKYLAKE").index, 1);
    EXPECT_EQ(ocl::chooseDevice(devices, "genuineintel").index, 1);
    EXPECT_EQ(ocl::chooseDevice(devices, "language / cpu-min").index, 2) << "the listed \"platform / device\" line";
    // With only PoCL installed, "intel" falls through to PoCL's device name.
    std::vector<ocl::DeviceInfo> pocl(devices.begin() + 1, devices.end());
    pocl[0].index = 0;
    pocl[1].index = 1;
    EXPECT_EQ(ocl::chooseDevice(pocl, "intel").index, 0);
}

TEST(Runtime, DeviceChoiceAcrossPlatformsOrNowhereIsAnErrorListingDevices) {
    std::vector<ocl::DeviceInfo> devices = intelAndPocl();
    std::string e = errorOf(devices, "xeon");
    EXPECT_NE(e.find("\"xeon\" matches devices of several platforms"), std::string::npos) << e;
    EXPECT_NE(e.find("[0] Intel(R) OpenCL / Intel(R) Xeon(R) Processor (CPU)"), std::string::npos) << e;
    EXPECT_NE(e.find("[1] Portable Computing Language / pthread-skylake-avx512-Intel(R) Xeon(R) Processor"),
              std::string::npos) << e;
    EXPECT_EQ(e.find("[2]"), std::string::npos) << "only the matches are listed:\n" << e;
    e = errorOf(devices, "nosuchdevice");
    EXPECT_NE(e.find("\"nosuchdevice\" matches no OpenCL device"), std::string::npos) << e;
    for (const char* listed : {"[0] Intel(R) OpenCL", "[1] Portable Computing Language", "[2] Portable Computing Language"})
        EXPECT_NE(e.find(listed), std::string::npos) << e;
    EXPECT_THROW(ocl::chooseDevice({}, ""), ocl::Error);
}

namespace {

// An assembled program as source_assembler makes it: #line markers name each file.
const std::string kAssembled = "#line 1 \"kernels/render.cl\"\n#line 1 \"shared/types.h\"\nstruct S;\n"
                               "#line 7 \"kernels/render.cl\"\n#line 1 \"bsdf/bsdf.cl\"\nfloat f();\n";

}  // namespace

TEST(Runtime, BuildFailureStartsWithFileLineFromPoclLog) {
    std::string log = "error: bsdf/bsdf.cl:34:25: expected ';' at end of declaration\n"
                      "Device pthread-skylake failed to build the program\n";
    std::string m = ocl::describeBuildFailure("kernels/render.cl", "pthread-skylake", CL_BUILD_PROGRAM_FAILURE,
                                              kAssembled, log, "/tmp/cl/");
    EXPECT_EQ(m, "/tmp/cl/bsdf/bsdf.cl:34:25: error: expected ';' at end of declaration\n"
                 "building OpenCL program kernels/render.cl for pthread-skylake failed: CL_BUILD_PROGRAM_FAILURE");
}

TEST(Runtime, BuildFailureKeepsTheRestOfAnIntelLog) {
    std::string log = "Compilation started\n"
                      "bsdf/bsdf.cl:34:25: error: expected ';' at end of declaration\n"
                      "   34 |     float eta = m->eta.x\n"
                      "      |                         ^\n"
                      "shared/types.h:11:32: error: use of undeclared identifier 'sigmaa'\n"
                      "shared/types.h:10:62: note: 'sigma' declared here\n"
                      "Compilation failed\n";
    std::string m = ocl::describeBuildFailure("kernels/render.cl", "Xeon", CL_BUILD_PROGRAM_FAILURE, kAssembled, log,
                                              "src/cl/");
    EXPECT_EQ(m, "src/cl/bsdf/bsdf.cl:34:25: error: expected ';' at end of declaration\n"
                 "building OpenCL program kernels/render.cl for Xeon failed: CL_BUILD_PROGRAM_FAILURE (2 errors); "
                 "compiler log:\n"
                 "src/cl/bsdf/bsdf.cl:34:25: error: expected ';' at end of declaration\n"
                 "   34 |     float eta = m->eta.x\n"
                 "      |                         ^\n"
                 "src/cl/shared/types.h:11:32: error: use of undeclared identifier 'sigmaa'\n"
                 "src/cl/shared/types.h:10:62: note: 'sigma' declared here");
}

TEST(Runtime, BuildFailureWithoutALocationGivesTheLog) {
    // Names that are not the program's files stay as they are.
    std::string m = ocl::describeBuildFailure("kernels/render.cl", "GPU", CL_BUILD_PROGRAM_FAILURE, kAssembled,
                                              "error: undefined reference to `xbsdf/bsdf.cl:3'\n", "src/cl/");
    EXPECT_EQ(m, "building OpenCL program kernels/render.cl for GPU failed: CL_BUILD_PROGRAM_FAILURE; compiler log:\n"
                 "error: undefined reference to `xbsdf/bsdf.cl:3'");
    m = ocl::describeBuildFailure("kernels/render.cl", "GPU", CL_INVALID_BUILD_OPTIONS, kAssembled, "", "src/cl/");
    EXPECT_EQ(m, "building OpenCL program kernels/render.cl for GPU failed: CL_INVALID_BUILD_OPTIONS (the compiler left no log)");
}

namespace {

// Records the launch's sizes and counts the work items that pass the usual bounds guard.
const char* kSizesSource = R"(
#define BODY                                                       \
    size_t id = get_global_id(0);                                  \
    if (id == 0) {                                                 \
        out[0] = (uint)get_local_size(0);                          \
        out[1] = (uint)get_global_size(0);                         \
    }                                                              \
    if (id >= count) return;                                       \
    atomic_inc(&out[2]);
__kernel void sizes(__global uint* out, uint count) { BODY }
__kernel __attribute__((reqd_work_group_size(16, 1, 1))) void sizes16(__global uint* out, uint count) { BODY }
)";

cl_kernel buildSizes(ocl::Context& ctx, const char* name) {
    cl_int err = CL_SUCCESS;
    cl_program prog = clCreateProgramWithSource(ctx.context(), 1, &kSizesSource, nullptr, &err);
    ocl::check(err, "clCreateProgramWithSource");
    err = clBuildProgram(prog, 1, &ctx.device().device, "-cl-std=CL1.2", nullptr, nullptr);
    if (err != CL_SUCCESS) clReleaseProgram(prog);
    ocl::check(err, "clBuildProgram");
    cl_kernel k = clCreateKernel(prog, name, &err);
    clReleaseProgram(prog);  // the kernel keeps it
    ocl::check(err, "clCreateKernel");
    return k;
}

std::vector<uint32_t> launch(ocl::Context& ctx, ocl::Kernel& k, uint32_t count, size_t local) {
    ocl::Buffer out(ctx, 3 * sizeof(uint32_t));
    out.fillZero();
    k.arg(0, out).arg(1, count).run(count, local);
    return out.readVector<uint32_t>(3);
}

}  // namespace

// The local size is the preference capped by what the kernel and the device allow, and the
// global size a multiple of it, so any preference launches.
TEST(Runtime, KernelLocalSizeRespectsKernelAndDeviceLimits) {
    ocl::Context& ctx = test::deviceContext();
    cl_kernel raw = buildSizes(ctx, "sizes");
    size_t kernelMax = 0;
    cl_int err = clGetKernelWorkGroupInfo(raw, ctx.device().device, CL_KERNEL_WORK_GROUP_SIZE, sizeof(kernelMax),
                                          &kernelMax, nullptr);
    ocl::Kernel k(ctx, raw, "sizes");
    ocl::check(err, "clGetKernelWorkGroupInfo");
    ASSERT_GT(kernelMax, 0u);
    size_t deviceMax = ctx.device().maxWorkGroupSize;
    ASSERT_GT(deviceMax, 0u);
    size_t most = std::min(kernelMax, deviceMax);
    EXPECT_EQ(k.localSize(64), std::min<size_t>(64, most));
    EXPECT_EQ(k.localSize(size_t(1) << 30), most);
    EXPECT_EQ(k.localSize(0), 1u);

    for (size_t preferred : {size_t(64), size_t(1) << 30, size_t(7)}) {
        std::vector<uint32_t> r = launch(ctx, k, 1000, preferred);
        EXPECT_EQ(r[0], k.localSize(preferred)) << "preferred " << preferred;
        EXPECT_EQ(r[1] % r[0], 0u) << "global " << r[1] << ", local " << r[0];
        EXPECT_GE(r[1], 1000u);
        EXPECT_LT(r[1], 1000u + r[0]);
        EXPECT_EQ(r[2], 1000u) << "work items past the count must return early, none may be missing";
    }
}

TEST(Runtime, KernelLocalSizeIsTheDeclaredRequiredSize) {
    ocl::Context& ctx = test::deviceContext();
    ocl::Kernel k(ctx, buildSizes(ctx, "sizes16"), "sizes16");
    EXPECT_EQ(k.localSize(64), 16u);
    EXPECT_EQ(k.localSize(3), 16u);
    std::vector<uint32_t> r = launch(ctx, k, 1000, 64);
    EXPECT_EQ(r[0], 16u);
    EXPECT_EQ(r[1], 1008u);
    EXPECT_EQ(r[2], 1000u);
}

}  // namespace kettle
