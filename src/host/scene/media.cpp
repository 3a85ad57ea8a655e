#include "scene/media.h"

#include "media/density_grid_file.h"
#include "scene/shapes.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <stdexcept>

namespace kettle {
namespace {

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// Refuses non-finite densities, clamps negative ones to 0 (with a warning), refuses a grid that
// holds no medium at all (every density 0).
void checkDensities(SceneMedium& m, const SourceLoc& loc, const std::string& what, std::vector<std::string>& warnings) {
    size_t nonFinite = 0, negative = 0;
    float maxDensity = 0.0f;
    for (float& d : m.density) {
        if (!std::isfinite(d)) ++nonFinite;
        else if (d < 0.0f) { ++negative; d = 0.0f; }
        else maxDensity = std::max(maxDensity, d);
    }
    if (nonFinite > 0)
        throw SceneError(loc, what + " has " + std::to_string(nonFinite) + " NaN or infinite densities (of " +
                                  std::to_string(m.density.size()) + ")");
    if (negative > 0)
        warnings.push_back(loc.str() + ": " + what + " has " + std::to_string(negative) +
                           " negative densities; they were set to 0");
    if (!(maxDensity > 0.0f)) throw SceneError(loc, what + " is empty: every density is 0");
}

glm::vec3 coefficient(ParamList& ps, const char* name, float scale) {
    return ps.getSpectrum(name, SpectrumUse::Unbounded).value_or(glm::vec3(1.0f)) * scale;
}

// pbrt-v4's "uniformgrid": nx * ny * nz cell-centred densities over the box [p0, p1] of medium
// space: sample (i, j, k) sits at p0 + (i + 0.5, j + 0.5, k + 0.5) (p1 - p0) / n.
void readUniformGrid(SceneMedium& m, ParamList& ps, const glm::mat4& ctm, const SourceLoc& loc) {
    int n[3] = {ps.getInt("nx", 1), ps.getInt("ny", 1), ps.getInt("nz", 1)};
    const char* names[3] = {"nx", "ny", "nz"};
    for (int a = 0; a < 3; ++a)
        if (n[a] < 1) ps.fail(names[a], ps.describe(*ps.find(names[a])) + " must be >= 1");
    // Overflow-free: each factor is checked before the product can wrap.
    const size_t limit = kMaxMediumVoxels;
    bool tooLarge = size_t(n[0]) > limit || size_t(n[1]) > limit / size_t(n[0]) ||
                    size_t(n[2]) > limit / (size_t(n[0]) * size_t(n[1]));
    size_t count = tooLarge ? 0 : size_t(n[0]) * size_t(n[1]) * size_t(n[2]);
    if (tooLarge)
        throw SceneError(loc, "the grid has " + std::to_string(n[0]) + "x" + std::to_string(n[1]) + "x" +
                                  std::to_string(n[2]) + " voxels; kettle takes at most " +
                                  std::to_string(kMaxMediumVoxels));
    const Param* density = ps.getArray("density", ParamType::Float);
    if (!density) throw SceneError(loc, "medium \"uniformgrid\" needs a \"float density\" parameter");
    if (density->numbers.size() != count)
        ps.fail("density", ps.describe(*density) + " has " + std::to_string(density->numbers.size()) +
                               " values but nx * ny * nz = " + std::to_string(count));
    glm::vec3 p0 = ps.getPoint3("p0").value_or(glm::vec3(0.0f));
    glm::vec3 p1 = ps.getPoint3("p1").value_or(glm::vec3(1.0f));
    for (int a = 0; a < 3; ++a)
        if (!(p1[a] > p0[a])) throw SceneError(loc, "the grid's box is empty: p1 must exceed p0 on every axis");
    m.nx = n[0];
    m.ny = n[1];
    m.nz = n[2];
    m.density.assign(density->numbers.begin(), density->numbers.end());
    glm::vec3 res(n[0], n[1], n[2]);
    // grid = (medium - p0) / (p1 - p0) * n - 0.5
    glm::mat4 gridFromMedium = glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f)) *
                               glm::scale(glm::mat4(1.0f), res / (p1 - p0)) * glm::translate(glm::mat4(1.0f), -p0);
    m.gridFromWorld = gridFromMedium * glm::inverse(ctm);
    m.gridLo = glm::vec3(-0.5f);  // the box [p0, p1] itself
    m.gridHi = res - 0.5f;
}

// "nanovdb": the "density" grid of a NanoVDB or OpenVDB file, its own index-to-world transform
// composed with the current one. Voxels sit at integer index coordinates; the trilinear density
// reaches 0 one voxel beyond the stored ones, so that is where the box ends.
void readGridFile(SceneMedium& m, ParamList& ps, const glm::mat4& ctm, const SourceLoc& loc,
                  const std::function<std::string(const std::string&)>& resolve) {
    std::optional<std::string> file = ps.getString("filename");
    if (!file) throw SceneError(loc, "medium \"nanovdb\" needs a \"string filename\" parameter");
    m.filename = resolve(*file);
    DensityGridData g;
    try {
        g = readDensityGridFile(m.filename, kMaxMediumVoxels);
    } catch (const std::exception& e) {
        throw SceneError(ps.find("filename")->loc, e.what());
    }
    m.nx = g.nx;
    m.ny = g.ny;
    m.nz = g.nz;
    m.density = std::move(g.density);
    glm::mat4 worldFromIndex = ctm * g.worldFromIndex;
    if (!allFinite(worldFromIndex) || glm::determinant(glm::dmat4(worldFromIndex)) == 0.0)
        throw SceneError(loc, "the grid's index-to-world transform (with the current transform) is singular");
    m.gridFromWorld = glm::translate(glm::mat4(1.0f), -glm::vec3(g.indexMin)) * glm::inverse(worldFromIndex);
    m.gridLo = glm::vec3(-1.0f);
    m.gridHi = glm::vec3(m.nx, m.ny, m.nz);
}

}  // namespace

SceneMedium parseMedium(const std::string& name, const std::string& type, const SourceLoc& typeLoc, ParamList& ps,
                        const glm::mat4& ctm, const std::function<std::string(const std::string&)>& resolve,
                        std::vector<std::string>& warnings) {
    SceneMedium m;
    m.name = name;
    m.loc = typeLoc;
    const std::string what = "medium " + quoted(name);
    if (type != "homogeneous" && type != "uniformgrid" && type != "nanovdb") {
        bool pbrt = type == "rgbgrid" || type == "cloud";
        throw SceneError(typeLoc, std::string(pbrt ? "unsupported" : "unknown") + " medium type " + quoted(type) +
                                      " (supported: homogeneous, uniformgrid, nanovdb)");
    }
    ps.reject("preset", "named scattering presets are not supported; give sigma_a and sigma_s");
    for (const char* emission : {"Le", "Lescale", "temperature", "temperaturescale", "temperaturecutoff"})
        ps.reject(emission, "emitting media are not supported");
    float scale = ps.getFloat("scale", 1.0f);
    if (!(scale >= 0.0f) || !std::isfinite(scale)) ps.fail("scale", ps.describe(*ps.find("scale")) + " must be >= 0");
    m.sigmaA = coefficient(ps, "sigma_a", scale);
    m.sigmaS = coefficient(ps, "sigma_s", scale);
    m.g = ps.getFloat("g", 0.0f);
    if (!(m.g > -1.0f && m.g < 1.0f)) ps.fail("g", ps.describe(*ps.find("g")) + " must be in (-1, 1)");
    if (!allFinite(ctm) || glm::determinant(glm::dmat4(ctm)) == 0.0)
        throw SceneError(typeLoc, "the current transform is singular or not finite");

    if (type == "homogeneous") {
        m.type = SceneMedium::Type::Homogeneous;
    } else {
        m.type = SceneMedium::Type::Grid;
        if (type == "uniformgrid") readUniformGrid(m, ps, ctm, typeLoc);
        else readGridFile(m, ps, ctm, typeLoc, resolve);
        checkDensities(m, typeLoc, what, warnings);
    }
    ps.checkAllUsed();
    return m;
}

}  // namespace kettle
