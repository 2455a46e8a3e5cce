// drt-bench: packet vs naive (and 16-wide vs 2x8-wide packets) on one scene, measured in one run.
#include <algorithm>
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/options.h"
#include "renderer/renderer.h"
#include "sampling/error.h"

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    std::string scenePath = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
    drt::RenderSettings rs;
    drt::SceneOverrides ov;
    std::string mode = "packet", width = "auto", json;
    int runs = 3;
    float apertureFrac = 0.03f, lightFrac = 0.5f, phong = 400.0f;
    CLI::App app{"drt-bench: packet vs naive renderer on the same scene and samples, median of several runs"};
    app.add_option("scene", scenePath, "Scene file (default: the Khronos 2CylinderEngine from assimp-testmodels)");
    drt::addRenderOptions(app, rs, ov, mode, width);
    app.add_option("--runs", runs, "Runs per configuration (median reported)")->check(CLI::Range(1, 100));
    app.add_option("--aperture-frac", apertureFrac, "Lens diameter as a fraction of the scene radius (when --aperture is not given)");
    app.add_option("--light-frac", lightFrac, "Light size as a fraction of the scene radius (when --light-size is not given)");
    app.add_option("--json", json, "Write the figures as JSON");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return drt::reportParseError(app, e, "drt-bench");
    }
    try {
        drt::finishRenderOptions(rs, mode);
        drt::Scene scene = drt::loadScene(scenePath);
        glm::vec3 lo, hi;
        scene.bounds(lo, hi);
        float radius = 0.5f * glm::length(hi - lo);
        // Depth of field, an area light and glossy reflection unless the command line says otherwise.
        if (ov.aperture < 0.0f) ov.aperture = apertureFrac * radius;
        if (ov.lightSize < 0.0f) ov.lightSize = lightFrac * radius;
        if (ov.phongExp < 0.0f) ov.phongExp = phong;
        drt::applyOverrides(scene, ov);
        drt::Renderer r16(scene, drt::TraceWidth::W16);
        drt::Renderer r8(scene, drt::TraceWidth::W8x2);
        drt::Renderer ra(scene, drt::TraceWidth::Adaptive);
        std::printf("scene %s: %zu triangles, %dx%d, %d spp, %s threads, features:", scenePath.c_str(),
                    r16.scene().triangleCount(false) + r16.scene().triangleCount(true), rs.width, rs.height, rs.spp,
                    rs.threads > 0 ? std::to_string(rs.threads).c_str() : "all");
        for (auto& f : r16.scene().features()) std::printf(" %s", f.c_str());
        std::printf("\n");
        struct Config { const char* name; const drt::Renderer* r; drt::RenderMode mode; };
        Config configs[] = {{"packet16", &r16, drt::RenderMode::Packet},
                            {"packet2x8", &r8, drt::RenderMode::Packet},
                            {"naive", &r16, drt::RenderMode::Naive},
                            {"adaptive", &ra, drt::RenderMode::Packet}};
        constexpr int kConfigs = 4;
        std::vector<double> secs[kConfigs];
        drt::RenderStats stats[kConfigs];
        drt::Image imgs[kConfigs];
        // Interleave the configurations so that machine noise hits them alike.
        for (int run = 0; run < runs; ++run)
            for (int c = 0; c < kConfigs; ++c) {
                drt::RenderSettings s = rs;
                s.mode = configs[c].mode;
                imgs[c] = configs[c].r->render(s, &stats[c]);
                secs[c].push_back(stats[c].renderSeconds);
            }
        double med[kConfigs];
        for (int c = 0; c < kConfigs; ++c) {
            med[c] = median(secs[c]);
            const drt::RenderStats& st = stats[c];
            std::printf("%-10s median %.3f s  %.2f Mrays/s  (primary %llu, shadow %llu, reflection %llu, refraction %llu)\n",
                        configs[c].name, med[c], double(st.totalRays()) / med[c] * 1e-6,
                        (unsigned long long)st.rays[0], (unsigned long long)st.rays[1], (unsigned long long)st.rays[2],
                        (unsigned long long)st.rays[3]);
        }
        // Traversal alone: the same primary rays as 16-ray packets, 2x8 halves and single rays.
        drt::TraversalTimes tt[3];
        for (int run = 0; run < runs; ++run) {
            drt::TraversalTimes a = drt::measurePrimaryTraversal(r16, rs), b = drt::measurePrimaryTraversal(r8, rs);
            tt[0].packetSeconds = run == 0 ? a.packetSeconds : std::min(tt[0].packetSeconds, a.packetSeconds);
            tt[1].packetSeconds = run == 0 ? b.packetSeconds : std::min(tt[1].packetSeconds, b.packetSeconds);
            tt[2].singleSeconds = run == 0 ? a.singleSeconds : std::min(tt[2].singleSeconds, a.singleSeconds);
            tt[0].rays = a.rays;
        }
        double mr = double(tt[0].rays) * 1e-6;
        std::printf("traversal only (primary rays, best of %d, 1 thread): rtcIntersect16 %.2f, 2x rtcIntersect8 %.2f, "
                    "rtcIntersect1 %.2f Mrays/s\n",
                    runs, mr / tt[0].packetSeconds, mr / tt[1].packetSeconds, mr / tt[2].singleSeconds);
        double rms = drt::rmse(imgs[0], imgs[2]);
        std::printf("speed-up over naive: packet16 %.2fx, packet2x8 %.2fx, adaptive %.2fx; 2x8 vs 16 %.2fx; "
                    "rmse packet vs naive %.3g\n",
                    med[2] / med[0], med[2] / med[1], med[2] / med[3], med[0] / med[1], rms);
        if (!json.empty()) {
            nlohmann::json j;
            j["scene"] = scenePath;
            j["runs"] = runs;
            for (int c = 0; c < kConfigs; ++c) {
                j[configs[c].name] = {{"median_seconds", med[c]},
                                      {"mrays_per_second", double(stats[c].totalRays()) / med[c] * 1e-6},
                                      {"rays", stats[c].totalRays()}};
            }
            j["speedup_packet16_vs_naive"] = med[2] / med[0];
            j["speedup_packet2x8_vs_naive"] = med[2] / med[1];
            j["speedup_adaptive_vs_naive"] = med[2] / med[3];
            j["rmse_packet_vs_naive"] = rms;
            j["traversal_only_mrays_per_second"] = {{"intersect16", mr / tt[0].packetSeconds},
                                                    {"intersect8x2", mr / tt[1].packetSeconds},
                                                    {"intersect1", mr / tt[2].singleSeconds}};
            drt::writeTextAtomically(json, j.dump(2) + "\n");
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "drt-bench: %s\n", e.what());
        return 2;
    }
}
