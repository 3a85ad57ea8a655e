// Spectra to RGB: named metals, piecewise-linear band averages, blackbody colours.
#include "scene/spectrum.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace kettle {
namespace {

TEST(Spectrum, NamedMetalsHaveThePublishedValues) {
    EXPECT_EQ(*namedSpectrumRGB("metal-Au-eta"), glm::vec3(0.143119f, 0.374957f, 1.44248f));
    EXPECT_EQ(*namedSpectrumRGB("metal-Au-k"), glm::vec3(3.98316f, 2.38572f, 1.60322f));
    EXPECT_EQ(*namedSpectrumRGB("metal-Cu-eta"), glm::vec3(0.200438f, 0.924033f, 1.10221f));
    EXPECT_EQ(*namedSpectrumRGB("metal-Cu-k"), glm::vec3(3.91295f, 2.45285f, 2.14219f));
    EXPECT_EQ(*namedSpectrumRGB("metal-Ag-eta"), glm::vec3(0.155265f, 0.116723f, 0.138342f));
    EXPECT_EQ(*namedSpectrumRGB("metal-Ag-k"), glm::vec3(4.82835f, 3.12225f, 2.14696f));
    EXPECT_EQ(*namedSpectrumRGB("metal-Al-eta"), glm::vec3(1.65746f, 0.880369f, 0.521229f));
    EXPECT_EQ(*namedSpectrumRGB("metal-Al-k"), glm::vec3(9.22387f, 6.26952f, 4.837f));
    EXPECT_FALSE(namedSpectrumRGB("metal-Pt-eta").has_value());
    EXPECT_FALSE(namedSpectrumRGB("").has_value());
}

TEST(Spectrum, ConstantSpectrumIsGrey) {
    glm::vec3 c = sampledSpectrumToRGB({300, 800}, {0.25, 0.25});
    EXPECT_NEAR(c.r, 0.25f, 1e-7f);
    EXPECT_NEAR(c.g, 0.25f, 1e-7f);
    EXPECT_NEAR(c.b, 0.25f, 1e-7f);
    // A single pair is a constant too (clamped at both ends).
    glm::vec3 d = sampledSpectrumToRGB({550}, {0.7});
    EXPECT_NEAR(d.r, 0.7f, 1e-7f);
    EXPECT_NEAR(d.b, 0.7f, 1e-7f);
}

TEST(Spectrum, LinearRampAveragesPerBand) {
    // f = (lambda - 400) / 100 over [400, 700]: band means 0.5 (B), 1.5 (G), 2.5 (R).
    glm::vec3 c = sampledSpectrumToRGB({400, 700}, {0, 3});
    EXPECT_NEAR(c.b, 0.5f, 1e-6f);
    EXPECT_NEAR(c.g, 1.5f, 1e-6f);
    EXPECT_NEAR(c.r, 2.5f, 1e-6f);
}

TEST(Spectrum, ClampsBeyondTheSamples) {
    // 0 up to 550 nm, a ramp to 1 at 551 nm, 1 beyond.
    glm::vec3 c = sampledSpectrumToRGB({550, 551}, {0, 1});
    EXPECT_NEAR(c.b, 0.0f, 1e-7f);
    EXPECT_NEAR(c.g, (0.5 + 49.0) / 100.0, 1e-6);
    EXPECT_NEAR(c.r, 1.0f, 1e-7f);
}

TEST(Spectrum, ManySamples) {
    std::vector<double> l, v;
    for (int i = 360; i <= 830; i += 5) {
        l.push_back(i);
        v.push_back(i < 500 ? 1.0 : 0.0);
    }
    glm::vec3 c = sampledSpectrumToRGB(l, v);
    // 1 up to 495 nm, a ramp down to 0 at 500 nm (inside B), 0 beyond.
    EXPECT_NEAR(c.b, (95.0 + 2.5) / 100.0, 1e-6);
    EXPECT_NEAR(c.g, 0.0f, 1e-7f);
    EXPECT_NEAR(c.r, 0.0f, 1e-7f);
}

TEST(Spectrum, BlackbodyNormalisedToMaxOne) {
    for (double t : {1.0, 800.0, 3000.0, 6500.0, 20000.0, 1e30}) {
        glm::vec3 c = blackbodyRGB(t);
        EXPECT_FLOAT_EQ(std::max({c.r, c.g, c.b}), 1.0f) << t;
        EXPECT_GE(std::min({c.r, c.g, c.b}), 0.0f) << t;
        EXPECT_TRUE(std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b)) << t;
    }
}

TEST(Spectrum, BlackbodyColourFollowsTemperature) {
    glm::vec3 warm = blackbodyRGB(3000.0);
    EXPECT_EQ(warm.r, 1.0f);
    EXPECT_GT(warm.g, warm.b);
    EXPECT_LT(warm.b, 0.5f);
    glm::vec3 hot = blackbodyRGB(20000.0);
    EXPECT_EQ(hot.b, 1.0f);
    EXPECT_LT(hot.r, hot.g);
    // 6500 K lies next to D65, sRGB's white: nearly white.
    glm::vec3 d65 = blackbodyRGB(6500.0);
    EXPECT_GT(std::min({d65.r, d65.g, d65.b}), 0.93f);
    // Very cold: 800 K's deep red (the colour is held there below 800 K).
    glm::vec3 cold = blackbodyRGB(1.0);
    EXPECT_EQ(cold, blackbodyRGB(800.0));
    EXPECT_EQ(cold.r, 1.0f);
    EXPECT_LT(cold.g, 0.2f);
    EXPECT_LT(cold.b, 0.05f);
}

// The colour's CIE 1931 chromaticity is on the Planckian locus (published values; the CMF fit
// is good to about 0.002 in x and y).
TEST(Spectrum, BlackbodyChromaticityIsOnThePlanckianLocus) {
    struct Point { double kelvin, x, y; };
    for (Point p : {Point{3000, 0.4369, 0.4041}, Point{5000, 0.3451, 0.3516}, Point{6500, 0.3135, 0.3237}}) {
        glm::dvec3 c(blackbodyRGB(p.kelvin));
        double X = 0.4124564 * c.r + 0.3575761 * c.g + 0.1804375 * c.b;
        double Y = 0.2126729 * c.r + 0.7151522 * c.g + 0.0721750 * c.b;
        double Z = 0.0193339 * c.r + 0.1191920 * c.g + 0.9503041 * c.b;
        EXPECT_NEAR(X / (X + Y + Z), p.x, 0.003) << p.kelvin << " K";
        EXPECT_NEAR(Y / (X + Y + Z), p.y, 0.003) << p.kelvin << " K";
    }
}

TEST(Spectrum, Luminance) {
    EXPECT_FLOAT_EQ(luminance(glm::vec3(1.0f)), 1.0f);
    EXPECT_FLOAT_EQ(luminance(glm::vec3(0, 1, 0)), 0.7152f);
}

}  // namespace
}  // namespace kettle
