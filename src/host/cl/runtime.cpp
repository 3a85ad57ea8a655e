#include "cl/runtime.h"

#include "cl/source_assembler.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace kettle::ocl {

const char* errorName(cl_int code) {
    switch (code) {
#define KETTLE_CL_ERROR(name) case name: return #name;
        KETTLE_CL_ERROR(CL_SUCCESS) KETTLE_CL_ERROR(CL_DEVICE_NOT_FOUND) KETTLE_CL_ERROR(CL_DEVICE_NOT_AVAILABLE)
        KETTLE_CL_ERROR(CL_COMPILER_NOT_AVAILABLE) KETTLE_CL_ERROR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
        KETTLE_CL_ERROR(CL_OUT_OF_RESOURCES) KETTLE_CL_ERROR(CL_OUT_OF_HOST_MEMORY)
        KETTLE_CL_ERROR(CL_PROFILING_INFO_NOT_AVAILABLE) KETTLE_CL_ERROR(CL_MEM_COPY_OVERLAP)
        KETTLE_CL_ERROR(CL_IMAGE_FORMAT_MISMATCH) KETTLE_CL_ERROR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
        KETTLE_CL_ERROR(CL_BUILD_PROGRAM_FAILURE) KETTLE_CL_ERROR(CL_MAP_FAILURE)
        KETTLE_CL_ERROR(CL_MISALIGNED_SUB_BUFFER_OFFSET) KETTLE_CL_ERROR(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
        KETTLE_CL_ERROR(CL_COMPILE_PROGRAM_FAILURE) KETTLE_CL_ERROR(CL_LINKER_NOT_AVAILABLE)
        KETTLE_CL_ERROR(CL_LINK_PROGRAM_FAILURE) KETTLE_CL_ERROR(CL_DEVICE_PARTITION_FAILED)
        KETTLE_CL_ERROR(CL_KERNEL_ARG_INFO_NOT_AVAILABLE) KETTLE_CL_ERROR(CL_INVALID_VALUE)
        KETTLE_CL_ERROR(CL_INVALID_DEVICE_TYPE) KETTLE_CL_ERROR(CL_INVALID_PLATFORM) KETTLE_CL_ERROR(CL_INVALID_DEVICE)
        KETTLE_CL_ERROR(CL_INVALID_CONTEXT) KETTLE_CL_ERROR(CL_INVALID_QUEUE_PROPERTIES)
        KETTLE_CL_ERROR(CL_INVALID_COMMAND_QUEUE) KETTLE_CL_ERROR(CL_INVALID_HOST_PTR) KETTLE_CL_ERROR(CL_INVALID_MEM_OBJECT)
        KETTLE_CL_ERROR(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR) KETTLE_CL_ERROR(CL_INVALID_IMAGE_SIZE)
        KETTLE_CL_ERROR(CL_INVALID_SAMPLER) KETTLE_CL_ERROR(CL_INVALID_BINARY) KETTLE_CL_ERROR(CL_INVALID_BUILD_OPTIONS)
        KETTLE_CL_ERROR(CL_INVALID_PROGRAM) KETTLE_CL_ERROR(CL_INVALID_PROGRAM_EXECUTABLE)
        KETTLE_CL_ERROR(CL_INVALID_KERNEL_NAME) KETTLE_CL_ERROR(CL_INVALID_KERNEL_DEFINITION) KETTLE_CL_ERROR(CL_INVALID_KERNEL)
        KETTLE_CL_ERROR(CL_INVALID_ARG_INDEX) KETTLE_CL_ERROR(CL_INVALID_ARG_VALUE) KETTLE_CL_ERROR(CL_INVALID_ARG_SIZE)
        KETTLE_CL_ERROR(CL_INVALID_KERNEL_ARGS) KETTLE_CL_ERROR(CL_INVALID_WORK_DIMENSION)
        KETTLE_CL_ERROR(CL_INVALID_WORK_GROUP_SIZE) KETTLE_CL_ERROR(CL_INVALID_WORK_ITEM_SIZE)
        KETTLE_CL_ERROR(CL_INVALID_GLOBAL_OFFSET) KETTLE_CL_ERROR(CL_INVALID_EVENT_WAIT_LIST) KETTLE_CL_ERROR(CL_INVALID_EVENT)
        KETTLE_CL_ERROR(CL_INVALID_OPERATION) KETTLE_CL_ERROR(CL_INVALID_GL_OBJECT) KETTLE_CL_ERROR(CL_INVALID_BUFFER_SIZE)
        KETTLE_CL_ERROR(CL_INVALID_MIP_LEVEL) KETTLE_CL_ERROR(CL_INVALID_GLOBAL_WORK_SIZE) KETTLE_CL_ERROR(CL_INVALID_PROPERTY)
        KETTLE_CL_ERROR(CL_INVALID_IMAGE_DESCRIPTOR) KETTLE_CL_ERROR(CL_INVALID_COMPILER_OPTIONS)
        KETTLE_CL_ERROR(CL_INVALID_LINKER_OPTIONS) KETTLE_CL_ERROR(CL_INVALID_DEVICE_PARTITION_COUNT)
#undef KETTLE_CL_ERROR
        case -1001: return "CL_PLATFORM_NOT_FOUND_KHR (no OpenCL platform: is an ICD such as pocl-opencl-icd installed?)";
        default: return "unknown OpenCL error";
    }
}

void check(cl_int code, const char* call) {
    if (code == CL_SUCCESS) return;
    std::ostringstream s;
    s << call << " failed: " << errorName(code) << " (" << code << ")";
    throw Error(s.str(), code);
}

namespace {

void configureKernelCache() {
    static bool done = false;
    if (done) return;
    done = true;
    if (std::getenv("POCL_CACHE_DIR")) return;
    std::error_code ec;
    std::filesystem::path dir = KETTLE_DEFAULT_KERNEL_CACHE;
    std::filesystem::create_directories(dir, ec);
    if (ec) {
        const char* home = std::getenv("HOME");
        if (!home) return;  // leave PoCL's own default
        dir = std::filesystem::path(home) / ".cache" / "kettle" / "kernels";
        std::filesystem::create_directories(dir, ec);
        if (ec) return;
    }
    setenv("POCL_CACHE_DIR", dir.c_str(), 0);
}

std::string platformString(cl_platform_id p, cl_platform_info what) {
    size_t n = 0;
    if (clGetPlatformInfo(p, what, 0, nullptr, &n) != CL_SUCCESS || n == 0) return "";
    std::string s(n, '\0');
    clGetPlatformInfo(p, what, n, s.data(), nullptr);
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
}

std::string deviceString(cl_device_id d, cl_device_info what) {
    size_t n = 0;
    if (clGetDeviceInfo(d, what, 0, nullptr, &n) != CL_SUCCESS || n == 0) return "";
    std::string s(n, '\0');
    clGetDeviceInfo(d, what, n, s.data(), nullptr);
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    return s;
}

std::string describeDevices(const std::vector<DeviceInfo>& devices) {
    std::ostringstream s;
    for (const DeviceInfo& d : devices)
        s << "\n  [" << d.index << "] " << d.platformName << " / " << d.deviceName << " (" << d.type << ")";
    return s.str();
}

}  // namespace

std::vector<DeviceInfo> listDevices() {
    configureKernelCache();
    cl_uint platformCount = 0;
    cl_int err = clGetPlatformIDs(0, nullptr, &platformCount);
    if (err == -1001 || platformCount == 0) return {};
    check(err, "clGetPlatformIDs");
    std::vector<cl_platform_id> platforms(platformCount);
    check(clGetPlatformIDs(platformCount, platforms.data(), nullptr), "clGetPlatformIDs");

    std::vector<DeviceInfo> out;
    for (cl_platform_id p : platforms) {
        cl_uint n = 0;
        if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &n) != CL_SUCCESS || n == 0) continue;
        std::vector<cl_device_id> ids(n);
        check(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, n, ids.data(), nullptr), "clGetDeviceIDs");
        for (cl_device_id d : ids) {
            DeviceInfo info;
            info.index = (int)out.size();
            info.platform = p;
            info.device = d;
            info.platformName = platformString(p, CL_PLATFORM_NAME);
            info.deviceName = deviceString(d, CL_DEVICE_NAME);
            info.version = deviceString(d, CL_DEVICE_VERSION);
            cl_device_type type = 0;
            clGetDeviceInfo(d, CL_DEVICE_TYPE, sizeof(type), &type, nullptr);
            info.type = (type & CL_DEVICE_TYPE_GPU) ? "GPU" : (type & CL_DEVICE_TYPE_CPU) ? "CPU"
                      : (type & CL_DEVICE_TYPE_ACCELERATOR) ? "accelerator" : "other";
            clGetDeviceInfo(d, CL_DEVICE_GLOBAL_MEM_SIZE, sizeof(info.globalMemory), &info.globalMemory, nullptr);
            clGetDeviceInfo(d, CL_DEVICE_MAX_MEM_ALLOC_SIZE, sizeof(info.maxAllocation), &info.maxAllocation, nullptr);
            clGetDeviceInfo(d, CL_DEVICE_MAX_COMPUTE_UNITS, sizeof(info.computeUnits), &info.computeUnits, nullptr);
            info.fp64 = deviceString(d, CL_DEVICE_EXTENSIONS).find("cl_khr_fp64") != std::string::npos;
            out.push_back(info);
        }
    }
    return out;
}

DeviceInfo selectDevice(const std::string& choice) {
    std::vector<DeviceInfo> devices = listDevices();
    if (devices.empty())
        throw Error("no OpenCL device found: install an OpenCL driver (on Debian: apt-get install "
                    "pocl-opencl-icd) and check `kettle devices`");
    if (choice.empty()) {
        for (const DeviceInfo& d : devices)
            if (d.type == "GPU") return d;
        return devices.front();
    }
    bool numeric = std::all_of(choice.begin(), choice.end(), [](unsigned char c) { return std::isdigit(c); });
    if (numeric) {
        size_t i = std::stoul(choice);
        if (i < devices.size()) return devices[i];
        throw Error("--device " + choice + ": there are only " + std::to_string(devices.size()) +
                    " devices:" + describeDevices(devices));
    }
    for (const DeviceInfo& d : devices)
        if (lower(d.platformName + " " + d.deviceName).find(lower(choice)) != std::string::npos) return d;
    throw Error("--device \"" + choice + "\" matches no device:" + describeDevices(devices));
}

// --- Context -------------------------------------------------------------------------------

Context::Context(const DeviceInfo& device) : device_(device) {
    cl_int err = CL_SUCCESS;
    cl_context_properties props[] = {CL_CONTEXT_PLATFORM, (cl_context_properties)device.platform, 0};
    context_ = clCreateContext(props, 1, &device.device, nullptr, nullptr, &err);
    check(err, "clCreateContext");
    queue_ = clCreateCommandQueue(context_, device.device, 0, &err);
    if (err != CL_SUCCESS) {
        clReleaseContext(context_);
        check(err, "clCreateCommandQueue");
    }
}

Context::~Context() {
    for (auto& kv : programs_) clReleaseProgram(kv.second);
    if (queue_) clReleaseCommandQueue(queue_);
    if (context_) clReleaseContext(context_);
}

void Context::finish() { check(clFinish(queue_), "clFinish"); }

cl_program Context::program(const std::string& entry) {
    auto found = programs_.find(entry);
    if (found != programs_.end()) return found->second;

    const char* devDir = std::getenv("KETTLE_CL_DIR");
    std::string source = assembleSource(entry, devDir ? devDir : "");
    const char* text = source.c_str();
    size_t length = source.size();
    cl_int err = CL_SUCCESS;
    cl_program prog = clCreateProgramWithSource(context_, 1, &text, &length, &err);
    check(err, "clCreateProgramWithSource");

    // No fast-math: the glint and volume safeguards rely on IEEE behaviour.
    std::string options = "-cl-std=CL1.2";
    if (device_.fp64) options += " -DKETTLE_HAS_FP64";
    auto start = std::chrono::steady_clock::now();
    err = clBuildProgram(prog, 1, &device_.device, options.c_str(), nullptr, nullptr);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    buildSeconds_ += seconds;
    if (err != CL_SUCCESS) {
        size_t n = 0;
        clGetProgramBuildInfo(prog, device_.device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
        std::string log(n, '\0');
        if (n) clGetProgramBuildInfo(prog, device_.device, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
        clReleaseProgram(prog);
        throw Error("building OpenCL program " + entry + " for " + device_.deviceName + " failed: " +
                        errorName(err) + "\n" + log,
                    err);
    }
    programs_[entry] = prog;
    return prog;
}

Kernel Context::kernel(const std::string& entry, const std::string& name) {
    cl_program prog = program(entry);
    cl_int err = CL_SUCCESS;
    cl_kernel k = clCreateKernel(prog, name.c_str(), &err);
    check(err, ("clCreateKernel(" + name + ")").c_str());
    return Kernel(*this, k, name);
}

// --- Buffer --------------------------------------------------------------------------------

Buffer::Buffer(Context& ctx, size_t bytes, const void* data, cl_mem_flags flags) : ctx_(&ctx), bytes_(bytes) {
    if (bytes > ctx.device().maxAllocation)
        throw Error("a buffer of " + std::to_string(bytes) + " bytes exceeds the device's largest allocation (" +
                    std::to_string(ctx.device().maxAllocation) + " bytes) on " + ctx.device().deviceName);
    cl_int err = CL_SUCCESS;
    size_t size = std::max<size_t>(bytes, 16);  // zero-sized buffers are invalid in OpenCL
    mem_ = clCreateBuffer(ctx.context(), flags, size, nullptr, &err);
    check(err, "clCreateBuffer");
    if (data && bytes) write(data, bytes);
}

Buffer::~Buffer() {
    if (mem_) clReleaseMemObject(mem_);
}

Buffer::Buffer(Buffer&& o) noexcept : ctx_(o.ctx_), mem_(o.mem_), bytes_(o.bytes_) { o.mem_ = nullptr; }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        if (mem_) clReleaseMemObject(mem_);
        ctx_ = o.ctx_;
        mem_ = o.mem_;
        bytes_ = o.bytes_;
        o.mem_ = nullptr;
    }
    return *this;
}

void Buffer::write(const void* data, size_t bytes, size_t offset) {
    check(clEnqueueWriteBuffer(ctx_->queue(), mem_, CL_TRUE, offset, bytes, data, 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
}

void Buffer::read(void* data, size_t bytes, size_t offset) const {
    check(clEnqueueReadBuffer(ctx_->queue(), mem_, CL_TRUE, offset, bytes, data, 0, nullptr, nullptr),
          "clEnqueueReadBuffer");
}

void Buffer::fillZero() {
    std::vector<unsigned char> zeros(std::max<size_t>(bytes_, 16), 0);
    write(zeros.data(), zeros.size());
}

// --- Kernel --------------------------------------------------------------------------------

Kernel::~Kernel() {
    if (kernel_) clReleaseKernel(kernel_);
}

Kernel::Kernel(Kernel&& o) noexcept : ctx_(o.ctx_), kernel_(o.kernel_), name_(std::move(o.name_)) { o.kernel_ = nullptr; }

Kernel& Kernel::arg(cl_uint index, const Buffer& b) {
    cl_mem m = b.mem();
    setRaw(index, sizeof(cl_mem), &m);
    return *this;
}

void Kernel::setRaw(cl_uint index, size_t size, const void* value) {
    check(clSetKernelArg(kernel_, index, size, value),
          ("clSetKernelArg(" + name_ + ", " + std::to_string(index) + ")").c_str());
}

void Kernel::run(size_t global, size_t local) {
    if (global == 0) return;
    size_t rounded = (global + local - 1) / local * local;
    check(clEnqueueNDRangeKernel(ctx_->queue(), kernel_, 1, nullptr, &rounded, &local, 0, nullptr, nullptr),
          ("clEnqueueNDRangeKernel(" + name_ + ")").c_str());
    check(clFinish(ctx_->queue()), ("clFinish after " + name_).c_str());
}

}  // namespace kettle::ocl
