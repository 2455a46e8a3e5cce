// drt-view: the interactive window. A render thread owns the Renderer and accumulates passes
// (progressive: still views converge to drt-render at the accumulated spp); the window thread
// handles events, the ImGui panel and shows the latest image, so rendering never blocks input.
// The pieces live in apps/view/: the render loop, the window, the panel and input, the bench.
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/options.h"
#include "apps/view/input.h"
#include "apps/view/render_loop.h"
#include "apps/view/view_bench.h"
#include "apps/view/window.h"
#include "common/error.h"

namespace {

using namespace drt::view;

/// The window's loop: show the newest pass, run the scripted events, follow the mouse, keys and
/// panel, hand changed controls to the render thread; --frames and --bench end it.
void runViewer(const Options& o) {
    drt::Scene scene = drt::loadScene(o.scene);
    for (const std::string& w : scene.warnings)
        std::fprintf(stderr, "drt-view: warning: %s\n", w.c_str());
    if (scene.animation.frames > 0) scene.setFrame(0.0f);
    std::vector<Event> events = o.input.empty() ? std::vector<Event>{} : readEvents(o.input);
    std::unique_ptr<ViewBench> bench = o.bench ? std::make_unique<ViewBench>(scene, o) : nullptr;
    Window window(o.render.width, o.render.height, o.scene, o.frames > 0 || o.bench);
    RenderLoop loop(scene, o);
    Published shown;
    uint64_t seen = 0;
    ViewState v;
    v.exposure = v.textureExposure = scene.camera.exposure;
    v.hasPath = v.followPath = !scene.camera.path.empty();
    size_t nextEvent = 0;
    while (!window.shouldClose()) {
        // Sleep until input or a new pass arrives (the render thread posts an event), so the window
        // takes no CPU from rendering while nothing changes.
        glfwWaitEventsTimeout(0.25);
        Controls c = loop.controls();
        bool changed = false;
        // The newest pass (or the shown one at a new exposure), as a texture.
        bool fresh = loop.latest(shown, seen);
        if (fresh) {
            std::string err = loop.error();
            if (!err.empty()) throw drt::Error("drt-view", err);
            if (bench) bench->onPass(shown);
        }
        if ((fresh || v.exposure != v.textureExposure) && shown.image.width > 0) {
            window.upload(shown, v.exposure);
            v.textureExposure = v.exposure;
        }
        // Scripted events fire at pass counts (frame 0: at once, while the first pass renders).
        while (nextEvent < events.size() && events[nextEvent].frame <= shown.passes)
            changed |= applyEvent(events[nextEvent++], o.input, v, c, loop, window, shown);
        // --frames: done once the script has run and the still view has its passes (checked every
        // turn: the last events may fire after the last pass arrived).
        if (o.frames > 0 && !changed && nextEvent >= events.size() &&
            shown.samples >= o.frames * c.perFrame && v.exposure == v.textureExposure &&
            loop.settled(shown.generation) && !window.shouldClose()) {
            if (!o.screenshot.empty()) saveScreenshot(shown.image, o.screenshot, v.exposure);
            window.close();
        }
        if (bench && bench->endPhaseIfDue(loop)) window.close();
        int fbw, fbh, ww, wh;
        window.beginFrame(fbw, fbh, ww, wh);
        changed |= handleMouse(window.glfw(), ww, wh, o.render.width, o.render.height, v, c, loop);
        changed |= handleKeys(window.glfw(), v, c, loop, shown);
        if (v.playing) {
            c.frame += 1.0f;
            if (c.frame >= float(loop.scene().animation.frames)) c.frame = 0.0f;
            changed = true;
        }
        if (v.showPanel) changed |= drawPanel(v, c, loop, shown);
        if (changed && v.followPath) {
            // The path's pose at the frame, the panel's lens (aperture, focus) kept.
            drt::CameraDesc posed = drt::cameraAt(scene.camera, c.frame);
            c.camera.position = posed.position;
            c.camera.target = posed.target;
            c.camera.up = posed.up;
            c.camera.fovY = posed.fovY;
        }
        if (changed) loop.set(c);
        window.endFrame(fbw, fbh, o.capture);
        ++v.fpsFrames;
        double since = std::chrono::duration<double>(Clock::now() - v.fpsStart).count();
        if (since > 0.5) v.fps = v.fpsFrames / since, v.fpsFrames = 0, v.fpsStart = Clock::now();
    }
    loop.stop(); // waits for the pass in flight
    if (bench) bench->report(o);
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
        runViewer(o);
        return 0;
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
