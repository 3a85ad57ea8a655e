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

struct DeviceInfo {
    int index = 0;  // position in listDevices(), what --device N means
    cl_platform_id platform = nullptr;
    cl_device_id device = nullptr;
    std::string platformName;
    std::string deviceName;
    std::string type;  // "CPU", "GPU", ...
    std::string version;
    cl_ulong globalMemory = 0;
    cl_ulong maxAllocation = 0;
    cl_uint computeUnits = 0;
    bool fp64 = false;
};

// Every device of every platform. Points PoCL's kernel cache at the build folder first (unless
// POCL_CACHE_DIR is already set), so runs and tests reuse compiled binaries.
std::vector<DeviceInfo> listDevices();

// Choice: "" = first GPU, else the first device; a number = that index; otherwise a
// case-insensitive substring of "platform device". Throws Error with the list when none matches.
DeviceInfo selectDevice(const std::string& choice);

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
    // (developer mode), else from the embedded copy. A build failure throws Error with the log.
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
    Kernel(Context& ctx, cl_kernel k, std::string name) : ctx_(&ctx), kernel_(k), name_(std::move(name)) {}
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
    // Enqueues `global` work items (rounded up to the local size) and waits for them.
    void run(size_t global, size_t local = 64);

private:
    void setRaw(cl_uint index, size_t size, const void* value);
    Context* ctx_;
    cl_kernel kernel_;
    std::string name_;
};

}  // namespace kettle::ocl
