// The kettle executable as a user meets it: exit codes and messages for bad input, a render that
// writes its image and prints its figures, `kettle devices` and --device (whatever OpenCL
// implementations are installed), no OpenCL platform, kernel build errors, and SIGINT keeping the
// accumulated image.
#include "render/image_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <vector>
#include <fcntl.h>
#include <unistd.h>

namespace kettle {
namespace {

namespace fs = std::filesystem;

struct CliRun {
    int exitCode;
    std::string output;  // stdout and stderr
};

// `env` goes before the binary on the shell's command line: "VAR=value ..." or "env -u VAR ...".
CliRun runKettle(const std::string& args, const std::string& env = "") {
    fs::path log = fs::temp_directory_path() / ("kettle_cli_" + std::to_string(getpid()) + ".log");
    std::string cmd = env + " " + std::string(KETTLE_BINARY) + " " + args + " > " + log.string() + " 2>&1";
    int status = std::system(cmd.c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    fs::remove(log);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

// Starts `kettle ARGS...` (output discarded), waits until `file` exists (the render is under
// way), sends `sig` and returns the exit status. Otherwise: -1 when the file never appeared (the
// child is killed and reaped, so nothing is left running), -2 - CODE when kettle exited with CODE
// before writing it, -128 - SIGNAL when the signal killed it.
int signalOnceWritten(const std::vector<std::string>& args, const fs::path& file, int sig, int timeoutSeconds) {
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        dup2(devnull, 1);
        dup2(devnull, 2);
        std::vector<char*> argv{const_cast<char*>(KETTLE_BINARY)};
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(KETTLE_BINARY, argv.data());
        _exit(127);
    }
    int status = 0;
    for (int i = 0; i < timeoutSeconds * 50 && !fs::exists(file); ++i) {
        if (waitpid(pid, &status, WNOHANG) == pid)  // it ended before writing the file
            return WIFEXITED(status) ? -2 - WEXITSTATUS(status) : -1;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const bool started = fs::exists(file);
    kill(pid, started ? sig : SIGKILL);
    waitpid(pid, &status, 0);
    if (!started) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -128 - WTERMSIG(status);
}

fs::path writeTemp(const std::string& name, const std::string& text) {
    fs::path p = fs::temp_directory_path() / name;
    std::ofstream(p) << text;
    return p;
}

const std::string kSmallScene = std::string(KETTLE_SCENES_DIR) + "/tests/reference-small.pbrt";

std::vector<std::string> linesOf(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

struct ListedDevice {
    int index;
    std::string platform, device;
};

// `kettle devices` in its documented format: per device "[INDEX] PLATFORM / DEVICE" then
// "    TYPE, VERSION, N compute units, X.X GiB, fp64 yes|no", indices from 0 in order; notes on
// stderr start with "kettle: ". Fails the calling test on any other line.
std::vector<ListedDevice> parseDeviceList(const std::string& output) {
    static const std::regex head(R"(\[(\d+)\] (.+?) / (.+))");
    static const std::regex detail(R"(    (CPU|GPU|accelerator|other), .*, \d+ compute units, \d+\.\d GiB, fp64 (yes|no))");
    std::vector<ListedDevice> devices;
    bool wantDetail = false;
    for (const std::string& line : linesOf(output)) {
        std::smatch m;
        if (line.rfind("kettle: ", 0) == 0) continue;
        if (wantDetail) {
            EXPECT_TRUE(std::regex_match(line, detail)) << "not a detail line: \"" << line << "\"\n" << output;
            wantDetail = false;
        } else if (std::regex_match(line, m, head)) {
            EXPECT_EQ(std::stoi(m[1]), (int)devices.size()) << output;
            devices.push_back({std::stoi(m[1]), m[2], m[3]});
            wantDetail = true;
        } else {
            ADD_FAILURE() << "not a device line: \"" << line << "\"\n" << output;
        }
    }
    EXPECT_FALSE(wantDetail) << "the last device has no detail line:\n" << output;
    return devices;
}

// A fresh folder, removed again however the test ends.
struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& name) : path(fs::temp_directory_path() / (name + "_" + std::to_string(getpid()))) {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

std::string upper(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return (char)std::toupper(c); });
    return s;
}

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

TEST(Cli, DevicesAreListedInTheDocumentedFormat) {
    CliRun r = runKettle("devices");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_FALSE(parseDeviceList(r.output).empty()) << r.output;
}

// Every listed index picks that device, and so does part of its platform's name in another case
// (the first device of that platform). Each is a 1-spp render of the small scene.
TEST(Cli, DeviceIndexAndPlatformNameSelectThatDevice) {
    std::vector<ListedDevice> devices = parseDeviceList(runKettle("devices").output);
    ASSERT_FALSE(devices.empty());
    fs::path out = fs::temp_directory_path() / "kettle_cli_device.exr";
    auto chosen = [&](const std::string& choice) {
        CliRun r = runKettle("render " + kSmallScene + " --spp 1 -q -o " + out.string() + " --device '" + choice + "'");
        EXPECT_EQ(r.exitCode, 0) << "--device " << choice << ":\n" << r.output;
        return r.output;
    };
    std::set<std::string> platformsSeen;
    for (const ListedDevice& d : devices) {
        std::string line = "kettle: device [" + std::to_string(d.index) + "] " + d.platform + " / " + d.device + "\n";
        std::string byIndex = chosen(std::to_string(d.index));
        EXPECT_NE(byIndex.find(line), std::string::npos) << "--device " << d.index << ":\n" << byIndex;
        if (!platformsSeen.insert(d.platform).second) continue;
        std::string part = upper(d.platform.size() > 4 ? d.platform.substr(1) : d.platform);
        std::string byName = chosen(part);
        EXPECT_NE(byName.find(line), std::string::npos) << "--device " << part << ":\n" << byName;
    }
    fs::remove(out);
}

TEST(Cli, UnknownDeviceIsAnErrorNamingTheDevices) {
    std::vector<ListedDevice> devices = parseDeviceList(runKettle("devices").output);
    ASSERT_FALSE(devices.empty());
    for (const std::string& choice : {std::string("nosuchdevice"), std::to_string(devices.size())}) {
        CliRun r = runKettle("render " + kSmallScene + " --spp 1 -q -o /tmp/kettle_cli_nodevice.exr --device " + choice);
        EXPECT_EQ(r.exitCode, 1) << r.output;
        EXPECT_NE(r.output.find("\"" + choice + "\""), std::string::npos) << r.output;
        for (const ListedDevice& d : devices)
            EXPECT_NE(r.output.find("[" + std::to_string(d.index) + "] " + d.platform + " / " + d.device), std::string::npos)
                << r.output;
        EXPECT_EQ(r.output.find("rendering"), std::string::npos) << "refused after starting:\n" << r.output;
    }
}

// Without a usable ICD (an empty vendors folder, or an .icd naming a missing library, which the
// loader skips silently) both commands give one line saying what to install or check, exit 1.
TEST(Cli, NoOpenClPlatformIsOneClearError) {
    TempDir emptyDir("kettle_cli_vendors"), brokenDir("kettle_cli_vendors_broken");
    const fs::path &empty = emptyDir.path, &broken = brokenDir.path;
    std::ofstream(broken / "missing.icd") << "/nonexistent/libkettle_no_such_icd.so\n";
    for (const fs::path& vendors : {empty, broken}) {
        // Unset, not emptied: ocl-icd would take an empty OCL_ICD_FILENAMES for a library name.
        std::string env = "env -u OCL_ICD_FILENAMES OCL_ICD_VENDORS=" + vendors.string();
        for (const std::string& args : {std::string("devices"), "render " + kSmallScene + " -q -o /tmp/kettle_cli_nocl.exr"}) {
            CliRun r = runKettle(args, env);
            EXPECT_EQ(r.exitCode, 1) << args << ":\n" << r.output;
            EXPECT_EQ(r.output.rfind("kettle: no OpenCL platform found: install", 0), 0u) << args << ":\n" << r.output;
            EXPECT_NE(r.output.find("pocl-opencl-icd"), std::string::npos) << r.output;
            EXPECT_NE(r.output.find("OCL_ICD_VENDORS=" + vendors.string()), std::string::npos) << r.output;
            EXPECT_EQ(linesOf(r.output).size(), 1u) << args << ":\n" << r.output;
            if (vendors == broken)
                EXPECT_NE(r.output.find("missing.icd names /nonexistent/libkettle_no_such_icd.so, which does not load"),
                          std::string::npos) << r.output;
        }
    }
}

// A kernel that does not compile: the message starts with the file and line of the error (in the
// KETTLE_CL_DIR copy, through the includes), then names the program and device.
TEST(Cli, KernelBuildErrorNamesFileAndLine) {
    TempDir copy("kettle_cli_cl");
    const fs::path& dir = copy.path;
    fs::copy(KETTLE_CL_SOURCE_DIR, dir, fs::copy_options::recursive);
    // The error goes at the end of the first file the render kernel includes.
    std::string included;
    {
        std::ifstream in(dir / "kernels" / "render.cl");
        for (std::string line; included.empty() && std::getline(in, line);) {
            std::smatch m;
            if (std::regex_search(line, m, std::regex(R"re(^\s*#\s*include\s+"([^"]+)")re"))) included = m[1];
        }
    }
    ASSERT_FALSE(included.empty());
    std::string text;
    {
        std::ifstream in(dir / included);
        std::stringstream ss;
        ss << in.rdbuf();
        text = ss.str();
    }
    if (!text.empty() && text.back() != '\n') text += '\n';
    int errorLine = (int)std::count(text.begin(), text.end(), '\n') + 1;
    std::ofstream(dir / included) << text << "#error kettle_cli_test_error\n";

    CliRun r = runKettle("render " + kSmallScene + " --spp 1 -q -o /tmp/kettle_cli_builderror.exr",
                         "KETTLE_CL_DIR=" + dir.string());
    EXPECT_EQ(r.exitCode, 1) << r.output;
    std::string location = (dir / included).string() + ":" + std::to_string(errorLine) + ":";
    std::vector<std::string> lines = linesOf(r.output);
    auto first = std::find_if(lines.begin(), lines.end(), [&](const std::string& l) { return l.rfind(location, 0) == 0; });
    ASSERT_NE(first, lines.end()) << "no line starts with " << location << ":\n" << r.output;
    EXPECT_NE(first->find(" error: "), std::string::npos) << *first;
    EXPECT_NE(first->find("kettle_cli_test_error"), std::string::npos) << *first;
    ASSERT_NE(first + 1, lines.end()) << r.output;
    EXPECT_EQ((first + 1)->rfind("building OpenCL program kernels/", 0), 0u) << r.output;
}

// SIGINT during a long render: exit code 130 and the image of the passes completed so far, with
// its spp in the metadata. The signal goes once the first periodic checkpoint shows the render is
// under way (a fixed delay raced the start-up under the sanitizers).
TEST(Cli, InterruptedRenderKeepsAccumulatedImage) {
    fs::path out = fs::temp_directory_path() / "kettle_cli_interrupted.exr";
    fs::remove(out);
    fs::path checkpoint = fs::temp_directory_path() / "kettle_cli_interrupted.checkpoint.exr";
    fs::remove(checkpoint);
    // Big enough to take minutes: 1 spp per pass at this resolution.
    const int code = signalOnceWritten({"render", std::string(KETTLE_SCENES_DIR) + "/spheres.pbrt", "--spp", "100000",
                                        "-q", "--checkpoint", "0.5", "-o", out.string()},
                                       checkpoint, SIGINT, 60);
    ASSERT_GE(code, 0) << "no checkpoint within 60 s, or kettle ended otherwise (" << code << ")";
    EXPECT_EQ(code, 130);
    Image img = readImageRgb(out.string());
    EXPECT_GT(img.spp, 0);
    EXPECT_LT(img.spp, 100000);
    EXPECT_TRUE(fs::exists(checkpoint)) << "an interrupted render leaves a checkpoint to resume from";
    fs::remove(out);
    fs::remove(checkpoint);
}

// A shard (--samples BEGIN:COUNT) stopped by SIGTERM, as Slurm stops a job at its time limit or
// on preemption, writes its partial film with the samples it finished (exit 130); resumed, it
// ends with the same sums, bit for bit, as the shard rendered in one go.
TEST(Cli, ShardStoppedBySigtermKeepsItsSamplesAndResumesExactly) {
    fs::path dir = fs::temp_directory_path() / ("kettle_cli_shard_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::string part = (dir / "part.exr").string(), whole = (dir / "whole.exr").string();
    // About 170 samples per pass at 48x32: 4000 samples take some seconds on two cores.
    const int code = signalOnceWritten({"render", kSmallScene, "--samples", "3:4000", "--seed", "2", "-q", "--checkpoint",
                                        "0.3", "-o", part},
                                       part, SIGTERM, 24);
    ASSERT_GE(code, 0) << "no partial film within 24 s, or kettle ended otherwise (" << code << ")";
    if (code == 0) {
        fs::remove_all(dir);
        GTEST_SKIP() << "the shard finished before the signal (a fast device): nothing was interrupted";
    }
    ASSERT_EQ(code, 130);
    FilmState stopped = readCheckpoint(part);
    EXPECT_EQ(stopped.sampleBegin, 3);
    EXPECT_EQ(stopped.requestedEnd, 4003);
    EXPECT_GT(stopped.spp, 0);
    EXPECT_LT(stopped.spp, 4000);
    // What it wrote are exactly the samples it finished: a shard of just those gives the same sums.
    const std::string finished = (dir / "finished.exr").string();
    ASSERT_EQ(runKettle("render " + kSmallScene + " --samples 3:" + std::to_string(stopped.spp) + " --seed 2 -q -o " +
                        finished).exitCode,
              0);
    EXPECT_EQ(readCheckpoint(finished).accum, stopped.accum);
    CliRun gap = runKettle("merge " + part + " -o " + (dir / "gap.exr").string());
    EXPECT_EQ(gap.exitCode, 1) << "a stopped part's unrendered tail is missing even without --spp";
    EXPECT_NE(gap.output.find("missing samples [" + std::to_string(3 + stopped.spp) + ", 4003)"), std::string::npos)
        << gap.output;

    CliRun resumed = runKettle("render " + kSmallScene + " --samples 3:4000 --seed 2 -q --resume " + part + " -o " + part);
    ASSERT_EQ(resumed.exitCode, 0) << resumed.output;
    CliRun again = runKettle("render " + kSmallScene + " --samples 3:4000 --seed 2 -q --resume " + part + " -o " + part);
    EXPECT_EQ(again.exitCode, 0) << "a complete shard resumed (a requeued task) has nothing to do";
    EXPECT_NE(again.output.find("nothing to render"), std::string::npos) << again.output;
    ASSERT_EQ(runKettle("render " + kSmallScene + " --samples 3:4000 --seed 2 -q -o " + whole).exitCode, 0);
    FilmState a = readCheckpoint(part), b = readCheckpoint(whole);
    EXPECT_EQ(a.sampleBegin, 3);
    EXPECT_EQ(a.spp, 4000);
    EXPECT_EQ(a.accum, b.accum);
    EXPECT_EQ(a.accumSq, b.accumSq);
    fs::remove_all(dir);
}

// `kettle merge` on the command line: the parts of a split render give the image with every
// sample; a missing range is named and refused (exit 1) unless --allow-gaps; a changed scene
// file cannot resume a part; --samples takes BEGIN:COUNT into an .exr only.
TEST(Cli, MergeCombinesShardsAndNamesWhatIsMissing) {
    fs::path dir = fs::temp_directory_path() / ("kettle_cli_merge_" + std::to_string(getpid()));
    fs::create_directories(dir);
    auto at = [&](const std::string& name) { return (dir / name).string(); };
    for (const char* range : {"0:5", "5:3", "8:8"})
        ASSERT_EQ(runKettle("render " + kSmallScene + " --samples " + std::string(range) + " --seed 6 -q -o " +
                            at("part-" + std::string(range).substr(0, std::string(range).find(':')) + ".exr"))
                      .exitCode,
                  0);
    CliRun merged = runKettle("merge " + at("part-8.exr") + " " + at("part-0.exr") + " " + at("part-5.exr") +
                              " --spp 16 -o " + at("merged.exr"));
    ASSERT_EQ(merged.exitCode, 0) << merged.output;
    EXPECT_EQ(readImageRgb(at("merged.exr")).spp, 16);

    CliRun gap = runKettle("merge " + at("part-0.exr") + " " + at("part-8.exr") + " --spp 20 -o " + at("gap.exr"));
    EXPECT_EQ(gap.exitCode, 1);
    EXPECT_NE(gap.output.find("missing samples [5, 8)"), std::string::npos) << gap.output;
    EXPECT_NE(gap.output.find("missing samples [16, 20)"), std::string::npos) << gap.output;
    EXPECT_FALSE(fs::exists(at("gap.exr")));
    CliRun allowed = runKettle("merge " + at("part-0.exr") + " " + at("part-8.exr") + " --allow-gaps -o " + at("gap.exr"));
    EXPECT_EQ(allowed.exitCode, 0) << allowed.output;
    EXPECT_EQ(readImageRgb(at("gap.exr")).spp, 13);

    // The scene's fingerprint covers its files: a changed copy cannot continue the part.
    const std::string scene = at("scene.pbrt");
    fs::copy_file(kSmallScene, scene);
    ASSERT_EQ(runKettle("render " + scene + " --samples 0:2 --seed 6 -q -o " + at("p.exr")).exitCode, 0);
    std::ofstream(scene, std::ios::app) << "# edited\n";
    CliRun changed = runKettle("render " + scene + " --samples 0:4 --seed 6 -q --resume " + at("p.exr") + " -o " + at("p.exr"));
    EXPECT_EQ(changed.exitCode, 1);
    EXPECT_NE(changed.output.find("other scene files"), std::string::npos) << changed.output;
    // A part rendered from the edited file does not merge with the others (the unedited copy's
    // p.exr would: the fingerprint is of the files' contents, wherever they live).
    ASSERT_EQ(runKettle("render " + scene + " --samples 16:2 --seed 6 -q -o " + at("q.exr")).exitCode, 0);
    CliRun otherScene = runKettle("merge " + at("part-8.exr") + " " + at("q.exr") + " -o " + at("x.exr"));
    EXPECT_EQ(otherScene.exitCode, 1);
    EXPECT_NE(otherScene.output.find("not parts of one render"), std::string::npos) << otherScene.output;

    // A part with more samples than the shard asks for, a shard without -o, and a merge whose
    // output is one of its parts are refused.
    CliRun more = runKettle("render " + kSmallScene + " --samples 0:2 --seed 6 -q --resume " + at("part-0.exr") + " -o " +
                            at("more.exr"));
    EXPECT_EQ(more.exitCode, 1);
    EXPECT_NE(more.output.find("more than the 2 asked for"), std::string::npos) << more.output;
    CliRun noOut = runKettle("render " + kSmallScene + " --samples 0:2 -q");
    EXPECT_EQ(noOut.exitCode, 1);
    EXPECT_NE(noOut.output.find("--samples needs --outfile"), std::string::npos) << noOut.output;
    CliRun over = runKettle("merge " + at("part-0.exr") + " " + at("part-5.exr") + " -o " + at("part-0.exr"));
    EXPECT_EQ(over.exitCode, 1);
    EXPECT_NE(over.output.find("is one of the parts"), std::string::npos) << over.output;
    EXPECT_EQ(readCheckpoint(at("part-0.exr")).spp, 5) << "the part is untouched";
    // A complete part resumed into another file (a requeued task with a new output) is copied there.
    CliRun copied = runKettle("render " + kSmallScene + " --samples 0:5 --seed 6 -q --resume " + at("part-0.exr") +
                              " -o " + at("copy.exr"));
    EXPECT_EQ(copied.exitCode, 0) << copied.output;
    EXPECT_EQ(readCheckpoint(at("copy.exr")).accum, readCheckpoint(at("part-0.exr")).accum);

    for (const char* bad : {"5", "a:3", "3:0", "-1:4"}) {
        CliRun r = runKettle("render " + kSmallScene + " --samples " + bad + " -q -o " + at("bad.exr"));
        EXPECT_EQ(r.exitCode, 1) << bad;
        EXPECT_NE(r.output.find("--samples"), std::string::npos) << r.output;
    }
    CliRun png = runKettle("render " + kSmallScene + " --samples 0:2 -q -o " + at("bad.png"));
    EXPECT_EQ(png.exitCode, 1);
    EXPECT_NE(png.output.find("partial film"), std::string::npos) << png.output;
    fs::remove_all(dir);
}

// The glint tools: make-normalmap writes a map, glint-ndf draws its P-NDF and reports the kernel
// against the double reference; bad arguments and missing maps exit 1 with a message.
TEST(Cli, GlintToolsWriteTheirImagesAndRefuseBadInput) {
    fs::path dir = fs::temp_directory_path() / ("kettle_cli_glints_" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::string map = (dir / "b.png").string(), ndf = (dir / "ndf.png").string();
    CliRun m = runKettle("make-normalmap brushed --size 64 --seed 2 --outfile " + map);
    EXPECT_EQ(m.exitCode, 0) << m.output;
    EXPECT_TRUE(fs::exists(map));
    CliRun g = runKettle("glint-ndf " + map + " --center 0.3 0.7 --footprint 2 --sigma-r 0.01 --resolution 24 -o " + ndf);
    EXPECT_EQ(g.exitCode, 0) << g.output;
    EXPECT_TRUE(fs::exists(ndf));
    std::smatch worst;
    ASSERT_TRUE(std::regex_search(g.output, worst, std::regex("where D > 1e-3 peak: ([0-9.e+-]+)"))) << g.output;
    EXPECT_LT(std::stod(worst[1]), 1e-3) << g.output;
    EXPECT_EQ(runKettle("make-normalmap wavy --outfile " + map).exitCode, 1);
    CliRun missing = runKettle("glint-ndf " + (dir / "none.png").string() + " -o " + ndf);
    EXPECT_EQ(missing.exitCode, 1);
    EXPECT_NE(missing.output.find("no such file"), std::string::npos) << missing.output;
    EXPECT_EQ(runKettle("glint-ndf " + map + " --sigma-r -1 -o " + ndf).exitCode, 1);
    EXPECT_EQ(runKettle("glint-ndf " + map + " --center abc 0.5 -o " + ndf).exitCode, 1);
    EXPECT_EQ(runKettle("glint-ndf " + map + " --center nan 0.5 -o " + ndf).exitCode, 1);
    fs::remove_all(dir);
}

}  // namespace kettle
