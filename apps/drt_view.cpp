// drt-view: the interactive window. A render thread owns the Renderer and accumulates passes
// (progressive: still views converge to drt-render at the accumulated spp); the window thread
// handles events, the ImGui panel and shows the latest image, so rendering never blocks input.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <time.h>

#define GL_SILENCE_DEPRECATION
#define GL_GLEXT_PROTOTYPES // glBlitFramebuffer and the framebuffer calls (OpenGL 3.0 core)
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <CLI/CLI.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "apps/options.h"
#include "common/error.h"
#include "renderer/renderer.h"

namespace {

using Clock = std::chrono::steady_clock;

/// The display image's byte order, and the texture's: B, G, R, A with an unsized GL_RGBA texture is
/// the window's own format with Mesa (llvmpipe), so the upload is a copy and the blit to the window a
/// memcpy (0.04 ms for 512x512, against 0.5 ms for a sized GL_RGBA8 texture of R, G, B, A bytes).
constexpr drt::ByteOrder kTextureOrder = drt::ByteOrder::Bgra;

/// The window's display transform at `exposure` (EV): the render threads' and the window's own
/// conversions must make the same bytes.
drt::Display windowDisplay(float exposure) {
    return drt::Display{exposure, drt::ToneMap::Filmic, kTextureOrder};
}

struct Options {
    std::string scene;
    drt::RenderSettings render;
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
    drt::CameraDesc camera;
    float lightSize = -1.0f; // -1: as loaded
    float phongExp = -1.0f;  // -1: as loaded
    int perFrame = 1;
    bool naive = false;
    bool volumes = true;
    std::string sampler = "coop-sudoku", tiling = "sudoku16";
    float frame = 0.0f;
    drt::SkyDesc sky; // the analytic sky, when the scene has one
    uint64_t generation = 0;
};

/// CPU seconds used so far by the calling thread (CLOCK_THREAD_CPUTIME_ID) or by every thread of the
/// process, the GL driver's included (CLOCK_PROCESS_CPUTIME_ID).
double cpuSeconds(clockid_t clock) {
    timespec t{};
    clock_gettime(clock, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
double threadCpuSeconds() {
    return cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
}
double processCpuSeconds() {
    return cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
}

/// What the render thread publishes after each pass.
struct Published {
    drt::Image image;                // the mean so far (linear)
    std::vector<unsigned char> rgba; // and through the display transform at `exposure` (RGBA8)
    float exposure = 0.0f;
    int samples = 0, target = 0;
    drt::RenderStats stats; // of the last pass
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

std::vector<Event> readEvents(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw drt::Error(path, "cannot open the input script");
    std::vector<Event> events;
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        Event e;
        long long frame;
        if (!(ls >> frame >> e.action) || frame < 0)
            throw drt::Error(path, "line " + std::to_string(lineNo) + ": expected \"FRAME ACTION [ARGS]\"");
        e.frame = uint64_t(frame);
        for (std::string a; ls >> a;)
            e.args.push_back(a);
        static const std::map<std::string, size_t> arity = {{"click", 2}, {"drag", 2},       {"key", 1},
                                                            {"set", 2},   {"screenshot", 1}, {"close", 0}};
        auto it = arity.find(e.action);
        if (it == arity.end())
            throw drt::Error(path,
                             "line " + std::to_string(lineNo) + ": unknown action \"" + e.action + "\"");
        if (e.args.size() != it->second)
            throw drt::Error(path, "line " + std::to_string(lineNo) + ": " + e.action + " takes " +
                                       std::to_string(it->second) + " arguments");
        events.push_back(e);
    }
    return events;
}

/// The render thread's side: a Renderer, its progressive accumulation, and the controls it last applied.
class RenderLoop {
  public:
    RenderLoop(drt::Scene scene, const Options& o) : scene_(std::move(scene)), opt_(o) {
        renderer_ = std::make_unique<drt::Renderer>(scene_);
        controls_.camera = scene_.camera;
        controls_.perFrame = o.perFrame;
        controls_.naive = o.mode == "naive";
        controls_.sampler = o.render.sampler;
        controls_.tiling = o.render.tiling;
        controls_.frame = scene_.frame;
        controls_.sky = scene_.sky;
        applied_.sky = scene_.sky;
        exposure_ = scene_.camera.exposure;
        thread_ = std::thread([this] { run(); });
    }
    ~RenderLoop() { stop(); }

    void stop() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            quit_ = true;
        }
        wake_.notify_all();
        if (thread_.joinable()) thread_.join();
    }
    /// The controls to edit (call changed() after).
    Controls controls() {
        std::lock_guard<std::mutex> lock(mutex_);
        return controls_;
    }
    void set(const Controls& c) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            controls_ = c;
            controls_.generation = ++generation_;
        }
        wake_.notify_all();
    }
    /// Pauses rendering (returns once the pass in flight is done) or resumes it: --bench measures
    /// the same passes without the window between the window's phases.
    void pause(bool on) {
        std::unique_lock<std::mutex> lock(mutex_);
        paused_ = on;
        if (on)
            idle_.wait(lock, [&] { return !busy_; });
        else
            wake_.notify_all();
    }
    /// Asks for the depth under a film position; answered after the next pass (focusAnswer).
    void requestFocus(glm::vec2 film) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            focusRequest_ = film;
            hasFocusRequest_ = true;
        }
        wake_.notify_all();
    }
    /// True when no focus request waits and the controls are still those of generation `g` (a
    /// pass of generation g shows the view as it now stands).
    bool settled(uint64_t g) {
        std::lock_guard<std::mutex> lock(mutex_);
        return !hasFocusRequest_ && controls_.generation == g;
    }
    bool latest(Published& out, uint64_t& seen) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (published_.passes == seen) return false;
        seen = published_.passes;
        std::swap(out, published_); // the shown pass's buffers go back to the render thread for reuse
        published_.passes = seen;
        return true;
    }
    const drt::Scene& scene() const { return scene_; }
    /// The exposure the next passes' display images are made with (the panel's).
    void setExposure(float ev) { exposure_.store(ev, std::memory_order_relaxed); }
    std::string error() {
        std::lock_guard<std::mutex> lock(mutex_);
        return error_;
    }

  private:
    void apply(const Controls& c) {
        // Light size changes the emitters' geometry and the sky its sun: rebuild; everything else
        // is applied in place.
        bool skyChanged = scene_.hasSky && (c.sky.sunDirection != applied_.sky.sunDirection ||
                                            c.sky.turbidity != applied_.sky.turbidity ||
                                            c.sky.pollution != applied_.sky.pollution);
        if ((c.lightSize != applied_.lightSize && c.lightSize >= 0.0f) || skyChanged) {
            drt::Scene s = scene_;
            if (skyChanged) {
                s.sky = c.sky;
                drt::applySky(s);
            }
            if (c.lightSize >= 0.0f)
                for (drt::Light& l : s.lights)
                    l.size = glm::vec2(c.lightSize);
            s.camera = c.camera;
            renderer_ = std::make_unique<drt::Renderer>(std::move(s));
            renderer_->setFrame(c.frame);
        }
        if (c.frame != applied_.frame) renderer_->setFrame(c.frame);
        renderer_->camera() = c.camera;
        if (c.phongExp > 0.0f && c.phongExp != applied_.phongExp)
            for (drt::Material& m : renderer_->materials())
                if (m.reflects()) m.glossExponent = c.phongExp;
        drt::RenderSettings rs = opt_.render;
        rs.mode = c.naive ? drt::RenderMode::Naive : drt::RenderMode::Packet;
        rs.volumes = c.volumes;
        rs.sampler = c.sampler;
        rs.tiling = c.tiling;
        int target = opt_.stillSpp();
        if (opt_.frames > 0 && opt_.accumulate == 0) target = opt_.frames * c.perFrame;
        progressive_ = std::make_unique<drt::Progressive>(rs, c.perFrame, std::max(target, c.perFrame));
        applied_ = c;
    }

    void run() {
        try {
            for (;;) {
                Controls c;
                {
                    std::unique_lock<std::mutex> lock(mutex_);
                    // Sleep while the view has converged and nothing changed (--bench: never converged).
                    wake_.wait(lock, [&] {
                        return quit_ ||
                               (!paused_ && (controls_.generation != applied_.generation || !progressive_ ||
                                             !progressive_->finished() || opt_.bench || hasFocusRequest_));
                    });
                    if (quit_) return;
                    c = controls_;
                    busy_ = true;
                }
                struct Idle { // marks the loop idle again however this turn ends
                    RenderLoop& loop;
                    ~Idle() {
                        std::lock_guard<std::mutex> lock(loop.mutex_);
                        loop.busy_ = false;
                        loop.idle_.notify_all();
                    }
                } idle{*this};
                if (!progressive_ || c.generation != applied_.generation) apply(c);
                if (hasFocusRequest_) {
                    glm::vec2 film;
                    {
                        std::lock_guard<std::mutex> lock(mutex_);
                        film = focusRequest_;
                        hasFocusRequest_ = false;
                    }
                    float depth = renderer_->depthAt(film, opt_.render.width, opt_.render.height);
                    std::lock_guard<std::mutex> lock(mutex_);
                    focusDepth_ = depth;
                    if (depth > 0.0f) {
                        controls_.camera.focusDistance = depth;
                        controls_.generation = ++generation_;
                        std::printf("drt-view: focus distance %.6g (pixel %.0f,%.0f)\n", double(depth),
                                    double(film.x), double(film.y));
                        std::fflush(stdout);
                    }
                    continue;
                }
                // --bench keeps rendering: a converged view starts again, as a user's moving view does
                // (so the passes stay within the sampler's tables, as they do for a user).
                if (progressive_->finished() && opt_.bench) progressive_->restart();
                if (progressive_->finished()) continue;
                drt::RenderStats st;
                auto t0 = Clock::now();
                // The mean and its display image go straight into the recycled buffers published next
                // (written on the render threads as each tile ends: no copy, no allocation per pass, and
                // no pass over the image on the window thread).
                next_.exposure = exposure_.load(std::memory_order_relaxed);
                progressive_->pass(*renderer_, next_.image, next_.rgba, windowDisplay(next_.exposure), &st);
                double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
                next_.samples = progressive_->samples();
                next_.target = progressive_->target();
                next_.stats = st;
                next_.passSeconds = seconds;
                next_.generation = applied_.generation;
                next_.finishedAt = Clock::now();
                std::lock_guard<std::mutex> lock(mutex_);
                next_.passes = published_.passes + 1;
                std::swap(next_, published_);
                glfwPostEmptyEvent(); // wakes the window thread to show it
            }
        } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(mutex_);
            error_ = e.what();
            published_.passes += 1;
        }
    }

    drt::Scene scene_;
    Options opt_;
    std::unique_ptr<drt::Renderer> renderer_;
    std::unique_ptr<drt::Progressive> progressive_;
    std::mutex mutex_;
    std::condition_variable wake_, idle_;
    Controls controls_, applied_;
    uint64_t generation_ = 0;
    bool quit_ = false, hasFocusRequest_ = false, paused_ = false, busy_ = false;
    glm::vec2 focusRequest_{0.0f};
    float focusDepth_ = -1.0f;
    Published published_, next_; // the newest pass, and the buffer the next one is copied into
    std::atomic<float> exposure_{0.0f};
    std::string error_;
    std::thread thread_;
};

/// Orbit about the target (left drag) and fly (WASD, Q/E down/up; right drag turns).
void orbit(drt::CameraDesc& c, float dx, float dy) {
    glm::vec3 offset = c.position - c.target;
    glm::vec3 up = glm::normalize(c.up);
    glm::mat4 yaw = glm::rotate(glm::mat4(1.0f), -dx * 0.01f, up);
    offset = glm::vec3(yaw * glm::vec4(offset, 0.0f));
    glm::vec3 right = glm::normalize(glm::cross(offset, up));
    glm::vec3 pitched = glm::vec3(glm::rotate(glm::mat4(1.0f), -dy * 0.01f, right) * glm::vec4(offset, 0.0f));
    if (std::abs(glm::dot(glm::normalize(pitched), up)) < 0.98f) offset = pitched;
    c.position = c.target + offset;
}

void fly(drt::CameraDesc& c, glm::vec3 move, float dx, float dy) {
    glm::vec3 fwd = glm::normalize(c.target - c.position), up = glm::normalize(c.up);
    glm::vec3 right = glm::normalize(glm::cross(fwd, up));
    float dist = glm::length(c.target - c.position);
    float speed = 0.02f * dist;
    glm::vec3 d = right * move.x + up * move.y + fwd * move.z;
    c.position += d * speed;
    c.target += d * speed;
    if (dx != 0.0f || dy != 0.0f) {
        glm::vec3 f = glm::vec3(glm::rotate(glm::mat4(1.0f), -dx * 0.005f, up) * glm::vec4(fwd, 0.0f));
        glm::vec3 r2 = glm::normalize(glm::cross(f, up));
        glm::vec3 g = glm::vec3(glm::rotate(glm::mat4(1.0f), -dy * 0.005f, r2) * glm::vec4(f, 0.0f));
        if (std::abs(glm::dot(g, up)) < 0.98f) f = g;
        c.target = c.position + f * dist;
    }
}

void saveScreenshot(const drt::Image& img, const std::string& path, float exposure) {
    drt::writeImage(img, path, drt::Display{exposure, drt::ToneMap::Filmic});
    std::printf("drt-view: saved %s\n", path.c_str());
    std::fflush(stdout);
}

int runViewer(const Options& o) {
    drt::Scene scene = drt::loadScene(o.scene);
    for (const std::string& w : scene.warnings)
        std::fprintf(stderr, "drt-view: warning: %s\n", w.c_str());
    if (scene.animation.frames > 0) scene.setFrame(0.0f);
    std::vector<Event> events = o.input.empty() ? std::vector<Event>{} : readEvents(o.input);

    // --bench: the same passes without the window (the baseline of its overhead), in phases of
    // one second alternating with the window's, so that the machine's changes of pace hit both alike.
    std::unique_ptr<drt::Renderer> aloneRenderer;
    std::unique_ptr<drt::Progressive> alone;
    drt::Image aloneMean;
    if (o.bench) {
        aloneRenderer = std::make_unique<drt::Renderer>(scene);
        drt::RenderSettings rs = o.render;
        rs.mode = o.mode == "naive" ? drt::RenderMode::Naive : drt::RenderMode::Packet;
        alone = std::make_unique<drt::Progressive>(rs, o.perFrame, o.stillSpp());
        alone->pass(*aloneRenderer, aloneMean); // warm-up
    }
    constexpr double kBenchPhase = 1.0;
    const int benchRounds = o.benchRounds;
    glfwSetErrorCallback(
        [](int code, const char* msg) { std::fprintf(stderr, "drt-view: GLFW error %d: %s\n", code, msg); });
    if (!glfwInit())
        throw drt::Error("drt-view", "cannot initialise GLFW (is there a display? try xvfb-run)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWwindow* window =
        glfwCreateWindow(o.render.width, o.render.height, ("drt-view: " + o.scene).c_str(), nullptr, nullptr);
    if (!window) {
        glfwTerminate();
        throw drt::Error("drt-view", "cannot open a window with OpenGL 3.3 core");
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(o.frames > 0 || o.bench ? 0 : 1);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");

    GLuint texture = 0, imageFramebuffer = 0; // the shown pass, and a framebuffer to blit it from
    glGenTextures(1, &texture);
    glGenFramebuffers(1, &imageFramebuffer);
    glBindTexture(GL_TEXTURE_2D, texture);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);

    int status = 0;
    {
        Options ro = o;
        RenderLoop loop(scene, ro);
        Published shown;
        uint64_t seen = 0;
        std::vector<unsigned char> rgba;
        int textureWidth = 0, textureHeight = 0;
        float exposure = scene.camera.exposure, textureExposure = exposure;
        bool playing = false, spaceWasDown = false, pWasDown = false, tabWasDown = false;
        // The panel shows the statistics, and the controls under a header that starts closed: open, the
        // panel covers most of a 512x512 image, and with software GL drawing it costs ~3 ms a frame.
        bool showPanel = true;
        int openControls = -1; // a scripted request to open (1) or close (0) the controls' header
        // Playing or scrubbing moves the camera along the scene's camera path (with the panel's lens)
        // until the user orbits or flies, which takes the camera over.
        const bool hasPath = !scene.camera.path.empty();
        bool followPath = hasPath;
        size_t nextEvent = 0;
        double lastX = 0, lastY = 0;
        bool dragging = false, dragged = false;
        int uiFrames = 0;
        double fps = 0.0;
        auto fpsStart = Clock::now();
        int fpsFrames = 0;
        // --bench: a phase is timed from the first pass done inside it to the last one the window
        // received, by the passes' own times (a pass finished before the phase began, or while the
        // phase was ending, counts in none), and the CPU clocks are read as those passes arrive.
        uint64_t windowPasses = 0, alonePasses = 0;
        struct PhaseMark {
            uint64_t passes = 0;
            Clock::time_point at;
            double threadCpu = 0.0, processCpu = 0.0;
        };
        bool phaseHasFirst = false;
        PhaseMark phaseFirst, phaseLast;
        double windowSeconds = 0.0, aloneSeconds = 0.0;
        int benchRound = 0;
        auto phaseStart = Clock::now();
        double windowCpu = 0.0; // this (the window's) thread, in window phases
        double windowProcessCpu = 0.0, aloneProcessCpu = 0.0;
        std::vector<double> roundOverheads;

        while (!glfwWindowShouldClose(window)) {
            // Sleep until input or a new pass arrives (the render thread posts an event), so the
            // window takes no CPU from rendering while nothing changes.
            glfwWaitEventsTimeout(0.25);
            Controls c = loop.controls();
            bool changed = false;
            // The newest pass (or the shown one at a new exposure), as an RGBA8 texture through the
            // display transform.
            bool fresh = loop.latest(shown, seen);
            if (fresh) {
                std::string err = loop.error();
                if (!err.empty()) throw drt::Error("drt-view", err);
                if (o.bench && shown.finishedAt > phaseStart) {
                    PhaseMark m{shown.passes, shown.finishedAt, threadCpuSeconds(), processCpuSeconds()};
                    if (!phaseHasFirst) phaseFirst = m, phaseHasFirst = true;
                    phaseLast = m;
                }
            }
            if ((fresh || exposure != textureExposure) && shown.image.width > 0) {
                const drt::Image& img = shown.image;
                // The render threads' display image, unless the exposure moved since the pass began.
                const std::vector<unsigned char>* shownRgba = &shown.rgba;
                if (shown.exposure != exposure || shown.rgba.size() != img.pixels.size() * 4) {
                    drt::toRgba8(img, windowDisplay(exposure), rgba);
                    shownRgba = &rgba;
                }
                glBindTexture(GL_TEXTURE_2D, texture);
                glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
                if (img.width != textureWidth || img.height != textureHeight) {
                    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, img.width, img.height, 0, GL_BGRA,
                                 GL_UNSIGNED_BYTE, shownRgba->data());
                    textureWidth = img.width, textureHeight = img.height;
                    glBindFramebuffer(GL_READ_FRAMEBUFFER, imageFramebuffer);
                    glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture,
                                           0);
                    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
                } else {
                    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, img.width, img.height, GL_BGRA, GL_UNSIGNED_BYTE,
                                    shownRgba->data());
                }
                textureExposure = exposure;
            }
            // Scripted events fire at pass counts (frame 0: at once, while the first pass renders).
            while (nextEvent < events.size() && events[nextEvent].frame <= shown.passes) {
                const Event& e = events[nextEvent++];
                if (e.action == "close")
                    glfwSetWindowShouldClose(window, GLFW_TRUE);
                else if (e.action == "screenshot" && shown.image.width > 0)
                    saveScreenshot(shown.image, e.args[0], exposure);
                else if (e.action == "click")
                    loop.requestFocus({std::stof(e.args[0]) + 0.5f, std::stof(e.args[1]) + 0.5f});
                else if (e.action == "drag")
                    orbit(c.camera, std::stof(e.args[0]), std::stof(e.args[1])), changed = true,
                                                                                 followPath = false;
                else if (e.action == "key") {
                    char k = e.args[0][0];
                    glm::vec3 mv(k == 'd' ? 1.0f : (k == 'a' ? -1.0f : 0.0f),
                                 k == 'e' ? 1.0f : (k == 'q' ? -1.0f : 0.0f),
                                 k == 'w' ? 1.0f : (k == 's' ? -1.0f : 0.0f));
                    fly(c.camera, mv, 0.0f, 0.0f);
                    changed = true;
                    followPath = false;
                } else if (e.action == "set") {
                    const std::string& what = e.args[0];
                    float v = std::stof(e.args[1]);
                    if (what == "panel" || what == "controls" ||
                        what == "exposure") { // the window's own state: not a render change
                        if (what == "panel")
                            showPanel = v != 0.0f;
                        else if (what == "controls")
                            openControls = v != 0.0f;
                        else
                            exposure = v, loop.setExposure(v);
                        continue;
                    }
                    if (what == "aperture")
                        c.camera.aperture = v;
                    else if (what == "focus")
                        c.camera.focusDistance = v;
                    else if (what == "light_size")
                        c.lightSize = v;
                    else if (what == "phong_exp")
                        c.phongExp = v;
                    else if (what == "shutter")
                        c.camera.shutterClose = std::min(1.0f, c.camera.shutterOpen + v);
                    else if (what == "spp")
                        c.perFrame = int(v);
                    else if (what == "frame")
                        c.frame = v;
                    else if (what == "follow")
                        followPath = hasPath && v != 0.0f;
                    else if (what == "naive")
                        c.naive = v != 0.0f;
                    else if (what == "volumes")
                        c.volumes = v != 0.0f;
                    else
                        throw drt::Error(o.input, "set: unknown control \"" + what + "\"");
                    changed = true;
                }
            }
            // --frames: done once the script has run and the still view has its passes (checked every turn:
            // the last events may fire after the last pass arrived).
            if (o.frames > 0 && !changed && nextEvent >= events.size() &&
                shown.samples >= o.frames * c.perFrame && exposure == textureExposure &&
                loop.settled(shown.generation) && !glfwWindowShouldClose(window)) {
                if (!o.screenshot.empty()) saveScreenshot(shown.image, o.screenshot, exposure);
                glfwSetWindowShouldClose(window, GLFW_TRUE);
            }
            if (o.bench && std::chrono::duration<double>(Clock::now() - phaseStart).count() > kBenchPhase) {
                // End of a window phase: its shown passes, then a phase of passes without the window.
                uint64_t wp = phaseHasFirst ? phaseLast.passes - phaseFirst.passes : 0, ap = 0;
                double ws =
                    phaseHasFirst ? std::chrono::duration<double>(phaseLast.at - phaseFirst.at).count() : 0.0;
                windowSeconds += ws;
                windowPasses += wp;
                if (wp > 0) {
                    windowCpu += phaseLast.threadCpu - phaseFirst.threadCpu;
                    windowProcessCpu += phaseLast.processCpu - phaseFirst.processCpu;
                }
                loop.pause(true); // after the pass in flight: its CPU is in neither phase
                // The first pass alone is not timed (as the window phase's first), the rest are.
                if (alone->finished()) alone->restart();
                alone->pass(*aloneRenderer, aloneMean);
                double aloneCpu0 = processCpuSeconds();
                auto t0 = Clock::now();
                while (std::chrono::duration<double>(Clock::now() - t0).count() < kBenchPhase) {
                    if (alone->finished()) alone->restart(); // as the window's view does under --bench
                    alone->pass(*aloneRenderer, aloneMean), ++ap;
                }
                double as = std::chrono::duration<double>(Clock::now() - t0).count();
                aloneProcessCpu += processCpuSeconds() - aloneCpu0;
                alonePasses += ap;
                aloneSeconds += as;
                // This round's overhead, from its two adjacent phases.
                if (wp > 0 && ap > 0)
                    roundOverheads.push_back(100.0 * ((double(ap) / as) / (double(wp) / ws) - 1.0));
                if (++benchRound == benchRounds) glfwSetWindowShouldClose(window, GLFW_TRUE);
                phaseStart = Clock::now();
                phaseHasFirst = false;
                loop.pause(false);
            }

            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            ImGuiIO& io = ImGui::GetIO();
            int fbw, fbh;
            glfwGetFramebufferSize(window, &fbw, &fbh);
            int ww, wh;
            glfwGetWindowSize(window, &ww, &wh);
            // Mouse: left drag orbits, a left click focuses on the surface under the cursor, right drag
            // flies.
            if (!io.WantCaptureMouse && ww > 0 && wh > 0) {
                double x, y;
                glfwGetCursorPos(window, &x, &y);
                bool left = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
                bool right = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
                if ((left || right) && !dragging) dragging = true, dragged = false, lastX = x, lastY = y;
                if (dragging && (left || right) && (x != lastX || y != lastY)) {
                    if (left)
                        orbit(c.camera, float(x - lastX), float(y - lastY));
                    else
                        fly(c.camera, glm::vec3(0.0f), float(x - lastX), float(y - lastY));
                    dragged = true;
                    changed = true;
                    followPath = false;
                    lastX = x, lastY = y;
                }
                if (dragging && !left && !right) {
                    if (!dragged)
                        loop.requestFocus({float(x) * float(o.render.width) / float(ww),
                                           float(y) * float(o.render.height) / float(wh)});
                    dragging = false;
                }
            }
            if (!io.WantCaptureKeyboard) {
                glm::vec3 mv(0.0f);
                if (glfwGetKey(window, GLFW_KEY_W) == GLFW_PRESS) mv.z += 1.0f;
                if (glfwGetKey(window, GLFW_KEY_S) == GLFW_PRESS) mv.z -= 1.0f;
                if (glfwGetKey(window, GLFW_KEY_D) == GLFW_PRESS) mv.x += 1.0f;
                if (glfwGetKey(window, GLFW_KEY_A) == GLFW_PRESS) mv.x -= 1.0f;
                if (glfwGetKey(window, GLFW_KEY_E) == GLFW_PRESS) mv.y += 1.0f;
                if (glfwGetKey(window, GLFW_KEY_Q) == GLFW_PRESS) mv.y -= 1.0f;
                if (mv != glm::vec3(0.0f)) fly(c.camera, mv, 0.0f, 0.0f), changed = true, followPath = false;
                // Edges of the space, P and Escape keys.
                bool space = glfwGetKey(window, GLFW_KEY_SPACE) == GLFW_PRESS,
                     p = glfwGetKey(window, GLFW_KEY_P) == GLFW_PRESS;
                if (space && !spaceWasDown && loop.scene().animation.frames > 0) playing = !playing;
                if (p && !pWasDown) saveScreenshot(shown.image, "drt-view.png", exposure);
                spaceWasDown = space;
                pWasDown = p;
                bool tab = glfwGetKey(window, GLFW_KEY_TAB) == GLFW_PRESS;
                if (tab && !tabWasDown) showPanel = !showPanel;
                tabWasDown = tab;
                if (glfwGetKey(window, GLFW_KEY_ESCAPE) == GLFW_PRESS)
                    glfwSetWindowShouldClose(window, GLFW_TRUE);
            }
            if (playing) {
                c.frame += 1.0f;
                if (c.frame >= float(loop.scene().animation.frames)) c.frame = 0.0f;
                changed = true;
            }

            // The panel (Tab hides it): statistics, then the controls under their header.
            if (showPanel) {
                ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
                ImGui::SetNextWindowBgAlpha(0.75f);
                ImGui::Begin("drt", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
                const drt::RenderStats& st = shown.stats;
                double rays = double(st.totalRays());
                ImGui::Text("%.1f fps, %.1f Mrays/s, %d / %d spp", double(fps),
                            shown.passSeconds > 0 ? rays / shown.passSeconds * 1e-6 : 0.0, shown.samples,
                            shown.target);
                for (int t = 0; t < drt::kRayTypeCount; ++t)
                    ImGui::Text("%-10s %9llu rays %5.2f lanes", drt::rayTypeName(drt::RayType(t)),
                                (unsigned long long)st.rays[size_t(t)],
                                st.packets[size_t(t)]
                                    ? double(st.activeLanes[size_t(t)]) / double(st.packets[size_t(t)])
                                    : 0.0);
                if (openControls >= 0) ImGui::SetNextItemOpen(openControls == 1), openControls = -1;
                if (ImGui::CollapsingHeader("controls")) {
                    ImGui::PushItemWidth(160.0f);
                    float sceneSize = std::max(1e-3f, glm::length(c.camera.target - c.camera.position));
                    changed |=
                        ImGui::SliderFloat("aperture", &c.camera.aperture, 0.0f, 0.2f * sceneSize, "%.4f");
                    changed |= ImGui::SliderFloat("focus", &c.camera.focusDistance, 1e-3f * sceneSize,
                                                  4.0f * sceneSize, "%.3f");
                    float size = c.lightSize >= 0.0f
                                     ? c.lightSize
                                     : (loop.scene().lights.empty() ? 0.0f : loop.scene().lights[0].size.x);
                    if (ImGui::SliderFloat("light size", &size, 0.0f, sceneSize, "%.3f"))
                        c.lightSize = size, changed = true;
                    float pe = c.phongExp > 0.0f ? c.phongExp : 256.0f;
                    if (ImGui::SliderFloat("phong exponent", &pe, 1.0f, 8192.0f, "%.0f",
                                           ImGuiSliderFlags_Logarithmic))
                        c.phongExp = pe, changed = true;
                    float shutter = c.camera.shutterClose - c.camera.shutterOpen;
                    if (ImGui::SliderFloat("shutter", &shutter, 0.0f, 1.0f))
                        c.camera.shutterClose = std::min(1.0f, c.camera.shutterOpen + shutter),
                        changed = true;
                    int sppIndex = c.perFrame >= 16 ? 2 : (c.perFrame >= 4 ? 1 : 0);
                    if (ImGui::Combo("spp per frame", &sppIndex,
                                     "1\0"
                                     "4\0"
                                     "16\0"))
                        c.perFrame = sppIndex == 0 ? 1 : (sppIndex == 1 ? 4 : 16), changed = true;
                    if (ImGui::BeginCombo("sampler", c.sampler.c_str())) {
                        for (const drt::SamplerInfo& s : drt::samplerRegistry())
                            if (ImGui::Selectable(s.name.c_str(), s.name == c.sampler))
                                c.sampler = s.name, changed = true;
                        ImGui::EndCombo();
                    }
                    bool sudoku = c.tiling == "sudoku16";
                    if (ImGui::Checkbox("sudoku16 tiling", &sudoku))
                        c.tiling = sudoku ? "sudoku16" : "regular4", changed = true;
                    changed |= ImGui::Checkbox("naive (one ray at a time)", &c.naive);
                    if (!loop.scene().volumes.empty()) changed |= ImGui::Checkbox("volumes", &c.volumes);
                    if (loop.scene().hasSky) {
                        // The sun by elevation and azimuth (degrees), turbidity and pollution.
                        glm::vec3 d = glm::normalize(c.sky.sunDirection);
                        float elevation = glm::degrees(std::asin(std::clamp(d.y, -1.0f, 1.0f)));
                        float azimuth = glm::degrees(std::atan2(d.z, d.x));
                        bool sun = ImGui::SliderFloat("sun elevation", &elevation, -10.0f, 90.0f);
                        sun |= ImGui::SliderFloat("sun azimuth", &azimuth, -180.0f, 180.0f);
                        if (sun) {
                            float e = glm::radians(elevation), a = glm::radians(azimuth);
                            c.sky.sunDirection = {std::cos(e) * std::cos(a), std::sin(e),
                                                  std::cos(e) * std::sin(a)};
                            changed = true;
                        }
                        changed |= ImGui::SliderFloat("turbidity", &c.sky.turbidity, 1.7f, 10.0f);
                        changed |= ImGui::SliderFloat("pollution", &c.sky.pollution, 0.0f, 1.0f);
                    }
                    if (ImGui::SliderFloat("exposure (EV)", &exposure, -10.0f, 10.0f))
                        loop.setExposure(exposure);
                    if (loop.scene().animation.frames > 0) {
                        if (ImGui::Button(playing ? "pause" : "play")) playing = !playing;
                        ImGui::SameLine();
                        int f = int(c.frame);
                        if (ImGui::SliderInt("frame", &f, 0, loop.scene().animation.frames - 1))
                            c.frame = float(f), changed = true;
                        if (hasPath) changed |= ImGui::Checkbox("follow camera path", &followPath);
                    }
                    if (ImGui::Button("screenshot")) {
                        saveScreenshot(shown.image, "drt-view.png", exposure);
                        drt::writeImage(shown.image, "drt-view.exr");
                    }
                    ImGui::PopItemWidth();
                    ImGui::TextUnformatted("drag: orbit, right drag: look, WASD/QE: fly");
                    ImGui::TextUnformatted("click: focus, space: play, P: screenshot");
                    ImGui::TextUnformatted("Tab: hide or show this panel");
                }
                ImGui::End();
            }
            if (changed && followPath) {
                // The path's pose at the frame, the panel's lens (aperture, focus) kept.
                drt::CameraDesc posed = drt::cameraAt(scene.camera, c.frame);
                c.camera.position = posed.position;
                c.camera.target = posed.target;
                c.camera.up = posed.up;
                c.camera.fovY = posed.fovY;
            }
            if (changed) loop.set(c);

            ImGui::Render();
            glViewport(0, 0, fbw, fbh);
            // The image fills the window, copied by a blit (no shading or blending: with software GL
            // a textured full-window quad was most of the window's cost), its first row at the top
            // (the window's own row order: with the texture's format, Mesa's blit is a copy); the
            // panel is drawn over it. A minimised window has no size: nothing to draw.
            if (fbw > 0 && fbh > 0 && textureWidth > 0) {
                glBindFramebuffer(GL_READ_FRAMEBUFFER, imageFramebuffer);
                glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
                glBlitFramebuffer(0, 0, textureWidth, textureHeight, 0, fbh, fbw, 0, GL_COLOR_BUFFER_BIT,
                                  GL_NEAREST);
                glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
            } else {
                glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
                glClear(GL_COLOR_BUFFER_BIT);
            }
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            if (!o.capture.empty() && glfwWindowShouldClose(window) && fbw > 0 && fbh > 0) {
                // The whole window as drawn (panel included), rows flipped to top-down.
                std::vector<unsigned char> px(size_t(fbw) * size_t(fbh) * 3);
                glPixelStorei(GL_PACK_ALIGNMENT, 1);
                glReadPixels(0, 0, fbw, fbh, GL_RGB, GL_UNSIGNED_BYTE, px.data());
                drt::Image win(fbw, fbh);
                for (int y = 0; y < fbh; ++y)
                    for (int x = 0; x < fbw; ++x)
                        for (int k = 0; k < 3; ++k) {
                            float v =
                                float(px[(size_t(fbh - 1 - y) * size_t(fbw) + size_t(x)) * 3 + size_t(k)]) /
                                255.0f;
                            win.at(x, y)[k] =
                                v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
                        }
                drt::writeImage(win, o.capture, drt::Display{0.0f, drt::ToneMap::Clamp});
            }
            glfwSwapBuffers(window);
            ++uiFrames;
            ++fpsFrames;
            double since = std::chrono::duration<double>(Clock::now() - fpsStart).count();
            if (since > 0.5) fps = fpsFrames / since, fpsFrames = 0, fpsStart = Clock::now();
        }
        loop.stop(); // waits for the pass in flight
        if (o.bench) {
            double shownFps = double(windowPasses) / std::max(windowSeconds, 1e-9);
            double aloneFps = double(alonePasses) / std::max(aloneSeconds, 1e-9);
            std::printf(
                "drt-view --bench: %s %dx%d, %d spp per frame: %.1f frames/s in the window, %.1f frames/s "
                "rendering alone (window overhead %.1f%%; %d alternating phases of %.0f s each)\n",
                o.scene.c_str(), o.render.width, o.render.height, o.perFrame, shownFps, aloneFps,
                shownFps > 0 ? 100.0 * (aloneFps / shownFps - 1.0) : 0.0, benchRounds, kBenchPhase);
            auto [lowest, highest] = std::minmax_element(roundOverheads.begin(), roundOverheads.end());
            bool rounds = !roundOverheads.empty();
            std::printf(
                "drt-view --bench: window overhead per round (adjacent phases) median %.1f%%, range %.1f%% "
                "to "
                "%.1f%%; the window thread's CPU %.2f ms per shown frame (display conversion, upload, panel, "
                "swap; the GL driver's own threads not included)\n",
                rounds ? drt::median(roundOverheads) : 0.0, rounds ? *lowest : 0.0, rounds ? *highest : 0.0,
                windowPasses > 0 ? 1e3 * windowCpu / double(windowPasses) : 0.0);
            // What the window costs in CPU, independent of how fast the machine runs at the moment: the
            // process's CPU per frame in the window phases less that per frame rendered alone.
            double windowPerFrame = windowPasses > 0 ? 1e3 * windowProcessCpu / double(windowPasses) : 0.0;
            double alonePerFrame = alonePasses > 0 ? 1e3 * aloneProcessCpu / double(alonePasses) : 0.0;
            std::printf("drt-view --bench: the process's CPU per frame %.2f ms in the window, %.2f ms alone: "
                        "the window "
                        "adds %.2f ms (%.1f%%; the GL driver's threads included, the X server not)\n",
                        windowPerFrame, alonePerFrame, windowPerFrame - alonePerFrame,
                        alonePerFrame > 0 ? 100.0 * (windowPerFrame / alonePerFrame - 1.0) : 0.0);
        }
        (void)uiFrames;
    }
    glDeleteFramebuffers(1, &imageFramebuffer);
    glDeleteTextures(1, &texture);
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return status;
}

} // namespace

int main(int argc, char** argv) {
    drt::stopIdleBlasThreads();
    Options o;
    o.render.width = 512;
    o.render.height = 512;
    CLI::App app{"drt-view: interactive distribution ray tracing in a window"};
    app.add_option("scene", o.scene, "Scene file (.json, .gltf, .glb)")->required()->check(CLI::ExistingFile);
    drt::addResolutionOption(app, o.render, "Window and image size WxH (default 512x512)");
    app.add_option("--spp", o.perFrame, "Samples per pixel per frame: 1 (default), 4 or 16")
        ->check(CLI::IsMember({1, 4, 16}));
    app.add_option("--accumulate", o.accumulate, "Samples per pixel a still view converges to (default 256)")
        ->check(CLI::Range(1, 65536));
    app.add_option("--threads", o.render.threads, "Render threads (default: all)")
        ->check(CLI::Range(1, 1024));
    app.add_option("--mode", o.mode, "packet or naive")->check(CLI::IsMember({"packet", "naive"}));
    app.add_option("--sampler", o.render.sampler, "Sample pattern (default coop-sudoku)");
    app.add_option("--frames", o.frames, "Render N frames of the still view, save --screenshot and exit")
        ->check(CLI::Range(1, 1000000));
    app.add_option("--screenshot", o.screenshot, "With --frames: save what the window shows (.png or .exr)");
    app.add_option("--capture-window", o.capture,
                   "With --frames: save the whole window, panel included (.png)");
    app.add_option("--input", o.input,
                   "Scripted events: lines \"FRAME ACTION ARGS\" (click X Y, drag DX DY, key K, set NAME V, "
                   "screenshot PATH, close)")
        ->check(CLI::ExistingFile);
    app.add_flag("--bench", o.bench,
                 "Print frames per second in the window and without it (alternating 1-s phases) and the "
                 "window's overhead");
    app.add_option("--bench-rounds", o.benchRounds,
                   "--bench: rounds of a window phase and a phase without it (default 5)")
        ->check(CLI::Range(1, 1000));
    try {
        app.parse(argc, argv);
        drt::findSampler(o.render.sampler);
        if (!o.screenshot.empty() && o.frames == 0) throw drt::Error("--screenshot", "needs --frames N");
        return runViewer(o);
    } catch (const CLI::ParseError& e) {
        return drt::reportParseError(app, e, "drt-view");
    } catch (const drt::Error& e) {
        std::fprintf(stderr, "drt-view: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "drt-view: %s\n", e.what());
        return 1;
    }
}
