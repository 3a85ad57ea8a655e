#include "scene/file_io.h"

#include <cerrno>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace kettle {

std::optional<std::string> readWholeFile(const std::string& path, std::string* why) {
    namespace fs = std::filesystem;
    std::error_code ec;
    // ifstream happily "opens" a directory on Linux; refuse anything but a regular file first.
    if (!fs::exists(path, ec)) {
        if (why) *why = "no such file";
        return std::nullopt;
    }
    if (!fs::is_regular_file(path, ec)) {
        if (why) *why = "not a regular file";
        return std::nullopt;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (why) *why = std::strerror(errno);
        return std::nullopt;
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) {
        if (why) *why = "read error";
        return std::nullopt;
    }
    return std::move(ss).str();
}

namespace {

struct Fnv1a64 {
    uint64_t h = 0xcbf29ce484222325ull;
    void add(const unsigned char* p, size_t n) {
        for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
    }
    void add(uint64_t v) {
        unsigned char b[8];
        for (int i = 0; i < 8; ++i) b[i] = (unsigned char)(v >> (8 * i));
        add(b, 8);
    }
    std::string hex() const {
        char s[17];
        std::snprintf(s, sizeof s, "%016" PRIx64, h);
        return s;
    }
};

}  // namespace

std::string fingerprintFiles(const std::vector<std::string>& paths) {
    Fnv1a64 hash;
    std::vector<unsigned char> buf(1 << 16);
    for (const std::string& path : paths) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(path, ec);
        std::ifstream in(path, std::ios::binary);
        if (ec || !in) throw std::runtime_error(path + ": cannot be read to fingerprint the scene");
        hash.add((uint64_t)size);  // so file boundaries count: "ab" + "c" differs from "a" + "bc"
        while (in) {
            in.read(reinterpret_cast<char*>(buf.data()), (std::streamsize)buf.size());
            hash.add(buf.data(), (size_t)in.gcount());
        }
        if (in.bad()) throw std::runtime_error(path + ": read error while fingerprinting the scene");
    }
    return hash.hex();
}

std::string fingerprintText(const std::string& text) {
    Fnv1a64 hash;
    hash.add((uint64_t)text.size());
    hash.add(reinterpret_cast<const unsigned char*>(text.data()), text.size());
    return hash.hex();
}

}  // namespace kettle
