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
};

int run(const Options& o) {
    drt::Scene scene = drt::loadScene(o.scene);
    drt::applyOverrides(scene, o.overrides);
    drt::Renderer renderer(std::move(scene), drt::parseTraceWidth(o.width));
    drt::RenderStats stats;
    std::fprintf(stderr, "drt-render: %s, %dx%d, %d spp, %s mode, trace width %s\n", o.scene.c_str(), o.render.width,
                 o.render.height, o.render.spp, o.mode.c_str(), drt::Tracer::widthName(renderer.tracer().width()));
    drt::Image img = renderer.render(o.render, &stats);
    for (const std::string& out : o.outputs) drt::writeImage(img, out);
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
    app.add_option("--report", o.report, "Write a JSON report of the render");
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
    } catch (const std::exception& e) {
        std::fprintf(stderr, "drt-render: %s\n", e.what());
        return 2;
    }
}
