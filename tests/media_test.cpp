// Participating media on the device, held against exact answers: single scattering in an infinite
// homogeneous medium against the double-precision reference (src/host/reference/media_reference.h)
// for every --media-sampling technique, equi-angular's zero variance, transmittance of absorbers
// (camera rays by delta tracking, shadow rays by ratio tracking) on homogeneous and grid media,
// a white furnace inside a grid medium, and the failure cases of shared/design/volumes.md.
//
// Statistics: a pixel's estimate comes with its variance (Image::varianceRgb); a test averages
// the pixels of a tiny image whose rays are all (nearly) the same ray, so the mean has variance
// sum(var) / n^2, and checks |mean - exact| < 4 standard errors (false-alarm rate 6e-5 per check
// under normality; each check uses its own seed).
#include "reference/media_reference.h"
#include "scene/scene.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace kettle {
namespace {
using namespace test;

constexpr uint32_t kTechniques[] = {MEDIA_SAMPLING_DELTA, MEDIA_SAMPLING_EQUIANGULAR, MEDIA_SAMPLING_MIS};
const char* techniqueName(uint32_t t) {
    return t == MEDIA_SAMPLING_DELTA ? "delta" : t == MEDIA_SAMPLING_EQUIANGULAR ? "equiangular" : "mis";
}

struct Estimate {
    double mean = 0, se = 0;
};

// Mean of channel `c` over all pixels, and its standard error.
Estimate imageMean(const Image& img, int c = 0) {
    Estimate e;
    double var = 0;
    size_t n = 0;
    for (size_t i = c; i < img.rgb.size(); i += 3, ++n) {
        e.mean += img.rgb[i];
        var += img.varianceRgb[i];
    }
    e.mean /= double(n);
    e.se = std::sqrt(var) / double(n);
    return e;
}

int addMedium(Scene& s, glm::vec3 sigmaA, glm::vec3 sigmaS, float g = 0.0f) {
    SceneMedium m;
    m.name = "m" + std::to_string(s.media.size());
    m.sigmaA = sigmaA;
    m.sigmaS = sigmaS;
    m.g = g;
    s.media.push_back(m);
    return int(s.media.size() - 1);
}

// A square of half-size h in the plane y = y0, facing -y (toward a camera at y < y0).
void addWall(Scene& s, float y0, float h, int material) {
    SceneMesh m;
    m.positions = {{-h, y0, -h}, {-h, y0, h}, {h, y0, h}, {h, y0, -h}};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = material;
    s.meshes.push_back(m);
}

int blackMaterial(Scene& s) {
    SceneMaterial black;
    black.reflectance = glm::vec3(0.0f);
    return addMaterial(s, black);
}

// A camera at the origin looking along +y with a field of view so narrow that every pixel's rays
// are the ray o = 0, w = +y (to 1e-6 rad), in an infinite homogeneous medium, a black wall at
// y = L, single scattering only.
Scene singleScatterScene(float L, float sigmaT, float sigmaS, float g) {
    Scene s = baseScene(4, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1e-4f);
    s.integrator.maxDepth = 1;
    s.filter.type = SceneFilter::Type::Box;
    s.filter.xRadius = s.filter.yRadius = 0.5f;
    s.cameraMedium = addMedium(s, glm::vec3(sigmaT - sigmaS), glm::vec3(sigmaS), g);
    addWall(s, L, 100.0f, blackMaterial(s));
    return s;
}

// The reference for singleScatterScene's ray (o = 0, w = +y) over [0, L] and a point light at c.
double exactPointLight(double L, glm::vec3 c, double I, double sigmaS, double sigmaT, double g) {
    reference::PointLightSetup ref;
    ref.w = {0, 1, 0};
    ref.L = L;
    ref.c = {c.x, c.y, c.z};
    ref.I = I;
    ref.sigma_s = sigmaS;
    ref.sigma_t = sigmaT;
    ref.g = g;
    return reference::singleScatterPointLight(ref);
}

// Every technique renders s (4096 spp, seeds from `seed` on) within 4 standard errors of exact,
// with a standard error below 5% of it (so the first check has teeth).
void expectEveryTechniqueMatches(const Scene& s, double exact, uint32_t& seed, const std::string& what) {
    for (uint32_t t : kTechniques) {
        Estimate e = imageMean(render(s, 4096, seed++, MIS_BOTH, t));
        SCOPED_TRACE(std::string(techniqueName(t)) + " " + what);
        EXPECT_LT(std::abs(e.mean - exact), 4.0 * e.se) << "kettle " << e.mean << " +- " << e.se << ", exact " << exact;
        EXPECT_LT(e.se, 0.05 * exact);
    }
}

TEST(Media, SingleScatteringFromPointLightMatchesReference) {
    const float L = 4.0f;
    const glm::vec3 c(0.6f, 1.3f, -0.4f);  // off the ray, its foot point inside the segment
    uint32_t seed = 1;
    for (float sigmaT : {0.01f, 0.5f, 5.0f}) {
        for (float g : {0.0f, 0.8f}) {
            const float sigmaS = 0.7f * sigmaT;
            Scene s = singleScatterScene(L, sigmaT, sigmaS, g);
            addLight(s, SceneLight::Type::Point, glm::vec3(3.0f), c);
            expectEveryTechniqueMatches(s, exactPointLight(L, c, 3.0, sigmaS, sigmaT, g), seed,
                                        "sigma_t " + std::to_string(sigmaT) + " g " + std::to_string(g));
        }
    }
}

// A far light (the segment subtends 0.4 rad at it): in mis, single scattering, equi-angular
// sampling takes the camera's segment even so (media_eq_takes_part; at maxdepth 2 and more it
// would stand aside, as in MisSplitAgreesWithDelta...); every technique must match the reference.
TEST(Media, SingleScatteringFromFarPointLightMatchesReference) {
    const float L = 4.0f, sigmaT = 0.5f, sigmaS = 0.35f;
    const glm::vec3 c(10.0f, 2.0f, 0.0f);
    Scene s = singleScatterScene(L, sigmaT, sigmaS, 0.3f);
    addLight(s, SceneLight::Type::Point, glm::vec3(300.0f), c);
    uint32_t seed = 60;
    expectEveryTechniqueMatches(s, exactPointLight(L, c, 300.0, sigmaS, sigmaT, 0.3), seed, "far light");
}

TEST(Media, SingleScatteringFromTriangleLightMatchesReference) {
    const float L = 4.0f;
    // A one-sided triangle beside the ray, emitting toward it (toward -x), and its reference.
    const glm::vec3 p0(0.8f, 0.8f, -0.5f), p1(0.8f, 2.0f, -0.3f), p2(0.8f, 1.2f, 0.6f);
    uint32_t seed = 100;
    // (g, sigma_t): majorant depth 2 along the ray (A and C in mis, B aside), and 5 (beyond
    // MEDIA_EQ_DEPTH: B and C, A aside).
    for (glm::vec2 c : {glm::vec2(0.0f, 0.5f), glm::vec2(0.8f, 0.5f), glm::vec2(0.3f, 1.25f)}) {
        const float g = c.x, sigmaT = c.y, sigmaS = 0.7f * sigmaT;
        reference::TriangleLightSetup ref;
        ref.w = {0, 1, 0};
        ref.L = L;
        ref.p0 = {p0.x, p0.y, p0.z};
        ref.p1 = {p1.x, p1.y, p1.z};
        ref.p2 = {p2.x, p2.y, p2.z};
        ref.Le = 2.0;
        ref.sigma_s = sigmaS;
        ref.sigma_t = sigmaT;
        ref.g = g;
        // The emitting side must face the ray: flip the winding if it does not.
        glm::vec3 n = glm::cross(p1 - p0, p2 - p0);
        bool flip = glm::dot(n, -p0) < 0.0f;
        if (flip) std::swap(ref.p1, ref.p2);
        const double exact = reference::singleScatterTriangleLight(ref);
        ASSERT_GT(exact, 0.0);
        Scene s = singleScatterScene(L, sigmaT, sigmaS, g);
        SceneMesh tri;
        tri.positions = {p0, flip ? p2 : p1, flip ? p1 : p2};
        tri.indices = {0, 1, 2};
        tri.emission = glm::vec3(2.0f);
        tri.material = blackMaterial(s);
        s.meshes.push_back(tri);
        for (uint32_t t : kTechniques) {
            for (uint32_t mis : {MIS_BOTH, MIS_LIGHT_ONLY, MIS_BSDF_ONLY}) {
                Image img = render(s, 4096, seed++, mis, t);
                Estimate e = imageMean(img);
                SCOPED_TRACE(std::string(techniqueName(t)) + " mis_mode " + std::to_string(mis) + " g " + std::to_string(g) +
                             " sigma_t " + std::to_string(sigmaT));
                EXPECT_LT(std::abs(e.mean - exact), 4.0 * e.se) << "kettle " << e.mean << " +- " << e.se << ", exact " << exact;
                EXPECT_LT(e.se, 0.1 * exact);
            }
        }
    }
}

// A ray that leaves all geometry inside an unbounded medium: no wall, t to infinity (the
// equi-angular segment [0, inf), tracking with no end but the medium's own), against the
// reference over a segment long enough that the rest is below e^-100.
TEST(Media, UnboundedMediumToInfinityMatchesReference) {
    const float sigmaT = 0.5f, sigmaS = 0.35f;
    const glm::vec3 c(0.6f, 1.3f, -0.4f);
    Scene s = singleScatterScene(4.0f, sigmaT, sigmaS, 0.3f);
    s.meshes.clear();  // no wall
    addLight(s, SceneLight::Type::Point, glm::vec3(3.0f), c);
    uint32_t seed = 900;
    expectEveryTechniqueMatches(s, exactPointLight(200.0 / sigmaT, c, 3.0, sigmaS, sigmaT, 0.3), seed, "to infinity");
}

// Without extinction to speak of (sigma_t L = 4e-4), an isotropic phase and nothing in the way,
// the equi-angular estimate sigma_s f_p I T T theta_d / D is the same for every sample.
TEST(Media, EquiangularHasZeroVarianceWithoutExtinction) {
    const float L = 4.0f, sigmaS = 1e-4f;
    Scene s = singleScatterScene(L, sigmaS, sigmaS, 0.0f);
    const glm::vec3 c(0.6f, 1.3f, -0.4f);
    addLight(s, SceneLight::Type::Point, glm::vec3(1.0f), c);
    Image img = render(s, 64, 7, MIS_BOTH, MEDIA_SAMPLING_EQUIANGULAR);
    const double exact = exactPointLight(L, c, 1.0, sigmaS, sigmaS, 0.0);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            size_t i = 3 * (size_t(y) * img.width + x);
            double sampleSd = std::sqrt(double(img.varianceRgb[i]) * img.spp);
            EXPECT_LT(sampleSd, 1e-3 * exact) << "pixel " << x << "," << y;
            EXPECT_NEAR(img.rgb[i], exact, 1e-3 * exact);
        }
}

// pbrt-v4 text for a camera at (-1, 0.5, 0.5) looking along +x through the unit box, where a
// medium `mediumDirective` (named "m") is the camera's, toward a diffuse emitter (L = 1) at x = 3
// that fills the view, emitting toward -x. What reaches the camera is the emitter times T.
std::string absorberScene(const std::string& mediumDirective, const std::string& camera = "-1 0.5 0.5") {
    return mediumDirective + "\nMediumInterface \"\" \"m\"\n"
           "LookAt " + camera + "  3 0.5 0.5  0 0 1\n"
           "Camera \"perspective\" \"float fov\" 0.001\n"
           "Film \"rgb\" \"integer xresolution\" 4 \"integer yresolution\" 4\n"
           "PixelFilter \"box\"\n"
           "Integrator \"volpath\" \"integer maxdepth\" 1\n"
           "WorldBegin\n"
           "AttributeBegin\n"
           "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n"
           "Shape \"trianglemesh\" \"point3 P\" [3 -50 -50  3 50 -50  3 50 50  3 -50 50] \"integer indices\" [0 2 1 0 3 2]\n"
           "AttributeEnd\n";
}

// A pure absorber: T = exp(-sigma_a l) along the chord, for a homogeneous medium bounded by
// nothing (the emitter's distance, 4) and a grid of constant density (the unit box, 1).
TEST(Media, PureAbsorberTransmitsExpOfChord) {
    struct Case {
        std::string medium;
        double expected;
    } cases[] = {
        {"MakeNamedMedium \"m\" \"string type\" \"homogeneous\" \"rgb sigma_a\" [0.25 0.125 0.5] \"rgb sigma_s\" [0 0 0]",
         std::exp(-0.25 * 4)},
        {"MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"rgb sigma_a\" [1.5 0.75 3] \"rgb sigma_s\" [0 0 0] "
         "\"integer nx\" 2 \"integer ny\" 2 \"integer nz\" 2 \"float density\" [1 1 1 1 1 1 1 1]",
         0.0},  // filled in below: the half-voxel margins at the faces read half the density
    };
    // The uniformgrid's density along the ray: 1 between the sample planes x = 0.25 and 0.75,
    // falling linearly to 1/2 at the faces (pbrt-v4: zero beyond the samples): integral 7/8.
    cases[1].expected = std::exp(-1.5 * 7.0 / 8.0);
    uint32_t seed = 300;
    for (const Case& c : cases) {
        Scene s = parseSceneString(absorberScene(c.medium), "absorber.pbrt");
        for (uint32_t t : kTechniques) {
            Image img = render(s, 2048, seed++, MIS_BOTH, t);
            // Channel ratios 1 : 0.5 : 2 of sigma_a: the expected value is per channel.
            for (int ch = 0; ch < 3; ++ch) {
                double scale = ch == 0 ? 1.0 : ch == 1 ? 0.5 : 2.0;
                double expected = std::pow(c.expected, scale);
                Estimate e = imageMean(img, ch);
                SCOPED_TRACE(c.medium + " " + techniqueName(t) + " channel " + std::to_string(ch));
                EXPECT_LT(std::abs(e.mean - expected), 4.0 * e.se + 1e-6) << e.mean << " +- " << e.se << " vs " << expected;
                EXPECT_LT(e.se, 0.03 * expected);
            }
        }
    }
}

// A strongly coloured absorber (tea: sigma_a = (0.05, 0.5, 3) over the 4 units to the emitter):
// the mean is exp(-sigma_a 4) per channel, and one sample's standard deviation stays below 1.5
// (the channel-averaged distance sampling bounds weights by 3; deciding by the mean coefficient,
// as the first cut did, gave 41 for red, found in review).
TEST(Media, ColouredAbsorberHasBoundedVariance) {
    Scene s = parseSceneString(absorberScene("MakeNamedMedium \"m\" \"string type\" \"homogeneous\" "
                                             "\"rgb sigma_a\" [0.05 0.5 3] \"rgb sigma_s\" [0 0 0]"),
                               "tea.pbrt");
    const double sigma[3] = {0.05, 0.5, 3.0};
    uint32_t seed = 350;
    for (uint32_t t : kTechniques) {
        Image img = render(s, 1024, seed++, MIS_BOTH, t);
        for (int c = 0; c < 3; ++c) {
            Estimate e = imageMean(img, c);
            double expected = std::exp(-4.0 * sigma[c]);
            SCOPED_TRACE(std::string(techniqueName(t)) + " channel " + std::to_string(c));
            EXPECT_LT(std::abs(e.mean - expected), 4.0 * e.se + 1e-7) << e.mean << " +- " << e.se << " vs " << expected;
            for (size_t i = c; i < img.rgb.size(); i += 3)
                EXPECT_LT(std::sqrt(double(img.varianceRgb[i]) * img.spp), 1.5);
        }
    }
}

// A linear density ramp on a grid, sigma(x) = 0.5 + 2 x at the cell centres of 8 cells over the
// unit box: trilinear interpolation is exact between the first and last sample planes, and the
// half-cell margins fall linearly to half the edge samples, so the optical depth along the axis is
//   int_{1/16}^{15/16} (0.5 + 2x) dx + (3/64)(d_0 + d_7)... written out below.
// A voxel-centre/corner mix-up moves it by about 2/16. The camera starts on the box's face
// (origin on a voxel face, axis-parallel ray: the slab test's 0 * inf cases). Camera rays see it
// by delta tracking; the shadow rays of a second scene by ratio tracking.
TEST(Media, LinearDensityRampGivesExactOpticalDepth) {
    std::string densities;
    double d[8];
    for (int i = 0; i < 8; ++i) {
        d[i] = 0.5 + 2.0 * (i + 0.5) / 8.0;
        densities += std::to_string(d[i]) + " ";
    }
    // Density along x: linear from d_0 / 2 at x = 0 to d_0 at 1/16 (half of the lerp toward the
    // virtual zero sample at -1/16), the ramp itself to 15/16, then down to d_7 / 2 at x = 1.
    const double margin = 0.5 * (0.5 * d[0] + d[0]) / 16.0 + 0.5 * (0.5 * d[7] + d[7]) / 16.0;
    const double inner = 0.5 * (15.0 / 16.0 - 1.0 / 16.0) * (d[0] + d[7]);
    const double tau = margin + inner;
    const std::string medium = "MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"rgb sigma_a\" [1 1 1] "
                               "\"rgb sigma_s\" [0 0 0] \"integer nx\" 8 \"integer ny\" 1 \"integer nz\" 1 "
                               "\"float density\" [" + densities + "]";
    uint32_t seed = 400;
    for (const char* camera : {"-1 0.5 0.5", "0 0.5 0.5"}) {
        Scene s = parseSceneString(absorberScene(medium, camera), "ramp.pbrt");
        Image img = render(s, 4096, seed++, MIS_BOTH, MEDIA_SAMPLING_DELTA);
        Estimate e = imageMean(img);
        SCOPED_TRACE(std::string("camera at ") + camera);
        EXPECT_LT(std::abs(e.mean - std::exp(-tau)), 4.0 * e.se) << e.mean << " +- " << e.se << " vs " << std::exp(-tau);
        EXPECT_LT(e.se, 0.03 * std::exp(-tau));
    }

    // Shadow rays: a white diffuse wall at x = 3 lit by a distant light from behind the camera
    // (radiance pi: the wall reflects 1 times the transmittance), camera outside the medium at
    // x = -1, the light's rays crossing the same ramp: T once, by ratio tracking.
    std::string lit = medium + "\nLookAt -1 0.5 0.5  3 0.5 0.5  0 0 1\n"
                      "Camera \"perspective\" \"float fov\" 0.001\n"
                      "Film \"rgb\" \"integer xresolution\" 4 \"integer yresolution\" 4\n"
                      "PixelFilter \"box\"\nIntegrator \"volpath\" \"integer maxdepth\" 1\nWorldBegin\n"
                      // The wall is no boundary (pbrt-v4 would make it one between vacuum and "m").
                      "MediumInterface \"\" \"\"\n"
                      "LightSource \"distant\" \"point3 from\" [-10 0.5 0.5] \"point3 to\" [3 0.5 0.5] \"rgb L\" [3.14159265 3.14159265 3.14159265]\n"
                      "Material \"diffuse\" \"rgb reflectance\" [1 1 1]\n"
                      "Shape \"trianglemesh\" \"point3 P\" [3 -50 -50  3 50 -50  3 50 50  3 -50 50] \"integer indices\" [0 1 2 0 2 3]\n";
    // The light's rays start beyond the box only if the medium is everywhere on their way: it is
    // the "outside" medium of nothing here, so make the wall's surroundings the medium instead.
    lit = "MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"rgb sigma_a\" [1 1 1] \"rgb sigma_s\" [0 0 0] "
          "\"integer nx\" 8 \"integer ny\" 1 \"integer nz\" 1 \"float density\" [" + densities + "]\n" +
          "MediumInterface \"\" \"m\"\n" + lit.substr(medium.size() + 1);
    Scene s = parseSceneString(lit, "ramp-lit.pbrt");
    Image img = render(s, 1024, seed++, MIS_BOTH, MEDIA_SAMPLING_MIS);
    Estimate e = imageMean(img);
    // The camera ray crosses the ramp too: T^2 in all.
    const double expected = std::exp(-2.0 * tau);
    EXPECT_LT(std::abs(e.mean - expected), 4.0 * e.se) << e.mean << " +- " << e.se << " vs " << expected;
    EXPECT_LT(e.se, 0.03 * expected);
}

// Empty space next to a dense voxel: with one majorant for the whole grid, a walk through the
// empty half crossed 2e6 tentative collisions per unit, hit MEDIUM_MAX_STEPS and came out black
// (found in review); the majorant cells skip it. An 8 x 1 x 1 grid with all its density in the
// first voxel; the camera looks along +y through x = 0.9, where the density is 0: T = 1, by delta
// tracking (camera) and ratio tracking (the shadow rays of a lit wall behind).
TEST(Media, MajorantCellsSkipEmptySpaceBesideADenseVoxel) {
    const std::string scene =
        "MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"rgb sigma_a\" [1 1 1] \"rgb sigma_s\" [1 1 1] "
        "\"integer nx\" 8 \"integer ny\" 1 \"integer nz\" 1 \"float density\" [1e6 0 0 0 0 0 0 0]\n"
        "MediumInterface \"\" \"m\"\n"
        "LookAt 0.9 -1 0.5  0.9 3 0.5  0 0 1\nCamera \"perspective\" \"float fov\" 0.001\n"
        "Film \"rgb\" \"integer xresolution\" 2 \"integer yresolution\" 2\nIntegrator \"volpath\" \"integer maxdepth\" 1\n"
        "WorldBegin\nMediumInterface \"\" \"\"\n"
        "LightSource \"distant\" \"point3 from\" [0.9 -10 0.5] \"point3 to\" [0.9 3 0.5] \"rgb L\" [3.14159265 3.14159265 3.14159265]\n"
        "Material \"diffuse\" \"rgb reflectance\" [1 1 1]\n"
        "Shape \"trianglemesh\" \"point3 P\" [-50 3 -50  50 3 -50  50 3 50  -50 3 50] \"integer indices\" [0 1 2 0 2 3]\n";
    Scene s = parseSceneString(scene, "dense-voxel.pbrt");
    for (uint32_t t : kTechniques) {
        Image img = render(s, 16, 950 + t, MIS_BOTH, t);
        Estimate e = imageMean(img);
        SCOPED_TRACE(techniqueName(t));
        EXPECT_NEAR(e.mean, 1.0, 1e-4);
    }
}

// White furnace: a sphere of radius 1 filled with a scattering-only grid medium (albedo 1,
// random densities, g = 0.5) behind an index-matched interface, under a constant environment of
// radiance 1, unlimited bounces: every pixel is 1 with every technique. Energy lost or gained
// anywhere in tracking, phase sampling or the MIS weights shows.
TEST(Media, WhiteFurnaceInGridMediumIsOne) {
    Scene s = baseScene(8, {0, -4, 0}, {0, 0, 0}, {0, 0, 1}, 35.0f);
    s.integrator.maxDepth = 1000;
    addLight(s, SceneLight::Type::Infinite, glm::vec3(1.0f));
    SceneMedium m;
    m.type = SceneMedium::Type::Grid;
    m.name = "cloud";
    m.sigmaA = glm::vec3(0.0f);
    m.sigmaS = glm::vec3(3.0f);
    m.g = 0.5f;
    m.nx = m.ny = m.nz = 6;
    uint32_t state = 12345;
    for (int i = 0; i < 216; ++i) {
        state = state * 1664525u + 1013904223u;
        m.density.push_back(float(state >> 8) / float(1u << 24));
    }
    // World [-1, 1]^3 onto the cell-centred grid: grid = (p + 1) / 2 * 6 - 0.5.
    m.gridFromWorld = glm::mat4(3.0f);
    m.gridFromWorld[3] = glm::vec4(2.5f, 2.5f, 2.5f, 1.0f);
    m.gridLo = glm::vec3(-0.5f);
    m.gridHi = glm::vec3(5.5f);
    s.media.push_back(m);
    SceneMaterial iface;
    iface.type = SceneMaterial::Type::Interface;
    SceneMesh sphere = makeSphereMesh(1.0f);
    sphere.material = addMaterial(s, iface);
    sphere.mediumInside = 0;
    s.meshes.push_back(sphere);
    uint32_t seed = 500;
    for (uint32_t t : kTechniques) {
        Image img = render(s, 256, seed++, MIS_BOTH, t);
        SCOPED_TRACE(techniqueName(t));
        Estimate e = imageMean(img);
        EXPECT_LT(std::abs(e.mean - 1.0), 4.0 * e.se) << e.mean << " +- " << e.se;
        EXPECT_LT(e.se, 0.01);
        for (size_t i = 0; i < img.rgb.size(); ++i) {
            double z = std::abs(img.rgb[i] - 1.0) / std::sqrt(std::max(1e-12f, img.varianceRgb[i]));
            ASSERT_LT(z, 5.5) << "pixel value " << img.rgb[i];
        }
    }
}

// pbrt text of an interface box [-h, h]^3 whose inside is `medium` (outside: none), faces outward.
std::string interfaceBox(const std::string& medium, float h) {
    std::string p;
    for (int i = 0; i < 8; ++i)  // corners: bottom face counter-clockwise, then the top face
        for (float c : {(i & 3) == 1 || (i & 3) == 2 ? h : -h, (i & 3) >= 2 ? h : -h, i >= 4 ? h : -h})
            p += std::to_string(c) + " ";
    return "AttributeBegin\nMediumInterface \"" + medium + "\" \"\"\nMaterial \"interface\"\n"
           "Shape \"trianglemesh\" \"point3 P\" [" + p + "]\n"
           "    \"integer indices\" [0 2 1 0 3 2  4 5 6 4 6 7  0 1 5 0 5 4  1 2 6 1 6 5  2 3 7 2 7 6  3 0 4 3 4 7]\n"
           "AttributeEnd\n";
}

// One render of `s` per technique of kTechniques (mis with both BSDF and light sampling), appended
// to imgs and names, seeds counting up from `seed`.
void renderEveryTechnique(const Scene& s, int spp, uint32_t& seed, std::vector<Image>& imgs,
                          std::vector<std::string>& names) {
    for (uint32_t t : kTechniques) {
        imgs.push_back(render(s, spp, seed++, MIS_BOTH, t));
        names.push_back(techniqueName(t));
    }
}

// Renders of one scene by different techniques: every image's per-channel standard error below
// `max_se` of its mean (so the comparison resolves a difference of 4.5 x sqrt(2) x max_se: 6.4%
// at 1%), and every pair's means within 4.5 standard errors of their difference, per channel.
void expectImagesAgree(const std::vector<Image>& imgs, const std::vector<std::string>& names, double max_se) {
    for (size_t i = 0; i < imgs.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            Estimate a = imageMean(imgs[i], c);
            EXPECT_LT(a.se, max_se * a.mean) << names[i] << ", channel " << c;
            for (size_t j = i + 1; j < imgs.size(); ++j) {
                Estimate b = imageMean(imgs[j], c);
                double z = std::abs(a.mean - b.mean) / std::hypot(a.se, b.se);
                EXPECT_LT(z, 4.5) << names[i] << " " << a.mean << " +- " << a.se << " vs " << names[j] << " " << b.mean
                                  << " +- " << b.se << ", channel " << c;
            }
        }
}

// Every technique on one scene with everything at once: a camera inside a box of coloured fog
// (an interface box), a glass sphere (dielectric, IOR 1.33) filled with an absorbing, scattering
// "tea" medium, inside it an interface sphere of vacuum (nested boundaries), a grid cloud in an
// interface sphere, a diffuse floor in the fog; a point light, a one-sided triangle light and a
// constant sky, all outside the fog (lights inside a scattering medium make the collision
// estimator heavy-tailed, and then standard errors mislead); multiple scattering (maxdepth 6).
// There is no exact answer; delta, equiangular and mis, and mis with the march and with ratio
// tracking on every transmittance, must agree per channel within 4.5 standard errors of the
// difference of their image means (30 comparisons), so equi-angular
// sampling after collisions, the weights across dielectric boundaries and the media on each side
// are all held against delta tracking, which shares none of technique A's code.
TEST(Media, TechniquesAgreeOnNestedColouredMediaWithEveryLight) {
    const std::string scene = R"(
MakeNamedMedium "fog" "string type" "homogeneous" "rgb sigma_a" [0.02 0.04 0.08] "rgb sigma_s" [0.7 0.5 0.3] "float g" 0.3
MakeNamedMedium "tea" "string type" "homogeneous" "rgb sigma_a" [0.3 1.0 2.5] "rgb sigma_s" [0.6 0.4 0.2] "float g" -0.2
MakeNamedMedium "cloud" "string type" "uniformgrid" "rgb sigma_a" [0.1 0.1 0.1] "rgb sigma_s" [2 2 2]
    "integer nx" 3 "integer ny" 3 "integer nz" 3 "point3 p0" [-0.5 -0.5 -0.5] "point3 p1" [0.5 0.5 0.5]
    "float density" [0 1 0  1 2 1  0 1 0   1 2 1  2 3 2  1 2 1   0 1 0  1 2 1  0 1 0]
MediumInterface "" "fog"
LookAt 0 -1.8 0.4  0 0 0.2  0 0 1
Camera "perspective" "float fov" 50
Film "rgb" "integer xresolution" 16 "integer yresolution" 16
Integrator "volpath" "integer maxdepth" 6
WorldBegin
LightSource "point" "rgb I" [30 30 30] "point3 from" [2.5 -2.5 3]
LightSource "infinite" "rgb L" [0.1 0.12 0.14]
AttributeBegin
AreaLightSource "diffuse" "rgb L" [4 3 2]
Shape "trianglemesh" "point3 P" [-3 -1 3.5  -3 1 3.5  -2.5 0 2.2] "integer indices" [0 1 2]
AttributeEnd
)" + interfaceBox("fog", 2.0f) + R"(
MediumInterface "fog" "fog"
Material "diffuse" "rgb reflectance" [0.6 0.5 0.4]
Shape "trianglemesh" "point3 P" [-1.9 -1.9 -0.5  1.9 -1.9 -0.5  1.9 1.9 -0.5  -1.9 1.9 -0.5] "integer indices" [0 1 2 0 2 3]
AttributeBegin
Translate -0.35 0 0.1
MediumInterface "tea" "fog"
Material "dielectric" "float eta" 1.33
Shape "sphere" "float radius" 0.4
MediumInterface "" "tea"
Material "interface"
Shape "sphere" "float radius" 0.15
AttributeEnd
AttributeBegin
Translate 0.45 0.2 0.2
MediumInterface "cloud" "fog"
Material "interface"
Shape "sphere" "float radius" 0.5
AttributeEnd
)";
    Scene s = parseSceneString(scene, "everything.pbrt");
    std::vector<Image> imgs;
    std::vector<std::string> names;
    uint32_t seed = 1000;
    renderEveryTechnique(s, 1024, seed, imgs, names);
    // mis with each transmittance estimator everywhere (the default mixes them).
    for (int tr : {(int)TRANSMITTANCE_SERIES, (int)TRANSMITTANCE_RATIO}) {
        imgs.push_back(render(s, 1024, seed++, MIS_BOTH, MEDIA_SAMPLING_MIS, tr));
        names.push_back(tr == (int)TRANSMITTANCE_SERIES ? "mis, series" : "mis, ratio");
    }
    expectImagesAgree(imgs, names, 0.01);
}

// The rule that splits the work between equi-angular sampling (A) and collision next-event
// estimation (B) in mis (media_eq_takes_part in integrator/media.cl): per segment and light point
// A takes part or not, by the segment's angle at the light, and its part of the segment ends at
// majorant depth 4, where B takes over. A 12^3 grid (3 majorant cells per axis) holds a dense
// ball (majorant depth ~5 through it) beside a faint uniform haze, lit by a point light beside
// the ball (large angles: A, up to depth 4 through the ball), a far point light (small angles:
// B) and a triangle light (A against phase sampling); maxdepth 2, so the camera's segments go
// through these rules too (in single scattering A takes every camera segment short of depth 4;
// the reference tests above hold that case). If the techniques disagreed about which one owns a light point
// and a distance, mis would count that light twice or not at all. In that scene little light
// lies beyond A's part, so a second one makes that part short: one dense voxel in each majorant
// cell over a faint haze (the majorant reaches depth 4 about 0.2 inside the grid's face, two
// voxels; the true depth through the grid is 0.5-0.7), with the near light just outside that face.
// The first scene's cloud is grey, so A's transmittance comes from the path's own collision there
// (media_eq_camera_transmittance: a factor 0.7 on that collision's distance fails the test), the
// second's coloured (ratio tracked). mis must agree with delta tracking and with equi-angular
// alone (expectImagesAgree).
TEST(Media, MisSplitAgreesWithDeltaOnACloudWithNearAndFarLights) {
    const int n = 12;
    std::string density;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                glm::vec3 p = (glm::vec3(x, y, z) + 0.5f) / float(n) * 1.2f - 0.6f;  // cell centres
                float r2 = glm::dot(p - glm::vec3(0.2f, 0, 0), p - glm::vec3(0.2f, 0, 0));
                float v = r2 < 0.16f ? 5.0f * (1.0f - r2 / 0.16f) : (p.x < -0.1f ? 0.08f : 0.0f);
                density += std::to_string(v) + " ";
            }
    const std::string scene = R"(
MakeNamedMedium "cloud" "string type" "uniformgrid" "rgb sigma_a" [0.1 0.1 0.1] "rgb sigma_s" [1.3 1.3 1.3]
    "integer nx" 12 "integer ny" 12 "integer nz" 12 "point3 p0" [-0.6 -0.6 -0.6] "point3 p1" [0.6 0.6 0.6]
    "float density" [)" + density + R"(]
LookAt 0 -3 0.3  0 0 0  0 0 1
Camera "perspective" "float fov" 30
Film "rgb" "integer xresolution" 32 "integer yresolution" 32
Integrator "volpath" "integer maxdepth" 2
WorldBegin
LightSource "point" "rgb I" [1 1 1] "point3 from" [0.9 -0.5 0.3]
LightSource "point" "rgb I" [100 100 100] "point3 from" [-6 -4 5]
AttributeBegin
AreaLightSource "diffuse" "rgb L" [3 3 3]
Shape "trianglemesh" "point3 P" [-1.5 1 -1  -1.5 1 1  -1.2 -0.5 0] "integer indices" [0 1 2]
AttributeEnd
)" + interfaceBox("cloud", 0.7f);
    Scene s = parseSceneString(scene, "thin-cloud.pbrt");
    std::vector<Image> imgs;
    std::vector<std::string> names;
    uint32_t seed = 1700;
    renderEveryTechnique(s, 8192, seed, imgs, names);
    expectImagesAgree(imgs, names, 0.005);

    // A's part cut short (B standing aside beyond it too fails the test by 5.4-6.9 standard
    // errors: about 3% of the light is missing).
    std::string spiky;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) spiky += (x % 4 == 1 && y % 4 == 1 && z % 4 == 1) ? "12 " : "0.2 ";
    std::string hazeScene = scene;
    hazeScene.replace(hazeScene.find(density), density.size(), spiky);
    hazeScene.replace(hazeScene.find("[0.9 -0.5 0.3]"), 14, "[0.1 -0.65 0.1]");
    // Coloured, so mis's A ratio tracks its transmittance here; the grey first scene takes it from
    // the path's own collision (media_eq_camera_transmittance).
    const std::string grey = "\"rgb sigma_a\" [0.1 0.1 0.1] \"rgb sigma_s\" [1.3 1.3 1.3]";
    hazeScene.replace(hazeScene.find(grey), grey.size(), "\"rgb sigma_a\" [0.05 0.1 0.2] \"rgb sigma_s\" [1.5 1.3 1.0]");
    Scene h = parseSceneString(hazeScene, "haze.pbrt");
    imgs.clear();
    names.clear();
    renderEveryTechnique(h, 4096, seed, imgs, names);
    expectImagesAgree(imgs, names, 0.015);  // delta tracking's collisions near the light: SE ~1.2%
}

// Where the methods fail: a point light exactly on the pixels' ray (D = 0 inside the segment,
// where the exact answer is infinite), and an optical depth of 1e5 through a grid (bounded time,
// no NaN, nothing gets through).
TEST(Media, LightOnTheRayAndHugeOpticalDepthStayFinite) {
    Scene s = singleScatterScene(4.0f, 0.5f, 0.35f, 0.0f);
    addLight(s, SceneLight::Type::Point, glm::vec3(1.0f), glm::vec3(0.0f, 1.3f, 0.0f));
    for (uint32_t t : kTechniques) {
        Image img = render(s, 64, 600 + t, MIS_BOTH, t);  // render() expects no non-finite samples
        for (float v : img.rgb) ASSERT_TRUE(std::isfinite(v));
    }
    const std::string thick = "MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"rgb sigma_a\" [50000 50000 50000] "
                              "\"rgb sigma_s\" [50000 50000 50000] \"integer nx\" 2 \"integer ny\" 2 \"integer nz\" 2 "
                              "\"float density\" [1 1 1 1 1 1 1 1]";
    Scene t = parseSceneString(absorberScene(thick), "thick.pbrt");
    auto start = std::chrono::steady_clock::now();
    for (uint32_t tech : kTechniques) {
        Image img = render(t, 16, 700 + tech, MIS_BOTH, tech);
        for (float v : img.rgb) EXPECT_EQ(v, 0.0f);
    }
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 60.0);  // a bound on the walk, not a timing: MEDIUM_MAX_STEPS caps it
}

// The zero-density rule (the original seed's "dark border"): a collision where the density is 0
// is no interaction. The same cloud in a grid padded with 4 voxels of zeros on every side and in a
// grid cropped to it (OpenVDB's convention, as nanovdb files read: samples at integer
// coordinates, the box one voxel beyond them) must render the same within noise, in each technique.
// At 4096 spp this caught correlated random-number streams (rng_medium_stream) at 7-11 standard
// errors; at 2048 spp it would have shown 3.4.
TEST(Media, PaddedAndCroppedGridsRenderTheSame) {
    const int n = 5, pad = 4;
    std::vector<float> cloud(n * n * n);
    uint32_t state = 99;
    for (float& d : cloud) {
        state = state * 1664525u + 1013904223u;
        d = 2.0f * float(state >> 8) / float(1u << 24);
    }
    auto makeScene = [&](int margin) {
        Scene s = baseScene(12, {0, -5, 0.3f}, {0, 0, 0}, {0, 0, 1}, 30.0f);
        s.integrator.maxDepth = 3;
        addLight(s, SceneLight::Type::Point, glm::vec3(4.0f), glm::vec3(1.2f, -1.4f, 0.9f));
        addLight(s, SceneLight::Type::Infinite, glm::vec3(0.2f));
        SceneMedium m;
        m.type = SceneMedium::Type::Grid;
        m.sigmaA = glm::vec3(0.2f);
        m.sigmaS = glm::vec3(1.5f);
        int N = n + 2 * margin;
        m.nx = m.ny = m.nz = N;
        m.density.assign(size_t(N) * N * N, 0.0f);
        for (int z = 0; z < n; ++z)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x)
                    m.density[(size_t(z + margin) * N + (y + margin)) * N + (x + margin)] = cloud[(size_t(z) * n + y) * n + x];
        // Voxel size 0.4, the cloud's first sample at world -0.8 whatever the margin.
        m.gridFromWorld = glm::mat4(2.5f);
        m.gridFromWorld[3] = glm::vec4(glm::vec3(2.0f + margin), 1.0f);
        m.gridLo = glm::vec3(-1.0f);
        m.gridHi = glm::vec3(float(N));
        s.media.push_back(m);
        s.cameraMedium = 0;
        return s;
    };
    Scene cropped = makeScene(0), padded = makeScene(pad);
    uint32_t seed = 800;
    for (uint32_t t : kTechniques) {
        Image a = render(cropped, 4096, seed++, MIS_BOTH, t), b = render(padded, 4096, seed++, MIS_BOTH, t);
        SCOPED_TRACE(techniqueName(t));
        double d = 0, v = 0, mean = 0;
        for (size_t i = 0; i < a.rgb.size(); ++i) {
            d += a.rgb[i] - b.rgb[i];
            v += a.varianceRgb[i] + b.varianceRgb[i];
            mean += a.rgb[i];
        }
        EXPECT_LT(std::abs(d) / std::sqrt(v), 4.0) << "cropped - padded: " << d / a.rgb.size();
        EXPECT_LT(std::sqrt(v), 0.02 * mean);  // the comparison resolves 2% of the image's light
    }
}

}  // namespace
}  // namespace kettle
