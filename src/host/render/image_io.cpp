#include "render/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <unistd.h>
#include <stdexcept>

namespace kettle {
namespace {

float srgbEncode(float linear) {
    float x = std::clamp(std::isfinite(linear) ? linear : 0.0f, 0.0f, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

float toneMapped(const ToneMap& tone, float x, float luminance) {
    float k = std::exp2(tone.exposure);
    x = std::isfinite(x) ? std::max(0.0f, x * k) : 0.0f;
    switch (tone.curve) {
        case ToneMap::Curve::Clamp: return std::min(x, 1.0f);
        case ToneMap::Curve::Reinhard: {
            float y = std::max(0.0f, luminance * k);
            return y > 0.0f ? std::min(1.0f, x / (1.0f + y)) : 0.0f;
        }
        case ToneMap::Curve::Aces:
            return std::clamp((x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
    }
    return std::min(x, 1.0f);
}

// Writes `finalPath` through a hidden temporary beside it (".NAME.PID.tmp.EXT": the extension
// OpenImageIO goes by, and no match for a part-*.exr glob), renamed into place: a kill mid-write
// never leaves half a file, and two processes writing one path never share a temporary. A symlink
// is followed (its target is replaced); the temporary is removed if anything fails.
void writeAtomically(const std::string& finalPath, const std::function<void(const std::string&)>& write) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path target = fs::is_symlink(finalPath, ec) ? fs::canonical(finalPath, ec) : fs::path(finalPath);
    if (ec) target = finalPath;
    const std::string ext = target.extension().string();
    const fs::path tmp = target.parent_path() / ("." + target.stem().string() + "." + std::to_string(::getpid()) + ".tmp" + ext);
    try {
        write(tmp.string());
        fs::rename(tmp, target, ec);
        if (ec) throw std::runtime_error(finalPath + ": cannot move the file into place: " + ec.message());
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
}

}  // namespace

std::string extensionOf(const std::string& path) {
    size_t dot = path.find_last_of('.');
    if (dot == std::string::npos) return "";
    std::string e = path.substr(dot + 1);
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    return e;
}

ToneMap::Curve parseToneCurve(const std::string& name) {
    if (name == "clamp") return ToneMap::Curve::Clamp;
    if (name == "reinhard") return ToneMap::Curve::Reinhard;
    if (name == "aces") return ToneMap::Curve::Aces;
    throw std::invalid_argument("unknown tone map \"" + name + "\" (clamp, reinhard or aces)");
}

void checkOutputPath(const std::string& path) {
    std::string ext = extensionOf(path);
    if (ext != "exr" && ext != "png")
        throw std::runtime_error(path + ": unsupported output format \"." + ext + "\" (use .exr or .png)");
    std::filesystem::path dir = std::filesystem::path(path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw std::runtime_error(path + ": output directory " + dir.string() + " does not exist");
    // Files are written through a temporary beside them (writeAtomically): the folder must take it.
    if (::access(dir.empty() ? "." : dir.c_str(), W_OK) != 0)
        throw std::runtime_error(path + ": output directory " + (dir.empty() ? std::string(".") : dir.string()) +
                                 " is not writable");
}

namespace {

void writeImageFile(const std::string& path, const std::string& finalPath, const Image& img, bool withVariance,
                    const ToneMap& tone) {
    std::string ext = extensionOf(finalPath);
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw std::runtime_error(path + ": cannot create image writer: " + OIIO::geterror());
    bool exr = ext == "exr";
    bool variance = exr && withVariance && img.varianceRgb.size() == img.rgb.size();
    OIIO::ImageSpec spec(img.width, img.height, variance ? 6 : 3, exr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    if (variance) spec.channelnames = {"R", "G", "B", "variance.R", "variance.G", "variance.B"};
    spec.attribute("kettle:spp", img.spp);
    spec.attribute("Software", "kettle");
    if (exr) spec.attribute("compression", "zip");
    if (!out->open(path, spec)) throw std::runtime_error(path + ": cannot open for writing: " + out->geterror());
    bool ok;
    if (exr) {
        if (variance) {
            std::vector<float> all(img.rgb.size() * 2);
            for (size_t p = 0; p < img.rgb.size() / 3; ++p)
                for (int c = 0; c < 3; ++c) {
                    all[6 * p + c] = img.rgb[3 * p + c];
                    all[6 * p + 3 + c] = img.varianceRgb[3 * p + c];
                }
            ok = out->write_image(OIIO::TypeDesc::FLOAT, all.data());
        } else {
            ok = out->write_image(OIIO::TypeDesc::FLOAT, img.rgb.data());
        }
    } else {
        std::vector<unsigned char> bytes(img.rgb.size());
        for (size_t p = 0; p < bytes.size() / 3; ++p) {
            const float* c = &img.rgb[3 * p];
            float y = 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
            for (int k = 0; k < 3; ++k)
                bytes[3 * p + k] = (unsigned char)std::lround(srgbEncode(toneMapped(tone, c[k], y)) * 255.0f);
        }
        ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    }
    if (!ok) throw std::runtime_error(finalPath + ": writing failed: " + out->geterror());
    if (!out->close()) throw std::runtime_error(finalPath + ": closing failed: " + out->geterror());
}

}  // namespace

void writeImage(const std::string& finalPath, const Image& img, bool withVariance, const ToneMap& tone) {
    checkOutputPath(finalPath);
    writeAtomically(finalPath, [&](const std::string& path) { writeImageFile(path, finalPath, img, withVariance, tone); });
}


Image readImageRgb(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw std::runtime_error(path + ": cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.nchannels < 3) throw std::runtime_error(path + ": needs at least 3 channels");
    Image img;
    img.width = spec.width;
    img.height = spec.height;
    img.spp = spec.get_int_attribute("kettle:spp", 0);
    std::vector<float> all((size_t)spec.width * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
        throw std::runtime_error(path + ": reading failed: " + in->geterror());
    size_t pixels = (size_t)spec.width * spec.height;
    img.rgb.resize(pixels * 3);
    int rgb[3] = {spec.channelindex("R"), spec.channelindex("G"), spec.channelindex("B")};
    for (int c = 0; c < 3; ++c)
        if (rgb[c] < 0) rgb[c] = c;  // unnamed channels: take them in order
    for (size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < 3; ++c) img.rgb[3 * p + c] = all[p * spec.nchannels + rgb[c]];
    // EXR keeps channels sorted by name: find each by its name, not its position.
    int var[3] = {spec.channelindex("variance.R"), spec.channelindex("variance.G"), spec.channelindex("variance.B")};
    if (var[0] >= 0 && var[1] >= 0 && var[2] >= 0) {
        img.varianceRgb.resize(pixels * 3);
        for (size_t p = 0; p < pixels; ++p)
            for (int c = 0; c < 3; ++c) img.varianceRgb[3 * p + c] = all[p * spec.nchannels + var[c]];
    }
    return img;
}

void writeCheckpoint(const std::string& path, const FilmState& film) {
    const size_t pixels = (size_t)film.width * film.height;
    if (film.accum.size() != pixels * 4 || film.accumSq.size() != pixels * 4)
        throw std::runtime_error(path + ": film state has the wrong size");
    OIIO::ImageSpec spec(film.width, film.height, 8, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"sum.R", "sum.G", "sum.B", "sum.W", "m2.R", "m2.G", "m2.B", "m2.N"};
    spec.attribute("kettle:checkpoint", 1);
    spec.attribute("kettle:spp", film.spp);
    spec.attribute("kettle:seed", (int)film.seed);
    spec.attribute("kettle:sample_begin", film.sampleBegin);
    spec.attribute("kettle:sample_end_requested", film.requestedEnd);
    const FilmProvenance& from = film.provenance;
    spec.attribute("kettle:scene_fingerprint", from.sceneFingerprint);
    spec.attribute("kettle:version", from.kettleVersion);
    spec.attribute("kettle:estimator", from.estimator);
    spec.attribute("kettle:device", from.device);
    spec.attribute("compression", "zip");
    std::vector<float> all(pixels * 8);
    for (size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < 4; ++c) {
            all[8 * p + c] = film.accum[4 * p + c];
            all[8 * p + 4 + c] = film.accumSq[4 * p + c];
        }
    writeAtomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out) throw std::runtime_error(path + ": cannot create image writer: " + OIIO::geterror());
        if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, all.data()) || !out->close())
            throw std::runtime_error(path + ": writing the checkpoint failed: " + out->geterror());
    });
}

FilmState readCheckpoint(const std::string& path, bool withSums) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw std::runtime_error(path + ": cannot read checkpoint: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.get_int_attribute("kettle:checkpoint", 0) != 1 || spec.nchannels != 8)
        throw std::runtime_error(path + ": not a kettle partial film or checkpoint (written by `kettle render "
                                        "--samples` or `--checkpoint`)");
    FilmState film;
    film.width = spec.width;
    film.height = spec.height;
    film.spp = spec.get_int_attribute("kettle:spp", 0);
    film.seed = (uint32_t)spec.get_int_attribute("kettle:seed", 0);
    film.sampleBegin = spec.get_int_attribute("kettle:sample_begin", 0);
    film.requestedEnd = spec.get_int_attribute("kettle:sample_end_requested", 0);
    FilmProvenance& from = film.provenance;
    from.sceneFingerprint = spec.get_string_attribute("kettle:scene_fingerprint");
    from.kettleVersion = spec.get_string_attribute("kettle:version");
    from.estimator = spec.get_string_attribute("kettle:estimator");
    from.device = spec.get_string_attribute("kettle:device");
    if (film.spp < 0 || film.sampleBegin < 0 || film.spp > INT32_MAX - film.sampleBegin)
        throw std::runtime_error(path + ": the checkpoint's sample range [" + std::to_string(film.sampleBegin) + ", +" +
                                 std::to_string(film.spp) + ") is not valid");
    if (!withSums) return film;
    const size_t pixels = (size_t)film.width * film.height;
    std::vector<float> all(pixels * 8);
    if (!in->read_image(0, 0, 0, 8, OIIO::TypeDesc::FLOAT, all.data()))
        throw std::runtime_error(path + ": reading the checkpoint failed: " + in->geterror());
    // EXR keeps channels sorted by name: find each by its name, not its position.
    const char* names[8] = {"sum.R", "sum.G", "sum.B", "sum.W", "m2.R", "m2.G", "m2.B", "m2.N"};
    int index[8];
    for (int c = 0; c < 8; ++c)
        if ((index[c] = spec.channelindex(names[c])) < 0)
            throw std::runtime_error(path + ": checkpoint lacks channel " + names[c]);
    film.accum.resize(pixels * 4);
    film.accumSq.resize(pixels * 4);
    for (size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < 4; ++c) {
            film.accum[4 * p + c] = all[8 * p + index[c]];
            film.accumSq[4 * p + c] = all[8 * p + index[4 + c]];
        }
    return film;
}

std::string checkpointPathFor(const std::string& outputPath) {
    std::filesystem::path p(outputPath);
    return (p.parent_path() / (p.stem().string() + ".checkpoint.exr")).string();
}

}  // namespace kettle
