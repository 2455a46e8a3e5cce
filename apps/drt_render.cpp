// drt-render: renders a scene (project JSON or glTF) to EXR/PNG, optionally with a JSON report.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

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
        drt::Renderer renderer(std::move(scene), drt::parseTraceWidth(o.width));
        double total = 0;
        for (int f = firstFrame; f <= lastFrame; ++f) {
            if (f != firstFrame) {
                renderer.setFrame(float(f));
                drt::applyCameraOverrides(renderer.camera(), o.overrides);
            }
            drt::RenderStats stats;
            drt::Image img = renderer.render(o.render, &stats);
            drt::Display display{renderer.camera().exposure, drt::parseToneMap(o.toneMap, "--tonemap")};
            for (const std::string& out : o.outputs) drt::writeImage(img, framePath(out, f), display);
            total += stats.renderSeconds;
            std::printf("frame %d/%d: %.3f s, %.2f Mrays/s -> %s\n", f, lastFrame, stats.renderSeconds,
                        double(stats.totalRays()) / stats.renderSeconds * 1e-6, framePath(o.outputs.front(), f).c_str());
            std::fflush(stdout);
        }
        std::printf("%d frames, %.3f s per frame\n", lastFrame - firstFrame + 1, total / (lastFrame - firstFrame + 1));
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
    app.add_option("--frames", o.frames, "Render frames A:B of the animation path; outputs get _NNNN (or a %d pattern)")
        ->excludes(frameOpt);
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
