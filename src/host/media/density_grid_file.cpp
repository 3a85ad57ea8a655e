#include "media/density_grid_file.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>

namespace kettle {

namespace {

// Our own refusals, kept apart from what OpenVDB throws so the catch-all below never rewords them.
struct DensityGridFileError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
    throw DensityGridFileError(path + ": " + what);
}

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

// Our own checks before OpenVDB's, whose messages for these cases are vague ("could not open").
void checkReadableVdb(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
    if (!std::filesystem::is_regular_file(path, ec)) fail(path, "not a regular file");
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot be opened for reading");
    // Every OpenVDB file starts with the 64-bit magic number 0x56444220 ("VDB "), little endian.
    unsigned char head[8] = {};
    in.read(reinterpret_cast<char*>(head), sizeof head);
    const unsigned char magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};
    if (in.gcount() != 8 || std::memcmp(head, magic, 8) != 0) fail(path, "not an OpenVDB (.vdb) file");
}

// OpenVDB's File reader does not notice a file cut short inside the last grid: it returns the grid
// with the missing values silently zeroed. The file's grid index records where every grid ends,
// so read that index the way OpenVDB's File does (Archive's protected readers) and compare.
class VdbGridIndex : public openvdb::io::Archive {
public:
    // The byte offset where the last grid ends, or -1 if the file records no offsets.
    int64_t gridsEnd(std::istream& is) {
        readHeader(is);
        if (!inputHasGridOffsets()) return -1;
        setFormatVersion(is);
        setLibraryVersion(is);
        setDataCompression(is);
        openvdb::MetaMap().readMeta(is);
        const int32_t count = readGridCount(is);
        int64_t end = int64_t(is.tellg());
        for (int32_t i = 0; i < count && is; ++i) {
            openvdb::io::GridDescriptor grid;
            grid.read(is);
            end = std::max(end, grid.getEndPos());
            is.seekg(grid.getEndPos());
        }
        return end;
    }
};

void checkNotTruncated(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    const int64_t end = VdbGridIndex().gridsEnd(in);
    if (!in) fail(path, "OpenVDB could not read it: the file is truncated (it ends inside its header or grid index)");
    const auto size = int64_t(std::filesystem::file_size(path));
    if (end < 0) {
        // Written as a stream (openvdb::io::Stream): no index to check against, so read every
        // grid in sequence and see that the reading ends where the file does.
        std::ifstream s(path, std::ios::binary);
        openvdb::io::Stream stream(s, /*delayLoad=*/false);
        stream.getGrids();
        if (!s || int64_t(s.tellg()) != size)
            fail(path, "OpenVDB could not read it: the file is truncated or has trailing bytes (its grids end "
                       "before its " + std::to_string(size) + " bytes do)");
        return;
    }
    if (end > size)
        fail(path, "OpenVDB could not read it: the file is truncated (its grid index says the grids end at byte " +
                       std::to_string(end) + ", but it holds " + std::to_string(size) + " bytes)");
}

// OpenVDB's messages can quote garbage read from a corrupt file; keep them readable.
std::string shortened(const std::string& what) {
    const size_t limit = 200;
    return what.size() <= limit ? what : what.substr(0, limit) + "...";
}

std::string quotedNames(const std::vector<std::string>& names) {
    if (names.empty()) return "the file holds no grids";
    std::string s = "the file holds ";
    for (size_t i = 0; i < names.size(); ++i) s += (i ? ", \"" : "\"") + names[i] + "\"";
    return s;
}

DensityGridData readVdb(const std::string& path, size_t maxVoxels) {
    openvdb::initialize();  // registers the grid types; idempotent and thread-safe
    checkNotTruncated(path);
    openvdb::io::File file(path);
    file.open(false);  // no delayed loading (memory mapping): readGrid reads the voxels at once

    const std::string want = "density";
    std::vector<std::string> names;
    for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(it.gridName());
    if (!file.hasGrid(want)) fail(path, "no grid named \"density\"; " + quotedNames(names));

    // The type from the metadata first, so a wrong-typed grid's voxels are never read.
    openvdb::GridBase::Ptr meta = file.readGridMetadata(want);
    if (!meta->isType<openvdb::FloatGrid>())
        fail(path, "grid \"density\" holds " + meta->valueType() + " values (" + meta->type() +
                       "); a float grid is needed");
    openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid(want));
    file.close();
    if (!grid) fail(path, "grid \"density\" could not be read as a float grid");

    const openvdb::math::Transform& xf = grid->transform();
    if (!xf.isLinear())
        fail(path, "grid \"density\" has a non-linear transform (" + xf.mapType() +
                       "); only linear (affine) index-to-world transforms are supported");

    if (grid->activeVoxelCount() == 0) fail(path, "grid \"density\" is empty (no active voxels)");
    const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();

    // Dimensions in 64 bits: an index box can span the whole int32 range.
    const int64_t dx = int64_t(box.max().x()) - box.min().x() + 1;
    const int64_t dy = int64_t(box.max().y()) - box.min().y() + 1;
    const int64_t dz = int64_t(box.max().z()) - box.min().z() + 1;
    const uint64_t limit = maxVoxels;
    // Overflow-free `dx * dy * dz > limit`.
    const bool tooLarge = dx > INT_MAX || dy > INT_MAX || dz > INT_MAX || uint64_t(dx) > limit ||
                          uint64_t(dy) > limit / uint64_t(dx) ||
                          uint64_t(dz) > limit / (uint64_t(dx) * uint64_t(dy));
    if (tooLarge)
        fail(path, "grid \"density\" needs a dense box of " + std::to_string(dx) + " x " + std::to_string(dy) +
                       " x " + std::to_string(dz) + " voxels, over the limit of " + std::to_string(maxVoxels) +
                       " voxels");

    DensityGridData out;
    out.nx = int(dx);
    out.ny = int(dy);
    out.nz = int(dz);
    out.indexMin = glm::ivec3(box.min().x(), box.min().y(), box.min().z());

    // OpenVDB maps row vectors (world = [i j k 1] * M, translation in row 3); glm maps column
    // vectors with m[column][row], so element (r, c) of M goes to m[r][c].
    const openvdb::math::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out.worldFromIndex[r][c] = float(m(r, c));

    // Background everywhere, then the active values (voxels and tiles) on top: inactive voxels may
    // hold any value in OpenVDB, and the background is what they mean.
    out.density.assign(size_t(dx) * size_t(dy) * size_t(dz), grid->background());
    const openvdb::Coord lo = box.min();
    auto at = [&](const openvdb::Coord& c) -> float& {
        return out.density[(size_t(c.z() - lo.z()) * size_t(dy) + size_t(c.y() - lo.y())) * size_t(dx) +
                           size_t(c.x() - lo.x())];
    };
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue()) {
            at(it.getCoord()) = *it;
        } else {
            const openvdb::CoordBBox tile = it.getBoundingBox();
            for (auto c = tile.begin(); c; ++c) at(*c) = *it;
        }
    }

    for (float v : out.density) {
        if (!std::isfinite(v)) ++out.nonFinite;
        else if (v < 0.0f) ++out.negative;
    }
    return out;
}

}  // namespace

DensityGridData readDensityGridFile(const std::string& path, size_t maxVoxels) {
    if (lowerExtension(path) == ".nvdb")
        fail(path, "NanoVDB (.nvdb) files are not supported (this build has no NanoVDB headers: "
                   "Debian 12's libopenvdb-dev does not ship them); convert the grid to OpenVDB (.vdb)");
    checkReadableVdb(path);
    // A truncated or corrupt file: say which file, keep OpenVDB's reason. OpenVDB trusts the sizes
    // it reads, so a corrupt one can surface as std::bad_alloc (seen on a CI machine with less
    // memory) or another standard exception rather than an openvdb::Exception.
    try {
        return readVdb(path, maxVoxels);
    } catch (const DensityGridFileError&) {
        throw;
    } catch (const openvdb::Exception& e) {
        fail(path, "OpenVDB could not read it: " + shortened(e.what()));
    } catch (const std::bad_alloc&) {
        fail(path, "OpenVDB could not read it: a size read from the file is too large to allocate "
                   "(the file is truncated or corrupt)");
    } catch (const std::exception& e) {
        fail(path, "OpenVDB could not read it: " + shortened(e.what()));
    }
}

}  // namespace kettle
