// Reading whole input files (scenes, includes, PLY meshes) into memory.
#pragma once

#include <optional>
#include <string>

namespace kettle {

// The file's bytes, or nullopt with `*why` set (e.g. "No such file or directory").
std::optional<std::string> readWholeFile(const std::string& path, std::string* why);

}  // namespace kettle
