// The pbrt-v4 scene parser: directives, graphics state and the Scene they build.
//
// Our subset follows pbrt-v4's meanings (defaults, parameter names, transform conventions) and
// refuses everything else with a located message rather than guessing. Decisions of our own:
// - An AttributeBegin left open at the end of the input is an error (pbrt-v4 also reports it).
// - A file without WorldBegin is accepted and gives an empty world.
// - NamedMaterial may name a material defined later, as in pbrt-v4 (which resolves names when it
//   builds the scene); a name never defined anywhere is an error at the NamedMaterial, even if
//   no shape uses it (pbrt-v4 only complains when a shape does).
// - Colour: kettle renders linear RGB. pbrt-v4 divides a light's scale by the photometric value
//   of its spectrum so that `"rgb I" [1 1 1]` emits like its colour space's white of luminance 1;
//   in RGB that normalisation is the identity, so an rgb value is used as is, times `scale`.
// - Light "power" / "illuminance": like pbrt-v4, the emission is rescaled to the photometric
//   target and `scale` still multiplies it (k_e * Y(emission) = scale * target). A target <= 0 is
//   an error here, where pbrt-v4 silently ignores it. For an environment image, k_e is the map's
//   true upper-hemisphere illuminance (each texel weighted by its solid angle); pbrt-v4 weights
//   equal-area texels by 2 pi / texels, half their solid angle, and so lands at twice the target.
// - Images: 8- and 16-bit images are sRGB-decoded unless a texture says "linear" (pbrt-v4 does so
//   only for .png files by default); float images are linear.
// - Environment map texels that are negative, NaN or Inf become 0 with a warning (pbrt-v4 stops
//   on NaN and Inf); texture texels that are NaN or Inf are an error.
// - Textures, like named materials, may be defined after the material that uses them (pbrt-v4
//   creates materials after all textures); a name never defined is an error at its use.
// - An area light on a shape whose material is "interface" is dropped with a warning (pbrt-v4).
#include "scene/scene.h"

#include "scene/file_io.h"
#include "scene/image.h"
#include "scene/media.h"
#include "scene/normal_map.h"
#include "scene/params.h"
#include "scene/ply.h"
#include "scene/shapes.h"
#include "scene/spectrum.h"
#include "scene/tokenizer.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cfloat>
#include <cstdint>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace kettle {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Include nesting beyond this is almost certainly a cycle; refusing it keeps the parser finite.
constexpr size_t kMaxIncludeDepth = 32;
// Image sides beyond this are a typo or an attack; 65536^2 pixels is already 64 GiB of RGBA.
constexpr int kMaxResolution = 65536;

[[noreturn]] void fail(const Token& t, const std::string& message) { throw SceneError(t.loc(), message); }
[[noreturn]] void failAt(const SourceLoc& loc, const std::string& message) { throw SceneError(loc, message); }

std::string inQuotes(const std::string& s) { return "\"" + s + "\""; }

std::string join(std::initializer_list<const char*> names) {
    std::string s;
    for (const char* n : names) s += (s.empty() ? "" : ", ") + std::string(n);
    return s;
}

bool contains(std::initializer_list<const char*> names, const std::string& s) {
    for (const char* n : names)
        if (s == n) return true;
    return false;
}

// For a value naming a variant we do not handle: pbrt-v4 knows it (unsupported) or not
// (unknown). Either way the message lists what we do support. `key` decides which.
[[noreturn]] void failChoice(const SourceLoc& loc, const std::string& value, const std::string& key, const char* what,
                             std::initializer_list<const char*> supported, std::initializer_list<const char*> pbrtOnly) {
    std::string kind = contains(pbrtOnly, key) ? "unsupported " : "unknown ";
    failAt(loc, kind + what + " " + inQuotes(value) + " (supported: " + join(supported) + ")");
}

[[noreturn]] void failType(const Token& type, const char* what, std::initializer_list<const char*> supported,
                           std::initializer_list<const char*> pbrtOnly) {
    failChoice(type.loc(), type.text, type.text, what, supported, pbrtOnly);
}

// Illuminance of an environment map (at scale 1) on an upward (+z in light space) surface: the
// integral of Y(L) cos(theta) over the upper hemisphere, each texel weighted by its solid angle.
// Equal-area texels all cover 4 pi / texels, with cos(theta) = 1 - (|u'| + |v'|)^2 at the texel
// centre (u', v' in [-1, 1]; the inner diamond is the upper hemisphere): the midpoint rule, within
// 4 / texels of the truth for a constant map. Lat-long rows (row 0 at +z, theta = pi v) are
// integrated exactly over theta, so a constant map gives pi * Y exactly.
double upperHemisphereIlluminance(const SceneLight& light) {
    const int w = light.width, h = light.height;
    const SceneLight::Mapping mapping = light.mapping;
    double sum = 0.0;
    for (int y = 0; y < h; ++y) {
        double rowWeight = 0.0;  // lat-long: integral of cos over one texel of this row
        if (mapping == SceneLight::Mapping::LatLong) {
            double t0 = kPi * y / h, t1 = std::min(kPi * (y + 1) / h, kPi / 2);
            if (t0 >= kPi / 2) break;
            rowWeight = (2.0 * kPi / w) * 0.5 * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0));
        }
        for (int x = 0; x < w; ++x) {
            const float* c = &light.rgb[3 * (size_t(y) * size_t(w) + size_t(x))];
            double weight = rowWeight;
            if (mapping == SceneLight::Mapping::EqualAreaSquare) {
                double s = std::fabs(2.0 * (x + 0.5) / w - 1.0) + std::fabs(2.0 * (y + 0.5) / h - 1.0);
                if (s >= 1.0) continue;
                weight = (1.0 - s * s) * 4.0 * kPi / (double(w) * h);
            }
            sum += weight * (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]);
        }
    }
    return sum;
}

// Everything the graphics state holds that we support (pbrt-v4 keeps more: media, colour space),
// saved and restored whole by AttributeBegin/End.
struct GraphicsState {
    glm::mat4 ctm{1.0f};
    int material = 0;   // index into Scene::materials
    int namedRef = -1;  // or, >= 0: a NamedMaterial not yet defined (index into namedRefs_)
    glm::vec3 areaEmission{0.0f};  // AreaLightSource "diffuse": L * scale for the shapes to come
    bool areaTwoSided = false;
    bool reverseOrientation = false;  // ReverseOrientation toggles it
    int mediumInside = -1, mediumOutside = -1;  // MediumInterface: Scene::media indices, -1 = vacuum
};

class Parser {
public:
    Parser(const std::string& name, const std::string& directory) {
        scene_.sourceFile = name;
        scene_.directory = directory;
        scene_.materials.push_back(SceneMaterial{});  // pbrt's default: diffuse, reflectance 0.5
    }

    Scene run(std::string text) {
        tokens_.push(std::move(text), scene_.sourceFile);
        while (std::optional<Token> t = tokens_.next()) directive(*t);
        finish();
        return std::move(scene_);
    }

private:
    using Handler = void (Parser::*)(const Token&);
    enum class Block { Options, World, Any };
    struct Directive {
        const char* name;
        Block block;
        Handler handler;
    };

    // --- Dispatch --------------------------------------------------------------------------------

    void directive(const Token& t) {
        if (t.kind == Token::Kind::String) fail(t, "expected a directive, got " + t.describe());
        if (t.kind != Token::Kind::Word) fail(t, "unexpected " + t.describe() + " where a directive should be");
        if (looksNumeric(t.text))
            fail(t, "unexpected number " + t.text + " where a directive should be (too many values for the one before?)");

        static const Directive kDirectives[] = {
            {"Camera", Block::Options, &Parser::camera},
            {"Film", Block::Options, &Parser::film},
            {"Sampler", Block::Options, &Parser::sampler},
            {"Integrator", Block::Options, &Parser::integrator},
            {"PixelFilter", Block::Options, &Parser::pixelFilter},
            {"Identity", Block::Any, &Parser::identity},
            {"Translate", Block::Any, &Parser::translate},
            {"Scale", Block::Any, &Parser::scale},
            {"Rotate", Block::Any, &Parser::rotate},
            {"LookAt", Block::Any, &Parser::lookAt},
            {"ConcatTransform", Block::Any, &Parser::concatTransform},
            {"Transform", Block::Any, &Parser::transform},
            {"Include", Block::Any, &Parser::include},
            {"WorldBegin", Block::Any, &Parser::worldBegin},
            {"AttributeBegin", Block::World, &Parser::attributeBegin},
            {"AttributeEnd", Block::World, &Parser::attributeEnd},
            {"Shape", Block::World, &Parser::shape},
            {"Material", Block::World, &Parser::material},
            {"MakeNamedMaterial", Block::World, &Parser::makeNamedMaterial},
            {"NamedMaterial", Block::World, &Parser::namedMaterial},
            {"LightSource", Block::World, &Parser::lightSource},
            {"AreaLightSource", Block::World, &Parser::areaLightSource},
            {"ReverseOrientation", Block::World, &Parser::reverseOrientation},
            {"Texture", Block::World, &Parser::texture},
            {"MakeNamedMedium", Block::Any, &Parser::makeNamedMedium},
            {"MediumInterface", Block::Any, &Parser::mediumInterface},
        };
        // pbrt-v4 directives we do not read (yet): refused by name, not as unknown words.
        static const char* const kUnsupported[] = {
            "ObjectBegin", "ObjectEnd", "ObjectInstance",
            "CoordinateSystem", "CoordSysTransform", "TransformBegin", "TransformEnd", "ColorSpace",
            "Option", "Attribute", "TransformTimes", "ActiveTransform", "Accelerator", "Import",
        };

        for (const Directive& d : kDirectives) {
            if (t.text != d.name) continue;
            if (d.block == Block::Options && inWorld_)
                fail(t, t.text + " is not allowed after WorldBegin (options come before it)");
            if (d.block == Block::World && !inWorld_)
                fail(t, t.text + " is only allowed after WorldBegin");
            (this->*d.handler)(t);
            return;
        }
        for (const char* u : kUnsupported)
            if (t.text == u) fail(t, "unsupported directive " + inQuotes(t.text));
        if (t.text == "WorldEnd") fail(t, "unsupported directive \"WorldEnd\" (pbrt-v3 syntax; pbrt-v4 has none)");
        fail(t, "unknown directive " + inQuotes(t.text));
    }

    // --- Arguments -------------------------------------------------------------------------------

    Token expectString(const Token& d, const char* what) {
        std::optional<Token> t = tokens_.next();
        if (!t) fail(d, d.text + " needs " + what + " (a quoted string), got end of file");
        if (t->kind != Token::Kind::String)
            fail(*t, d.text + " needs " + what + " (a quoted string), got " + t->describe());
        return *t;
    }

    static float toNumber(const Token& t, const std::string& context) {
        double v = 0.0;
        if (t.kind != Token::Kind::Word || !looksNumeric(t.text))
            fail(t, context + " expects a number, got " + t.describe());
        NumberStatus s = parseDouble(t.text, v);
        if (s == NumberStatus::Malformed) fail(t, "malformed number " + inQuotes(t.text));
        if (s == NumberStatus::OutOfRange || std::fabs(v) > double(FLT_MAX))
            fail(t, "number " + t.text + " is out of range");
        return float(v);
    }

    // `n` bare numbers after directive `d` (Translate 1 2 3).
    std::vector<float> readNumbers(const Token& d, int n) {
        std::vector<float> v;
        const std::string context = d.text + " (" + std::to_string(n) + " numbers)";
        for (int i = 0; i < n; ++i) {
            std::optional<Token> t = tokens_.next();
            if (!t) fail(d, context + " expects a number, got end of file");
            v.push_back(toNumber(*t, context));
        }
        return v;
    }

    // [ n numbers ] after directive `d` (Transform, ConcatTransform).
    std::vector<float> readBracketed(const Token& d, size_t n) {
        const std::string context = d.text + " [" + std::to_string(n) + " numbers]";
        std::optional<Token> open = tokens_.next();
        if (!open) fail(d, context + " expects \"[\", got end of file");
        if (open->kind != Token::Kind::LBracket) fail(*open, context + " expects \"[\", got " + open->describe());
        std::vector<float> v;
        while (true) {
            std::optional<Token> t = tokens_.next();
            if (!t) fail(*open, "unterminated \"[\" after " + d.text);
            if (t->kind == Token::Kind::RBracket) break;
            v.push_back(toNumber(*t, context));
        }
        if (v.size() != n) fail(*open, context + " expects exactly " + std::to_string(n) + " numbers, got " +
                                           std::to_string(v.size()));
        return v;
    }

    // A file the scene reads, resolved as pbrt-v4 does (relative to the main file's directory)
    // and recorded in Scene::inputFiles, whose contents fingerprint the render.
    std::string resolve(const std::string& path) {
        namespace fs = std::filesystem;
        fs::path p(path);
        std::string resolved = p.is_absolute() || scene_.directory.empty()
                                   ? path
                                   : (fs::path(scene_.directory) / p).lexically_normal().string();
        std::vector<std::string>& files = scene_.inputFiles;
        if (std::find(files.begin(), files.end(), resolved) == files.end()) files.push_back(resolved);
        return resolved;
    }

    // --- Options ---------------------------------------------------------------------------------

    void camera(const Token& t) {
        Token type = expectString(t, "a camera type");
        ParamList ps = ParamList::parse(tokens_, "Camera " + inQuotes(type.text));
        if (type.text != "perspective") failType(type, "camera", {"perspective"}, {"orthographic", "realistic", "spherical"});
        SceneCamera cam;
        cam.fovDegrees = ps.getFloat("fov", 90.0f);
        if (!(cam.fovDegrees > 0.0f && cam.fovDegrees < 180.0f))
            ps.fail("fov", describeOf(ps, "fov") + " must be between 0 and 180 degrees (exclusive)");
        cam.lensRadius = ps.getFloat("lensradius", 0.0f);
        if (cam.lensRadius < 0.0f) ps.fail("lensradius", describeOf(ps, "lensradius") + " must be >= 0");
        cam.focalDistance = ps.getFloat("focaldistance", 1e6f);
        if (!(cam.focalDistance > 0.0f)) ps.fail("focaldistance", describeOf(ps, "focaldistance") + " must be > 0");
        ps.checkAllUsed();

        // pbrt-v4: the CTM here is camera-from-world (it also names it the "camera" coordinate
        // system, which we do not support).
        if (!allFinite(gs_.ctm) || glm::determinant(glm::dmat4(gs_.ctm)) == 0.0)
            fail(t, "the camera transform is singular or not finite");
        cam.cameraFromWorld = gs_.ctm;
        scene_.camera = cam;
        scene_.cameraMedium = gs_.mediumOutside;  // pbrt-v4: the camera sits in the outside medium
    }

    void film(const Token& t) {
        Token type = expectString(t, "a film type");
        ParamList ps = ParamList::parse(tokens_, "Film " + inQuotes(type.text));
        if (type.text != "rgb") failType(type, "film", {"rgb"}, {"gbuffer", "spectral"});
        SceneFilm f;
        f.xResolution = ps.getInt("xresolution", f.xResolution);
        f.yResolution = ps.getInt("yresolution", f.yResolution);
        auto checkResolution = [&](const char* name, int v) {
            if (v < 1 || v > kMaxResolution)
                ps.fail(name, describeOf(ps, name) + " must be in [1, " + std::to_string(kMaxResolution) +
                                  "], got " + std::to_string(v));
        };
        checkResolution("xresolution", f.xResolution);
        checkResolution("yresolution", f.yResolution);
        f.filename = ps.getString("filename", f.filename);
        if (f.filename.empty()) ps.fail("filename", describeOf(ps, "filename") + " is empty");
        ps.checkAllUsed();
        scene_.film = f;
    }

    void sampler(const Token& t) {
        Token type = expectString(t, "a sampler type");
        ParamList ps = ParamList::parse(tokens_, "Sampler " + inQuotes(type.text));
        static const std::initializer_list<const char*> kSamplers = {"independent", "stratified", "halton", "sobol", "zsobol", "paddedsobol", "pmj02bn"};
        if (!contains(kSamplers, type.text)) failType(type, "sampler", kSamplers, {});
        SceneSampler s;
        s.type = type.text;
        if (type.text == "stratified") {
            // pbrt-v4's stratified sampler counts xsamples * ysamples, not pixelsamples. Its
            // jitter switch is accepted and has no effect: kettle's stratified sampler is Sobol.
            int x = ps.getInt("xsamples", 4), y = ps.getInt("ysamples", 4);
            if (x < 1) ps.fail("xsamples", describeOf(ps, "xsamples") + " must be >= 1");
            if (y < 1) ps.fail("ysamples", describeOf(ps, "ysamples") + " must be >= 1");
            long long n = (long long)x * y;
            if (n > INT32_MAX) fail(type, "xsamples * ysamples is too large");
            s.pixelSamples = int(n);
            ps.getBool("jitter");
        } else {
            s.pixelSamples = ps.getInt("pixelsamples", 16);
            if (s.pixelSamples < 1)
                ps.fail("pixelsamples", describeOf(ps, "pixelsamples") + " must be >= 1, got " +
                                            std::to_string(s.pixelSamples));
        }
        ps.checkAllUsed();
        scene_.sampler = s;
    }

    void integrator(const Token& t) {
        Token type = expectString(t, "an integrator type");
        ParamList ps = ParamList::parse(tokens_, "Integrator " + inQuotes(type.text));
        if (type.text != "volpath" && type.text != "path")
            failType(type, "integrator", {"volpath", "path"},
                     {"ambientocclusion", "aov", "bdpt", "lightpath", "mlt", "randomwalk", "simplepath",
                      "simplevolpath", "sppm", "function"});
        SceneIntegrator in;
        in.volumetric = type.text == "volpath";
        integratorLoc_ = type.loc();
        in.maxDepth = ps.getInt("maxdepth", 5);
        if (in.maxDepth < 0) ps.fail("maxdepth", describeOf(ps, "maxdepth") + " must be >= 0");
        ps.checkAllUsed();
        scene_.integrator = in;
    }

    void pixelFilter(const Token& t) {
        Token type = expectString(t, "a filter type");
        ParamList ps = ParamList::parse(tokens_, "PixelFilter " + inQuotes(type.text));
        SceneFilter f;
        if (type.text == "box") {
            f.type = SceneFilter::Type::Box;
            f.xRadius = f.yRadius = 0.5f;
        } else if (type.text == "gaussian") {
            f.type = SceneFilter::Type::Gaussian;
            f.xRadius = f.yRadius = 1.5f;
            f.sigma = ps.getFloat("sigma", 0.5f);
            if (!(f.sigma > 0.0f)) ps.fail("sigma", describeOf(ps, "sigma") + " must be > 0");
        } else {
            failType(type, "filter", {"box", "gaussian"}, {"mitchell", "sinc", "triangle"});
        }
        f.xRadius = ps.getFloat("xradius", f.xRadius);
        f.yRadius = ps.getFloat("yradius", f.yRadius);
        if (!(f.xRadius > 0.0f)) ps.fail("xradius", describeOf(ps, "xradius") + " must be > 0");
        if (!(f.yRadius > 0.0f)) ps.fail("yradius", describeOf(ps, "yradius") + " must be > 0");
        ps.checkAllUsed();
        scene_.filter = f;
    }

    static std::string describeOf(const ParamList& ps, const std::string& name) {
        const Param* p = ps.find(name);
        return p ? ps.describe(*p) : "parameter " + inQuotes(name) + " of " + ps.context();
    }

    // A pbrt-v4 parameter we know but do not implement, if given.
    static void rejectUnsupported(const ParamList& ps, const char* name, const std::string& why) {
        if (ps.has(name)) ps.fail(name, "unsupported " + describeOf(ps, name) + " (" + why + ")");
    }

    // A string parameter choosing one of `supported` (`def` if absent); other values fail at the
    // value. Its first word decides unsupported vs unknown, so pbrt's "gamma 2.2" is known.
    static std::string choice(ParamList& ps, const char* name, const char* def, const char* what,
                              std::initializer_list<const char*> supported,
                              std::initializer_list<const char*> pbrtOnly) {
        std::string v = ps.getString(name, def);
        if (!contains(supported, v))
            failChoice(ps.find(name)->valueLoc(0), v, v.substr(0, v.find(' ')), what, supported, pbrtOnly);
        return v;
    }

    // --- Transforms: each post-multiplies the CTM (CTM = CTM * T), as pbrt does -------------------

    void identity(const Token&) { gs_.ctm = glm::mat4(1.0f); }

    void translate(const Token& t) {
        std::vector<float> v = readNumbers(t, 3);
        gs_.ctm = glm::translate(gs_.ctm, glm::vec3(v[0], v[1], v[2]));
    }

    void scale(const Token& t) {
        std::vector<float> v = readNumbers(t, 3);
        gs_.ctm = glm::scale(gs_.ctm, glm::vec3(v[0], v[1], v[2]));
    }

    void rotate(const Token& t) {
        std::vector<float> v = readNumbers(t, 4);
        glm::vec3 axis(v[1], v[2], v[3]);
        if (!(glm::length(axis) > 0.0f) || !std::isfinite(glm::length(axis))) fail(t, "Rotate axis has zero length");
        // Counter-clockwise by `angle` degrees about the axis (right-hand rule), as pbrt's Rotate.
        gs_.ctm = glm::rotate(gs_.ctm, float(double(v[0]) * kPi / 180.0), glm::normalize(axis));
    }

    void lookAt(const Token& t) {
        std::vector<float> v = readNumbers(t, 9);
        const glm::dvec3 eye(v[0], v[1], v[2]), look(v[3], v[4], v[5]), up(v[6], v[7], v[8]);
        if (glm::length(look - eye) == 0.0) fail(t, "LookAt eye and look-at points are the same");
        if (glm::length(up) == 0.0) fail(t, "LookAt up vector has zero length");
        // pbrt's left-handed camera: +z along the view, +x = up x dir (image right), +y = dir x right.
        const glm::dvec3 dir = glm::normalize(look - eye);
        glm::dvec3 right = glm::cross(glm::normalize(up), dir);
        if (glm::length(right) < 1e-6) fail(t, "LookAt up vector is parallel to the viewing direction");
        right = glm::normalize(right);
        const glm::dvec3 newUp = glm::cross(dir, right);
        // camera-from-world: rows right, newUp, dir; the eye maps to the origin.
        glm::dmat4 m(1.0);
        for (int c = 0; c < 3; ++c) {
            m[c][0] = right[c];
            m[c][1] = newUp[c];
            m[c][2] = dir[c];
        }
        m[3][0] = -glm::dot(right, eye);
        m[3][1] = -glm::dot(newUp, eye);
        m[3][2] = -glm::dot(dir, eye);
        gs_.ctm = gs_.ctm * glm::mat4(m);
    }

    // pbrt writes 4x4 matrices so that the 16 numbers in order are the columns (the transpose of
    // the row-major matrix), translation in the last four: exactly glm's column-major layout.
    void concatTransform(const Token& t) { gs_.ctm = gs_.ctm * glm::make_mat4(readBracketed(t, 16).data()); }
    void transform(const Token& t) { gs_.ctm = glm::make_mat4(readBracketed(t, 16).data()); }

    // --- Structure -------------------------------------------------------------------------------

    void include(const Token& t) {
        Token file = expectString(t, "a file name");
        if (tokens_.depth() > kMaxIncludeDepth)
            fail(t, "Include nested more than " + std::to_string(kMaxIncludeDepth) +
                        " deep (does a file include itself?)");
        const std::string path = resolve(file.text);
        std::string why;
        std::optional<std::string> text = readWholeFile(path, &why);
        if (!text) fail(t, "cannot read included file " + inQuotes(path) + ": " + why);
        tokens_.push(std::move(*text), path);
    }

    void worldBegin(const Token& t) {
        if (inWorld_) fail(t, "WorldBegin given twice (first at " + worldBeginLoc_.str() + ")");
        inWorld_ = true;
        worldBeginLoc_ = t.loc();
        gs_.ctm = glm::mat4(1.0f);  // world space starts here (pbrt-v4)
    }

    void attributeBegin(const Token& t) { attributeStack_.push_back({gs_, t.loc()}); }

    void attributeEnd(const Token& t) {
        if (attributeStack_.empty()) fail(t, "AttributeEnd without a matching AttributeBegin");
        gs_ = attributeStack_.back().first;
        attributeStack_.pop_back();
    }

    void finish() {
        if (!attributeStack_.empty())
            failAt(attributeStack_.back().second, "AttributeBegin has no matching AttributeEnd");
        if (!scene_.integrator.volumetric && !scene_.media.empty())
            scene_.warnings.push_back(integratorLoc_.str() + ": Integrator \"path\" ignores the scene's media "
                                      "(as pbrt-v4's does); use \"volpath\" to render them");
        // Named materials may be defined after their use (pbrt-v4); resolve those uses now.
        std::vector<int> resolved(namedRefs_.size(), -1);
        for (size_t i = 0; i < namedRefs_.size(); ++i) {
            auto it = namedMaterials_.find(namedRefs_[i].first);
            if (it == namedMaterials_.end())
                failAt(namedRefs_[i].second, "undefined named material " + inQuotes(namedRefs_[i].first));
            resolved[i] = it->second;
        }
        for (const auto& [mesh, ref] : pendingMeshes_) scene_.meshes[mesh].material = resolved[ref];
        // Textures may likewise be defined after the materials that use them.
        for (const PendingTexture& p : pendingTextures_) {
            auto it = textures_.find(p.name);
            if (it == textures_.end()) failAt(p.loc, "undefined texture " + inQuotes(p.name));
            scene_.materials[p.material].reflectanceTexture = it->second;
        }
        // A glint's footprint lives in texture space: pbrt's per-triangle default uv would tile the
        // map once per triangle.
        for (const SceneMesh& m : scene_.meshes) {
            const SceneMaterial& mat = scene_.materials[size_t(m.material)];
            if (mat.type == SceneMaterial::Type::Glint && m.uvs.empty())
                failAt(m.loc, "the shape has no \"uv\" but its material (" + mat.loc.str() +
                                  ") is \"glint\": glints need texture coordinates");
        }
        // pbrt-v4 makes no area light for a shape with the "interface" material: it has no surface.
        for (SceneMesh& m : scene_.meshes) {
            if (scene_.materials[size_t(m.material)].type != SceneMaterial::Type::Interface) continue;
            if (m.emission == glm::vec3(0.0f)) continue;
            scene_.warnings.push_back(m.loc.str() + ": area light ignored: the shape's material is \"interface\"");
            m.emission = glm::vec3(0.0f);
            m.twoSided = false;
        }
    }

    // --- Materials -------------------------------------------------------------------------------

    // roughness, or uroughness/vroughness (which default to roughness), and remaproughness, as
    // pbrt-v4's conductor and dielectric read them.
    static void readRoughness(ParamList& ps, SceneMaterial& m) {
        // pbrt-v4 reports roughness unused when both uroughness and vroughness are given, and so
        // do we.
        std::optional<float> u = ps.getFloat("uroughness"), v = ps.getFloat("vroughness");
        if (u && v && ps.has("roughness"))
            ps.fail("roughness", describeOf(ps, "roughness") + " is unused: uroughness and vroughness override it");
        float rough = (u && v) ? 0.0f : ps.getFloat("roughness", 0.0f);
        float ur = u.value_or(rough), vr = v.value_or(rough);
        for (const char* n : {"roughness", "uroughness", "vroughness"}) {
            std::optional<float> x = ps.has(n) ? ps.getFloat(n) : std::nullopt;
            if (x && *x < 0.0f) ps.fail(n, describeOf(ps, n) + " must be >= 0");
        }
        // Trowbridge-Reitz (GGX) alpha: sqrt(roughness) when remapping, as pbrt-v4.
        bool remap = ps.getBool("remaproughness", true);
        m.alphaX = remap ? std::sqrt(ur) : ur;
        m.alphaY = remap ? std::sqrt(vr) : vr;
    }

    // The callers append the result to Scene::materials at once: a pending texture reference
    // records that index.
    // Fresnel of a conductor: "rgb reflectance", or "spectrum eta" and "spectrum k" (default copper),
    // as pbrt-v4's conductor reads them.
    static void readConductorFresnel(ParamList& ps, SceneMaterial& m) {
        if (ps.has("reflectance") && (ps.has("eta") || ps.has("k")))
            ps.fail("reflectance", describeOf(ps, "reflectance") + ": give either reflectance or eta and k, not both");
        if (std::optional<glm::vec3> r = ps.getSpectrum("reflectance", SpectrumUse::Albedo)) {
            // pbrt-v4: the eta = 1 conductor whose normal-incidence Fresnel reflectance is r.
            m.eta = glm::vec3(1.0f);
            for (int c = 0; c < 3; ++c) {
                float rc = std::clamp((*r)[c], 0.0f, 0.9999f);
                m.k[c] = 2.0f * std::sqrt(rc) / std::sqrt(1.0f - rc);
            }
        } else {
            m.eta = ps.getSpectrum("eta", SpectrumUse::Unbounded).value_or(*namedSpectrumRGB("metal-Cu-eta"));
            m.k = ps.getSpectrum("k", SpectrumUse::Unbounded).value_or(*namedSpectrumRGB("metal-Cu-k"));
        }
    }

    // "string normalmap": read once per file (materials naming the same file share it).
    int normalMap(const std::string& file, const SourceLoc& loc) {
        const std::string path = resolve(file);
        auto it = normalMaps_.find(path);
        if (it != normalMaps_.end()) return it->second;
        SceneNormalMap map = readNormalMap(path, loc);
        if (map.repaired)
            scene_.warnings.push_back(loc.str() + ": normal map " + inQuotes(path) + ": " +
                                      std::to_string(map.repaired) + " of " +
                                      std::to_string(size_t(map.width) * size_t(map.height)) +
                                      " texels were NaN/Inf, zero-length or below the surface; replaced by (0, 0, 1)");
        normalMaps_[path] = int(scene_.normalMaps.size());
        scene_.normalMaps.push_back(std::move(map));
        return normalMaps_[path];
    }

    // The callers append the result to Scene::materials at once: a pending texture reference
    // records that index.
    SceneMaterial makeMaterial(const std::string& type, const SourceLoc& typeLoc, ParamList& ps) {
        if (!contains({"diffuse", "conductor", "dielectric", "interface", "glint"}, type)) {
            std::string kind = contains({"coateddiffuse", "coatedconductor", "thindielectric", "diffusetransmission",
                                         "hair", "measured", "mix", "subsurface"},
                                        type)
                                   ? "unsupported "
                                   : "unknown ";
            failAt(typeLoc, kind + "material " + inQuotes(type) +
                                " (supported: diffuse, conductor, dielectric, interface, glint)");
        }
        if (type == "dielectric" || type == "interface")
            ps.reject("normalmap", "normal maps are supported on diffuse, conductor and glint materials");
        for (const Param& p : ps.params())
            if (p.type == ParamType::Texture && !(type == "diffuse" && p.name == "reflectance"))
                failAt(p.loc, "textures are only supported for diffuse reflectance (" + ps.describe(p) + ")");

        SceneMaterial m;
        m.loc = typeLoc;
        if (type == "diffuse") {
            m.type = SceneMaterial::Type::Diffuse;
            const Param* r = ps.find("reflectance");
            if (r && r->type == ParamType::Texture) {
                std::string tex = *ps.getTexture("reflectance");
                auto it = textures_.find(tex);
                if (it != textures_.end()) m.reflectanceTexture = it->second;
                else pendingTextures_.push_back({scene_.materials.size(), tex, r->valueLoc(0)});
            } else {
                m.reflectance = ps.getSpectrum("reflectance", SpectrumUse::Albedo).value_or(glm::vec3(0.5f));
            }
        } else if (type == "conductor") {
            m.type = SceneMaterial::Type::Conductor;
            readConductorFresnel(ps, m);
            readRoughness(ps, m);
        } else if (type == "glint") {
            m.type = SceneMaterial::Type::Glint;
            readConductorFresnel(ps, m);
            if (!ps.has("normalmap")) failAt(typeLoc, "material \"glint\" needs a \"string normalmap\" parameter");
            m.sigmaR = ps.getFloat("sigma_r", 0.005f);
            // Below 1e-6, sigma_r^4 (a term of every element's det C) leaves float's normal range.
            if (!(m.sigmaR >= 1e-6f) || !std::isfinite(m.sigmaR) || m.sigmaR > 1.0f)
                ps.fail("sigma_r", describeOf(ps, "sigma_r") + " must be in [1e-6, 1] (typical 0.001-0.01)");
            m.smithFromMap = !ps.has("roughness") && !ps.has("uroughness") && !ps.has("vroughness");
            readRoughness(ps, m);
        } else if (type == "dielectric") {
            m.type = SceneMaterial::Type::Dielectric;
            // pbrt-v4 also takes a spectral eta (dispersion), which one RGB path cannot follow.
            const Param* eta = ps.find("eta");
            if (eta && eta->type != ParamType::Float)
                ps.fail("eta", describeOf(ps, "eta") + " is " + eta->typeName +
                                   ": kettle renders RGB and needs a float eta (e.g. \"float eta\" 1.5)");
            m.dielectricEta = ps.getFloat("eta", 1.5f);
            if (!(m.dielectricEta > 0.0f) || !std::isfinite(m.dielectricEta))
                ps.fail("eta", describeOf(ps, "eta") + " must be > 0");
            readRoughness(ps, m);
        } else {
            m.type = SceneMaterial::Type::Interface;
        }
        std::optional<std::string> normalFile = ps.getString("normalmap");
        SourceLoc normalLoc = normalFile ? ps.find("normalmap")->valueLoc(0) : SourceLoc{};
        ps.checkAllUsed();  // before the (slow) normal map read
        if (normalFile) m.normalMap = normalMap(*normalFile, normalLoc);
        return m;
    }

    void material(const Token& t) {
        Token type = expectString(t, "a material type");
        ParamList ps = ParamList::parse(tokens_, "Material " + inQuotes(type.text));
        scene_.materials.push_back(makeMaterial(type.text, type.loc(), ps));
        gs_.material = int(scene_.materials.size() - 1);
        gs_.namedRef = -1;
    }

    void makeNamedMaterial(const Token& t) {
        Token name = expectString(t, "a material name");
        auto it = namedMaterialLocs_.find(name.text);
        if (it != namedMaterialLocs_.end())
            fail(name, "named material " + inQuotes(name.text) + " is already defined at " + it->second.str());
        ParamList ps = ParamList::parse(tokens_, "MakeNamedMaterial " + inQuotes(name.text));
        std::optional<std::string> type = ps.getString("type");
        if (!type) fail(name, "MakeNamedMaterial " + inQuotes(name.text) + " needs a \"string type\" parameter");
        SceneMaterial m = makeMaterial(*type, ps.find("type")->valueLoc(0), ps);
        m.name = name.text;
        scene_.materials.push_back(m);
        namedMaterials_[name.text] = int(scene_.materials.size() - 1);
        namedMaterialLocs_[name.text] = name.loc();
    }

    void namedMaterial(const Token& t) {
        Token name = expectString(t, "a material name");
        auto it = namedMaterials_.find(name.text);
        if (it != namedMaterials_.end()) {
            gs_.material = it->second;
            gs_.namedRef = -1;
        } else {
            namedRefs_.push_back({name.text, name.loc()});
            gs_.namedRef = int(namedRefs_.size() - 1);
        }
    }

    // --- Textures --------------------------------------------------------------------------------

    void texture(const Token& t) {
        Token name = expectString(t, "a texture name");
        Token type = expectString(t, "a texture type");
        Token cls = expectString(t, "a texture class");
        ParamList ps = ParamList::parse(tokens_, "Texture " + inQuotes(name.text));
        if (type.text != "spectrum") failType(type, "texture type", {"spectrum"}, {"float"});
        if (cls.text != "imagemap")
            failType(cls, "texture class", {"imagemap"},
                     {"bilerp", "checkerboard", "constant", "directionmix", "dots", "fbm", "marble", "mix", "ptex",
                      "scale", "windy", "wrinkled"});
        auto it = textures_.find(name.text);
        if (it != textures_.end())
            fail(name, "texture " + inQuotes(name.text) + " is already defined at " +
                           scene_.textures[size_t(it->second)].loc.str());

        SceneTexture tex;
        tex.name = name.text;
        tex.loc = t.loc();
        std::optional<std::string> file = ps.getString("filename");
        if (!file) fail(t, "Texture " + inQuotes(name.text) + " needs a \"string filename\" parameter");
        std::string encoding = choice(ps, "encoding", "sRGB", "encoding", {"sRGB", "linear"}, {"gamma"});
        choice(ps, "wrap", "repeat", "wrap mode", {"repeat"}, {"black", "clamp", "octahedralsphere"});
        choice(ps, "filter", "bilinear", "filter", {"bilinear"}, {"point", "trilinear", "ewa", "EWA"});
        choice(ps, "mapping", "uv", "texture mapping", {"uv"}, {"spherical", "cylindrical", "planar"});
        tex.uscale = ps.getFloat("uscale", 1.0f);
        tex.vscale = ps.getFloat("vscale", 1.0f);
        tex.udelta = ps.getFloat("udelta", 0.0f);
        tex.vdelta = ps.getFloat("vdelta", 0.0f);
        ps.checkAllUsed();  // before the (slow) image read

        tex.filename = resolve(*file);
        RgbImage img = readRgbImage(tex.filename, encoding == "linear" ? ImageEncoding::Linear : ImageEncoding::SRGB,
                                    t.loc());
        for (size_t i = 0; i < img.rgb.size(); ++i)
            if (!std::isfinite(img.rgb[i])) {
                size_t texel = i / 3;
                fail(t, "image " + inQuotes(tex.filename) + " of texture " + inQuotes(name.text) +
                            " has NaN or infinite texels (the first at x " + std::to_string(texel % size_t(img.width)) +
                            ", y " + std::to_string(texel / size_t(img.width)) + ")");
            }
        tex.width = img.width;
        tex.height = img.height;
        tex.rgb = std::move(img.rgb);
        textures_[name.text] = int(scene_.textures.size());
        scene_.textures.push_back(std::move(tex));
    }

    // --- Area lights and orientation: graphics state for the shapes that follow ---------------------

    void areaLightSource(const Token& t) {
        Token type = expectString(t, "an area light type");
        ParamList ps = ParamList::parse(tokens_, "AreaLightSource " + inQuotes(type.text));
        if (type.text != "diffuse") failType(type, "area light", {"diffuse"}, {});
        rejectUnsupported(ps, "power", "give L and scale");
        rejectUnsupported(ps, "filename", "emission images are not supported");
        // Negative L fails in getSpectrum; zero is allowed and makes no light.
        glm::vec3 L = ps.getSpectrum("L", SpectrumUse::Illuminant).value_or(glm::vec3(1.0f));
        float scale = ps.getFloat("scale", 1.0f);
        if (scale < 0.0f) ps.fail("scale", describeOf(ps, "scale") + " must be >= 0");
        bool twoSided = ps.getBool("twosided", false);
        ps.checkAllUsed();
        glm::vec3 emission = L * scale;
        if (!allFinite(emission)) fail(t, "the area light's emission is not finite");
        gs_.areaEmission = emission;
        gs_.areaTwoSided = twoSided;
    }

    void reverseOrientation(const Token&) { gs_.reverseOrientation = !gs_.reverseOrientation; }

    // --- Media -----------------------------------------------------------------------------------

    void makeNamedMedium(const Token& t) {
        Token name = expectString(t, "a medium name");
        ParamList ps = ParamList::parse(tokens_, "MakeNamedMedium " + inQuotes(name.text));
        if (name.text.empty()) fail(name, "a medium needs a name (\"\" means no medium)");
        auto it = namedMedia_.find(name.text);
        if (it != namedMedia_.end())
            fail(name, "medium " + inQuotes(name.text) + " is defined twice (first at " +
                           scene_.media[size_t(it->second)].loc.str() + ")");
        std::optional<std::string> type = ps.getString("type");
        if (!type) fail(name, "MakeNamedMedium " + inQuotes(name.text) + " needs a \"string type\" parameter");
        auto resolver = [this](const std::string& path) { return resolve(path); };
        scene_.media.push_back(parseMedium(name.text, *type, ps.find("type")->valueLoc(0), ps, gs_.ctm, resolver,
                                           scene_.warnings));
        namedMedia_[name.text] = int(scene_.media.size() - 1);
    }

    // MediumInterface "inside" "outside" (one name: both sides); "" is vacuum.
    void mediumInterface(const Token& t) {
        Token inside = expectString(t, "the inside medium's name");
        Token outside = inside;
        if (const Token* next = tokens_.peek(); next && next->kind == Token::Kind::String) outside = *tokens_.next();
        auto lookupMedium = [&](const Token& n) {
            if (n.text.empty()) return -1;
            auto it = namedMedia_.find(n.text);
            if (it == namedMedia_.end()) fail(n, "undefined medium " + inQuotes(n.text) + " (define it with MakeNamedMedium first)");
            return it->second;
        };
        gs_.mediumInside = lookupMedium(inside);
        gs_.mediumOutside = lookupMedium(outside);
    }

    // --- Shapes ----------------------------------------------------------------------------------

    void shape(const Token& t) {
        Token type = expectString(t, "a shape type");
        ParamList ps = ParamList::parse(tokens_, "Shape " + inQuotes(type.text));
        SceneMesh mesh;
        if (type.text == "trianglemesh") mesh = triangleMesh(t, ps);
        else if (type.text == "plymesh") mesh = plyMesh(t, ps);
        else if (type.text == "sphere") mesh = sphere(ps);
        else
            failType(type, "shape", {"trianglemesh", "plymesh", "sphere"},
                     {"bilinearmesh", "curve", "cylinder", "disk", "loopsubdiv"});
        ps.checkAllUsed();

        transformMesh(mesh, gs_.ctm, t.loc(), gs_.reverseOrientation);
        mesh.emission = gs_.areaEmission;
        mesh.twoSided = gs_.areaTwoSided;
        mesh.material = gs_.material;
        mesh.mediumInside = gs_.mediumInside;
        mesh.mediumOutside = gs_.mediumOutside;
        mesh.loc = t.loc();
        if (gs_.namedRef >= 0) {
            // Either defined since the NamedMaterial, or resolved at the end.
            auto it = namedMaterials_.find(namedRefs_[size_t(gs_.namedRef)].first);
            if (it != namedMaterials_.end()) mesh.material = it->second;
            else pendingMeshes_.push_back({scene_.meshes.size(), gs_.namedRef});
        }
        scene_.meshes.push_back(std::move(mesh));
    }

    SceneMesh triangleMesh(const Token& t, ParamList& ps) {
        const Param* P = ps.getArray("P", ParamType::Point3);
        const Param* ind = ps.getArray("indices", ParamType::Integer);
        const Param* N = ps.getArray("N", ParamType::Normal);
        const Param* uv = ps.getArray("uv", ParamType::Point2);
        if (!P) fail(t, "Shape \"trianglemesh\" needs a \"point3 P\" parameter");
        const size_t nv = P->numbers.size() / 3;

        SceneMesh mesh;
        mesh.positions.reserve(nv);
        for (size_t i = 0; i < nv; ++i)
            mesh.positions.emplace_back(P->numbers[3 * i], P->numbers[3 * i + 1], P->numbers[3 * i + 2]);

        if (!ind) {
            if (nv != 3)
                failAt(P->loc, "\"indices\" may be omitted only for exactly 3 vertices, but \"P\" has " +
                                   std::to_string(nv));
            mesh.indices = {0, 1, 2};
        } else {
            if (ind->numbers.size() % 3 != 0)
                failAt(ind->loc, ps.describe(*ind) + " needs a multiple of 3 values, got " +
                                     std::to_string(ind->numbers.size()));
            mesh.indices.reserve(ind->numbers.size());
            for (size_t i = 0; i < ind->numbers.size(); ++i) {
                double v = ind->numbers[i];
                if (v < 0.0 || v >= double(nv))
                    failAt(ind->valueLoc(i), "index " + std::to_string((long long)v) + " in \"indices\" is out of range: " +
                                                 "the mesh has " + std::to_string(nv) + " vertices");
                mesh.indices.push_back(uint32_t(v));
            }
        }
        if (N) {
            size_t n = N->numbers.size() / 3;
            if (n != nv)
                failAt(N->loc, ps.describe(*N) + " has " + std::to_string(n) + " normals but \"P\" has " +
                                   std::to_string(nv) + " points");
            for (size_t i = 0; i < n; ++i) {
                glm::vec3 v(N->numbers[3 * i], N->numbers[3 * i + 1], N->numbers[3 * i + 2]);
                float len = glm::length(v);
                if (!(len > 0.0f) || !std::isfinite(len))
                    failAt(N->valueLoc(3 * i), "normal " + std::to_string(i) + " in \"N\" has zero length");
                mesh.normals.push_back(v / len);
            }
        }
        if (uv) {
            size_t n = uv->numbers.size() / 2;
            if (n != nv)
                failAt(uv->loc, ps.describe(*uv) + " has " + std::to_string(n) + " uvs but \"P\" has " +
                                    std::to_string(nv) + " points");
            for (size_t i = 0; i < n; ++i) mesh.uvs.emplace_back(uv->numbers[2 * i], uv->numbers[2 * i + 1]);
        }
        return mesh;
    }

    SceneMesh plyMesh(const Token& t, ParamList& ps) {
        std::optional<std::string> file = ps.getString("filename");
        if (!file) fail(t, "Shape \"plymesh\" needs a \"string filename\" parameter");
        // Named in messages as resolved, so the user sees which file was tried.
        return readPly(resolve(*file), t.loc());
    }

    SceneMesh sphere(ParamList& ps) {
        for (const char* n : {"zmin", "zmax", "phimax"})
            ps.reject(n, "partial spheres are not supported");
        float radius = ps.getFloat("radius", 1.0f);
        if (!(radius > 0.0f)) ps.fail("radius", describeOf(ps, "radius") + " must be > 0");
        return makeSphereMesh(radius);
    }

    // --- Lights ----------------------------------------------------------------------------------

    void lightSource(const Token& t) {
        Token type = expectString(t, "a light type");
        ParamList ps = ParamList::parse(tokens_, "LightSource " + inQuotes(type.text));
        if (!allFinite(gs_.ctm)) fail(t, "the current transform is not finite");
        SceneLight light;
        light.loc = t.loc();

        float scale = ps.getFloat("scale", 1.0f);
        if (scale < 0.0f) ps.fail("scale", describeOf(ps, "scale") + " must be >= 0");
        // pbrt-v4 rescales an emitter to a photometric target *and* keeps `scale` as a factor
        // on top: target luminance (power, illuminance) times scale. kE * Y(colour) is the
        // quantity the target names, at scale 1.
        auto rescale = [&](const char* param, glm::vec3 colour, double kE) {
            std::optional<float> target = ps.getFloat(param);
            if (!target) return colour * scale;
            if (!(*target > 0.0f)) ps.fail(param, describeOf(ps, param) + " must be > 0");
            float y = luminance(colour);
            if (!(kE * y > 0.0)) ps.fail(param, describeOf(ps, param) + " cannot be met: the emission has zero luminance");
            // In double, and range-checked: converting an out-of-range double to float is UB.
            double factor = double(scale) * *target / (kE * y);
            if (!(factor <= double(FLT_MAX))) fail(t, "the light's emission is not finite");
            return colour * float(factor);
        };

        if (type.text == "point") {
            light.type = SceneLight::Type::Point;
            glm::vec3 I = ps.getSpectrum("I", SpectrumUse::Illuminant).value_or(glm::vec3(1.0f));
            light.emission = rescale("power", I, 4.0 * kPi);  // power = 4 pi Y(I) for isotropic I
            glm::vec3 from = ps.getPoint3("from").value_or(glm::vec3(0.0f));
            glm::vec4 p = gs_.ctm * glm::vec4(from, 1.0f);
            light.position = glm::vec3(p) / p.w;
            if (!allFinite(light.position)) fail(t, "the light position is not finite");
        } else if (type.text == "distant") {
            light.type = SceneLight::Type::Distant;
            glm::vec3 L = ps.getSpectrum("L", SpectrumUse::Illuminant).value_or(glm::vec3(1.0f));
            light.emission = rescale("illuminance", L, 1.0);  // irradiance at normal incidence = Y(L)
            glm::vec3 from = ps.getPoint3("from").value_or(glm::vec3(0.0f));
            glm::vec3 to = ps.getPoint3("to").value_or(glm::vec3(0.0f, 0.0f, 1.0f));
            // A direction: the linear part of the CTM only.
            glm::vec3 w = glm::mat3(gs_.ctm) * (from - to);
            float len = glm::length(w);
            if (!(len > 0.0f) || !std::isfinite(len)) fail(t, "distant light direction (from - to) is degenerate");
            light.direction = w / len;
        } else if (type.text == "infinite") {
            light.type = SceneLight::Type::Infinite;
            light.worldFromLight = gs_.ctm;
            rejectUnsupported(ps, "portal", "portal lights are not supported");
            std::optional<std::string> file = ps.getString("filename");
            if (file && ps.has("L")) ps.fail("L", describeOf(ps, "L") + ": give either L or filename, not both");
            if (!file) {
                glm::vec3 L = ps.getSpectrum("L", SpectrumUse::Illuminant).value_or(glm::vec3(1.0f));
                // A constant L gives an upward-facing surface illuminance pi * Y(L).
                light.emission = rescale("illuminance", L, kPi);
            } else {
                environmentMap(t, resolve(*file), light);
                // The texels stay as in the file; emission is their multiplier (scale, and the
                // illuminance factor) in every channel, applied by the renderer per texel.
                light.emission = rescale("illuminance", glm::vec3(1.0f), upperHemisphereIlluminance(light));
            }
        } else {
            failType(type, "light", {"point", "distant", "infinite"}, {"spot", "goniometric", "projection"});
        }
        ps.checkAllUsed();
        if (!allFinite(light.emission)) fail(t, "the light's emission is not finite");
        scene_.lights.push_back(light);
    }

    // Reads an infinite light's image into `light`: PNG and other integer images sRGB-decoded;
    // the aspect ratio picks the mapping; bad texels become 0 with a warning.
    void environmentMap(const Token& t, const std::string& path, SceneLight& light) {
        RgbImage img = readRgbImage(path, ImageEncoding::SRGB, t.loc());
        const std::string name = "environment map " + inQuotes(path);
        if (img.width == img.height) light.mapping = SceneLight::Mapping::EqualAreaSquare;
        else if (img.width == 2 * img.height) light.mapping = SceneLight::Mapping::LatLong;
        else
            fail(t, name + " is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                        ": it must be square (equal-area) or twice as wide as high (lat-long)");
        // Count texels, replace only the offending channels.
        size_t bad = 0;
        for (size_t i = 0; i < img.rgb.size(); i += 3) {
            bool any = false;
            for (size_t c = i; c < i + 3; ++c)
                if (!(img.rgb[c] >= 0.0f) || !std::isfinite(img.rgb[c])) {
                    img.rgb[c] = 0.0f;
                    any = true;
                }
            bad += any;
        }
        if (bad > 0)
            scene_.warnings.push_back(t.loc().str() + ": " + name + ": replaced " + std::to_string(bad) +
                                      " texels that were negative, NaN or Inf by 0");
        light.filename = path;
        light.width = img.width;
        light.height = img.height;
        light.rgb = std::move(img.rgb);
    }

    // --- State -----------------------------------------------------------------------------------

    Scene scene_;
    TokenStream tokens_;
    GraphicsState gs_;
    std::vector<std::pair<GraphicsState, SourceLoc>> attributeStack_;
    bool inWorld_ = false;
    SourceLoc worldBeginLoc_;
    std::map<std::string, int> namedMaterials_;
    std::map<std::string, int> normalMaps_;  // resolved path -> index into Scene::normalMaps
    std::map<std::string, SourceLoc> namedMaterialLocs_;
    std::vector<std::pair<std::string, SourceLoc>> namedRefs_;
    std::map<std::string, int> namedMedia_;
    SourceLoc integratorLoc_;  // NamedMaterial before definition
    std::vector<std::pair<size_t, int>> pendingMeshes_;         // (mesh, namedRefs_ index)
    std::map<std::string, int> textures_;                       // name -> index into Scene::textures
    struct PendingTexture {
        size_t material;  // index into Scene::materials
        std::string name;
        SourceLoc loc;    // the reference
    };
    std::vector<PendingTexture> pendingTextures_;  // texture references before the definition
};

}  // namespace

Scene parseSceneString(const std::string& text, const std::string& name, const std::string& directory) {
    Parser parser(name, directory);
    return parser.run(text);
}

Scene parseSceneFile(const std::string& path) {
    std::string why;
    std::optional<std::string> text = readWholeFile(path, &why);
    if (!text) throw SceneError(SourceLoc{path, 0, 0}, "cannot read scene file: " + why);
    std::string dir = std::filesystem::path(path).parent_path().string();
    Parser parser(path, dir.empty() ? "." : dir);
    Scene scene = parser.run(std::move(*text));
    scene.inputFiles.insert(scene.inputFiles.begin(), path);
    return scene;
}

}  // namespace kettle
