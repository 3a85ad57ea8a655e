#include "scene/image.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <memory>

namespace kettle {

namespace {

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// OIIO keeps errors (on the input and globally) until someone asks; asking also clears them, so
// none pile up across reads.
std::string oiioError(const OIIO::ImageInput* in, const char* fallback) {
    std::string e = in ? in->geterror() : std::string();
    std::string global = OIIO::geterror();
    if (e.empty()) e = global;
    return e.empty() ? fallback : e;
}

}  // namespace

float srgbToLinear(float v) {
    if (v <= 0.04045f) return v / 12.92f;
    return std::pow((v + 0.055f) / 1.055f, 2.4f);
}

RgbImage readRgbImage(const std::string& path, ImageEncoding encoding, const SourceLoc& loc) {
    namespace fs = std::filesystem;
    const std::string what = "cannot read image " + quoted(path) + ": ";
    std::error_code ec;
    // OIIO's own messages for these are vague ("could not find a format reader").
    if (!fs::exists(path, ec)) throw SceneError(loc, what + "no such file");
    if (!fs::is_regular_file(path, ec)) throw SceneError(loc, what + "not a regular file");

    // PNG stores colour unassociated with alpha; OIIO would premultiply it on reading, darkening
    // the texels we keep while dropping alpha.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path, &config);
    if (!in) throw SceneError(loc, what + oiioError(nullptr, "not an image OpenImageIO can read"));
    const OIIO::ImageSpec& spec = in->spec();
    const std::string size = std::to_string(spec.width) + "x" + std::to_string(spec.height);
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw SceneError(loc, "image " + quoted(path) + " is empty (" + size + ", " +
                                  std::to_string(spec.nchannels) + " channels)");
    if (spec.depth > 1) throw SceneError(loc, "image " + quoted(path) + " is volumetric, not a 2D image");
    const size_t w = size_t(spec.width), h = size_t(spec.height);
    if (w > kMaxImageTexels / h) throw SceneError(loc, "image " + quoted(path) + " is too large (" + size + ")");

    const int channels = spec.nchannels >= 3 ? 3 : 1;  // grey (+ alpha) reads just the grey
    std::vector<float> data(w * h * size_t(channels));
    if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, data.data()))
        throw SceneError(loc, what + oiioError(in.get(), "the pixels cannot be read (truncated or corrupt?)"));
    in->close();

    RgbImage img;
    img.width = spec.width;
    img.height = spec.height;
    img.channels = spec.nchannels;
    const OIIO::TypeDesc::BASETYPE base = OIIO::TypeDesc::BASETYPE(spec.format.basetype);
    img.isFloat = base == OIIO::TypeDesc::HALF || base == OIIO::TypeDesc::FLOAT || base == OIIO::TypeDesc::DOUBLE;
    const bool decode = !img.isFloat && encoding == ImageEncoding::SRGB;
    img.rgb.resize(w * h * 3);
    for (size_t i = 0; i < w * h; ++i)
        for (size_t c = 0; c < 3; ++c) {
            float v = data[i * size_t(channels) + (channels == 3 ? c : 0)];
            img.rgb[3 * i + c] = decode ? srgbToLinear(v) : v;
        }
    return img;
}

}  // namespace kettle
