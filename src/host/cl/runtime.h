// A thin layer over the OpenCL C API: device discovery and choice, program builds from the
// embedded sources (timed, logged, cached by PoCL on disk), kernels and buffers with RAII, and
// every error reported by name with the call that failed.
#pragma once

#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace kettle::ocl {

class Error : public std::runtime_error {
public:
    Error(const std::string& what, cl_int code = CL_SUCCESS) : std::runtime_error(what), code_(code) {}
    cl_int code() const { return code_; }

private:
    cl_int code_;
};

const char* errorName(cl_int code);
// Throws Error("<call> failed: <NAME> (<code>)") unless code is CL_SUCCESS.
void check(cl_int code, const char* call);

// A failed clBuildProgram. what() starts with the compiler's first error as
// "file:line:col: error: message" (file as under src/cl/, or under KETTLE_CL_DIR), then says which
// program failed for which device, then the rest of the compiler's log when it says more.
class BuildError : public Error {
public:
    using Error::Error;
};

struct DeviceInfo {
    int index = 0;  // position in listDevices(), what --device N means
    cl_platform_id platform = nullptr;
    cl_device_id device = nullptr;
    std::string platformName;
    std::string platformVendor;
    std::string platformSuffix;  // CL_PLATFORM_ICD_SUFFIX_KHR: "POCL", "INTEL", ...; may be empty
    std::string deviceName;
    std::string deviceVendor;
    std::string type;  // "CPU", "GPU", ...
    std::string version;
    cl_ulong globalMemory = 0;
    cl_ulong maxAllocation = 0;
    cl_uint computeUnits = 0;
    size_t maxWorkGroupSize = 0;  // 1D: min(CL_DEVICE_MAX_WORK_GROUP_SIZE, first CL_DEVICE_MAX_WORK_ITEM_SIZES); 0 = unknown
    bool fp64 = false;
};

// Every device of every platform, numbered from 0 in the order the ICD loader reports platforms
// (ocl-icd sorts them, platforms with GPUs first, unless OCL_ICD_PLATFORM_SORT=none), then in each
// platform's own device order: the same numbers from run to run while the installed drivers and
// the loader's environment stay the same. Empty when there is no platform or no device (see
// noDeviceMessage). A platform without a usable device adds a line to `skipped` when given.
// Points PoCL's kernel cache at the build folder first (unless POCL_CACHE_DIR is already set), so
// runs and tests reuse compiled binaries.
std::vector<DeviceInfo> listDevices(std::vector<std::string>* skipped = nullptr);

// Why listDevices(&skipped) came back empty, in one line: no platform at all (`skipped` empty;
// with what the ICD files in OCL_ICD_VENDORS or /etc/OpenCL/vendors name, and why those did not
// load) or platforms without devices (`skipped`), and what to install.
std::string noDeviceMessage(const std::vector<std::string>& skipped);

// Choice: "" = the first GPU, else the first device; a number = that index; otherwise a
// case-insensitive substring of a platform's name, vendor or ICD suffix ("pocl", "intel",
// "nvidia"), or failing that of a device's name or vendor or of "platform / device" as listed.
// Several matching devices on one platform: the first. Matches on several platforms, or none:
// Error listing them (or all devices). No device at all: Error(noDeviceMessage(...)).
DeviceInfo selectDevice(const std::string& choice);
// The same choice among `devices` (must not be empty); what selectDevice does after listing.
DeviceInfo chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& choice);

// The BuildError message for a failed build of `entry` (see BuildError): `source` is the
// assembled program (its #line markers give the file names to look for in `log`), and
// `fileRoot` is put in front of those names ("src/cl/" or the KETTLE_CL_DIR folder).
std::string describeBuildFailure(const std::string& entry, const std::string& deviceName, cl_int code,
                                 const std::string& source, const std::string& log, const std::string& fileRoot);

class Kernel;

class Context {
public:
    explicit Context(const DeviceInfo& device);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    const DeviceInfo& device() const { return device_; }
    cl_context context() const { return context_; }
    cl_command_queue queue() const { return queue_; }

    // Builds (once per context) the program whose entry file is `entry` (relative to src/cl/)
    // and returns one of its kernels. Sources come from KETTLE_CL_DIR when that is set
    // (developer mode), else from the embedded copy. A build failure throws BuildError.
    Kernel kernel(const std::string& entry, const std::string& name);

    // Seconds spent in clBuildProgram by this context (all programs).
    double buildSeconds() const { return buildSeconds_; }

    void finish();

private:
    cl_program program(const std::string& entry);

    DeviceInfo device_;
    cl_context context_ = nullptr;
    cl_command_queue queue_ = nullptr;
    std::map<std::string, cl_program> programs_;
    double buildSeconds_ = 0.0;
};

class Buffer {
public:
    Buffer() = default;
    // A device buffer of `bytes` (at least 1), filled from `data` when given.
    Buffer(Context& ctx, size_t bytes, const void* data = nullptr, cl_mem_flags flags = CL_MEM_READ_WRITE);
    ~Buffer();
    Buffer(Buffer&& o) noexcept;
    Buffer& operator=(Buffer&& o) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    template <typename T>
    static Buffer fromVector(Context& ctx, const std::vector<T>& v, cl_mem_flags flags = CL_MEM_READ_ONLY) {
        return Buffer(ctx, v.size() * sizeof(T), v.empty() ? nullptr : v.data(), flags);
    }

    void write(const void* data, size_t bytes, size_t offset = 0);
    void read(void* data, size_t bytes, size_t offset = 0) const;
    void fillZero();
    template <typename T>
    std::vector<T> readVector(size_t count) const {
        std::vector<T> v(count);
        if (count) read(v.data(), count * sizeof(T));
        return v;
    }

    cl_mem mem() const { return mem_; }
    size_t size() const { return bytes_; }

private:
    Context* ctx_ = nullptr;
    cl_mem mem_ = nullptr;
    size_t bytes_ = 0;
};

class Kernel {
public:
    // Takes ownership of `k`, a kernel built for ctx's device.
    Kernel(Context& ctx, cl_kernel k, std::string name);
    ~Kernel();
    Kernel(Kernel&& o) noexcept;
    Kernel(const Kernel&) = delete;
    Kernel& operator=(const Kernel&) = delete;
    Kernel& operator=(Kernel&&) = delete;

    Kernel& arg(cl_uint index, const Buffer& b);
    template <typename T>
    Kernel& arg(cl_uint index, const T& value) {
        setRaw(index, sizeof(T), &value);
        return *this;
    }
    // The work-group size run() uses for a preference: the kernel's reqd_work_group_size if it
    // declares one, else min(preferred, CL_KERNEL_WORK_GROUP_SIZE, the device's limit), at least 1.
    size_t localSize(size_t preferred = 64) const;
    // The number of parameters the kernel declares (CL_KERNEL_NUM_ARGS).
    cl_uint argCount() const;
    // Enqueues `global` work items in groups of localSize(local), the count rounded up to a
    // multiple of it (kernels return early for ids past their count), and waits for them.
    void run(size_t global, size_t local = 64);

private:
    void setRaw(cl_uint index, size_t size, const void* value);
    Context* ctx_;
    cl_kernel kernel_;
    std::string name_;
    size_t maxLocal_ = 0;       // CL_KERNEL_WORK_GROUP_SIZE; 0 = unknown
    size_t requiredLocal_ = 0;  // CL_KERNEL_COMPILE_WORK_GROUP_SIZE[0]; 0 = none declared
};

}  // namespace kettle::ocl
