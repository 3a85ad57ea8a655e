// Merging the partial films of one render split by sample range (`kettle render --samples
// BEGIN:COUNT` on many machines, `kettle merge` after): sums add, and the per-pixel M2s combine by
// the parallel form of Welford's update (Chan, Golub & LeVeque), all in double.
//
// Exactness: each part's sums are the float sums the kernel kept, so a merge differs from the
// single render of the same samples only in how float rounding fell. For the radiance and weight
// sums (non-negative terms) both are within gamma_{n-1} = (n-1)u/(1-(n-1)u) of the exact sum of
// the same n sample values (u = 2^-24), and the merge adds one rounding to float: they differ by
// at most (2n - 1) u (1 + O(nu)) of the sum. The M2s differ by about n kappa u of M2 (the bound of
// the updating algorithm, kappa = sqrt(1 + n mean^2 / M2)). tests/film_merge_test.cpp checks both.
#pragma once

#include "render/renderer.h"

#include <cstdint>
#include <string>
#include <vector>

namespace kettle {

struct SampleRange {
    int64_t begin = 0, end = 0;  // [begin, end)
};
std::string describe(const SampleRange& r);  // "[begin, end)"

// Running combination of films of one size, pixel by pixel, in double.
class FilmAccumulator {
public:
    FilmAccumulator(int width, int height);
    void add(const FilmState& part);  // the part's sample range is the caller's business
    // The combined sums rounded to float (the film's own format), samples held as spp.
    FilmState result() const;

private:
    int width_, height_;
    std::vector<double> count_;  // samples per pixel
    std::vector<double> sum_;    // 4 per pixel: sum w L.rgb, sum w
    std::vector<double> m2_;     // 3 per pixel: M2 of w L.rgb
};

struct MergeRequest {
    std::vector<std::string> parts;  // partial EXRs (or checkpoints) of one render
    int64_t expectedSpp = 0;         // > 0: the parts should cover samples [0, expectedSpp)
    bool allowGaps = false;          // merge what there is when ranges are missing
};

struct MergedFilm {
    FilmState film;                      // spp = samples held, sampleBegin = the first part's
    std::vector<SampleRange> held;       // the ranges merged, sorted, adjacent ones joined
    std::vector<SampleRange> missing;    // holes, and the tail up to expectedSpp or what the parts were asked for
    std::vector<std::string> incomplete; // "P holds samples [a, b) of the [a, c) it was asked for"
    std::vector<std::string> devices;    // the distinct devices the parts ran on
};

// Reads the parts one at a time (memory: one part plus the double sums). Throws
// std::runtime_error, naming the files, on parts of different scenes, seeds, kettle versions,
// estimator options or resolutions, on overlapping sample ranges, on ranges past expectedSpp, on
// corrupt parts, and (unless allowGaps) on missing ranges, each named "missing samples [B, E)"; a
// part that stopped before the end of the range it was asked for leaves that tail missing.
MergedFilm mergeFilmParts(const MergeRequest& request);

}  // namespace kettle
