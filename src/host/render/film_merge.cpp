#include "render/film_merge.h"

#include "render/image_io.h"

#include <algorithm>
#include <stdexcept>

namespace kettle {

std::string describe(const SampleRange& r) {
    return "[" + std::to_string(r.begin) + ", " + std::to_string(r.end) + ")";
}

FilmAccumulator::FilmAccumulator(int width, int height)
    : width_(width), height_(height), count_((size_t)width * height, 0.0), sum_((size_t)width * height * 4, 0.0),
      m2_((size_t)width * height * 3, 0.0) {}

void FilmAccumulator::add(const FilmState& part) {
    const size_t pixels = count_.size();
    if (part.width != width_ || part.height != height_ || part.accum.size() != pixels * 4 ||
        part.accumSq.size() != pixels * 4)
        throw std::logic_error("FilmAccumulator::add: a film of another size");
    for (size_t i = 0; i < pixels; ++i) {
        const double nb = part.accumSq[4 * i + 3];
        if (!(nb > 0.0)) continue;
        const double na = count_[i], n = na + nb;
        for (int c = 0; c < 3; ++c) {
            const double sb = part.accum[4 * i + c], mb = part.accumSq[4 * i + c];
            double& s = sum_[4 * i + c];
            double& m = m2_[3 * i + c];
            // Chan et al.: M2 = M2a + M2b + delta^2 na nb / n, delta the difference of the means.
            const double delta = na > 0.0 ? sb / nb - s / na : 0.0;
            m += mb + delta * delta * (na * nb / n);
            s += sb;
        }
        sum_[4 * i + 3] += part.accum[4 * i + 3];
        count_[i] = n;
    }
}

FilmState FilmAccumulator::result() const {
    FilmState f;
    f.width = width_;
    f.height = height_;
    const size_t pixels = count_.size();
    f.accum.resize(pixels * 4);
    f.accumSq.resize(pixels * 4);
    double most = 0.0;
    for (size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 4; ++c) f.accum[4 * i + c] = (float)sum_[4 * i + c];
        for (int c = 0; c < 3; ++c) f.accumSq[4 * i + c] = (float)m2_[3 * i + c];
        f.accumSq[4 * i + 3] = (float)count_[i];
        most = std::max(most, count_[i]);
    }
    f.spp = (int)most;
    return f;
}

namespace {

struct PartHeader {
    std::string path;
    FilmState film;  // metadata only
    SampleRange range() const { return {film.sampleBegin, (int64_t)film.sampleBegin + film.spp}; }
};

// Refuses a part that does not belong with the first one, naming both files and what differs.
void checkSameRender(const PartHeader& first, const std::string& path, const FilmState& b) {
    auto differ = [&](const std::string& what, const std::string& x, const std::string& y) {
        throw std::runtime_error(first.path + " and " + path + " are not parts of one render: " + what + " (" +
                                 (x.empty() ? "unknown" : x) + " vs " + (y.empty() ? "unknown" : y) + ")");
    };
    const FilmState& a = first.film;
    if (a.width != b.width || a.height != b.height)
        differ("different resolutions", std::to_string(a.width) + "x" + std::to_string(a.height),
               std::to_string(b.width) + "x" + std::to_string(b.height));
    if (a.provenance.sceneFingerprint != b.provenance.sceneFingerprint)
        differ("different scenes or scene files (fingerprint of everything the scene reads)",
               a.provenance.sceneFingerprint, b.provenance.sceneFingerprint);
    if (a.seed != b.seed) differ("different seeds", std::to_string(a.seed), std::to_string(b.seed));
    if (a.provenance.kettleVersion != b.provenance.kettleVersion)
        differ("different kettle versions", a.provenance.kettleVersion, b.provenance.kettleVersion);
    if (a.provenance.estimator != b.provenance.estimator)
        differ("different render options", a.provenance.estimator, b.provenance.estimator);
}

}  // namespace

MergedFilm mergeFilmParts(const MergeRequest& request) {
    if (request.parts.empty()) throw std::runtime_error("no parts to merge");
    std::vector<PartHeader> parts;
    for (const std::string& path : request.parts) parts.push_back({path, readCheckpoint(path, false)});
    for (const PartHeader& p : parts) checkSameRender(parts.front(), p.path, p.film);

    // In sample order, so the result does not depend on the order the files were given in.
    std::stable_sort(parts.begin(), parts.end(), [](const PartHeader& a, const PartHeader& b) {
        return a.range().begin != b.range().begin ? a.range().begin < b.range().begin : a.range().end < b.range().end;
    });
    MergedFilm out;
    int64_t covered = 0;               // every sample below this is held or reported missing
    const PartHeader* lastHolder = nullptr;  // the part that reaches `covered`
    for (const PartHeader& p : parts) {
        const SampleRange r = p.range();
        if (r.end == r.begin) continue;  // an empty part (interrupted before its first pass)
        if (lastHolder && r.begin < covered)
            throw std::runtime_error(lastHolder->path + " holds samples " + describe(lastHolder->range()) + " and " +
                                     p.path + " holds " + describe(r) + ": they overlap in " +
                                     describe({r.begin, std::min(covered, r.end)}) +
                                     ", which would count twice");
        if (r.begin > covered) out.missing.push_back({covered, r.begin});
        if (!out.held.empty() && out.held.back().end == r.begin) out.held.back().end = r.end;
        else out.held.push_back(r);
        covered = r.end;
        lastHolder = &p;
    }
    if (!lastHolder) throw std::runtime_error("the parts hold no samples (" + parts.front().path + ", ...)");
    // A part that stopped early (SIGTERM, a time limit) records the range it was asked for: its
    // unrendered tail is missing even without --spp.
    int64_t wanted = request.expectedSpp;
    for (const PartHeader& p : parts) {
        if (p.film.requestedEnd > p.range().end)
            out.incomplete.push_back(p.path + " holds samples " + describe(p.range()) + " of the " +
                                     describe({p.film.sampleBegin, p.film.requestedEnd}) + " it was asked for");
        if (request.expectedSpp <= 0) wanted = std::max<int64_t>(wanted, p.film.requestedEnd);
    }
    if (request.expectedSpp > 0 && covered > request.expectedSpp)
        throw std::runtime_error(lastHolder->path + " holds samples " + describe(lastHolder->range()) + ", past the " +
                                 std::to_string(request.expectedSpp) + " samples expected (--spp)");
    if (covered < wanted) out.missing.push_back({covered, wanted});
    int64_t held = 0;
    for (const SampleRange& r : out.held) held += r.end - r.begin;
    if (held > kMaxSamplesPerPixel)
        throw std::runtime_error("the parts hold " + std::to_string(held) +
                                 " samples per pixel; the film counts at most 2^24");
    if (!out.missing.empty() && !request.allowGaps) {
        std::string msg;
        for (const SampleRange& m : out.missing) msg += (msg.empty() ? "" : "; ") + std::string("missing samples ") + describe(m);
        for (const std::string& why : out.incomplete) msg += "; " + why;
        throw std::runtime_error(msg + " (no part holds them; --allow-gaps merges what there is)");
    }

    FilmAccumulator acc(parts.front().film.width, parts.front().film.height);
    for (const PartHeader& p : parts) {
        if (p.film.spp == 0) continue;
        FilmState f = readCheckpoint(p.path);
        if (f.sampleBegin != p.film.sampleBegin || f.spp != p.film.spp)
            throw std::runtime_error(p.path + " changed while being merged (is its shard still running?)");
        checkSameRender(parts.front(), p.path, f);
        for (size_t i = 0; i < f.accumSq.size() / 4; ++i)
            if (f.accumSq[4 * i + 3] != (float)f.spp)
                throw std::runtime_error(p.path + ": pixel " + std::to_string(i) + " counts " +
                                         std::to_string(f.accumSq[4 * i + 3]) + " samples, the part " +
                                         std::to_string(f.spp) + ": the file is corrupt");
        acc.add(f);
        if (std::find(out.devices.begin(), out.devices.end(), f.provenance.device) == out.devices.end())
            out.devices.push_back(f.provenance.device);
    }
    out.film = acc.result();
    out.film.spp = (int)held;
    out.film.sampleBegin = (int)out.held.front().begin;
    out.film.seed = parts.front().film.seed;
    out.film.provenance = parts.front().film.provenance;
    out.film.provenance.device = out.devices.size() == 1 ? out.devices.front() : "several";
    return out;
}

}  // namespace kettle
