// Density grids for heterogeneous media, read from OpenVDB files (.vdb) into a dense box.
//
// NanoVDB (.nvdb) is not supported: Debian 12's libopenvdb-dev (10.0.1) ships no NanoVDB headers
// (/usr/include/nanovdb is absent), so a .nvdb path gets an error saying so; convert it to .vdb.
#pragma once

#include <glm/glm.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace kettle {

struct DensityGridData {
    int nx = 0, ny = 0, nz = 0;          // dense box = the active voxels' index bounding box
    glm::ivec3 indexMin{0};              // index coords of voxel (0,0,0) of the dense box
    glm::mat4 worldFromIndex{1.0f};      // the grid's own index-to-world transform (affine), voxel
                                         // centres at integer index coordinates (OpenVDB convention)
    std::vector<float> density;          // nx*ny*nz, x fastest, then y, then z
    size_t nonFinite = 0, negative = 0;  // counts of such values found (left as read; caller decides)
};

// Reads the float grid named "density" from the OpenVDB file `path`. Voxel (i, j, k) of the dense
// box is index coordinate indexMin + (i, j, k); its centre is worldFromIndex * (index, 1). Inactive
// voxels inside the box read as the grid's background (normally 0). The counts cover every value
// of the dense box, background included: nonFinite counts NaN and +-inf, negative the finite
// values below 0.
// Throws std::runtime_error whose message starts with the path and says what is wrong:
// missing/unreadable file, not a VDB/NanoVDB file, no grid named "density" (list the grid names
// that are there), density not a float grid, empty grid (no active voxels), a non-linear (frustum)
// transform, or dense size over `maxVoxels` (give the dimensions and the limit).
DensityGridData readDensityGridFile(const std::string& path, size_t maxVoxels);

}  // namespace kettle
