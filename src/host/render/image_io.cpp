#include "render/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace kettle {
namespace {

std::string extensionOf(const std::string& path) {
    size_t dot = path.find_last_of('.');
    if (dot == std::string::npos) return "";
    std::string e = path.substr(dot + 1);
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    return e;
}

float srgbEncode(float linear) {
    float x = std::clamp(std::isfinite(linear) ? linear : 0.0f, 0.0f, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

}  // namespace

void checkOutputPath(const std::string& path) {
    std::string ext = extensionOf(path);
    if (ext != "exr" && ext != "png")
        throw std::runtime_error(path + ": unsupported output format \"." + ext + "\" (use .exr or .png)");
    std::filesystem::path dir = std::filesystem::path(path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw std::runtime_error(path + ": output directory " + dir.string() + " does not exist");
}

void writeImage(const std::string& path, const Image& img, bool withVariance) {
    checkOutputPath(path);
    std::string ext = extensionOf(path);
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
        for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = (unsigned char)std::lround(srgbEncode(img.rgb[i]) * 255.0f);
        ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    }
    if (!ok) throw std::runtime_error(path + ": writing failed: " + out->geterror());
    if (!out->close()) throw std::runtime_error(path + ": closing failed: " + out->geterror());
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
    for (size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < 3; ++c) img.rgb[3 * p + c] = all[p * spec.nchannels + c];
    int var = spec.channelindex("variance.R");
    if (var >= 0 && spec.channelindex("variance.B") == var + 2) {
        img.varianceRgb.resize(pixels * 3);
        for (size_t p = 0; p < pixels; ++p)
            for (int c = 0; c < 3; ++c) img.varianceRgb[3 * p + c] = all[p * spec.nchannels + var + c];
    }
    return img;
}

}  // namespace kettle
