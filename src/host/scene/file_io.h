// Reading whole input files (scenes, includes, PLY meshes) into memory.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace kettle {

// The file's bytes, or nullopt with `*why` set (e.g. "No such file or directory").
std::optional<std::string> readWholeFile(const std::string& path, std::string* why);

// 16 hex digits: FNV-1a (64-bit) over each file's size and bytes, in order. Tells whether two
// renders read the same inputs (Scene::inputFiles), wherever the files live; not cryptographic.
// Throws std::runtime_error naming a file that cannot be read.
std::string fingerprintFiles(const std::vector<std::string>& paths);
// The same hash over text in memory.
std::string fingerprintText(const std::string& text);

}  // namespace kettle
