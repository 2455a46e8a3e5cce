// drt-render: renders a scene (project JSON or glTF) to EXR/PNG, optionally with a JSON report.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "apps/options.h"
#include "renderer/renderer.h"
#include "sampling/error.h"

namespace {

struct Options {
    std::string scene;
    std::vector<std::string> outputs;
    std::string report;
    drt::SceneOverrides overrides;
    drt::RenderSettings render;
    std::string mode = "packet";
    std::string width = "auto";
    int frame = -1;
    std::string frames; // "A:B" batch range
    std::string toneMap = "filmic";
    bool resume = false;    // --frames: skip frames whose outputs exist and read back whole
};

/// Output path of frame f: printf-style "%d"/"%04d" in the name, or "_NNNN" before the extension.
std::string framePath(const std::string& pattern, int f) {
    if (pattern.find('%') != std::string::npos) {
        char buf[4096];
        std::snprintf(buf, sizeof buf, pattern.c_str(), f);
        return buf;
    }
    std::filesystem::path p(pattern);
    char num[32];
    std::snprintf(num, sizeof num, "_%04d", f);
    return (p.parent_path() / (p.stem().string() + num + p.extension().string())).string();
}

/// True when every output of frame f exists and reads back as a whole image of the render's size.
bool frameComplete(const Options& o, int f) {
    for (const std::string& out : o.outputs) {
        std::string path = framePath(out, f);
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) return false;
        try {
            drt::Image img = drt::readImage(path);
            if (img.width != o.render.width || img.height != o.render.height || !drt::allFinite(img)) return false;
        } catch (const drt::Error&) {
            return false;
        }
    }
    return true;
}

/// "h:mm:ss" or "m:ss".
std::string clock(double seconds) {
    long s = long(seconds + 0.5);
    char buf[32];
    if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
    return buf;
}

int run(const Options& o) {
    drt::Scene scene = drt::loadScene(o.scene);
    for (const std::string& w : scene.warnings) std::fprintf(stderr, "drt-render: warning: %s\n", w.c_str());
    int firstFrame = o.frame, lastFrame = o.frame;
    if (!o.frames.empty()) {
        if (std::sscanf(o.frames.c_str(), "%d:%d", &firstFrame, &lastFrame) != 2 || firstFrame < 0 || lastFrame < firstFrame)
            throw drt::Error("--frames", "expected A:B with 0 <= A <= B, got " + o.frames);
    }
    if (firstFrame >= 0) {
        if (scene.animation.frames == 0) throw drt::Error(o.scene, "the scene has no animation (--frame needs one)");
        if (lastFrame >= scene.animation.frames)
            throw drt::Error("--frame", "frame " + std::to_string(lastFrame) + " is past the scene's " +
                                            std::to_string(scene.animation.frames) + " frames");
        scene.setFrame(float(firstFrame));
    }
    drt::applyOverrides(scene, o.overrides);
    if (!o.frames.empty()) {
        // Batch render of an animation path: the BVH is built once, then only moving meshes change.
        // Each frame's images are written whole (temporary name, then rename), so a killed run
        // leaves only complete frames; --resume skips those. A CSV log beside the images gets a line
        // per frame; progress goes to stdout (a bar on a terminal, plain lines otherwise).
        std::vector<int> todo;
        int skipped = 0;
        for (int f = firstFrame; f <= lastFrame; ++f)
            if (o.resume && frameComplete(o, f)) ++skipped;
            else todo.push_back(f);
        std::filesystem::path first(o.outputs.front());
        std::string logPath = (first.parent_path() / (first.stem().string() + "_frames.csv")).string();
        bool logExists = std::filesystem::exists(logPath);
        std::ofstream log(logPath, o.resume ? std::ios::app : std::ios::trunc);
        if (!log) throw drt::Error(logPath, "cannot write the frame log");
        if (!o.resume || !logExists)
            log << "frame,seconds,primary_rays,shadow_rays,reflection_rays,refraction_rays,mrays_per_second\n";
        if (skipped > 0) std::printf("resume: %d of %d frames already complete\n", skipped, lastFrame - firstFrame + 1);
        bool tty = isatty(fileno(stdout));
        drt::Renderer renderer(std::move(scene), drt::parseTraceWidth(o.width));
        drt::Display display{0.0f, drt::parseToneMap(o.toneMap, "--tonemap")};
        double total = 0;
        uint64_t totalRays = 0;
        bool posed = true; // the renderer is at firstFrame
        for (size_t i = 0; i < todo.size(); ++i) {
            int f = todo[i];
            if (!(posed && f == firstFrame)) {
                renderer.setFrame(float(f));
                drt::applyCameraOverrides(renderer.camera(), o.overrides);
            }
            posed = false;
            drt::RenderStats stats;
            drt::Image img = renderer.render(o.render, &stats);
            display.exposure = renderer.camera().exposure;
            for (const std::string& out : o.outputs) drt::writeImage(img, framePath(out, f), display);
            total += stats.renderSeconds;
            totalRays += stats.totalRays();
            double mrays = double(stats.totalRays()) / stats.renderSeconds * 1e-6;
            log << f << ',' << stats.renderSeconds << ',' << stats.rays[0] << ',' << stats.rays[1] << ',' << stats.rays[2]
                << ',' << stats.rays[3] << ',' << mrays << '\n';
            log.flush();
            size_t done = i + 1;
            double eta = total / double(done) * double(todo.size() - done);
            if (tty) {
                // One line redrawn in place: a bar, frames done, ETA and the rate.
                int width = 30, filled = int(double(width) * double(done) / double(todo.size()));
                std::printf("\r[%s%s] %zu/%zu frames, ETA %s, %.1f Mrays/s   ", std::string(size_t(filled), '#').c_str(),
                            std::string(size_t(width - filled), '.').c_str(), done, todo.size(), clock(eta).c_str(), mrays);
                if (done == todo.size()) std::printf("\n");
            } else {
                std::printf("frame %d (%zu/%zu): %.3f s, %.2f Mrays/s, ETA %s -> %s\n", f, done, todo.size(),
                            stats.renderSeconds, mrays, clock(eta).c_str(), framePath(o.outputs.front(), f).c_str());
            }
            std::fflush(stdout);
        }
        if (!todo.empty())
            std::printf("%zu frames, %.3f s per frame, %.2f Mrays/s; log %s\n", todo.size(), total / double(todo.size()),
                        double(totalRays) / total * 1e-6, logPath.c_str());
        else
            std::printf("nothing to render: every frame is complete\n");
        return 0;
    }
    drt::Renderer renderer(std::move(scene), drt::parseTraceWidth(o.width));
    drt::RenderStats stats;
    std::fprintf(stderr, "drt-render: %s, %dx%d, %d spp, %s mode, trace width %s\n", o.scene.c_str(), o.render.width,
                 o.render.height, o.render.spp, o.mode.c_str(), drt::Tracer::widthName(renderer.tracer().width()));
    drt::Image img = renderer.render(o.render, &stats);
    drt::Display display{renderer.camera().exposure, drt::parseToneMap(o.toneMap, "--tonemap")};
    for (const std::string& out : o.outputs) drt::writeImage(img, out, display);
    double mrays = double(stats.totalRays()) / stats.renderSeconds * 1e-6;
    std::printf("%s: build %.3f s, render %.3f s, %.2f Mrays/s (%llu rays: %llu primary, %llu shadow, %llu reflection, "
                "%llu refraction)\n",
                o.outputs.front().c_str(), renderer.buildSeconds(), stats.renderSeconds, mrays,
                (unsigned long long)stats.totalRays(), (unsigned long long)stats.rays[0], (unsigned long long)stats.rays[1],
                (unsigned long long)stats.rays[2], (unsigned long long)stats.rays[3]);
    if (!o.report.empty()) {
        nlohmann::json j = drt::makeReport(renderer, o.render, stats);
        drt::writeTextAtomically(o.report, j.dump(2) + "\n");
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"drt-render: interactive distribution ray tracer, batch renderer"};
    app.add_option("scene", o.scene, "Scene file (.json, .gltf, .glb)")->required();
    app.add_option("-o,--output", o.outputs, "Output image (.exr or .png); repeat for several formats")->required();
    drt::addRenderOptions(app, o.render, o.overrides, o.mode, o.width);
    app.add_option("--tonemap", o.toneMap, "Tone map of PNG output: filmic (default; never clips) or clamp")
        ->check(CLI::IsMember({"filmic", "clamp"}));
    app.add_option("--report", o.report, "Write a JSON report of the render");
    auto* frameOpt = app.add_option("--frame", o.frame, "Render frame F of the scene's animation")->check(CLI::Range(0, 1000000));
    auto* framesOpt = app.add_option("--frames", o.frames, "Render frames A:B of the animation path; outputs get _NNNN (or a %d pattern)")
        ->excludes(frameOpt);
    app.add_flag("--resume", o.resume, "With --frames: skip frames whose outputs exist and read back whole")->needs(framesOpt);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return drt::reportParseError(app, e, "drt-render");
    }
    try {
        drt::finishRenderOptions(o.render, o.mode);
        for (const std::string& out : o.outputs) {
            std::string ext = std::filesystem::path(out).extension().string();
            if (ext != ".exr" && ext != ".png") throw drt::Error(out, "output must end in .exr or .png");
            std::filesystem::path dir = std::filesystem::path(out).parent_path();
            if (!dir.empty() && !std::filesystem::is_directory(dir)) throw drt::Error(out, "output folder does not exist");
        }
        return run(o);
    } catch (const drt::Error& e) {
        std::fprintf(stderr, "drt-render: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        // Not a project error (out of memory, say): still one line, naming the scene.
        std::fprintf(stderr, "drt-render: %s: %s\n", o.scene.c_str(), e.what());
        return 2;
    }
}
