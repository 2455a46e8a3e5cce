// The batch path render (drt-render --frames) as a long run uses it: killed with SIGKILL and
// restarted with --resume, it finishes with every frame present and none corrupt (each equal to a
// run that was never interrupted), and its per-frame CSV log has the documented columns. Also the
// build-comparison script that runs drt-render (scripts/compare_builds.sh).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "renderer/film/image.h"

namespace fs = std::filesystem;

namespace {

const std::string kScene = std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json";
constexpr int kFrames = 40;

fs::path freshDir(const std::string& name) {
    fs::path d = fs::path(::testing::TempDir()) / ("drt_batch_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::vector<std::string> batchArgs(const fs::path& dir, bool resume) {
    std::vector<std::string> a = {DRT_RENDER_BIN, kScene,
                                  "--frames",     "0:" + std::to_string(kFrames - 1),
                                  "--res",        "48x48",
                                  "--spp",        "4",
                                  "-o",           (dir / "f.exr").string()};
    if (resume) a.push_back("--resume");
    return a;
}

pid_t spawn(const std::vector<std::string>& args) {
    pid_t pid = fork();
    if (pid == 0) {
        std::vector<char*> argv;
        for (const std::string& a : args)
            argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        int devnull = open("/dev/null", 1);
        dup2(devnull, 1);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

int runToEnd(const std::vector<std::string>& args) {
    pid_t pid = spawn(args);
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string frameFile(const fs::path& dir, int f) {
    char name[32];
    std::snprintf(name, sizeof name, "f_%04d.exr", f);
    return (dir / name).string();
}

int framesPresent(const fs::path& dir) {
    int n = 0;
    for (int f = 0; f < kFrames; ++f)
        n += fs::exists(frameFile(dir, f)) ? 1 : 0;
    return n;
}

} // namespace

TEST(Batch, KilledRunResumesWithEveryFrameWhole) {
    fs::path ref = freshDir("ref"), run = freshDir("run");
    ASSERT_EQ(runToEnd(batchArgs(ref, false)), 0);
    ASSERT_EQ(framesPresent(ref), kFrames);
    // Kill the run a few frames in.
    pid_t pid = spawn(batchArgs(run, false));
    auto start = std::chrono::steady_clock::now();
    while (framesPresent(run) < 3 && std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    kill(pid, SIGKILL);
    int st = 0;
    waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFSIGNALED(st)) << "the run ended before it could be killed";
    int before = framesPresent(run);
    EXPECT_LT(before, kFrames);
    // Whatever the kill left is whole (images are renamed into place once written).
    for (int f = 0; f < kFrames; ++f) {
        if (fs::exists(frameFile(run, f))) {
            EXPECT_NO_THROW(drt::readImage(frameFile(run, f))) << f;
        }
    }
    // Resume: every frame, each identical to the uninterrupted run's.
    ASSERT_EQ(runToEnd(batchArgs(run, true)), 0);
    for (int f = 0; f < kFrames; ++f) {
        drt::Image a = drt::readImage(frameFile(ref, f)), b = drt::readImage(frameFile(run, f));
        EXPECT_EQ(drt::maxAbsDiff(a, b), 0.0) << "frame " << f;
    }
    // The log: the header, and a line per rendered frame with sane values.
    std::ifstream log(run / "f_frames.csv");
    std::string header, line;
    std::getline(log, header);
    EXPECT_EQ(header, "frame,seconds,primary_rays,shadow_rays,reflection_rays,refraction_rays,mrays_per_"
                      "second,pose_seconds,"
                      "write_seconds");
    int lines = 0;
    std::set<int> logged;
    while (std::getline(log, line)) {
        std::istringstream ls(line);
        std::string cell;
        std::vector<double> v;
        while (std::getline(ls, cell, ','))
            v.push_back(std::stod(cell));
        ASSERT_EQ(v.size(), 9u) << line;
        logged.insert(int(v[0]));
        EXPECT_GT(v[1], 0.0);
        EXPECT_EQ(v[2], 48.0 * 48.0 * 4.0);
        EXPECT_GT(v[6], 0.0);
        EXPECT_GE(v[7], 0.0); // (posing the first frame of a run costs nothing: it is posed on load)
        EXPECT_GT(v[8], 0.0); // (its images' writing)
        ++lines;
    }
    EXPECT_EQ(int(logged.size()), kFrames);
    EXPECT_GE(lines, kFrames);
}

TEST(Batch, ResumeOfACompleteRunRendersNothing) {
    fs::path dir = freshDir("done");
    ASSERT_EQ(runToEnd(batchArgs(dir, false)), 0);
    auto stamp = fs::last_write_time(frameFile(dir, 5));
    ASSERT_EQ(runToEnd(batchArgs(dir, true)), 0);
    EXPECT_EQ(fs::last_write_time(frameFile(dir, 5)), stamp);
    // A corrupt frame (truncated) is rendered again.
    fs::resize_file(frameFile(dir, 7), 100);
    ASSERT_EQ(runToEnd(batchArgs(dir, true)), 0);
    EXPECT_NO_THROW(drt::readImage(frameFile(dir, 7)));
}

#ifdef DRT_MPIRUN
namespace {

std::vector<std::string> mpirun(int ranks, std::vector<std::string> args) {
    std::vector<std::string> a = {DRT_MPIRUN, "--allow-run-as-root", "--oversubscribe", "-np",
                                  std::to_string(ranks)};
    a.insert(a.end(), args.begin(), args.end());
    return a;
}

std::string bytesOf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// The pids of drt-render processes whose command line mentions `marker`.
std::vector<pid_t> renderProcesses(const std::string& marker) {
    std::vector<pid_t> pids;
    for (const auto& e : fs::directory_iterator("/proc")) {
        std::string name = e.path().filename().string();
        if (name.find_first_not_of("0123456789") != std::string::npos) continue;
        std::ifstream in(e.path() / "cmdline", std::ios::binary);
        std::string cmd((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (cmd.find("drt-render") != std::string::npos && cmd.find(marker) != std::string::npos &&
            cmd.find("mpirun") == std::string::npos)
            pids.push_back(pid_t(std::stoi(name)));
    }
    return pids;
}

} // namespace

TEST(Mpi, SevenFramesOnThreeRanksEqualOneProcessByteForByte) {
    fs::path one = freshDir("mpi_one"), three = freshDir("mpi_three");
    auto args = [](const fs::path& d) {
        return std::vector<std::string>{DRT_RENDER_BIN, kScene,
                                        "--frames",     "10:16",
                                        "--res",        "48x48",
                                        "--spp",        "4",
                                        "-o",           (d / "f.exr").string(),
                                        "-o",           (d / "f.png").string()};
    };
    ASSERT_EQ(runToEnd(args(one)), 0);
    ASSERT_EQ(runToEnd(mpirun(3, args(three))), 0);
    for (int f = 10; f <= 16; ++f)
        for (const char* ext : {".exr", ".png"}) {
            char name[32];
            std::snprintf(name, sizeof name, "f_%04d%s", f, ext);
            ASSERT_TRUE(fs::exists(three / name)) << name;
            EXPECT_EQ(bytesOf((one / name).string()), bytesOf((three / name).string())) << name;
        }
}

TEST(Mpi, OneFrameSplitIntoTilesOnThreeRanksEqualsOneProcess) {
    fs::path d = freshDir("mpi_tiles");
    auto args = [&](const std::string& out) {
        return std::vector<std::string>{DRT_RENDER_BIN, kScene,  "--frame", "20", "--res",
                                        "80x48",        "--spp", "4",       "-o", (d / out).string()};
    };
    ASSERT_EQ(runToEnd(args("one.exr")), 0);
    ASSERT_EQ(runToEnd(mpirun(3, args("three.exr"))), 0);
    EXPECT_EQ(bytesOf((d / "one.exr").string()), bytesOf((d / "three.exr").string()));
    // Fewer frames than ranks in a batch: each frame split too.
    ASSERT_EQ(runToEnd(mpirun(3, {DRT_RENDER_BIN, kScene, "--frames", "20:21", "--res", "80x48", "--spp", "4",
                                  "-o", (d / "b.exr").string()})),
              0);
    EXPECT_EQ(bytesOf((d / "one.exr").string()), bytesOf((d / "b_0020.exr").string()));
}

TEST(Mpi, KilledRankResumesWithNothingLostOrDuplicated) {
    fs::path ref = freshDir("mpi_kill_ref"), run = freshDir("mpi_kill_run");
    ASSERT_EQ(runToEnd(batchArgs(ref, false)), 0);
    pid_t job = spawn(mpirun(3, batchArgs(run, false)));
    auto start = std::chrono::steady_clock::now();
    while (framesPresent(run) < 4 && std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::vector<pid_t> ranks = renderProcesses(run.string());
    ASSERT_FALSE(ranks.empty());
    kill(ranks.front(), SIGKILL); // one rank dies: mpirun ends the job
    int st = 0;
    waitpid(job, &st, 0);
    EXPECT_FALSE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "the job must not report success";
    EXPECT_LT(framesPresent(run), kFrames);
    ASSERT_EQ(runToEnd(mpirun(3, batchArgs(run, true))), 0);
    for (int f = 0; f < kFrames; ++f)
        EXPECT_EQ(bytesOf(frameFile(ref, f)), bytesOf(frameFile(run, f))) << "frame " << f;
    // Nothing duplicated: each frame is logged by the one rank it belongs to.
    for (int r = 0; r < 3; ++r) {
        std::ifstream log(run / ("f_frames_rank" + std::to_string(r) + ".csv"));
        std::string line;
        std::getline(log, line);
        while (std::getline(log, line))
            EXPECT_EQ(std::stoi(line) % 3, r) << line;
    }
}
#endif

TEST(Batch, Mp4OfThePngSequenceWhenFfmpegIsInstalled) {
    if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg is not installed";
    fs::path d = freshDir("mp4");
    ASSERT_EQ(runToEnd({DRT_RENDER_BIN, kScene, "--frames", "0:5", "--res", "48x48", "--spp", "1", "-o",
                        (d / "f.png").string(), "--mp4", (d / "f.mp4").string()}),
              0);
    EXPECT_GT(fs::file_size(d / "f.mp4"), 100u);
}

namespace {

/// Runs scripts/compare_builds.sh with `args`; its exit status and standard output.
std::pair<int, std::string> compareBuilds(const std::string& args) {
    fs::path out = freshDir("compare") / "out.txt";
    std::string cmd = std::string("timeout 120 ") + DRT_SOURCE_DIR + "/scripts/compare_builds.sh " + args +
                      " > '" + out.string() + "' 2>&1";
    int rc = std::system(cmd.c_str());
    std::ifstream in(out);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, text};
}

} // namespace

TEST(Scripts, CompareBuildsSaysWhetherTheImagesAreTheSame) {
    // One binary against itself: byte-identical images, a new / old ratio and frame / Embree for both;
    // against a wrapper that renders with a lens: the images differ. Bad arguments: one error line, exit 2.
    // (Every packet timed: a sampled estimate of Embree's share, from the few packets of so small a render,
    // can come out above the tiles' time.)
    const std::string cornell =
        std::string(DRT_SOURCE_DIR) + "/scenes/cornell.json --res 32x32 --spp 4 --timing-stride 1";
    auto [rc, out] =
        compareBuilds(std::string("-n 2 ") + DRT_RENDER_BIN + " " + DRT_RENDER_BIN + " " + cornell);
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("images byte-identical: yes"), std::string::npos) << out;
    double ratio = 0.0, oldFe = 0.0, newFe = 0.0;
    size_t at = out.find("new / old ");
    ASSERT_NE(at, std::string::npos) << out;
    ASSERT_EQ(std::sscanf(out.c_str() + at, "new / old %lf", &ratio), 1) << out;
    EXPECT_GT(ratio, 0.0);
    at = out.find("frame / Embree old ");
    ASSERT_NE(at, std::string::npos) << out;
    ASSERT_EQ(std::sscanf(out.c_str() + at, "frame / Embree old %lf, new %lf", &oldFe, &newFe), 2) << out;
    EXPECT_GE(oldFe, 1.0); // the tiles' time includes Embree's
    EXPECT_GE(newFe, 1.0);
    fs::path lens = freshDir("compare_lens") / "lens-render";
    std::ofstream(lens) << "#!/bin/sh\nexec " << DRT_RENDER_BIN << " \"$@\" --aperture 0.3\n";
    fs::permissions(lens, fs::perms::owner_all);
    std::tie(rc, out) =
        compareBuilds(std::string("-n 1 ") + DRT_RENDER_BIN + " " + lens.string() + " " + cornell);
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("images byte-identical: no"), std::string::npos) << out;
    std::tie(rc, out) = compareBuilds("-n 0 a b c");
    EXPECT_EQ(rc, 2);
    EXPECT_NE(out.find("compare_builds: -n needs a positive number of rounds"), std::string::npos) << out;
    std::tie(rc, out) = compareBuilds(std::string("/nonexistent ") + DRT_RENDER_BIN + " " + cornell);
    EXPECT_EQ(rc, 2);
    EXPECT_NE(out.find("/nonexistent: not an executable drt-render"), std::string::npos) << out;
}
