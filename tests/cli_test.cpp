// The kettle executable as a user meets it: exit codes and messages for bad input, a render that
// writes its image and prints its figures, `kettle devices`, and SIGINT keeping the accumulated
// image.
#include "render/image_io.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <fcntl.h>
#include <unistd.h>

namespace kettle {
namespace {

namespace fs = std::filesystem;

struct CliRun {
    int exitCode;
    std::string output;  // stdout and stderr
};

CliRun runKettle(const std::string& args) {
    fs::path log = fs::temp_directory_path() / ("kettle_cli_" + std::to_string(getpid()) + ".log");
    std::string cmd = std::string(KETTLE_BINARY) + " " + args + " > " + log.string() + " 2>&1";
    int status = std::system(cmd.c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    fs::remove(log);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

fs::path writeTemp(const std::string& name, const std::string& text) {
    fs::path p = fs::temp_directory_path() / name;
    std::ofstream(p) << text;
    return p;
}

const std::string kSmallScene = std::string(KETTLE_SCENES_DIR) + "/tests/reference-small.pbrt";

}  // namespace

TEST(Cli, SceneErrorGivesLocationAndExitCodeOne) {
    fs::path scene = writeTemp("kettle_cli_bad.pbrt", "WorldBegin\nMaterial \"conductor\" \"float roughnes\" 0.1\n");
    CliRun r = runKettle("render " + scene.string());
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("kettle_cli_bad.pbrt:2:22: unknown parameter \"roughnes\""), std::string::npos) << r.output;
}

TEST(Cli, MissingSceneAndBadArgumentsExitOne) {
    CliRun missing = runKettle("render /nonexistent/scene.pbrt");
    EXPECT_EQ(missing.exitCode, 1);
    EXPECT_NE(missing.output.find("/nonexistent/scene.pbrt"), std::string::npos) << missing.output;
    EXPECT_EQ(runKettle("render " + kSmallScene + " --spp 0").exitCode, 1);
    EXPECT_EQ(runKettle("render").exitCode, 1);
    EXPECT_EQ(runKettle("frobnicate").exitCode, 1);
    EXPECT_EQ(runKettle("--help").exitCode, 0);
}

TEST(Cli, UnwritableOutputIsRefusedBeforeRendering) {
    CliRun jpg = runKettle("render " + kSmallScene + " -o /tmp/out.jpg");
    EXPECT_EQ(jpg.exitCode, 1);
    EXPECT_NE(jpg.output.find("unsupported output format"), std::string::npos) << jpg.output;
    EXPECT_EQ(jpg.output.find("spp"), std::string::npos) << "rendered before refusing:\n" << jpg.output;
    CliRun dir = runKettle("render " + kSmallScene + " -o /nonexistent/dir/out.exr");
    EXPECT_EQ(dir.exitCode, 1);
    EXPECT_NE(dir.output.find("does not exist"), std::string::npos) << dir.output;
}

TEST(Cli, RenderWritesImageAndReportsRates) {
    fs::path out = fs::temp_directory_path() / "kettle_cli_render.exr";
    fs::remove(out);
    CliRun r = runKettle("render " + kSmallScene + " --spp 2 --seed 3 -q -o " + out.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("samples/s"), std::string::npos);
    EXPECT_NE(r.output.find("rays/s"), std::string::npos);
    EXPECT_NE(r.output.find("kernel build"), std::string::npos);
    Image img = readImageRgb(out.string());
    EXPECT_EQ(img.width, 48);
    EXPECT_EQ(img.height, 32);
    EXPECT_EQ(img.spp, 2);
    fs::remove(out);
}

// A render stopped at 16 spp and resumed from its checkpoint to 40 equals a 40-spp render with the
// same seed, bit for bit (samples are keyed by their index, and the film's sums are saved exactly).
TEST(Cli, ResumedRenderEqualsUninterrupted) {
    fs::path dir = fs::temp_directory_path();
    std::string full = (dir / "kettle_cli_full.exr").string(), part = (dir / "kettle_cli_part.exr").string();
    ASSERT_EQ(runKettle("render " + kSmallScene + " --spp 40 --seed 4 -q -o " + full).exitCode, 0);
    ASSERT_EQ(runKettle("render " + kSmallScene + " --spp 16 --seed 4 -q --checkpoint 1000 -o " + part).exitCode, 0);
    std::string checkpoint = (dir / "kettle_cli_part.checkpoint.exr").string();
    ASSERT_TRUE(fs::exists(checkpoint));
    CliRun resumed = runKettle("render " + kSmallScene + " --spp 40 -q -o " + part + " --resume " + checkpoint);
    ASSERT_EQ(resumed.exitCode, 0) << resumed.output;
    Image a = readImageRgb(full), b = readImageRgb(part);
    EXPECT_EQ(b.spp, 40);
    EXPECT_EQ(a.rgb, b.rgb);
    // A different seed cannot continue it.
    CliRun wrongSeed = runKettle("render " + kSmallScene + " --spp 48 --seed 5 -q -o " + part + " --resume " + checkpoint);
    EXPECT_EQ(wrongSeed.exitCode, 1);
    EXPECT_NE(wrongSeed.output.find("seed"), std::string::npos) << wrongSeed.output;
    for (const std::string& f : {full, part, checkpoint}) fs::remove(f);
}

// Films too large for 32-bit pixel indices, or for the device's memory, are refused with the
// sizes, before anything is allocated.
TEST(Cli, OversizedFilmsAreRefusedWithTheirSizes) {
    fs::path huge = writeTemp("kettle_cli_huge.pbrt",
                              "Film \"rgb\" \"integer xresolution\" 65536 \"integer yresolution\" 65536\nWorldBegin\n");
    CliRun r = runKettle("render " + huge.string() + " -q -o /tmp/kettle_cli_huge.exr");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("4294967296 pixels"), std::string::npos) << r.output;
    fs::path big = writeTemp("kettle_cli_big.pbrt",
                             "Film \"rgb\" \"integer xresolution\" 46000 \"integer yresolution\" 46000\nWorldBegin\n");
    CliRun m = runKettle("render " + big.string() + " -q -o /tmp/kettle_cli_big.exr");
    EXPECT_EQ(m.exitCode, 1);
    EXPECT_NE(m.output.find("of device memory (geometry"), std::string::npos) << m.output;
}

TEST(Cli, DevicesListsPocl) {
    CliRun r = runKettle("devices");
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_NE(r.output.find("Portable Computing Language"), std::string::npos) << r.output;
}

// SIGINT during a long render: exit code 130 and the image of the passes completed so far, with
// its spp in the metadata. The signal goes once the first periodic checkpoint shows the render is
// under way (a fixed delay raced the start-up under the sanitizers).
TEST(Cli, InterruptedRenderKeepsAccumulatedImage) {
    fs::path out = fs::temp_directory_path() / "kettle_cli_interrupted.exr";
    fs::remove(out);
    pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        dup2(devnull, 1);
        dup2(devnull, 2);
        // Big enough to take minutes: 1 spp per pass at this resolution.
        execl(KETTLE_BINARY, KETTLE_BINARY, "render", (std::string(KETTLE_SCENES_DIR) + "/spheres.pbrt").c_str(),
              "--spp", "100000", "-q", "--checkpoint", "0.5", "-o", out.c_str(), (char*)nullptr);
        _exit(127);
    }
    fs::path checkpoint = fs::temp_directory_path() / "kettle_cli_interrupted.checkpoint.exr";
    fs::remove(checkpoint);
    for (int i = 0; i < 1200 && !fs::exists(checkpoint); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(fs::exists(checkpoint)) << "no checkpoint within 60 s";
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 130);
    Image img = readImageRgb(out.string());
    EXPECT_GT(img.spp, 0);
    EXPECT_LT(img.spp, 100000);
    EXPECT_TRUE(fs::exists(checkpoint)) << "an interrupted render leaves a checkpoint to resume from";
    fs::remove(out);
    fs::remove(checkpoint);
}

}  // namespace kettle
