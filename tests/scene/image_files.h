// Test images written with OpenImageIO into fresh temp folders, so each test shows the texels it
// expects (images_test.cpp, normal_map_test.cpp).
#pragma once

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace kettle::test {

// An empty folder under the test temp dir, named "kettle_" + name.
inline std::filesystem::path freshTempDir(const std::string& name) {
    std::filesystem::path d = std::filesystem::path(::testing::TempDir()) / ("kettle_" + name);
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

// Writes `pixels` (w * h * channels floats, top row first) in `format` (uint8 for PNG).
inline void writeTestImage(const std::filesystem::path& path, int w, int h, int channels,
                           const std::vector<float>& pixels, OIIO::TypeDesc format = OIIO::TypeDesc::FLOAT) {
    ASSERT_EQ(pixels.size(), size_t(w) * size_t(h) * size_t(channels));
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(w, h, channels, format);
    ASSERT_TRUE(out->open(path.string(), spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) << out->geterror();
    out->close();
}

}  // namespace kettle::test
