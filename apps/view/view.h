#pragma once
// drt-view's shared pieces: its options, the controls the panel and the events change, what the render
// thread publishes, scripted events and the camera moves.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <time.h>

#include "renderer/renderer.h"

namespace drt::view {

using Clock = std::chrono::steady_clock;

/// The display image's byte order, and the texture's: B, G, R, A with an unsized GL_RGBA texture is
/// the window's own format with Mesa (llvmpipe), so the upload is a copy and the blit to the window a
/// memcpy (0.04 ms for 512x512, against 0.5 ms for a sized GL_RGBA8 texture of R, G, B, A bytes).
constexpr ByteOrder kTextureOrder = ByteOrder::Bgra;

/// The window's display transform at `exposure` (EV): the render threads' and the window's own
/// conversions must make the same bytes.
inline Display windowDisplay(float exposure) {
    return Display{exposure, ToneMap::Filmic, kTextureOrder};
}

struct Options {
    std::string scene;
    RenderSettings render;
    int perFrame = 1;       // samples per pass: 1, 4 or 16
    int accumulate = 0;     // target spp of a still view (0: 256, or frames x perFrame with --frames)
    int frames = 0;         // render this many passes of a still view, save --screenshot, exit
    std::string screenshot; // with --frames: where to save what the window shows
    std::string capture;    // with --frames: the whole window, panel included (PNG)
    std::string input;      // scripted events
    bool bench = false;
    int benchRounds = 5;
    std::string mode = "packet";
    /// The spp a still view converges to without --frames (--accumulate, or 256).
    int stillSpp() const { return accumulate > 0 ? accumulate : 256; }
};

/// Everything the panel and the events change; the render thread applies a copy when `generation` moves.
struct Controls {
    CameraDesc camera;
    float lightSize = -1.0f; // -1: as loaded
    float phongExp = -1.0f;  // -1: as loaded
    int perFrame = 1;
    bool naive = false;
    bool volumes = true;
    std::string sampler = "coop-sudoku", tiling = "sudoku16";
    float frame = 0.0f;
    SkyDesc sky; // the analytic sky, when the scene has one
    uint64_t generation = 0;
};

/// CPU seconds used so far by the calling thread (CLOCK_THREAD_CPUTIME_ID) or by every thread of the
/// process, the GL driver's included (CLOCK_PROCESS_CPUTIME_ID).
inline double cpuSeconds(clockid_t clock) {
    timespec t{};
    clock_gettime(clock, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
inline double threadCpuSeconds() {
    return cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
}
inline double processCpuSeconds() {
    return cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
}

/// What the render thread publishes after each pass.
struct Published {
    Image image;                     // the mean so far (linear)
    std::vector<unsigned char> rgba; // and through the display transform at `exposure` (RGBA8)
    float exposure = 0.0f;
    int samples = 0, target = 0;
    RenderStats stats; // of the last pass
    double passSeconds = 0.0;
    uint64_t generation = 0;      // of the controls it was rendered with
    uint64_t passes = 0;          // passes completed since start (scripted events count these)
    Clock::time_point finishedAt; // when the pass was done (--bench times passes by these)
};

/// One scripted event: at pass count `frame`, an action with arguments.
struct Event {
    uint64_t frame;
    std::string action;
    std::vector<std::string> args;
};

/// The window thread's state between frames: exposure, playback, the panel, the camera path, the mouse.
struct ViewState {
    float exposure = 0.0f, textureExposure = 0.0f; // the panel's, and the shown texture's
    bool playing = false, spaceWasDown = false, pWasDown = false, tabWasDown = false;
    // The panel shows the statistics, and the controls under a header that starts closed: open, the
    // panel covers most of a 512x512 image, and with software GL drawing it costs ~3 ms a frame.
    bool showPanel = true;
    int openControls = -1; // a scripted request to open (1) or close (0) the controls' header
    // Playing or scrubbing moves the camera along the scene's camera path (with the panel's lens)
    // until the user orbits or flies, which takes the camera over.
    bool hasPath = false, followPath = false;
    double lastX = 0, lastY = 0;
    bool dragging = false, dragged = false;
    double fps = 0.0;
    Clock::time_point fpsStart = Clock::now();
    int fpsFrames = 0;
};

/// The scripted events of an --input file, checked (one error naming the file and line).
std::vector<Event> readEvents(const std::string& path);

/// Orbit about the target (left drag) and fly (WASD, Q/E down/up; right drag turns).
void orbit(CameraDesc& c, float dx, float dy);
void fly(CameraDesc& c, glm::vec3 move, float dx, float dy);

/// Writes what the window shows (tone-mapped at `exposure`) and says so on stdout.
void saveScreenshot(const Image& img, const std::string& path, float exposure);

} // namespace drt::view
