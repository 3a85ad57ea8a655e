#include "cl/source_assembler.h"

#include "cl/embedded_sources.h"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace kettle::ocl {
namespace {

bool loadSource(const std::string& path, const std::string& sourceDir, std::string& text) {
    if (sourceDir.empty()) {
        for (const EmbeddedSource& s : embeddedSources()) {
            if (path == s.path) {
                text = s.text;
                return true;
            }
        }
        return false;
    }
    std::ifstream in(sourceDir + "/" + path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
    return true;
}

// The quoted name of an `#include "name"` line, or "" if the line is not one.
std::string includedName(const std::string& line) {
    size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || line[i] != '#') return "";
    i = line.find_first_not_of(" \t", i + 1);
    if (i == std::string::npos || line.compare(i, 7, "include") != 0) return "";
    size_t open = line.find('"', i + 7);
    if (open == std::string::npos) return "";
    size_t close = line.find('"', open + 1);
    if (close == std::string::npos) return "";
    return line.substr(open + 1, close - open - 1);
}

void append(const std::string& path, const std::string& sourceDir, std::set<std::string>& done,
            std::string& out, int depth) {
    if (!done.insert(path).second) return;
    if (depth > 64) throw std::runtime_error("OpenCL include nesting too deep at " + path);
    std::string text;
    if (!loadSource(path, sourceDir, text))
        throw std::runtime_error("OpenCL source not found: " + path +
                                 (sourceDir.empty() ? " (embedded)" : " in " + sourceDir));
    std::istringstream lines(text);
    std::string line;
    int number = 0;
    out += "#line 1 \"" + path + "\"\n";
    while (std::getline(lines, line)) {
        ++number;
        std::string inc = includedName(line);
        if (inc.empty()) {
            out += line;
            out += '\n';
            continue;
        }
        std::string probe;
        if (!loadSource(inc, sourceDir, probe))
            throw std::runtime_error(path + ":" + std::to_string(number) +
                                     ": OpenCL include not found: \"" + inc + "\"");
        append(inc, sourceDir, done, out, depth + 1);
        out += "#line " + std::to_string(number + 1) + " \"" + path + "\"\n";
    }
}

}  // namespace

std::string assembleSource(const std::string& entryPath, const std::string& sourceDir) {
    std::set<std::string> done;
    std::string out;
    append(entryPath, sourceDir, done, out, 0);
    return out;
}

}  // namespace kettle::ocl
