// Turns an OpenCL entry file into one translation unit: #include "..." resolved against src/cl/
// (embedded copy, or a directory on disk in developer mode), each file once, with #line markers
// so the compiler's messages name the real file and line.
#pragma once

#include <string>

namespace kettle::ocl {

// sourceDir empty: use the embedded sources. Otherwise read from that directory (developer mode).
// Throws std::runtime_error naming the including file and line for a missing include.
std::string assembleSource(const std::string& entryPath, const std::string& sourceDir);

}  // namespace kettle::ocl
