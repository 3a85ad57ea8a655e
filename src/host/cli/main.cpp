// kettle: command-line entry point. Subcommands: render, merge, devices, compare, bench-bvh,
// bench-glints, glint-ndf, make-normalmap.
#include "bench/bench_bvh.h"
#include "bench/bench_glints.h"
#include "cl/runtime.h"
#include "cl/source_assembler.h"
#include "cli/version.h"
#include "glints/glint_ndf_command.h"
#include "glints/normalmap_generator.h"
#include "render/film_merge.h"
#include "render/image_io.h"
#include "render/image_metrics.h"
#include "render/renderer.h"
#include "scene/file_io.h"
#include "scene/scene.h"

#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop.store(true); }

// One line on stderr, redrawn: [#####.....] 12/64 spp  3.2 s
void drawProgress(int done, int total, double seconds) {
    const int width = 40;
    int filled = total > 0 ? (int)((double)done / total * width) : width;
    std::string bar(filled, '#');
    bar.resize(width, '.');
    double eta = done > 0 ? seconds / done * (total - done) : 0.0;
    std::fprintf(stderr, "\r[%s] %d/%d spp  %.1f s  eta %.1f s ", bar.c_str(), done, total, seconds, eta);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
}

std::string humanRate(double perSecond) {
    char buf[64];
    if (perSecond >= 1e9) std::snprintf(buf, sizeof buf, "%.2f G", perSecond / 1e9);
    else if (perSecond >= 1e6) std::snprintf(buf, sizeof buf, "%.2f M", perSecond / 1e6);
    else if (perSecond >= 1e3) std::snprintf(buf, sizeof buf, "%.2f k", perSecond / 1e3);
    else std::snprintf(buf, sizeof buf, "%.2f ", perSecond);
    return buf;
}

struct RenderArgs {
    std::string scene;
    int spp = 0;
    std::string outfile;
    uint32_t seed = 0;
    std::string device;
    bool quiet = false;
    bool variance = false;
    double checkpointSeconds = 0.0;
    std::string resume;
    std::string misMode = "mis";
    bool seedGiven = false;
    std::string toneCurve = "clamp";
    float exposure = 0.0f;
    std::string glintFootprint = "pixel";
    int glintFootprintSpp = 0;
    std::string mediaSampling = "mis";
    float marchStep = 1.0f;
    std::string samples;  // "BEGIN:COUNT": render one shard of a longer render
    int rrDepth = 5;
    std::string sampler;  // empty: the scene's Sampler
    std::string transmittance;  // empty: the media technique's
};

struct SampleShard {
    int begin = 0, count = 0;
};

// "BEGIN:COUNT" -> the shard; throws with the text and the rule it breaks.
SampleShard parseSampleShard(const std::string& text) {
    auto bad = [&](const std::string& why) {
        throw std::runtime_error("--samples " + text + ": " + why + " (expected BEGIN:COUNT, e.g. 0:256)");
    };
    const size_t colon = text.find(':');
    if (colon == std::string::npos) bad("no colon");
    auto number = [&](const std::string& s, const char* what) -> long long {
        if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) bad(std::string(what) + " is not a whole number");
        if (s.size() > 10) bad(std::string(what) + " is too large");
        return std::stoll(s);
    };
    const long long begin = number(text.substr(0, colon), "BEGIN"), count = number(text.substr(colon + 1), "COUNT");
    if (count < 1) bad("COUNT must be at least 1");
    if (count > kettle::kMaxSamplesPerPixel) bad("COUNT is over 2^24, the most one film counts");
    if (begin + count > INT32_MAX) bad("sample indices run from 0 to 2^31 - 1");
    return {(int)begin, (int)count};
}

// SAMPLER_* of the render: --sampler, else the scene's.
uint32_t samplerFor(const RenderArgs& a, const kettle::Scene& scene) {
    if (a.sampler.empty()) return kettle::samplerOf(scene.sampler);
    return a.sampler == "independent" ? SAMPLER_INDEPENDENT : SAMPLER_SOBOL;
}

uint32_t mediaSamplingFor(const RenderArgs& a) {
    return a.mediaSampling == "delta"         ? MEDIA_SAMPLING_DELTA
           : a.mediaSampling == "equiangular" ? MEDIA_SAMPLING_EQUIANGULAR
           : a.mediaSampling == "march"       ? MEDIA_SAMPLING_MARCH
                                              : MEDIA_SAMPLING_MIS;
}

// TRANSMITTANCE_* of the render: --transmittance, else the media technique's.
uint32_t transmittanceFor(const RenderArgs& a) {
    if (a.transmittance.empty()) return kettle::transmittanceFor(mediaSamplingFor(a));
    if (a.transmittance == "series") return TRANSMITTANCE_SERIES;
    // Without equi-angular sampling mixed is ratio tracking: name it so, so equal parts merge.
    if (a.transmittance == "ratio" || mediaSamplingFor(a) == MEDIA_SAMPLING_DELTA) return TRANSMITTANCE_RATIO;
    return TRANSMITTANCE_MIXED;
}

// The options that change what a sample estimates, as they take effect: parts and checkpoints
// must agree on them.
std::string estimatorOptions(const RenderArgs& a, const kettle::Scene& scene) {
    std::string s = "light-sampling=" + a.misMode + " media-sampling=" + a.mediaSampling;
    s += " rr-depth=" + std::to_string(a.rrDepth);
    s += std::string(" sampler=") + kettle::samplerName(samplerFor(a, scene));
    if (a.mediaSampling != "march") s += std::string(" transmittance=") + kettle::transmittanceName(transmittanceFor(a));
    if (a.mediaSampling == "march") {
        char step[32];
        std::snprintf(step, sizeof step, "%.9g", a.marchStep);
        s += std::string(" march-step=") + step;
    }
    const int footprintSpp = a.glintFootprintSpp > 0 ? a.glintFootprintSpp : scene.sampler.pixelSamples;
    return s + " glint-footprint=" + a.glintFootprint + " glint-footprint-spp=" + std::to_string(footprintSpp);
}

// The build and the kernel source it compiles (embedded, or KETTLE_CL_DIR's in developer mode).
std::string buildVersion() {
    const char* devDir = std::getenv("KETTLE_CL_DIR");
    return std::string(kettleVersion()) + ", kernels " +
           kettle::fingerprintText(kettle::ocl::assembleSource("kernels/render.cl", devDir ? devDir : ""));
}

int runRender(const RenderArgs& args) {
    // From the start, so an interrupt during parsing, BVH or kernel builds is an orderly stop too.
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    kettle::Scene scene = kettle::parseSceneFile(args.scene);
    const bool shard = !args.samples.empty();
    const SampleShard range = shard ? parseSampleShard(args.samples) : SampleShard{0, 0};
    int spp = shard ? range.count : args.spp > 0 ? args.spp : scene.sampler.pixelSamples;
    std::string out = args.outfile;
    if (out.empty()) {
        std::filesystem::path f = scene.film.filename;
        out = f.is_absolute() ? f.string() : (std::filesystem::path(scene.directory) / f).string();
    }
    if (shard && args.outfile.empty())
        throw std::runtime_error("--samples needs --outfile PART.exr: shards of one render must not share the Film's file name");
    kettle::checkOutputPath(out);
    if (shard && kettle::extensionOf(out) != "exr")
        throw std::runtime_error(out + ": --samples writes a partial film (the sums `kettle merge` combines), which is "
                                       "an .exr; name the output *.exr");
    kettle::ocl::DeviceInfo dev = kettle::ocl::selectDevice(args.device);
    if (shard)
        std::fprintf(stderr, "kettle: rendering %s: %dx%d, samples [%d, %d) of each pixel, maxdepth %d, %zu triangles, "
                             "%zu lights, %zu media\n",
                     args.scene.c_str(), scene.film.xResolution, scene.film.yResolution, range.begin,
                     range.begin + range.count, scene.integrator.maxDepth, scene.triangleCount(), scene.lights.size(),
                     scene.media.size());
    else
        std::fprintf(stderr, "kettle: rendering %s: %dx%d, %d spp, maxdepth %d, %zu triangles, %zu lights, %zu media\n",
                     args.scene.c_str(), scene.film.xResolution, scene.film.yResolution, spp,
                     scene.integrator.maxDepth, scene.triangleCount(), scene.lights.size(), scene.media.size());
    std::fprintf(stderr, "kettle: device [%d] %s / %s\n", dev.index, dev.platformName.c_str(), dev.deviceName.c_str());

    kettle::FilmProvenance provenance;
    provenance.sceneFingerprint = kettle::fingerprintFiles(scene.inputFiles);
    provenance.kettleVersion = buildVersion();
    provenance.estimator = estimatorOptions(args, scene);
    provenance.device = dev.platformName + " / " + dev.deviceName;

    kettle::FilmState resumed;
    if (!args.resume.empty()) {
        resumed = kettle::readCheckpoint(args.resume);
        kettle::RenderOptions asked;
        asked.spp = spp;
        asked.sampleBegin = range.begin;
        asked.seed = args.seedGiven ? args.seed : resumed.seed;
        asked.provenance = provenance;
        // Before any device work: a checkpoint of another scene, build, seed or range is refused here.
        kettle::checkCanResume(resumed, asked, scene.film.xResolution, scene.film.yResolution, args.resume);
        const std::string& before = resumed.provenance.device;
        const std::string lastDevice = before.substr(before.rfind("; ") == std::string::npos ? 0 : before.rfind("; ") + 2);
        if (!before.empty() && lastDevice != provenance.device) provenance.device = before + "; " + provenance.device;
        else if (!before.empty()) provenance.device = before;
        if (shard && resumed.spp == spp) {
            // A requeued shard whose part is complete: nothing to render.
            std::fprintf(stderr, "kettle: %s already holds samples [%d, %d): nothing to render\n", args.resume.c_str(),
                         resumed.sampleBegin, resumed.sampleBegin + resumed.spp);
            std::error_code ec;
            const bool inPlace = std::filesystem::equivalent(out, args.resume, ec);
            if (!inPlace || resumed.requestedEnd != range.begin + range.count) {
                resumed.requestedEnd = range.begin + range.count;  // what this shard asks for
                kettle::writeCheckpoint(out, resumed);
                std::fprintf(stderr, "kettle: wrote %s\n", out.c_str());
            }
            return 0;
        }
        if (resumed.spp >= spp)
            throw std::runtime_error(args.resume + ": already holds " + std::to_string(resumed.spp) +
                                     " spp; ask for more with --spp");
        std::fprintf(stderr, "kettle: resuming %s at sample %d\n", args.resume.c_str(), resumed.sampleBegin + resumed.spp);
    }
    // A shard's output is its partial film, rewritten in place at checkpoints.
    const std::string checkpoint = shard ? out : kettle::checkpointPathFor(out);
    kettle::ToneMap tone;
    tone.curve = kettle::parseToneCurve(args.toneCurve);
    tone.exposure = args.exposure;
    for (const std::string& w : scene.warnings) std::fprintf(stderr, "kettle: warning: %s\n", w.c_str());

    kettle::ocl::Context ctx(dev);
    kettle::Renderer renderer(ctx, scene);
    auto start = std::chrono::steady_clock::now();
    kettle::RenderOptions opt;
    opt.spp = spp;
    opt.sampleBegin = range.begin;
    opt.provenance = provenance;
    // A resumed render keeps its checkpoint's seed unless --seed says otherwise (then it is refused).
    opt.seed = (!args.resume.empty() && !args.seedGiven) ? resumed.seed : args.seed;
    opt.stopRequested = &g_stop;
    opt.misMode = args.misMode == "light" ? MIS_LIGHT_ONLY : args.misMode == "bsdf" ? MIS_BSDF_ONLY : MIS_BOTH;
    opt.glintFootprintMode = args.glintFootprint == "axes"    ? GLINT_FOOTPRINT_AXES
                             : args.glintFootprint == "pixel" ? GLINT_FOOTPRINT_PIXEL
                                                              : GLINT_FOOTPRINT_FULL;
    opt.glintFootprintSpp = args.glintFootprintSpp;
    opt.mediaSampling = mediaSamplingFor(args);
    opt.transmittance = (int)transmittanceFor(args);
    opt.marchStep = args.marchStep;
    opt.rrDepth = args.rrDepth;
    opt.sampler = (int)samplerFor(args, scene);
    opt.checkpointSeconds = args.checkpointSeconds;
    opt.onCheckpoint = [&](const kettle::FilmState& film) {
        kettle::writeCheckpoint(checkpoint, film);
        if (!shard) kettle::writeImage(out, film.toImage(), args.variance, tone);
    };
    if (!args.quiet)
        opt.onProgress = [&](int done, int total) {
            drawProgress(done, total, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        };
    kettle::RenderStats stats;
    kettle::FilmState film;
    kettle::Image img = renderer.render(opt, stats, args.resume.empty() ? nullptr : &resumed, &film);
    // The handlers stay until exit: a SIGTERM now (a time limit during the final write) must not
    // kill the process before the samples it has are on disk.
    if (stats.interrupted && img.spp == 0) {
        std::fprintf(stderr, "kettle: interrupted before the first pass: nothing to write\n");
        return 130;
    }

    if (shard) {
        kettle::writeCheckpoint(out, film);
        if (stats.interrupted)
            std::fprintf(stderr, "\nkettle: interrupted: wrote %s with samples [%d, %d) of [%d, %d) (continue with "
                                 "--resume %s --samples %s)\n",
                         out.c_str(), film.sampleBegin, film.sampleBegin + film.spp, range.begin,
                         range.begin + range.count, out.c_str(), args.samples.c_str());
    } else {
        kettle::writeImage(out, img, args.variance, tone);
    }
    if (!shard && (stats.interrupted || args.checkpointSeconds > 0.0)) {
        // An interrupted render can be resumed from here; a finished one keeps its final state.
        kettle::writeCheckpoint(checkpoint, film);
        if (stats.interrupted)
            std::fprintf(stderr, "\nkettle: interrupted after %d spp: wrote the image and %s (continue with --resume)\n",
                         img.spp, checkpoint.c_str());
    }
    std::fprintf(stderr, "kettle: BVH %.3f s (depth %d), kernel build %.2f s, render %.2f s\n", stats.bvhSeconds,
                 renderer.arrays().bvhDepth, stats.kernelBuildSeconds, stats.renderSeconds);
    double secs = std::max(stats.renderSeconds, 1e-9);
    std::fprintf(stderr, "kettle: %ssamples/s, %srays/s (%.2f rays per sample)\n", humanRate(stats.samples / secs).c_str(),
                 humanRate(stats.rays / secs).c_str(), stats.samples ? (double)stats.rays / stats.samples : 0.0);
    if (stats.nonfinite)
        std::fprintf(stderr, "kettle: warning: %llu samples had NaN/Inf radiance and were dropped\n",
                     (unsigned long long)stats.nonfinite);
    std::fprintf(stderr, "kettle: wrote %s\n", out.c_str());
    return stats.interrupted ? 130 : 0;
}

struct MergeArgs {
    std::vector<std::string> parts;
    std::string outfile;
    long long spp = 0;
    bool allowGaps = false;
    bool variance = false;
    std::string toneCurve = "clamp";
    float exposure = 0.0f;
};

int runMerge(const MergeArgs& a) {
    kettle::checkOutputPath(a.outfile);
    for (const std::string& part : a.parts) {
        std::error_code ec;
        if (std::filesystem::equivalent(a.outfile, part, ec))
            throw std::runtime_error(a.outfile + " is one of the parts: the merged image would overwrite it");
    }
    kettle::MergeRequest req;
    req.parts = a.parts;
    req.expectedSpp = a.spp;
    req.allowGaps = a.allowGaps;
    kettle::MergedFilm merged = kettle::mergeFilmParts(req);
    std::string held;
    for (const kettle::SampleRange& r : merged.held) held += " " + kettle::describe(r);
    std::fprintf(stderr, "kettle: merged %zu part%s: samples%s, %d spp\n", a.parts.size(), a.parts.size() == 1 ? "" : "s", held.c_str(), merged.film.spp);
    for (const kettle::SampleRange& m : merged.missing)
        std::fprintf(stderr, "kettle: warning: missing samples %s: the image holds %d spp\n", kettle::describe(m).c_str(),
                     merged.film.spp);
    for (const std::string& why : merged.incomplete) std::fprintf(stderr, "kettle: warning: %s\n", why.c_str());
    for (const std::string& d : merged.devices) std::fprintf(stderr, "kettle: rendered on %s\n", d.empty() ? "(unknown)" : d.c_str());
    kettle::ToneMap tone;
    tone.curve = kettle::parseToneCurve(a.toneCurve);
    tone.exposure = a.exposure;
    kettle::writeImage(a.outfile, merged.film.toImage(), a.variance, tone);
    std::fprintf(stderr, "kettle: wrote %s\n", a.outfile.c_str());
    return 0;
}

struct CompareArgs {
    std::string test, reference;
    double maxRelMse = -1.0;       // < 0: no threshold
    double maxShareOutside = -1.0;
    double tolerance = 0.05;
    std::string errorImage;
    double errorScale = 0.5;
};

// Prints the metrics; exit 2 when a threshold is exceeded (1 stays for bad input).
int runCompare(const CompareArgs& a) {
    kettle::Image test = kettle::readImageRgb(a.test), ref = kettle::readImageRgb(a.reference);
    kettle::ImageError e = kettle::compareImages(test, ref, a.tolerance);
    std::printf("RMSE %.6g\nrelMSE %.6g\noutside tolerance %.4f%% of pixels (|x - ref| > %g (|ref| + 0.01))\n", e.rmse,
                e.relMse, 100.0 * e.shareOutsideTolerance, a.tolerance);
    if (!test.varianceRgb.empty() && !ref.varianceRgb.empty())
        std::printf("error/noise %.4f (sum (x - ref)^2 / sum (var_x + var_ref), 1 = noise only)\n", e.errorToNoiseRatio);
    if (!a.errorImage.empty()) {
        kettle::checkOutputPath(a.errorImage);
        kettle::writeImage(a.errorImage, kettle::falseColorError(test, ref, a.errorScale));
        std::printf("wrote %s (red: relative error >= %g)\n", a.errorImage.c_str(), a.errorScale);
    }
    bool fail = (a.maxRelMse >= 0.0 && !(e.relMse <= a.maxRelMse)) ||
                (a.maxShareOutside >= 0.0 && !(e.shareOutsideTolerance <= a.maxShareOutside));
    if (fail) std::printf("FAIL: past the threshold\n");
    return fail ? 2 : 0;
}

// The documented format (tests/cli_test.cpp checks it), on stdout, one entry per device:
//   [INDEX] PLATFORM / DEVICE
//       TYPE, VERSION, N compute units, X.X GiB, fp64 yes|no
// Platforms without a device are named on stderr.
int runDevices() {
    std::vector<std::string> skipped;
    std::vector<kettle::ocl::DeviceInfo> devices = kettle::ocl::listDevices(&skipped);
    if (devices.empty()) throw kettle::ocl::Error(kettle::ocl::noDeviceMessage(skipped));
    for (const auto& d : devices) {
        std::printf("[%d] %s / %s\n    %s, %s, %u compute units, %.1f GiB, fp64 %s\n", d.index, d.platformName.c_str(),
                    d.deviceName.c_str(), d.type.c_str(), d.version.c_str(), d.computeUnits,
                    d.globalMemory / (1024.0 * 1024.0 * 1024.0), d.fp64 ? "yes" : "no");
    }
    std::fflush(stdout);
    for (const std::string& s : skipped) std::fprintf(stderr, "kettle: %s\n", s.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"kettle: an OpenCL path tracer for glints and steam (pbrt-v4 scene subset)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", [] { return "kettle " + buildVersion(); });

    RenderArgs r;
    CLI::App* render = app.add_subcommand("render", "Render a pbrt-v4 scene file");
    render->add_option("scene", r.scene, "Scene file (.pbrt)")->required();
    render->add_option("--spp", r.spp, "Samples per pixel (overrides Sampler \"pixelsamples\")")->check(CLI::Range(1, 1 << 20));
    render->add_option("--outfile,-o", r.outfile, "Output image: .exr (linear) or .png (sRGB, clamped); overrides Film \"filename\"");
    render->add_option("--seed", r.seed, "Random seed (same seed, scene and device: same image)");
    render->add_option("--device,-d", r.device,
                       "OpenCL device: index from `kettle devices`, or a case-insensitive part of a platform name, vendor "
                       "or ICD suffix (pocl, intel, nvidia), else of a device name; default: the first GPU, else device 0")
        ->envname("KETTLE_DEVICE");
    render->add_flag("--quiet,-q", r.quiet, "No progress bar");
    render->add_flag("--variance", r.variance, "EXR only: add channels variance.R/G/B (variance of each pixel estimate)");
    render->add_option("--checkpoint", r.checkpointSeconds,
                       "Every SECONDS write the image and OUT.checkpoint.exr (the film's sums) so a killed render loses at most that")
        ->check(CLI::PositiveNumber);
    render->add_option("--resume", r.resume, "Continue the render saved in this checkpoint (same scene, --seed and a larger --spp)")
        ->check(CLI::ExistingFile);
    render->add_option("--light-sampling", r.misMode, "How paths reach lights: mis (default), light (NEE only), bsdf (BSDF sampling only)")
        ->check(CLI::IsMember({"mis", "light", "bsdf"}));
    render->add_option("--media-sampling", r.mediaSampling,
                       "How media reach the lights: mis (default: equi-angular, distance and phase sampling, power "
                       "heuristic), equiangular (equi-angular for point and area lights), delta (distance sampling by "
                       "delta tracking only, as pbrt-v4 and Mitsuba 3), march (equiangular with grid transmittances "
                       "by a fixed-step ray march: the original seed's biased estimator, for bias charts)")
        ->check(CLI::IsMember({"mis", "equiangular", "delta", "march"}));
    render->add_option("--march-step", r.marchStep, "--media-sampling march: the ray marcher's step in voxels (default 1)")
        ->check(CLI::Range(1e-3f, 1e3f));
    render->add_option("--tonemap", r.toneCurve, "PNG only: clamp (default, as pbrt), reinhard, aces")
        ->check(CLI::IsMember({"clamp", "reinhard", "aces"}));
    render->add_option("--exposure", r.exposure, "PNG only: scale by 2^EV before the tone map");
    render->add_option("--glint-footprint", r.glintFootprint,
                       "Glint pixel footprints: pixel (default: as full, but at a camera ray's hit point and distant lights "
                       "see the whole pixel filter's footprint, centred on the pixel, so every sample of a pixel sees "
                       "the same glints from them), full (each sample a share of the pixel: the covariance of both ray "
                       "differentials) or axes (the seed's two-axis rule)")
        ->check(CLI::IsMember({"full", "axes", "pixel"}));
    render->add_option("--glint-footprint-spp", r.glintFootprintSpp,
                       "Each sample's glint footprint is 1/N of the pixel (default: the Sampler's pixelsamples; 1: the "
                       "whole pixel per sample, least noise, a slightly wider pixel filter). With --glint-footprint "
                       "pixel it sets every footprint but the camera ray's hit's for point and distant lights")
        ->check(CLI::Range(1, 1 << 20));

    render->add_option("--rr-depth", r.rrDepth,
                       "Russian roulette from this scattering event on (default 5, as Mitsuba 3; pbrt-v4's "
                       "rule is 2): for efficiency experiments")
        ->check(CLI::Range(1, 1 << 16));
    render->add_option("--transmittance", r.transmittance,
                       "Transmittance through density grids: mixed (the default of mis and equiangular: an unbiased ray "
                       "march on equi-angular sampling's segments in single scattering, ratio tracking on every "
                       "other transmittance), series "
                       "(the march everywhere) or ratio (ratio tracking everywhere, the default of delta, as pbrt-v4 "
                       "and Mitsuba 3)")
        ->check(CLI::IsMember({"ratio", "series", "mixed"}));
    render->add_option("--sampler", r.sampler,
                       "independent or sobol (padded Owen-scrambled Sobol: every aligned power-of-two run of a pixel's "
                       "samples stratified in each pair of dimensions). Default: the scene's Sampler, where "
                       "\"independent\" is independent and every other type (pbrt-v4's default zsobol too) is sobol")
        ->check(CLI::IsMember({"independent", "sobol"}));
    render->add_option("--samples", r.samples,
                       "Render samples BEGIN .. BEGIN+COUNT-1 of every pixel (BEGIN:COUNT) and write them as a partial "
                       "film (.exr) for `kettle merge`: one shard of a render split across machines. SIGTERM writes "
                       "the samples finished; --resume PART --samples BEGIN:COUNT continues it")
        ->excludes("--spp");

    MergeArgs mg;
    CLI::App* merge = app.add_subcommand(
        "merge", "Combine partial films (`kettle render --samples`) of one render into its image, exactly");
    merge->add_option("parts", mg.parts, "Partial films (.exr) of disjoint sample ranges")->required()->check(CLI::ExistingFile);
    merge->add_option("--outfile,-o", mg.outfile, "Output image: .exr (linear) or .png (tone-mapped)")->required();
    merge->add_option("--spp", mg.spp, "The parts should cover samples 0 .. N-1: a range missing at the end is reported too")
        ->check(CLI::Range(1, 1 << 24));
    merge->add_flag("--allow-gaps", mg.allowGaps, "Merge what there is when sample ranges are missing (they are listed)");
    merge->add_flag("--variance", mg.variance, "EXR only: add channels variance.R/G/B");
    merge->add_option("--tonemap", mg.toneCurve, "PNG only: clamp (default), reinhard, aces")
        ->check(CLI::IsMember({"clamp", "reinhard", "aces"}));
    merge->add_option("--exposure", mg.exposure, "PNG only: scale by 2^EV before the tone map");
    merge->footer("Refuses parts of different scenes (a fingerprint of every file the scene reads), seeds, kettle "
                  "versions,\nrender options or resolutions, and overlapping ranges, naming the files.");

    CLI::App* devices = app.add_subcommand("devices", "List OpenCL platforms and devices");
    devices->footer("Each device: \"[INDEX] PLATFORM / DEVICE\", then \"    TYPE, VERSION, N compute units, X.X GiB, fp64 yes|no\".\n"
                    "INDEX is what --device takes: devices numbered in the ICD loader's platform order, then each\n"
                    "platform's device order; it stays the same while the installed drivers do.");

    CompareArgs c;
    CLI::App* compare = app.add_subcommand("compare", "Compare an image with a reference: RMSE, relMSE, pixels outside a tolerance; exit 2 past a threshold");
    compare->add_option("test", c.test, "Image to judge (.exr)")->required()->check(CLI::ExistingFile);
    compare->add_option("reference", c.reference, "Reference image (.exr)")->required()->check(CLI::ExistingFile);
    compare->add_option("--max-relmse", c.maxRelMse, "Fail (exit 2) if relMSE exceeds this");
    compare->add_option("--max-outside", c.maxShareOutside, "Fail (exit 2) if this share of pixels (0-1) is outside the tolerance");
    compare->add_option("--tolerance", c.tolerance, "Per-pixel relative tolerance (default 0.05)");
    compare->add_option("--error-image", c.errorImage, "Write a false-colour relative-error image (.png or .exr)");
    compare->add_option("--error-scale", c.errorScale, "Relative error shown as full red (default 0.5)");

    kettle::BenchBvhArgs b;
    CLI::App* bench = app.add_subcommand("bench-bvh", "Rays/s of the BVH kernel vs Embree rtcIntersect1 on one mesh");
    bench->add_option("--mesh", b.meshPath, "PLY mesh (default: a generated mesh of about 2^17 triangles)");
    bench->add_option("--resolution", b.resolution, "Primary rays: resolution x resolution")->check(CLI::Range(16, 4096));
    bench->add_option("--threads", b.threads, "Embree threads (default: hardware threads)");
    bench->add_option("--repeat", b.repeat, "Timed repetitions (best is reported)")->check(CLI::Range(1, 100));
    bench->add_option("--device,-d", b.device, "OpenCL device")->envname("KETTLE_DEVICE");

    kettle::BenchGlintsArgs bg;
    CLI::App* benchGlints = app.add_subcommand(
        "bench-glints", "Glint P-NDF query cost vs map resolution and footprint, memory, and float-vs-double stability maps");
    benchGlints->add_option("--what", bg.what, "cost, stability or all (default)")->check(CLI::IsMember({"cost", "stability", "all"}));
    benchGlints->add_option("--out-dir", bg.outDir, "CSV tables and PNG charts (default docs/glints)");
    benchGlints->add_flag("--quick", bg.quick, "Smoke run (about a minute)");
    benchGlints->add_option("--threads", bg.threads, "Host threads for the double reference (default: hardware)");
    benchGlints->add_option("--device,-d", bg.device, "OpenCL device")->envname("KETTLE_DEVICE");

    kettle::glints::GlintNdfArgs gn;
    CLI::App* glintNdf = app.add_subcommand(
        "glint-ndf", "Draw a normal map's P-NDF over one footprint on the disk of half vectors: kernel | double reference | difference");
    glintNdf->add_option("map", gn.map, "Normal map (RGB, linear, n = 2 rgb - 1)")->required();
    std::vector<float> center;
    glintNdf->add_option("--center", center, "Footprint centre U V in texture coordinates (default 0.5 0.5)")->expected(2);
    glintNdf->add_option("--footprint", gn.footprint, "Footprint standard deviation in texels (default 4)");
    glintNdf->add_option("--sigma-r", gn.sigmaR, "Intrinsic roughness sigma_r (default 0.005)");
    glintNdf->add_option("--resolution", gn.resolution, "Pixels per panel side (default 128)")->check(CLI::Range(8, 2048));
    glintNdf->add_flag("!--no-reference", gn.reference, "Skip the double reference (it costs one quadrature per pixel)");
    glintNdf->add_option("--outfile,-o", gn.outfile, "Output image (.png or .exr)")->required();
    glintNdf->add_option("--device,-d", gn.device, "OpenCL device")->envname("KETTLE_DEVICE");

    std::string nmKind, nmOut;
    int nmSize = 1024;
    uint32_t nmSeed = 1;
    CLI::App* makeNormalmap = app.add_subcommand("make-normalmap", "Generate a brushed or scratched 16-bit tangent-space normal map (data/normalmaps/)");
    makeNormalmap->add_option("kind", nmKind, "brushed | scratched")->required()->check(CLI::IsMember({"brushed", "scratched"}));
    makeNormalmap->add_option("--size", nmSize, "Width and height in texels (default 1024)")->check(CLI::Range(16, 16384));
    makeNormalmap->add_option("--seed", nmSeed, "Random seed (default 1)");
    makeNormalmap->add_option("--outfile,-o", nmOut, "Output .png (16-bit RGB)")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // --help and --version exit 0; every usage error exits 1, like every other bad input.
        return app.exit(e) == 0 ? 0 : 1;
    }
    try {
        r.seedGiven = render->count("--seed") > 0;
        if (render->parsed()) return runRender(r);
        if (merge->parsed()) return runMerge(mg);
        if (devices->parsed()) return runDevices();
        if (compare->parsed()) return runCompare(c);
        if (bench->parsed()) return kettle::runBenchBvh(b);
        if (benchGlints->parsed()) return kettle::runBenchGlints(bg);
        if (glintNdf->parsed()) {
            if (center.size() == 2) gn.u = center[0], gn.v = center[1];
            return kettle::glints::runGlintNdf(gn);
        }
        if (makeNormalmap->parsed()) return kettle::glints::runMakeNormalmap(nmKind, nmSize, nmSeed, nmOut);
    } catch (const kettle::SceneError& e) {
        std::cerr << e.what() << "\n";
        return 1;
    } catch (const kettle::ocl::BuildError& e) {
        // Starts with "file:line:col: error: ..." as scene errors do, for editors to jump to.
        std::cerr << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "kettle: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
