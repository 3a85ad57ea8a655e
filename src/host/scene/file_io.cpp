#include "scene/file_io.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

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

}  // namespace kettle
