// Shards and merge (render/film_merge.h): the merge of disjoint sample ranges equals the single
// render of the same samples within the stated float-rounding bound; Chan's combination against
// a two-pass double computation; and every refusal (other scene, seed, version, options,
// resolution, overlap, gaps) naming the files.
#include "device_fixture.h"
#include "render/film_merge.h"
#include "render/image_io.h"
#include "scene/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

namespace kettle {
namespace {

namespace fs = std::filesystem;

const double kU = std::ldexp(1.0, -24);  // float's unit roundoff

FilmState renderRange(Renderer& r, int begin, int count, uint32_t seed) {
    RenderOptions o;
    o.sampleBegin = begin;
    o.spp = count;
    o.seed = seed;
    o.samplesPerLaunch = 3;  // several launches per shard, as a long render has
    RenderStats stats;
    FilmState f;
    r.render(o, stats, nullptr, &f);
    return f;
}

// The single render of samples [0, 24) and the merge of [0, 7), [7, 16), [16, 24), rendered as
// separate shards, agree within the bounds film_merge.h states: sums within (2n - 1) u of the
// sum (all terms are >= 0), the sample count exactly, M2 within 2 n kappa u of M2 (twice the
// updating algorithm's n kappa u bound, one for each side). The Gaussian filter makes the
// weight sums inexact too. And the bounds are not vacuous: a merge missing one sample is caught.
TEST(FilmMerge, ShardsMergeToTheSingleRenderWithinTheRoundingBound) {
    Scene scene = parseSceneFile(std::string(KETTLE_SCENES_DIR) + "/tests/reference-small.pbrt");
    scene.filter.type = SceneFilter::Type::Gaussian;
    Renderer r(test::deviceContext(), scene);
    const int n = 24;
    const FilmState single = renderRange(r, 0, n, 7);
    FilmAccumulator acc(single.width, single.height);
    for (auto [b, c] : {std::pair{0, 7}, {7, 9}, {16, 8}}) acc.add(renderRange(r, b, c, 7));
    const FilmState merged = acc.result();
    ASSERT_EQ(merged.spp, n);

    double worstSum = 0.0, worstM2 = 0.0;  // error / bound, at most 1
    int wPixelsInexact = 0;
    const size_t pixels = (size_t)single.width * single.height;
    for (size_t i = 0; i < pixels; ++i) {
        ASSERT_EQ(merged.accumSq[4 * i + 3], (float)n) << "pixel " << i;
        for (int c = 0; c < 4; ++c) {
            const double s = single.accum[4 * i + c], m = merged.accum[4 * i + c];
            ASSERT_GE(s, 0.0);
            const double bound = (2 * n - 1) * kU * s * (1 + 2 * n * kU);
            if (bound > 0) worstSum = std::max(worstSum, std::abs(m - s) / bound);
            else ASSERT_EQ(m, s);
            if (c == 3 && m != s) ++wPixelsInexact;
        }
        for (int c = 0; c < 3; ++c) {
            const double m2s = single.accumSq[4 * i + c], m2m = merged.accumSq[4 * i + c];
            const double mean = single.accum[4 * i + c] / n;
            if (m2s <= 0.0) {
                // A constant pixel: both sides keep only rounding residue, of order n (u mean)^2.
                ASSERT_LE(std::abs(m2m - m2s), 4.0 * n * n * (kU * mean) * (kU * mean) + 1e-30) << "pixel " << i;
                continue;
            }
            const double kappa = std::sqrt(1.0 + n * mean * mean / m2s);
            worstM2 = std::max(worstM2, std::abs(m2m - m2s) / (2.0 * n * kappa * kU * m2s));
        }
    }
    EXPECT_GT(wPixelsInexact, 0) << "the Gaussian filter's weights should make the weight sums round differently";
    EXPECT_LE(worstSum, 1.0) << "a sum outside (2n - 1) u of the single render's";
    EXPECT_LE(worstM2, 1.0) << "an M2 outside 2 n kappa u of the single render's";
    std::printf("worst sum difference %.3f of its bound, worst M2 difference %.3f of its bound; "
                "%d of %zu weight sums differ in rounding\n", worstSum, worstM2, wPixelsInexact, pixels);

    // One sample short: the 24th sample is missing from the merge, far outside the bounds.
    FilmAccumulator shortAcc(single.width, single.height);
    for (auto [b, c] : {std::pair{0, 7}, {7, 9}, {16, 7}}) shortAcc.add(renderRange(r, b, c, 7));
    const FilmState shortMerge = shortAcc.result();
    int outside = 0;
    for (size_t i = 0; i < pixels; ++i) {
        const double s = single.accum[4 * i], m = shortMerge.accum[4 * i];
        outside += std::abs(m - s) > (2 * n - 1) * kU * s * (1 + 2 * n * kU);
    }
    EXPECT_GT(outside, (int)pixels / 2);
}

// Chan's update against a two-pass double computation over the same values: parts made of
// exactly rounded (n, sum, M2) of chunks of random samples with a large mean and a small spread
// (where a naive sum of squares would cancel) combine to the whole set's M2.
TEST(FilmMerge, ChanCombinationMatchesTwoPassDouble) {
    std::mt19937 rng(5);
    std::normal_distribution<double> dist(100.0, 0.01);
    const int pixels = 7;
    std::vector<std::vector<double>> values(pixels);
    FilmAccumulator acc(pixels, 1);
    const int chunks[] = {1, 5, 17, 2, 40};
    for (int c : chunks) {
        FilmState part;
        part.width = pixels;
        part.height = 1;
        part.accum.assign(pixels * 4, 0.0f);
        part.accumSq.assign(pixels * 4, 0.0f);
        for (int p = 0; p < pixels; ++p) {
            double s = 0.0, m2 = 0.0;
            std::vector<double> x(c);
            for (double& v : x) v = (float)dist(rng), s += v;
            for (double v : x) m2 += (v - s / c) * (v - s / c);
            values[p].insert(values[p].end(), x.begin(), x.end());
            for (int ch = 0; ch < 3; ++ch) part.accum[4 * p + ch] = (float)s, part.accumSq[4 * p + ch] = (float)m2;
            part.accum[4 * p + 3] = (float)c;
            part.accumSq[4 * p + 3] = (float)c;
        }
        acc.add(part);
    }
    const FilmState f = acc.result();
    for (int p = 0; p < pixels; ++p) {
        const std::vector<double>& x = values[p];
        double mean = 0.0, m2 = 0.0;
        for (double v : x) mean += v / x.size();
        for (double v : x) m2 += (v - mean) * (v - mean);
        EXPECT_EQ(f.accumSq[4 * p + 3], (float)x.size());
        // Each part's float M2 and sum carry one rounding (u); the sum's enters M2 through the
        // means' difference, amplified by mean / spread ~ 1e4: well within 1e-2 relative.
        EXPECT_NEAR(f.accumSq[4 * p], m2, 1e-2 * m2) << "pixel " << p;
        EXPECT_NEAR(f.accum[4 * p], mean * x.size(), 1e-6 * mean * x.size());
    }
}

// The accumulation is in double: 4096 parts whose sums are 1 + k 2^-20 total exactly what double
// gives, where a float accumulator would have dropped the low bits past 2^4.
TEST(FilmMerge, ManyPartsAccumulateInDouble) {
    FilmAccumulator acc(1, 1);
    double exact = 0.0;
    for (int k = 0; k < 4096; ++k) {
        FilmState part;
        part.width = part.height = 1;
        const float s = 1.0f + std::ldexp(1.0f, -20) * (float)(k % 7);
        part.accum = {s, s, s, 1.0f};
        part.accumSq = {0.0f, 0.0f, 0.0f, 1.0f};
        exact += s;
        acc.add(part);
    }
    const FilmState f = acc.result();
    EXPECT_EQ(f.accum[0], (float)exact);
    float naive = 0.0f;
    for (int k = 0; k < 4096; ++k) naive += 1.0f + std::ldexp(1.0f, -20) * (float)(k % 7);
    EXPECT_NE(naive, (float)exact) << "the case would not tell float from double";
    EXPECT_EQ(f.accumSq[3], 4096.0f);
}

// Partial films written to disk, for the refusal tests (no device needed).
class FilmMergeFiles : public ::testing::Test {
protected:
    fs::path dir = fs::temp_directory_path() / ("kettle_merge_" + std::to_string(::getpid()));
    void SetUp() override { fs::create_directories(dir); }
    void TearDown() override { fs::remove_all(dir); }

    FilmState film(int begin, int count, float value = 1.0f) const {
        FilmState f;
        f.width = 3;
        f.height = 2;
        f.sampleBegin = begin;
        f.spp = count;
        f.seed = 9;
        f.provenance = {"00112233deadbeef", "0.6.0+gtest", "light-sampling=mis", "test device"};
        f.accum.assign(6 * 4, 0.0f);
        f.accumSq.assign(6 * 4, 0.0f);
        for (int p = 0; p < 6; ++p) {
            for (int c = 0; c < 3; ++c) f.accum[4 * p + c] = value * (float)count * (float)(begin + 1);
            f.accum[4 * p + 3] = (float)count;
            f.accumSq[4 * p + 3] = (float)count;
        }
        return f;
    }
    std::string write(const std::string& name, const FilmState& f) const {
        std::string path = (dir / name).string();
        writeCheckpoint(path, f);
        return path;
    }
    // The merge's error message, or "" when it succeeds.
    std::string refusal(const MergeRequest& req) const {
        try {
            mergeFilmParts(req);
        } catch (const std::runtime_error& e) {
            return e.what();
        }
        return "";
    }
};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST_F(FilmMergeFiles, PartsOfOtherRendersAreRefusedNamingBothFiles) {
    const std::string a = write("a.exr", film(0, 4));
    struct Case {
        const char* what;
        void (*change)(FilmState&);
    };
    const Case cases[] = {
        {"different scenes", [](FilmState& f) { f.provenance.sceneFingerprint = "ffffffffffffffff"; }},
        {"different seeds", [](FilmState& f) { f.seed = 10; }},
        {"different kettle versions", [](FilmState& f) { f.provenance.kettleVersion = "0.5.0"; }},
        {"different render options", [](FilmState& f) { f.provenance.estimator = "light-sampling=bsdf"; }},
        {"different resolutions", [](FilmState& f) {
             f.width = 6;
             f.height = 1;
         }},
    };
    for (const Case& c : cases) {
        FilmState other = film(4, 4);
        c.change(other);
        const std::string b = write("b.exr", other);
        const std::string why = refusal({{a, b}, 0, false});
        EXPECT_TRUE(contains(why, c.what) && contains(why, a) && contains(why, b)) << c.what << ": " << why;
    }
    // The device is recorded, not compared: parts from other machines belong together.
    FilmState elsewhere = film(4, 4);
    elsewhere.provenance.device = "another GPU";
    MergedFilm m = mergeFilmParts({{a, write("b.exr", elsewhere)}, 8, false});
    EXPECT_EQ(m.devices.size(), 2u);
    EXPECT_EQ(m.film.spp, 8);
}

TEST_F(FilmMergeFiles, OverlapsAreRefusedNamingBothFilesAndTheSamples) {
    const std::string a = write("a.exr", film(0, 10)), b = write("b.exr", film(8, 4));
    const std::string why = refusal({{b, a}, 0, false});
    EXPECT_TRUE(contains(why, a) && contains(why, b) && contains(why, "overlap in [8, 10)")) << why;
    EXPECT_TRUE(contains(refusal({{a, a}, 0, false}), "overlap in [0, 10)"));  // one file twice
}

TEST_F(FilmMergeFiles, MissingRangesAreNamedAndMergedOnlyWhenAllowed) {
    const std::string a = write("a.exr", film(0, 4)), c = write("c.exr", film(8, 4)), d = write("d.exr", film(12, 2));
    std::string why = refusal({{d, a, c}, 16, false});
    EXPECT_TRUE(contains(why, "missing samples [4, 8)") && contains(why, "missing samples [14, 16)")) << why;
    EXPECT_TRUE(contains(refusal({{c}, 0, false}), "missing samples [0, 8)"));  // a hole at the start
    EXPECT_TRUE(contains(refusal({{a, c}, 10, false}), "past the 10 samples expected"));

    // A part stopped before the end of what it was asked for leaves that tail missing, --spp or not.
    FilmState stopped = film(14, 3);
    stopped.requestedEnd = 20;
    const std::string s = write("s.exr", stopped);
    why = refusal({{a, write("b.exr", film(4, 4)), c, d, s}, 0, false});
    EXPECT_TRUE(contains(why, "missing samples [17, 20)") && contains(why, s + " holds samples [14, 17) of the [14, 20)"))
        << why;

    MergedFilm m = mergeFilmParts({{d, a, c}, 16, true});
    ASSERT_EQ(m.missing.size(), 2u);
    EXPECT_EQ(describe(m.missing[0]), "[4, 8)");
    EXPECT_EQ(describe(m.missing[1]), "[14, 16)");
    ASSERT_EQ(m.held.size(), 2u);
    EXPECT_EQ(describe(m.held[0]), "[0, 4)");
    EXPECT_EQ(describe(m.held[1]), "[8, 14)");  // adjacent parts joined
    EXPECT_EQ(m.film.spp, 10);                  // the image says how many samples it holds
    EXPECT_EQ(m.film.toImage().spp, 10);
}

// The parts are combined in sample order whatever the command line's order, so the image is the
// same bit for bit; an empty part (a shard stopped before its first pass) is skipped.
TEST_F(FilmMergeFiles, ResultDoesNotDependOnTheOrderOfTheFiles) {
    const std::string a = write("a.exr", film(0, 3, 0.1f)), b = write("b.exr", film(3, 5, 0.7f)),
                      c = write("c.exr", film(8, 1, 3.3f)), e = write("e.exr", film(9, 0));
    const FilmState x = mergeFilmParts({{a, b, c, e}, 9, false}).film;
    const FilmState y = mergeFilmParts({{c, e, a, b}, 9, false}).film;
    EXPECT_EQ(x.accum, y.accum);
    EXPECT_EQ(x.accumSq, y.accumSq);
    EXPECT_EQ(x.spp, 9);
}

}  // namespace
}  // namespace kettle
