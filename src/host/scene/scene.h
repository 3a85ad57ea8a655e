// The parsed scene: what a pbrt-v4 file (our subset) describes, in world space, with pbrt-v4's
// meanings already applied (defaults, roughness remapping, light scale). Knows nothing of OpenCL;
// the renderer flattens it into device buffers.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace kettle {

// Where something was written, for messages of the form "file:line:col: message".
struct SourceLoc {
    std::string file;
    int line = 0;  // 1-based; 0 = the file as a whole
    int col = 0;   // 1-based; 0 = the line as a whole

    std::string str() const;  // "file:line:col", "file:line" or "file"
};

// Every error in the input (scene files, PLY meshes, images) is one of these. what() is the full
// message, already prefixed with the location.
class SceneError : public std::runtime_error {
public:
    SceneError(const SourceLoc& loc, const std::string& message);
    const SourceLoc& loc() const { return loc_; }
    const std::string& message() const { return message_; }

private:
    SourceLoc loc_;
    std::string message_;
};

struct SceneCamera {
    glm::mat4 cameraFromWorld{1.0f};  // pbrt's left-handed camera space: +x right, +y up, +z view
    float fovDegrees = 90.0f;         // spans the shorter image axis (pbrt-v4)
    float lensRadius = 0.0f;
    float focalDistance = 1e6f;
};

struct SceneFilm {
    int xResolution = 1280;
    int yResolution = 720;
    std::string filename = "pbrt.exr";  // as written; resolved against the scene directory
};

struct SceneFilter {
    enum class Type { Box, Gaussian };
    Type type = Type::Gaussian;  // pbrt-v4 default
    float xRadius = 1.5f;
    float yRadius = 1.5f;
    float sigma = 0.5f;  // gaussian only
};

struct SceneSampler {
    std::string type = "zsobol";  // pbrt-v4's default; kettle has two samplers (render/renderer.h samplerOf)
    int pixelSamples = 16;
};

struct SceneIntegrator {
    bool volumetric = true;  // "volpath" (pbrt-v4's default); "path" ignores media, as in pbrt-v4
    int maxDepth = 5;  // scattering events; 1 = direct lighting only, 0 = emission only
};

// An image texture (pbrt-v4 Texture "name" "spectrum" "imagemap"), decoded to linear RGB.
struct SceneTexture {
    std::string name;
    std::string filename;          // resolved path, for messages
    int width = 0, height = 0;
    std::vector<float> rgb;        // linear RGB, row-major from the top row (v = 1 at the top:
                                   // pbrt looks up (u, 1 - v)), 3 floats per texel
    float uscale = 1.0f, vscale = 1.0f, udelta = 0.0f, vdelta = 0.0f;  // uv' = uv * scale + delta
    SourceLoc loc;
};

// A tangent-space normal map ("string normalmap"): pbrt-v4's convention, linear RGB,
// n = normalize(2 rgb - 1), x along dp/du, y along dp/dv. Shared by the materials naming the
// same file.
struct SceneNormalMap {
    std::string filename;          // resolved path, for messages
    int width = 0, height = 0;
    std::vector<float> normals;    // unit xyz, z > 0, row-major from the top row (v = 1 at the top)
    size_t repaired = 0;           // texels whose normal was NaN/Inf, zero-length or not above the
                                   // surface (z <= 0), replaced by (0, 0, 1) (with a warning)
    SourceLoc loc;                 // the first material that named it
};

struct SceneMaterial {
    // Interface: no scattering, the ray passes straight through (a boundary between media).
    // Glint: a conductor whose microfacet distribution is the position-normal distribution of
    // its normal map over each pixel's footprint (Yan et al. 2016).
    enum class Type { Diffuse, Conductor, Dielectric, Interface, Glint };
    Type type = Type::Diffuse;
    std::string name;                // named material name, or "" for anonymous
    glm::vec3 reflectance{0.5f};     // diffuse albedo
    int reflectanceTexture = -1;     // diffuse: index into Scene::textures instead, or -1
    glm::vec3 eta{1.0f}, k{0.0f};    // conductor complex IOR in linear RGB
    float dielectricEta = 1.5f;      // dielectric: IOR inside / outside (pbrt "float eta")
    float alphaX = 0.0f;             // GGX alpha along dp/du, after remaproughness
    float alphaY = 0.0f;             // GGX alpha along dp/dv
    int normalMap = -1;              // index into Scene::normalMaps, or -1 (glint: always set)
    float sigmaR = 0.005f;           // glint: intrinsic roughness
    bool smithFromMap = false;       // glint without roughness: the Smith term's alphas come
                                     // from the normal map's RMS slopes (render/scene_arrays.cpp)
    SourceLoc loc;                   // the Material / MakeNamedMaterial directive
};

// A participating medium (pbrt-v4 MakeNamedMedium): sigma_t(x) = density(x) (sigma_a + sigma_s),
// coefficients per unit length in world space, `scale` already applied. Homogeneous media have
// density 1 everywhere; grid media read density from a voxel grid (trilinear, 0 outside it).
struct SceneMedium {
    enum class Type { Homogeneous, Grid };
    Type type = Type::Homogeneous;
    std::string name;
    glm::vec3 sigmaA{1.0f}, sigmaS{1.0f};  // pbrt-v4 defaults, times scale
    float g = 0.0f;                         // Henyey-Greenstein asymmetry, in (-1, 1)
    // Grid: nx * ny * nz densities, x fastest, sample (i, j, k) at grid coordinate (i, j, k);
    // gridFromWorld maps world points to grid coordinates. Density is trilinear between samples
    // and 0 beyond them (a virtual ring of zero samples); rays see the medium only inside the
    // box [gridLo, gridHi] (grid coordinates).
    int nx = 0, ny = 0, nz = 0;
    std::vector<float> density;
    glm::mat4 gridFromWorld{1.0f};
    glm::vec3 gridLo{0.0f}, gridHi{0.0f};
    std::string filename;                   // grid read from a file: the resolved path
    SourceLoc loc;                          // the MakeNamedMedium directive
};

// A triangle mesh in world space. Spheres are tessellated into one.
struct SceneMesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // empty, or one per position (world space, unit length)
    std::vector<glm::vec2> uvs;      // empty, or one per position
    std::vector<uint32_t> indices;   // three per triangle, each < positions.size()
    int material = 0;                // index into Scene::materials
    // AreaLightSource "diffuse" in effect at the Shape: emitted radiance L * scale (zero: not a
    // light). One-sided lights emit on the side of cross(p1 - p0, p2 - p0) (ReverseOrientation
    // and mirroring transforms are already folded into the winding), or, when the mesh has
    // normals, on the side they point to (pbrt-v4; render/scene_arrays.cpp).
    glm::vec3 emission{0.0f};
    bool twoSided = false;
    // MediumInterface in effect at the Shape: indices into Scene::media, -1 = vacuum. Inside is
    // the side opposite the geometric normal (the winding's, or the shading normals' side). Equal
    // inside and outside: not a medium boundary (a ray keeps the medium it is in; pbrt-v4).
    int mediumInside = -1, mediumOutside = -1;
    SourceLoc loc;                   // the Shape directive that made it
};

struct SceneLight {
    enum class Type { Point, Distant, Infinite };
    Type type = Type::Point;
    glm::vec3 position{0.0f};   // point: world position
    glm::vec3 direction{0.0f};  // distant: unit vector from the scene toward the light
    glm::vec3 emission{0.0f};   // point: intensity I; distant: radiance L (irradiance at normal
                                // incidence); infinite: radiance L (the image's multiplier when
                                // it has one). Already multiplied by scale.

    // Infinite light with an image ("string filename"): linear RGB texels (3 floats each),
    // negative/NaN/Inf texels already replaced by 0 (with a warning in Scene::warnings).
    enum class Mapping { EqualAreaSquare, LatLong };
    Mapping mapping = Mapping::EqualAreaSquare;  // square image: pbrt-v4's equal-area octahedral
                                                 // map; 2:1 image: lat-long (our extension)
    std::string filename;       // resolved path, empty for a constant light
    int width = 0, height = 0;
    std::vector<float> rgb;
    glm::mat4 worldFromLight{1.0f};  // the CTM at the LightSource: directions in the map's frame
    SourceLoc loc;
};

struct Scene {
    std::string sourceFile;  // the main file as given
    std::string directory;   // its directory: where relative paths resolve (pbrt-v4 rule)

    SceneCamera camera;
    SceneFilm film;
    SceneFilter filter;
    SceneSampler sampler;
    SceneIntegrator integrator;

    std::vector<SceneMaterial> materials;  // materials[0] is pbrt's default diffuse 0.5
    std::vector<SceneTexture> textures;
    std::vector<SceneNormalMap> normalMaps;
    std::vector<SceneMesh> meshes;
    std::vector<SceneLight> lights;
    std::vector<SceneMedium> media;
    int cameraMedium = -1;                 // the outside medium current at Camera, or -1
    std::vector<std::string> warnings;     // "file:line:col: message", for the CLI to print
    // Every file the scene read (the main file first, then includes, meshes, images, grids, in
    // the order first read): what sceneFingerprint hashes.
    std::vector<std::string> inputFiles;

    size_t triangleCount() const;
};

// Parse a scene file (and everything it includes). Throws SceneError for any problem.
Scene parseSceneFile(const std::string& path);
// Same, from text in memory; `name` is used in messages and `directory` for relative paths.
Scene parseSceneString(const std::string& text, const std::string& name,
                       const std::string& directory = ".");

}  // namespace kettle
