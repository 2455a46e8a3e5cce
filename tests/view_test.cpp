// drt-view as a real window (CTest runs this under xvfb-run with Mesa's llvmpipe): it opens,
// renders and closes; its still screenshot equals the renderer at the accumulated spp; scripted
// click-to-focus and aperture changes do what they say; closing mid-frame exits cleanly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include "renderer/renderer.h"

using namespace drt;

namespace {

const std::string kCornell = std::string(DRT_SOURCE_DIR) + "/scenes/cornell.json";

struct ViewRun {
    int status;
    std::string out;
};

/// Runs drt-view with arguments (stderr merged into the output).
ViewRun view(const std::string& args) {
    std::string cmd = std::string(DRT_VIEW_BIN) + " " + args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    ViewRun r{-1, ""};
    if (!p) return r;
    char buf[4096];
    while (size_t n = fread(buf, 1, sizeof buf, p))
        r.out.append(buf, n);
    int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

std::string temp(const std::string& name) {
    return ::testing::TempDir() + "drt_view_" + name;
}

std::string script(const std::string& name, const std::string& text) {
    std::string path = temp(name);
    std::ofstream(path) << text;
    return path;
}

} // namespace

TEST(View, OpensRendersAndCloses) {
    std::string shot = temp("open.png");
    std::filesystem::remove(shot);
    ViewRun r = view(kCornell + " --res 64x64 --frames 2 --screenshot " + shot);
    ASSERT_EQ(r.status, 0) << r.out;
    Image img = readImage(shot);
    EXPECT_EQ(img.width, 64);
    EXPECT_GT(meanValue(img), 0.05);
}

TEST(View, StillScreenshotEqualsTheRendererAtTheAccumulatedSpp) {
    // 4 frames of 4 spp accumulate to the 16-spp render, sample for sample; what differs is the
    // order of float sums: bound 1e-5 of the largest value.
    std::string shot = temp("still.exr");
    ViewRun r = view(kCornell + " --res 64x64 --spp 4 --frames 4 --screenshot " + shot);
    ASSERT_EQ(r.status, 0) << r.out;
    Image shown = readImage(shot);
    RenderSettings rs;
    rs.width = rs.height = 64;
    rs.spp = 16;
    Image ref = Renderer(loadScene(kCornell)).render(rs);
    double peak = 0;
    for (const glm::vec3& p : ref.pixels)
        peak = std::max(peak, double(std::max(p.x, std::max(p.y, p.z))));
    EXPECT_LE(maxAbsDiff(shown, ref), 1e-5 * peak);
}

TEST(View, ClickToFocusFocusesOnTheDepthUnderTheCursor) {
    // With an aperture, a click at (20, 44) sets the focus to the depth seen there: the value the
    // window prints equals the renderer's depth at that pixel, and the image changes.
    std::string before = temp("focus_before.exr"), after = temp("focus_after.exr");
    ViewRun a = view(kCornell + " --res 64x64 --spp 4 --frames 2 --screenshot " + before + " --input " +
                     script("aperture.txt", "0 set aperture 0.4\n"));
    ASSERT_EQ(a.status, 0) << a.out;
    ViewRun b = view(kCornell + " --res 64x64 --spp 4 --frames 2 --screenshot " + after + " --input " +
                     script("click.txt", "0 set aperture 0.4\n1 click 20 44\n"));
    ASSERT_EQ(b.status, 0) << b.out;
    double printed = 0;
    auto at = b.out.find("focus distance ");
    ASSERT_NE(at, std::string::npos) << b.out;
    printed = std::stod(b.out.substr(at + 15));
    Scene s = loadScene(kCornell);
    Renderer r(s);
    double depth = r.depthAt({20.5f, 44.5f}, 64, 64);
    ASSERT_GT(depth, 0.0);
    EXPECT_NEAR(printed, depth, 1e-4 * depth);
    EXPECT_GT(std::abs(depth - double(s.camera.focusDistance)), 0.05 * depth)
        << "pick a pixel off the focus plane";
    EXPECT_GT(meanAbsDiff(readImage(before), readImage(after)), 1e-3);
}

TEST(View, ApertureChangeChangesTheImage) {
    std::string pinhole = temp("pinhole.exr"), lens = temp("lens.exr");
    ASSERT_EQ(view(kCornell + " --res 64x64 --spp 4 --frames 2 --screenshot " + pinhole + " --input " +
                   script("pin.txt", "0 set aperture 0\n"))
                  .status,
              0);
    ASSERT_EQ(view(kCornell + " --res 64x64 --spp 4 --frames 2 --screenshot " + lens + " --input " +
                   script("lens.txt", "0 set aperture 0.6\n"))
                  .status,
              0);
    EXPECT_GT(meanAbsDiff(readImage(pinhole), readImage(lens)), 1e-3);
}

TEST(View, ClosingMidFrameExitsCleanly) {
    // A close while a long pass renders: the window waits for it and exits with status 0.
    ViewRun r = view(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json --res 256x256 --spp 16 --input " +
                     script("close.txt", "0 close\n"));
    EXPECT_EQ(r.status, 0) << r.out;
}

TEST(View, BadScriptIsOneErrorLine) {
    ViewRun r = view(kCornell + " --res 32x32 --frames 1 --input " + script("bad.txt", "0 explode now\n"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.out.find("unknown action \"explode\""), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

TEST(View, BenchReportsBothRatesAndTheOverhead) {
    // --bench alternates phases with and without the window: both rates are positive and the
    // overhead printed is the one they give (to the printed precision).
    ViewRun r = view(kCornell + " --res 64x64 --bench --bench-rounds 3");
    ASSERT_EQ(r.status, 0) << r.out;
    double shown = 0, alone = 0, overhead = 0;
    size_t at = r.out.find("per frame: ");
    ASSERT_NE(at, std::string::npos) << r.out;
    ASSERT_EQ(std::sscanf(r.out.c_str() + at,
                          "per frame: %lf frames/s in the window, %lf frames/s rendering alone "
                          "(window overhead %lf%%",
                          &shown, &alone, &overhead),
              3)
        << r.out;
    EXPECT_GT(shown, 0.0);
    EXPECT_GT(alone, 0.0);
    // Rates are printed to 0.05 and the overhead to 0.05 percent: the bound that rounding allows.
    EXPECT_NEAR(overhead, 100.0 * (alone / shown - 1.0),
                0.05 + 100.0 * 0.05 * (1.0 / shown + alone / (shown * shown)));
    EXPECT_NE(r.out.find("(adjacent phases)"), std::string::npos) << r.out;
    // The process's CPU per frame in both phases, and their difference as printed.
    double inWindow = 0, aloneCpu = 0, added = 0;
    at = r.out.find("CPU per frame ");
    ASSERT_NE(at, std::string::npos) << r.out;
    ASSERT_EQ(std::sscanf(r.out.c_str() + at,
                          "CPU per frame %lf ms in the window, %lf ms alone: the window adds %lf ms",
                          &inWindow, &aloneCpu, &added),
              3)
        << r.out;
    EXPECT_GT(inWindow, 0.0);
    EXPECT_GT(aloneCpu, 0.0);
    EXPECT_NEAR(added, inWindow - aloneCpu, 0.011);
}

TEST(View, PanelStateIsScriptableAndNotARenderChange) {
    // Opening the controls and hiding the panel are the window's own state: the still image after
    // them is the same render as without them.
    std::string plain = temp("plain.exr"), panel = temp("panel.exr");
    ASSERT_EQ(view(kCornell + " --res 64x64 --spp 4 --frames 2 --screenshot " + plain).status, 0);
    ViewRun r = view(kCornell + " --res 64x64 --spp 4 --frames 2 --screenshot " + panel + " --input " +
                     script("panel.txt", "0 set controls 1\n1 set panel 0\n"));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(meanAbsDiff(readImage(plain), readImage(panel)), 0.0);
}

TEST(View, ExposureChangesTheShownImageOfAConvergedView) {
    // The panel's exposure is display only: set once the view has converged (no pass follows), the
    // window shows the same render through the new exposure, as a PNG at that exposure has it.
    std::string exr = temp("exposed.exr"), capture = temp("exposed_window.png"),
                plain = temp("plain_window.png");
    ViewRun a = view(kCornell + " --res 64x64 --spp 4 --frames 2 --capture-window " + plain + " --input " +
                     script("plain_exposure.txt", "0 set panel 0\n"));
    ASSERT_EQ(a.status, 0) << a.out;
    ViewRun b = view(kCornell + " --res 64x64 --spp 4 --frames 2 --screenshot " + exr + " --capture-window " +
                     capture + " --input " + script("exposure.txt", "0 set panel 0\n2 set exposure 2\n"));
    ASSERT_EQ(b.status, 0) << b.out;
    Image shown = readImage(capture), dim = readImage(plain);
    std::string png = temp("exposed_ref.png");
    writeImage(readImage(exr), png, Display{2.0f, ToneMap::Filmic});
    Image want = readImage(png);
    ASSERT_EQ(shown.width, want.width);
    ASSERT_EQ(shown.height, want.height);
    // Both decoded from 8 bits: within two 8-bit steps at the top of the sRGB curve.
    EXPECT_LE(maxAbsDiff(shown, want), 0.02);
    EXPECT_GT(meanValue(shown), 1.4 * meanValue(dim)); // two stops up, through the filmic tone map
}

TEST(View, ScrubbingFollowsTheCameraPathUntilTurnedOff) {
    // Billiards has a camera path: a scripted scrub to frame 100 shows what the renderer shows at
    // frame 100 (same samples; bound as for a still view); with "follow" off the camera stays where
    // it was and the view differs.
    const std::string billiards = std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json";
    std::string follow = temp("follow.exr"), stay = temp("stay.exr");
    ViewRun a = view(billiards + " --res 48x48 --spp 4 --frames 4 --screenshot " + follow + " --input " +
                     script("scrub.txt", "0 set frame 100\n"));
    ASSERT_EQ(a.status, 0) << a.out;
    ViewRun b = view(billiards + " --res 48x48 --spp 4 --frames 4 --screenshot " + stay + " --input " +
                     script("scrub_stay.txt", "0 set follow 0\n0 set frame 100\n"));
    ASSERT_EQ(b.status, 0) << b.out;
    Scene scene = loadScene(billiards);
    scene.setFrame(0.0f);
    Renderer r(scene);
    r.setFrame(100.0f);
    RenderSettings rs;
    rs.width = rs.height = 48;
    rs.spp = 16;
    Image ref = r.render(rs);
    double peak = 0;
    for (const glm::vec3& p : ref.pixels)
        peak = std::max(peak, double(std::max(p.x, std::max(p.y, p.z))));
    EXPECT_LE(maxAbsDiff(readImage(follow), ref), 1e-5 * peak);
    EXPECT_GT(meanAbsDiff(readImage(stay), ref), 0.05 * meanValue(ref));
}
