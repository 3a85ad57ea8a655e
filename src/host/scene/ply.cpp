#include "scene/ply.h"

#include "scene/file_io.h"
#include "scene/tokenizer.h"

#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace kettle {

namespace {

// --- Header model --------------------------------------------------------------------------------

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyFormat { Ascii, BinaryLE, BinaryBE };

struct PlyTypeName {
    const char* name;
    PlyType type;
};

// Both the classic and the sized spellings are in use.
const PlyTypeName kPlyTypes[] = {
    {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
    {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
    {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
    {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
    {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
    {"float64", PlyType::Float64},
};

size_t typeSize(PlyType t) {
    switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
    }
    return 1;
}

bool isIntegerType(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

void integerRange(PlyType t, long long& lo, long long& hi) {
    switch (t) {
    case PlyType::Int8: lo = INT8_MIN; hi = INT8_MAX; break;
    case PlyType::UInt8: lo = 0; hi = UINT8_MAX; break;
    case PlyType::Int16: lo = INT16_MIN; hi = INT16_MAX; break;
    case PlyType::UInt16: lo = 0; hi = UINT16_MAX; break;
    case PlyType::Int32: lo = INT32_MIN; hi = INT32_MAX; break;
    default: lo = 0; hi = UINT32_MAX; break;
    }
}

struct PlyProperty {
    std::string name;
    bool isList = false;
    PlyType countType = PlyType::UInt8;  // lists only
    PlyType type = PlyType::Float32;     // the value type, or the list's item type
};

struct PlyElement {
    std::string name;
    uint64_t count = 0;
    std::vector<PlyProperty> props;
    int headerLine = 0;

    int find(const char* n) const {
        for (size_t i = 0; i < props.size(); ++i)
            if (props[i].name == n) return int(i);
        return -1;
    }
};

// --- Reader --------------------------------------------------------------------------------------

class PlyReader {
public:
    PlyReader(const std::string& bytes, const std::string& name, const SourceLoc& referencedFrom)
        : data_(bytes), name_(name), ref_(referencedFrom) {}

    SceneMesh read() {
        readHeader();
        const PlyElement* vertexElem = nullptr;
        const PlyElement* faceElem = nullptr;
        for (const PlyElement& e : elements_) {
            if (e.name == "vertex") vertexElem = &e;
            if (e.name == "face") faceElem = &e;
        }
        if (!vertexElem || vertexElem->count == 0) fail("the file has no vertices");
        if (!faceElem || faceElem->count == 0) fail("the file has no faces");
        if (vertexElem->count > UINT32_MAX) fail("too many vertices for 32-bit indices");
        vertexCount_ = vertexElem->count;
        // Check the layout before reading any data, so a wrong header is reported as such.
        findVertexLayout(*vertexElem);
        findFaceLayout(*faceElem);

        for (const PlyElement& e : elements_) {
            if (&e == vertexElem) readVertices(e);
            else if (&e == faceElem) readFaces(e);
            else skipElement(e);
        }
        // Data after the last element is ignored, as other PLY readers do.
        return std::move(mesh_);
    }

private:
    // Fails at the PLY file (with a line for ascii data, where we know it).
    [[noreturn]] void fail(const std::string& message, int line = 0) const {
        std::string m = message;
        if (!ref_.file.empty()) m += " (PLY file used by " + ref_.str() + ")";
        throw SceneError(SourceLoc{name_, line, 0}, m);
    }

    std::string entry(const PlyElement& e, uint64_t i) const {
        return "element \"" + e.name + "\" " + std::to_string(i) + " (of " + std::to_string(e.count) + ")";
    }

    [[noreturn]] void truncated(const PlyElement& e, uint64_t i) const {
        // No line: past the last token, the line number would only point at the file's end.
        fail("unexpected end of file in " + entry(e, i) + ": the file is truncated or has fewer " +
             e.name + " entries than its header says");
    }

    // -- Header --

    // Next header line (without its line ending); false at the end of the data.
    bool headerLine(std::string& out) {
        if (pos_ >= data_.size()) return false;
        size_t end = data_.find('\n', pos_);
        if (end == std::string::npos) end = data_.size();
        out = data_.substr(pos_, end - pos_);
        if (!out.empty() && out.back() == '\r') out.pop_back();
        pos_ = end < data_.size() ? end + 1 : end;
        ++line_;
        return true;
    }

    static std::vector<std::string> words(const std::string& s) {
        std::vector<std::string> w;
        size_t i = 0;
        while (i < s.size()) {
            while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
            size_t start = i;
            while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
            if (i > start) w.push_back(s.substr(start, i - start));
        }
        return w;
    }

    PlyType parseType(const std::string& s) const {
        for (const PlyTypeName& t : kPlyTypes)
            if (s == t.name) return t.type;
        fail("unknown PLY property type \"" + s + "\"", line_);
    }

    void readHeader() {
        std::string line;
        if (!headerLine(line) || words(line) != std::vector<std::string>{"ply"})
            fail("not a PLY file (it does not start with \"ply\")");
        bool haveFormat = false;
        while (true) {
            if (!headerLine(line)) fail("truncated PLY header: no \"end_header\"");
            std::vector<std::string> w = words(line);
            if (w.empty()) continue;
            const std::string& key = w[0];
            if (key == "end_header") break;
            if (key == "comment" || key == "obj_info") continue;
            if (key == "format") {
                if (w.size() != 3) fail("malformed PLY format line", line_);
                if (w[1] == "ascii") format_ = PlyFormat::Ascii;
                else if (w[1] == "binary_little_endian") format_ = PlyFormat::BinaryLE;
                else if (w[1] == "binary_big_endian") format_ = PlyFormat::BinaryBE;
                else fail("unsupported PLY format \"" + w[1] + "\"", line_);
                haveFormat = true;
            } else if (key == "element") {
                if (w.size() != 3) fail("malformed PLY element line", line_);
                long long count = 0;
                if (parseInteger(w[2], 0, std::numeric_limits<long long>::max(), count) != NumberStatus::Ok)
                    fail("bad element count \"" + w[2] + "\" for element \"" + w[1] + "\"", line_);
                for (const PlyElement& e : elements_)
                    if (e.name == w[1]) fail("element \"" + w[1] + "\" is declared twice", line_);
                PlyElement e;
                e.name = w[1];
                e.count = uint64_t(count);
                e.headerLine = line_;
                elements_.push_back(std::move(e));
            } else if (key == "property") {
                if (elements_.empty()) fail("PLY property before any element", line_);
                PlyProperty p;
                if (w.size() == 5 && w[1] == "list") {
                    p.isList = true;
                    p.countType = parseType(w[2]);
                    p.type = parseType(w[3]);
                    p.name = w[4];
                } else if (w.size() == 3 && w[1] != "list") {
                    p.type = parseType(w[1]);
                    p.name = w[2];
                } else {
                    fail("malformed PLY property line", line_);
                }
                elements_.back().props.push_back(std::move(p));
            } else {
                fail("unknown PLY header line \"" + line + "\"", line_);
            }
        }
        if (!haveFormat) fail("PLY header has no format line");
        // From here on line_ is the line the ascii reader is on (the first data line).
        ++line_;
    }

    // -- Values --

    // Lower bound on the bytes one entry of `e` takes, to bound its count before allocating.
    // `minListItems` applies to the lists we require to be non-trivial (face indices).
    size_t minEntryBytes(const PlyElement& e, int indexList) const {
        size_t n = 0;
        for (size_t i = 0; i < e.props.size(); ++i) {
            const PlyProperty& p = e.props[i];
            size_t items = int(i) == indexList ? 3 : 0;
            if (format_ == PlyFormat::Ascii) n += 1 + items;  // >= 1 character per token
            else n += p.isList ? typeSize(p.countType) + items * typeSize(p.type) : typeSize(p.type);
        }
        return n;
    }

    void checkRoom(const PlyElement& e, int indexList) const {
        size_t perEntry = minEntryBytes(e, indexList);
        size_t left = data_.size() - pos_;
        if (perEntry > 0 && e.count > left / perEntry)
            fail("element \"" + e.name + "\" declares " + std::to_string(e.count) + " entries, but only " +
                     std::to_string(left) + " bytes of data remain: the file is truncated or its header is wrong",
                 e.headerLine);
    }

    // One value, as a double (exact for every PLY integer type).
    double readValue(PlyType t, const PlyElement& e, uint64_t i) {
        if (format_ == PlyFormat::Ascii) return readAsciiValue(t, e, i);
        size_t size = typeSize(t);
        if (data_.size() - pos_ < size) truncated(e, i);
        uint64_t bits = 0;
        for (size_t b = 0; b < size; ++b) {
            uint64_t byte = uint8_t(data_[pos_ + (format_ == PlyFormat::BinaryLE ? b : size - 1 - b)]);
            bits |= byte << (8 * b);
        }
        pos_ += size;
        switch (t) {
        case PlyType::Int8: return double(int8_t(uint8_t(bits)));
        case PlyType::UInt8: return double(uint8_t(bits));
        case PlyType::Int16: return double(int16_t(uint16_t(bits)));
        case PlyType::UInt16: return double(uint16_t(bits));
        case PlyType::Int32: return double(int32_t(uint32_t(bits)));
        case PlyType::UInt32: return double(uint32_t(bits));
        case PlyType::Float32: {
            uint32_t b32 = uint32_t(bits);
            float f;
            std::memcpy(&f, &b32, 4);
            return double(f);
        }
        case PlyType::Float64: {
            double d;
            std::memcpy(&d, &bits, 8);
            return d;
        }
        }
        return 0.0;
    }

    double readAsciiValue(PlyType t, const PlyElement& e, uint64_t i) {
        // Tokens are whitespace-separated; entries are usually one per line but need not be.
        const size_t n = data_.size();
        while (pos_ < n && std::isspace(static_cast<unsigned char>(data_[pos_]))) {
            if (data_[pos_] == '\n') ++line_;
            ++pos_;
        }
        if (pos_ >= n) truncated(e, i);
        size_t start = pos_;
        while (pos_ < n && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
        std::string tok = data_.substr(start, pos_ - start);
        if (isIntegerType(t)) {
            long long lo, hi, v = 0;
            integerRange(t, lo, hi);
            if (parseInteger(tok, lo, hi, v) != NumberStatus::Ok)
                fail("bad integer \"" + tok + "\" in " + entry(e, i), line_);
            return double(v);
        }
        double v = 0.0;
        NumberStatus s = parseDouble(tok, v);
        if (s == NumberStatus::OutOfRange) return HUGE_VAL;  // caught as non-finite where it matters
        if (s != NumberStatus::Ok) fail("bad number \"" + tok + "\" in " + entry(e, i), line_);
        return v;
    }

    // Reads a list's length: a non-negative integer.
    uint64_t readCount(const PlyProperty& p, const PlyElement& e, uint64_t i) {
        double c = readValue(p.countType, e, i);
        if (!(c >= 0.0) || c != std::floor(c) || c > double(UINT32_MAX))
            fail("bad list length in property \"" + p.name + "\" of " + entry(e, i), lineForErrors());
        return uint64_t(c);
    }

    void skipList(const PlyProperty& p, uint64_t count, const PlyElement& e, uint64_t i) {
        if (format_ == PlyFormat::Ascii) {
            // Each item consumes at least one byte or fails, so this loop ends at the file's end.
            for (uint64_t k = 0; k < count; ++k) readValue(p.type, e, i);
            return;
        }
        size_t left = data_.size() - pos_;
        if (count > left / typeSize(p.type)) truncated(e, i);
        pos_ += size_t(count) * typeSize(p.type);
    }

    void skipProperty(const PlyProperty& p, const PlyElement& e, uint64_t i) {
        if (p.isList) skipList(p, readCount(p, e, i), e, i);
        else readValue(p.type, e, i);
    }

    int lineForErrors() const { return format_ == PlyFormat::Ascii ? line_ : 0; }

    // A float from a double, refusing NaN, infinities and values beyond float range (whose
    // conversion would be undefined behaviour).
    static bool toFloat(double d, float& out) {
        if (!(std::fabs(d) <= double(FLT_MAX))) return false;
        out = float(d);
        return true;
    }

    // -- Elements --

    // Which vertex properties hold what (indices into PlyElement::props; -1 if absent).
    struct VertexLayout {
        int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, u = -1, v = -1;
    };

    void findVertexLayout(const PlyElement& e) {
        VertexLayout& l = vertexLayout_;
        l.x = e.find("x");
        l.y = e.find("y");
        l.z = e.find("z");
        if (l.x < 0 || l.y < 0 || l.z < 0) fail("the vertex element has no x, y and z properties", e.headerLine);
        l.nx = e.find("nx");
        l.ny = e.find("ny");
        l.nz = e.find("nz");
        bool hasN = l.nx >= 0 && l.ny >= 0 && l.nz >= 0;
        if (!hasN && (l.nx >= 0 || l.ny >= 0 || l.nz >= 0))
            fail("the vertex element has only some of nx, ny, nz", e.headerLine);
        if (!hasN) l.nx = l.ny = l.nz = -1;
        // Texture coordinates go by several names (pbrt-v4 reads the same four pairs).
        const char* uvNames[][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
        for (auto& pair : uvNames) {
            int a = e.find(pair[0]), b = e.find(pair[1]);
            if (a >= 0 && b >= 0) {
                l.u = a;
                l.v = b;
                break;
            }
        }
        for (int k : {l.x, l.y, l.z, l.nx, l.ny, l.nz, l.u, l.v})
            if (k >= 0 && e.props[size_t(k)].isList)
                fail("vertex property \"" + e.props[size_t(k)].name + "\" is a list", e.headerLine);
    }

    void findFaceLayout(const PlyElement& e) {
        faceList_ = e.find("vertex_indices");
        if (faceList_ < 0) faceList_ = e.find("vertex_index");
        if (faceList_ < 0) fail("the face element has no vertex_indices list", e.headerLine);
        const PlyProperty& list = e.props[size_t(faceList_)];
        if (!list.isList) fail("face property \"" + list.name + "\" is not a list", e.headerLine);
    }

    void readVertices(const PlyElement& e) {
        const VertexLayout& l = vertexLayout_;
        const int ix = l.x, iy = l.y, iz = l.z, inx = l.nx, iny = l.ny, inz = l.nz, iu = l.u, iv = l.v;
        const bool hasN = inx >= 0;

        checkRoom(e, -1);
        const size_t n = size_t(e.count);
        mesh_.positions.resize(n);
        if (hasN) mesh_.normals.resize(n);
        if (iu >= 0) mesh_.uvs.resize(n);

        std::vector<double> v(e.props.size(), 0.0);
        for (uint64_t i = 0; i < e.count; ++i) {
            int entryLine = 0;
            for (size_t k = 0; k < e.props.size(); ++k) {
                const PlyProperty& p = e.props[k];
                if (p.isList) skipProperty(p, e, i);
                else v[k] = readValue(p.type, e, i);
                if (k == 0) entryLine = lineForErrors();
            }
            glm::vec3& pos = mesh_.positions[i];
            if (!toFloat(v[size_t(ix)], pos.x) || !toFloat(v[size_t(iy)], pos.y) || !toFloat(v[size_t(iz)], pos.z))
                fail("vertex " + std::to_string(i) + " has a non-finite position", entryLine);
            if (hasN) {
                glm::vec3 nrm;
                if (!toFloat(v[size_t(inx)], nrm.x) || !toFloat(v[size_t(iny)], nrm.y) ||
                    !toFloat(v[size_t(inz)], nrm.z))
                    fail("vertex " + std::to_string(i) + " has a non-finite normal", entryLine);
                float len = glm::length(nrm);
                if (!(len > 0.0f) || !std::isfinite(len))
                    fail("vertex " + std::to_string(i) + " has a zero-length normal", entryLine);
                mesh_.normals[i] = nrm / len;
            }
            if (iu >= 0) {
                glm::vec2& uv = mesh_.uvs[i];
                if (!toFloat(v[size_t(iu)], uv.x) || !toFloat(v[size_t(iv)], uv.y))
                    fail("vertex " + std::to_string(i) + " has non-finite texture coordinates", entryLine);
            }
        }
    }

    void readFaces(const PlyElement& e) {
        const int il = faceList_;
        checkRoom(e, il);
        mesh_.indices.reserve(size_t(e.count) * 3);
        for (uint64_t i = 0; i < e.count; ++i) {
            for (size_t k = 0; k < e.props.size(); ++k) {
                const PlyProperty& p = e.props[k];
                if (int(k) != il) {
                    skipProperty(p, e, i);
                    continue;
                }
                uint64_t count = readCount(p, e, i);
                int faceLine = lineForErrors();
                if (count < 3 || count > 4)
                    fail("face " + std::to_string(i) + " has " + std::to_string(count) +
                             " vertices; only triangles and quads are supported",
                         faceLine);
                uint32_t idx[4];
                for (uint64_t c = 0; c < count; ++c) {
                    double d = readValue(p.type, e, i);
                    if (!(d >= 0.0) || d != std::floor(d) || d >= double(vertexCount_))
                        fail("face " + std::to_string(i) + ": vertex index " + formatIndex(d) +
                                 " is out of range (the file has " + std::to_string(vertexCount_) + " vertices)",
                             lineForErrors());
                    idx[c] = uint32_t(d);
                }
                mesh_.indices.insert(mesh_.indices.end(), {idx[0], idx[1], idx[2]});
                if (count == 4) mesh_.indices.insert(mesh_.indices.end(), {idx[0], idx[2], idx[3]});
            }
        }
    }

    static std::string formatIndex(double d) {
        if (std::fabs(d) < 1e15 && d == std::floor(d)) return std::to_string((long long)d);
        return std::to_string(d);
    }

    void skipElement(const PlyElement& e) {
        if (e.props.empty()) return;  // nothing stored, whatever the count
        checkRoom(e, -1);
        bool fixed = format_ != PlyFormat::Ascii;
        size_t bytes = 0;
        for (const PlyProperty& p : e.props) {
            if (p.isList) fixed = false;
            bytes += typeSize(p.type);
        }
        if (fixed) {
            // checkRoom bounded count * bytes by what is left.
            pos_ += size_t(e.count) * bytes;
            return;
        }
        for (uint64_t i = 0; i < e.count; ++i)
            for (const PlyProperty& p : e.props) skipProperty(p, e, i);
    }

    const std::string& data_;
    std::string name_;
    SourceLoc ref_;
    size_t pos_ = 0;
    int line_ = 0;  // header lines read, then the current ascii data line
    PlyFormat format_ = PlyFormat::Ascii;
    std::vector<PlyElement> elements_;
    uint64_t vertexCount_ = 0;
    VertexLayout vertexLayout_;
    int faceList_ = -1;  // the vertex index list among the face properties
    SceneMesh mesh_;
};

}  // namespace

SceneMesh readPlyData(const std::string& bytes, const std::string& name, const SourceLoc& referencedFrom) {
    PlyReader reader(bytes, name, referencedFrom);
    return reader.read();
}

SceneMesh readPly(const std::string& path, const SourceLoc& referencedFrom) {
    std::string why;
    std::optional<std::string> bytes = readWholeFile(path, &why);
    if (!bytes) {
        SourceLoc at = referencedFrom.file.empty() ? SourceLoc{path, 0, 0} : referencedFrom;
        throw SceneError(at, "cannot read PLY file \"" + path + "\": " + why);
    }
    return readPlyData(*bytes, path, referencedFrom);
}

}  // namespace kettle
