// drt-render: renders a scene (project JSON or glTF) to EXR/PNG, optionally with a JSON report.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "apps/options.h"
#include "renderer/renderer.h"
#include "sampling/error.h"

namespace {

struct Options {
    std::string scene;
    std::string output;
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
    drt::writeImage(img, o.output);
    double mrays = double(stats.totalRays()) / stats.renderSeconds * 1e-6;
    std::printf("%s: build %.3f s, render %.3f s, %.2f Mrays/s (%llu rays)\n", o.output.c_str(), renderer.buildSeconds(),
                stats.renderSeconds, mrays, (unsigned long long)stats.totalRays());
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
    app.add_option("-o,--output", o.output, "Output image (.exr or .png)")->required();
    drt::addRenderOptions(app, o.render, o.overrides, o.mode, o.width);
    app.add_option("--report", o.report, "Write a JSON report of the render");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    }
    try {
        drt::finishRenderOptions(o.render, o.mode);
        std::string ext = std::filesystem::path(o.output).extension().string();
        if (ext != ".exr" && ext != ".png") throw drt::Error(o.output, "output must end in .exr or .png");
        return run(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "drt-render: %s\n", e.what());
        return 2;
    }
}
