#include "cl/runtime.h"

#include "cl/source_assembler.h"

#include <CL/cl_ext.h>
#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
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

std::string describeDevices(const std::vector<const DeviceInfo*>& devices) {
    std::ostringstream s;
    for (const DeviceInfo* d : devices)
        s << "\n  [" << d->index << "] " << d->platformName << " / " << d->deviceName << " (" << d->type << ")";
    return s.str();
}

std::string describeDevices(const std::vector<DeviceInfo>& devices) {
    std::vector<const DeviceInfo*> all;
    for (const DeviceInfo& d : devices) all.push_back(&d);
    return describeDevices(all);
}

// What the .icd files the loader reads name and why those libraries give no platform: ocl-icd
// skips an ICD whose library does not load without a word.
std::string describeIcdFiles() {
    namespace fs = std::filesystem;
    const char* env = std::getenv("OCL_ICD_VENDORS");
    bool fromEnv = env && *env;
    fs::path dir = fromEnv ? env : "/etc/OpenCL/vendors";
    std::string where = fromEnv ? "OCL_ICD_VENDORS=" + dir.string() : dir.string();
    std::error_code ec;
    std::vector<fs::path> files;
    if (fs::is_directory(dir, ec)) {
        for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
            if (e.path().extension() == ".icd") files.push_back(e.path());
        std::sort(files.begin(), files.end());
    } else if (fs::is_regular_file(dir, ec) && dir.extension() == ".icd") {
        files.push_back(dir);
    } else {
        return where + (fs::exists(dir, ec) ? " is not a folder of .icd files" : " does not exist");
    }
    if (files.empty()) return where + " holds no .icd file";
    std::string out = where + ":";
    for (const fs::path& f : files) {
        std::string library;  // the first line, as the loaders read it
        std::ifstream in(f);
        std::getline(in, library);
        while (!library.empty() && std::isspace((unsigned char)library.back())) library.pop_back();
        library.erase(0, std::min(library.size(), library.find_first_not_of(" \t")));
        out += " " + f.filename().string();
        if (library.empty()) {
            out += " is empty;";
            continue;
        }
        out += " names " + library;
        if (void* h = dlopen(library.c_str(), RTLD_LAZY | RTLD_LOCAL)) {
            dlclose(h);
            out += ", which loads but reports no platform;";
        } else {
            const char* why = dlerror();
            out += std::string(", which does not load (") + (why ? why : "unknown reason") + ");";
        }
    }
    out.pop_back();
    return out;
}

}  // namespace

std::vector<DeviceInfo> listDevices(std::vector<std::string>* skipped) {
    configureKernelCache();
    cl_uint platformCount = 0;
    cl_int err = clGetPlatformIDs(0, nullptr, &platformCount);
    if (err == CL_PLATFORM_NOT_FOUND_KHR || (err == CL_SUCCESS && platformCount == 0)) return {};
    check(err, "clGetPlatformIDs");
    std::vector<cl_platform_id> platforms(platformCount);
    check(clGetPlatformIDs(platformCount, platforms.data(), nullptr), "clGetPlatformIDs");

    std::vector<DeviceInfo> out;
    for (cl_platform_id p : platforms) {
        // One broken platform must not hide the others' devices.
        cl_uint n = 0;
        err = clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &n);
        std::vector<cl_device_id> ids(n);
        if (err == CL_SUCCESS && n > 0) err = clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, n, ids.data(), nullptr);
        if (err != CL_SUCCESS || n == 0) {
            if (skipped)
                skipped->push_back("platform \"" + platformString(p, CL_PLATFORM_NAME) + "\" has no device (clGetDeviceIDs: " +
                                   (err == CL_SUCCESS ? "none" : errorName(err)) + ")");
            continue;
        }
        for (cl_device_id d : ids) {
            DeviceInfo info;
            info.index = (int)out.size();
            info.platform = p;
            info.device = d;
            info.platformName = platformString(p, CL_PLATFORM_NAME);
            info.platformVendor = platformString(p, CL_PLATFORM_VENDOR);
            info.platformSuffix = platformString(p, CL_PLATFORM_ICD_SUFFIX_KHR);
            info.deviceName = deviceString(d, CL_DEVICE_NAME);
            info.deviceVendor = deviceString(d, CL_DEVICE_VENDOR);
            info.version = deviceString(d, CL_DEVICE_VERSION);
            cl_device_type type = 0;
            clGetDeviceInfo(d, CL_DEVICE_TYPE, sizeof(type), &type, nullptr);
            info.type = (type & CL_DEVICE_TYPE_GPU) ? "GPU" : (type & CL_DEVICE_TYPE_CPU) ? "CPU"
                      : (type & CL_DEVICE_TYPE_ACCELERATOR) ? "accelerator" : "other";
            clGetDeviceInfo(d, CL_DEVICE_GLOBAL_MEM_SIZE, sizeof(info.globalMemory), &info.globalMemory, nullptr);
            clGetDeviceInfo(d, CL_DEVICE_MAX_MEM_ALLOC_SIZE, sizeof(info.maxAllocation), &info.maxAllocation, nullptr);
            clGetDeviceInfo(d, CL_DEVICE_MAX_COMPUTE_UNITS, sizeof(info.computeUnits), &info.computeUnits, nullptr);
            clGetDeviceInfo(d, CL_DEVICE_MAX_WORK_GROUP_SIZE, sizeof(info.maxWorkGroupSize), &info.maxWorkGroupSize, nullptr);
            cl_uint dims = 0;
            clGetDeviceInfo(d, CL_DEVICE_MAX_WORK_ITEM_DIMENSIONS, sizeof(dims), &dims, nullptr);
            std::vector<size_t> items(std::max<cl_uint>(dims, 1), 0);
            if (dims > 0 &&
                clGetDeviceInfo(d, CL_DEVICE_MAX_WORK_ITEM_SIZES, items.size() * sizeof(size_t), items.data(), nullptr) ==
                    CL_SUCCESS &&
                items[0] > 0 && (info.maxWorkGroupSize == 0 || items[0] < info.maxWorkGroupSize))
                info.maxWorkGroupSize = items[0];
            info.fp64 = deviceString(d, CL_DEVICE_EXTENSIONS).find("cl_khr_fp64") != std::string::npos;
            out.push_back(info);
        }
    }
    return out;
}

std::string noDeviceMessage(const std::vector<std::string>& skipped) {
    if (skipped.empty())
        return "no OpenCL platform found: install an OpenCL driver (Debian: apt-get install pocl-opencl-icd) or check "
               "OCL_ICD_VENDORS / /etc/OpenCL/vendors (" + describeIcdFiles() + ")";
    std::string s = "no OpenCL device found: ";
    for (const std::string& line : skipped) s += line + "; ";
    return s + "install a driver for the hardware, or pocl-opencl-icd (Debian) for the CPU";
}

DeviceInfo selectDevice(const std::string& choice) {
    std::vector<std::string> skipped;
    std::vector<DeviceInfo> devices = listDevices(&skipped);
    if (devices.empty()) throw Error(noDeviceMessage(skipped));
    return chooseDevice(devices, choice);
}

DeviceInfo chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& choice) {
    if (devices.empty()) throw Error("no OpenCL device to choose from");
    if (choice.empty()) {
        for (const DeviceInfo& d : devices)
            if (d.type == "GPU") return d;
        return devices.front();
    }
    const std::string quoted = "--device/KETTLE_DEVICE \"" + choice + "\"";
    bool numeric = std::all_of(choice.begin(), choice.end(), [](unsigned char c) { return std::isdigit(c); });
    if (numeric) {
        // Past 9 digits it is out of range anyway (and stoul could overflow).
        size_t i = choice.size() <= 9 ? std::stoul(choice) : devices.size();
        if (i < devices.size()) return devices[i];
        throw Error(quoted + ": no device has that index; the devices are:" + describeDevices(devices));
    }
    // Platform names first, so "intel" means Intel's platform rather than also every platform
    // running on an Intel CPU (PoCL's device is "pthread-...-Intel(R) Xeon(R) ...").
    const std::string want = lower(choice);
    auto has = [&](const std::string& text) { return lower(text).find(want) != std::string::npos; };
    std::vector<const DeviceInfo*> matches;
    for (const DeviceInfo& d : devices)
        if (has(d.platformName) || has(d.platformVendor) || has(d.platformSuffix)) matches.push_back(&d);
    if (matches.empty())
        for (const DeviceInfo& d : devices)
            if (has(d.deviceName) || has(d.deviceVendor) || has(d.platformName + " / " + d.deviceName)) matches.push_back(&d);
    if (matches.empty()) throw Error(quoted + " matches no OpenCL device; the devices are:" + describeDevices(devices));
    for (const DeviceInfo* d : matches)
        if (d->platform != matches.front()->platform)
            throw Error(quoted + " matches devices of several platforms; give an index or a longer name:" +
                        describeDevices(matches));
    return *matches.front();
}

namespace {

bool isPathChar(char c) { return std::isalnum((unsigned char)c) || c == '/' || c == '_' || c == '.' || c == '-'; }

// The file names in an assembled program's #line markers, longest first (so that no name is
// taken for the tail of a longer one).
std::vector<std::string> sourceFileNames(const std::string& source) {
    std::set<std::string> names;
    std::istringstream in(source);
    std::string line;
    while (std::getline(in, line)) {
        if (line.compare(0, 6, "#line ") != 0) continue;
        size_t open = line.find('"'), close = line.rfind('"');
        if (open != std::string::npos && close > open + 1) names.insert(line.substr(open + 1, close - open - 1));
    }
    std::vector<std::string> v(names.begin(), names.end());
    std::stable_sort(v.begin(), v.end(), [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
    return v;
}

// The end of "name:line[:col]" at s[i] for one of `names`, else 0.
size_t locationEnd(const std::string& s, size_t i, const std::vector<std::string>& names) {
    if (i > 0 && isPathChar(s[i - 1])) return 0;
    for (const std::string& n : names) {
        size_t j = i + n.size();
        if (s.compare(i, n.size(), n) != 0 || j + 1 >= s.size() || s[j] != ':' || !std::isdigit((unsigned char)s[j + 1]))
            continue;
        ++j;
        while (j < s.size() && (std::isdigit((unsigned char)s[j]) ||
                                (s[j] == ':' && j + 1 < s.size() && std::isdigit((unsigned char)s[j + 1]))))
            ++j;
        return j;
    }
    return 0;
}

// Lines of build logs that say nothing (Intel's frame, PoCL's summary).
bool isLogNoise(const std::string& line) {
    return line == "Compilation started" || line == "Compilation failed" || line == "Compilation done" ||
           (line.compare(0, 7, "Device ") == 0 && line.find(" failed to build the program") != std::string::npos);
}

}  // namespace

std::string describeBuildFailure(const std::string& entry, const std::string& deviceName, cl_int code,
                                 const std::string& source, const std::string& log, const std::string& fileRoot) {
    const std::vector<std::string> names = sourceFileNames(source);
    std::vector<std::string> lines;
    std::string headline;
    int errors = 0;
    std::istringstream in(log);
    std::string line;
    while (std::getline(in, line)) {
        while (!line.empty() && std::isspace((unsigned char)line.back())) line.pop_back();
        if (isLogNoise(line) || (lines.empty() && line.empty())) continue;
        // PoCL puts the severity first ("error: f.cl:3:5: text"); clang and the rest after the
        // location ("f.cl:3:5: error: text"). Both become the latter.
        for (const char* severity : {"fatal error", "error", "warning", "note"}) {
            std::string prefix = std::string(severity) + ": ";
            if (line.compare(0, prefix.size(), prefix) != 0) continue;
            std::string rest = line.substr(prefix.size());
            size_t end = locationEnd(rest, 0, names);
            if (end && rest.compare(end, 2, ": ") == 0)
                line = rest.substr(0, end) + ": " + severity + rest.substr(end);
            break;
        }
        size_t end = locationEnd(line, 0, names);
        bool isError = end && (line.compare(end, 9, ": error: ") == 0 || line.compare(end, 15, ": fatal error: ") == 0);
        std::string rooted;
        for (size_t i = 0; i < line.size();) {
            size_t e = locationEnd(line, i, names);
            if (e) {
                size_t nameEnd = line.find(':', i);  // names hold no ':'
                rooted += fileRoot + line.substr(i, nameEnd - i);
                rooted += line.substr(nameEnd, e - nameEnd);
                i = e;
            } else {
                rooted += line[i++];
            }
        }
        if (isError && ++errors == 1) headline = rooted;
        lines.push_back(rooted);
    }
    while (!lines.empty() && lines.back().empty()) lines.pop_back();

    std::string what = "building OpenCL program " + entry + " for " + deviceName + " failed: " + errorName(code);
    if (errors > 1) what += " (" + std::to_string(errors) + " errors)";
    if (!headline.empty()) what = headline + "\n" + what;
    bool onlyHeadline = lines.size() == 1 && lines.front() == headline;
    if (lines.empty()) return what + (headline.empty() ? " (the compiler left no log)" : "");
    if (onlyHeadline) return what;
    const size_t maxLines = 60;  // the first errors are the ones to read; a cascade can be long
    what += "; compiler log:";
    for (size_t i = 0; i < lines.size() && i < maxLines; ++i) what += "\n" + lines[i];
    if (lines.size() > maxLines) what += "\n... " + std::to_string(lines.size() - maxLines) + " more lines";
    return what;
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

    // No -cl-fast-relaxed-math: it implies finite-math-only, and the kernels test isfinite/isinf
    // (pdf guards, dropping NaN/Inf samples) and use INFINITY for misses and distant lights.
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
        while (!log.empty() && log.back() == '\0') log.pop_back();
        clReleaseProgram(prog);
        // Names as the user can open them: the folder in developer mode, else the repository's.
        std::string root = devDir && *devDir ? std::string(devDir) : "src/cl";
        if (root.back() != '/') root += '/';
        throw BuildError(describeBuildFailure(entry, device_.deviceName, err, source, log, root), err);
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
        throw Error("an OpenCL buffer of " + std::to_string(bytes) + " bytes exceeds the device's largest allocation (" +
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

Kernel::Kernel(Context& ctx, cl_kernel k, std::string name) : ctx_(&ctx), kernel_(k), name_(std::move(name)) {
    // Failed queries leave the limits unknown; the launch then reports any error itself.
    cl_device_id dev = ctx.device().device;
    size_t most = 0;
    if (clGetKernelWorkGroupInfo(k, dev, CL_KERNEL_WORK_GROUP_SIZE, sizeof(most), &most, nullptr) == CL_SUCCESS)
        maxLocal_ = most;
    size_t compiled[3] = {0, 0, 0};
    if (clGetKernelWorkGroupInfo(k, dev, CL_KERNEL_COMPILE_WORK_GROUP_SIZE, sizeof(compiled), compiled, nullptr) ==
        CL_SUCCESS)
        requiredLocal_ = compiled[0];
}

Kernel::~Kernel() {
    if (kernel_) clReleaseKernel(kernel_);
}

Kernel::Kernel(Kernel&& o) noexcept
    : ctx_(o.ctx_), kernel_(o.kernel_), name_(std::move(o.name_)), maxLocal_(o.maxLocal_), requiredLocal_(o.requiredLocal_) {
    o.kernel_ = nullptr;
}

Kernel& Kernel::arg(cl_uint index, const Buffer& b) {
    cl_mem m = b.mem();
    setRaw(index, sizeof(cl_mem), &m);
    return *this;
}

void Kernel::setRaw(cl_uint index, size_t size, const void* value) {
    check(clSetKernelArg(kernel_, index, size, value),
          ("clSetKernelArg(" + name_ + ", " + std::to_string(index) + ")").c_str());
}

cl_uint Kernel::argCount() const {
    cl_uint n = 0;
    check(clGetKernelInfo(kernel_, CL_KERNEL_NUM_ARGS, sizeof(n), &n, nullptr),
          ("clGetKernelInfo(" + name_ + ", CL_KERNEL_NUM_ARGS)").c_str());
    return n;
}

size_t Kernel::localSize(size_t preferred) const {
    if (requiredLocal_) return requiredLocal_;  // anything else is CL_INVALID_WORK_GROUP_SIZE
    size_t local = preferred;
    if (maxLocal_) local = std::min(local, maxLocal_);
    if (ctx_->device().maxWorkGroupSize) local = std::min(local, ctx_->device().maxWorkGroupSize);
    return std::max<size_t>(local, 1);
}

void Kernel::run(size_t global, size_t local) {
    if (global == 0) return;
    local = localSize(local);
    size_t rounded = (global + local - 1) / local * local;
    check(clEnqueueNDRangeKernel(ctx_->queue(), kernel_, 1, nullptr, &rounded, &local, 0, nullptr, nullptr),
          ("clEnqueueNDRangeKernel(" + name_ + ", global " + std::to_string(rounded) + ", local " +
           std::to_string(local) + ")").c_str());
    check(clFinish(ctx_->queue()), ("clFinish after " + name_).c_str());
}

}  // namespace kettle::ocl
