// drt-bench: packet vs naive (and the packet query widths) on the scenes users render, measured
// in one run with the configurations interleaved; medians, ratios and where the time goes.
#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/options.h"
#include "common/error.h"
#include "renderer/renderer.h"

namespace {

/// One scene to measure: a file and, for animations, the frame.
struct BenchScene {
    std::string path;
    int frame = -1;
    std::string label() const { return frame >= 0 ? path + " --frame " + std::to_string(frame) : path; }
};

struct Config {
    const char* name;
    drt::TraceWidth width;
    drt::RenderMode mode;
    float roulette = -1.0f;                            // >= 0: replaces RenderSettings::rouletteWeight
    std::optional<drt::RayOrder> order = std::nullopt; // replaces RenderSettings::rayOrder
};

/// The CPU's model name and family/model numbers (from /proc/cpuinfo; "unknown" elsewhere).
std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line, name = "unknown", model;
    while (std::getline(in, line)) {
        auto value = [&] { return line.substr(line.find(':') + 2); };
        if (line.rfind("model name", 0) == 0 && name == "unknown") name = value();
        if (line.rfind("model\t", 0) == 0 && model.empty()) model = value();
    }
    return model.empty() ? name : name + " (model " + model + ")";
}

/// One configuration's figures over its runs; every figure is reported as the median of its runs.
struct RunFigures {
    std::vector<double> seconds, embree, shading, volumes, tiles, scheduling, frameOverEmbree, embreeFraction;
    std::array<std::vector<double>, drt::kRayTypeCount> perType; // Embree thread-seconds per ray type
    void add(const drt::RenderStats& st) {
        double e = st.embreeSeconds();
        seconds.push_back(st.renderSeconds);
        embree.push_back(e);
        shading.push_back(st.shadeSeconds);
        volumes.push_back(st.volumeSeconds);
        tiles.push_back(st.tileSeconds);
        // What is left of the tiles' time once Embree, shading and the volume march are taken out (as
        // --report).
        scheduling.push_back(std::max(0.0, st.tileSeconds - e - st.shadeSeconds - st.volumeSeconds));
        frameOverEmbree.push_back(e > 0 ? st.tileSeconds / e : 0.0);
        embreeFraction.push_back(st.tileSeconds > 0 ? e / st.tileSeconds : 0.0);
        for (int t = 0; t < drt::kRayTypeCount; ++t)
            perType[size_t(t)].push_back(st.traceSeconds[size_t(t)]);
    }
};

/// Embree's thread-seconds per ray type (medians), printed and as JSON.
nlohmann::json printPerType(const RunFigures& f) {
    nlohmann::json j;
    std::printf("  embree s");
    for (int t = 0; t < drt::kRayTypeCount; ++t) {
        double m = drt::median(f.perType[size_t(t)]);
        j[drt::rayTypeName(drt::RayType(t))] = m;
        std::printf(" %s %.3f", drt::rayTypeName(drt::RayType(t)), m);
    }
    return j;
}

/// One configuration's line and JSON: medians over the runs (the lanes and rays of the last run: they do not
/// change between runs).
nlohmann::json reportConfig(const Config& config, const RunFigures& f, const drt::RenderStats& st,
                            const RunFigures& naive) {
    using drt::median;
    double med = median(f.seconds), naiveMed = median(naive.seconds);
    // The speed-up within each run too (the two renders of a run are neighbours in time, so a slow
    // minute of the host moves both): its median and range.
    std::vector<double> perRun;
    for (size_t r = 0; r < f.seconds.size() && r < naive.seconds.size(); ++r)
        perRun.push_back(naive.seconds[r] / f.seconds[r]);
    auto [lo, hi] = std::minmax_element(perRun.begin(), perRun.end());
    nlohmann::json cj = {{"median_seconds", med},
                         {"all_seconds", f.seconds},
                         {"speedup_vs_naive", naiveMed / med},
                         {"speedup_vs_naive_per_run", perRun},
                         {"speedup_vs_naive_per_run_median", median(perRun)},
                         {"mrays_per_second", double(st.totalRays()) / med * 1e-6},
                         {"rays", st.totalRays()}};
    std::printf("%-10s median %.3f s  %.2fx naive", config.name, med, naiveMed / med);
    if (config.mode == drt::RenderMode::Packet)
        std::printf(" (per run %.2fx, %.2f-%.2f)", median(perRun), *lo, *hi);
    std::printf("  %.2f Mrays/s", double(st.totalRays()) / med * 1e-6);
    if (config.mode != drt::RenderMode::Packet) {
        // The naive twin's single-ray queries are timed per type with --time-rays only.
        if (median(f.embree) > 0.0) cj["embree_seconds_median"] = printPerType(f);
        return cj;
    }
    // The most packets could gain with shading, volumes and scheduling free: each run's naive time over
    // the packet render's time inside Embree.
    std::vector<double> bound;
    for (size_t r = 0; r < perRun.size() && r < f.embreeFraction.size(); ++r)
        bound.push_back(f.embreeFraction[r] > 0.0 ? perRun[r] / f.embreeFraction[r] : 0.0);
    cj["speedup_bound_embree_only"] = median(bound);
    double tiles = median(f.tiles);
    std::printf("  frame/embree %.3f (bound %.2fx naive)  embree %.0f%% shading %.0f%% volumes %.0f%% "
                "scheduling %.0f%%  lanes",
                median(f.frameOverEmbree), median(bound), 100 * median(f.embreeFraction),
                100 * median(f.shading) / tiles, 100 * median(f.volumes) / tiles,
                100 * median(f.scheduling) / tiles);
    nlohmann::json lanes;
    for (int t = 0; t < drt::kRayTypeCount; ++t) {
        double mean =
            st.packets[size_t(t)] ? double(st.activeLanes[size_t(t)]) / double(st.packets[size_t(t)]) : 0;
        std::printf(" %s %.1f", drt::rayTypeName(drt::RayType(t)), mean);
        lanes[drt::rayTypeName(drt::RayType(t))] = mean;
    }
    cj["mean_active_lanes"] = lanes;
    cj["embree_fraction"] = median(f.embreeFraction);
    cj["frame_over_embree"] = median(f.frameOverEmbree);
    cj["frame_over_embree_all"] = f.frameOverEmbree;
    cj["thread_seconds_median"] = {{"embree", median(f.embree)},
                                   {"shading", median(f.shading)},
                                   {"volumes", median(f.volumes)},
                                   {"scheduling", median(f.scheduling)},
                                   {"tiles", tiles}};
    cj["embree_seconds_median"] = printPerType(f);
    return cj;
}

nlohmann::json benchScene(const BenchScene& bs, const drt::RenderSettings& rs, const drt::SceneOverrides& ov,
                          int runs, const std::vector<Config>& configs) {
    drt::Scene scene = drt::loadScene(bs.path);
    if (bs.frame >= 0) {
        if (scene.animation.frames == 0)
            throw drt::Error(bs.path, "the scene has no animation (--frame needs one)");
        if (bs.frame >= scene.animation.frames)
            throw drt::Error("--frame", "frame past the scene's animation");
        scene.setFrame(float(bs.frame));
    }
    drt::applyOverrides(scene, ov);
    std::vector<std::unique_ptr<drt::Renderer>> renderers;
    for (const Config& c : configs)
        renderers.push_back(std::make_unique<drt::Renderer>(scene, c.width));
    const drt::Scene& s0 = renderers.front()->scene();
    size_t moving = s0.triangleCount(true), instanced = s0.instancedTriangleCount();
    for (const drt::Instance& in : s0.instances) // (moving instances' triangles move too)
        for (uint32_t mi : s0.prototypes[in.prototype].meshes)
            moving += in.moving() ? s0.meshes[mi].triangles.size() : 0;
    std::printf(
        "== %s: %zu triangles (%zu moving, %zu in %zu instances), %dx%d, %d spp, %s threads, features:",
        bs.label().c_str(), s0.triangleCount(false) + s0.triangleCount(true) + instanced, moving, instanced,
        s0.instances.size(), rs.width, rs.height, rs.spp,
        rs.threads > 0 ? std::to_string(rs.threads).c_str() : "all");
    for (auto& f : s0.features())
        std::printf(" %s", f.c_str());
    std::printf("\n");
    size_t nc = configs.size();
    std::vector<RunFigures> figures(nc);
    std::vector<drt::RenderStats> stats(nc);
    std::vector<drt::Image> imgs(nc);
    // Interleave the configurations so that machine noise hits them alike, each run starting one further
    // along (a fixed order would always give the same configuration the place after the same other one).
    for (int run = 0; run < runs; ++run)
        for (size_t k = 0; k < nc; ++k) {
            size_t c = (k + size_t(run)) % nc;
            drt::RenderSettings s = rs;
            s.mode = configs[c].mode;
            if (configs[c].roulette >= 0.0f) s.rouletteWeight = configs[c].roulette;
            if (configs[c].order) s.rayOrder = *configs[c].order;
            imgs[c] = renderers[c]->render(s, &stats[c]);
            figures[c].add(stats[c]);
            std::fprintf(stderr, "\r  run %d/%d %-10s %.3f s   ", run + 1, runs, configs[c].name,
                         stats[c].renderSeconds);
        }
    std::fprintf(stderr, "\r%60s\r", "");
    nlohmann::json j;
    j["scene"] = bs.label();
    j["runs"] = runs;
    size_t naive = 0;
    for (size_t c = 0; c < nc; ++c)
        if (configs[c].mode == drt::RenderMode::Naive) naive = c;
    for (size_t c = 0; c < nc; ++c) {
        j[configs[c].name] = reportConfig(configs[c], figures[c], stats[c], figures[naive]);
        std::printf("\n");
    }
    double rms = drt::rmse(imgs[0], imgs[naive]);
    double mad = drt::meanAbsDiff(imgs[0], imgs[naive]), mean = drt::meanValue(imgs[naive]);
    std::printf("packet vs naive image: rmse %.3g, mean |diff| %.3g (%.2g of the mean pixel value)\n", rms,
                mad, mean > 0 ? mad / mean : 0.0);
    j["rmse_packet_vs_naive"] = rms;
    j["mean_abs_diff_over_mean_packet_vs_naive"] = mean > 0 ? mad / mean : 0.0;
    // Traversal alone: the render's primary packets as 16-wide queries and as single rays, one thread.
    drt::TraversalTimes tt = drt::measurePrimaryTraversal(*renderers.front(), rs);
    double mr = double(tt.rays) * 1e-6;
    std::printf("traversal only (the render's primary packets, 1 thread): packets %.2f, single rays %.2f "
                "Mrays/s (%.2fx)\n",
                mr / tt.packetSeconds, mr / tt.singleSeconds, tt.singleSeconds / tt.packetSeconds);
    j["traversal_only_mrays_per_second"] = {{"packet", mr / tt.packetSeconds},
                                            {"single", mr / tt.singleSeconds}};
    return j;
}

} // namespace

int main(int argc, char** argv) {
    drt::stopIdleBlasThreads();
    std::vector<std::string> scenePaths;
    int frame = -1;
    drt::RenderSettings rs;
    drt::SceneOverrides ov;
    std::string mode = "packet", width = "auto", json;
    int runs = 3;
    bool widths = false, orders = false;
    CLI::App app{
        "drt-bench: packet vs naive renderer on the same scenes and samples, median of interleaved runs.\n"
        "Default: engine, billiards --frame 20, cornell, outdoor, many-lights and forest in scenes/ (run "
        "from the source folder)."};
    app.add_option("scene", scenePaths, "Scene files (default: the six bench scenes)");
    app.add_option("--frame", frame, "Frame of the given scene's animation")->check(CLI::Range(0, 1000000));
    drt::addRenderOptions(app, rs, ov, mode, width);
    app.add_option("--runs", runs, "Runs per configuration (median reported)")->check(CLI::Range(1, 100));
    app.add_flag("--variants,--widths", widths,
                 "Also measure 2x8-wide and adaptive (16/8/4/1 by active lanes) packet queries, and packets "
                 "without reflection roulette");
    app.add_flag(
        "--ray-orders", orders,
        "Also measure packets with the child queues sorted (--ray-order octant, morton and hash), and "
        "coherent secondary packets with Embree's coherent traversal (--trace-width coherent), unsorted and "
        "by "
        "octant");
    app.add_option("--json", json, "Write the figures as JSON");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return drt::reportParseError(app, e, "drt-bench");
    }
    try {
        drt::finishRenderOptions(rs, mode);
        std::vector<BenchScene> scenes;
        if (scenePaths.empty()) {
            scenes = {{"scenes/engine.json", -1},      {"scenes/billiards.json", 20},
                      {"scenes/cornell.json", -1},     {"scenes/outdoor.json", -1},
                      {"scenes/many-lights.json", -1}, {"scenes/forest.json", -1}};
            if (frame >= 0) throw drt::Error("--frame", "needs a scene file");
        } else {
            for (const std::string& p : scenePaths)
                scenes.push_back({p, frame});
        }
        std::vector<Config> configs = {{"packet", drt::parseTraceWidth(width), drt::RenderMode::Packet},
                                       {"naive", drt::TraceWidth::W16, drt::RenderMode::Naive}};
        if (widths) {
            configs.push_back({"packet2x8", drt::TraceWidth::W8x2, drt::RenderMode::Packet});
            configs.push_back({"adaptive", drt::TraceWidth::Adaptive, drt::RenderMode::Packet});
            configs.push_back({"no-roulette", drt::parseTraceWidth(width), drt::RenderMode::Packet, 0.0f});
        }
        if (orders) {
            static const char* names[] = {"octant", "morton", "hash"};
            for (const char* n : names)
                configs.push_back({n, drt::parseTraceWidth(width), drt::RenderMode::Packet, -1.0f,
                                   drt::parseRayOrder(n, "--ray-orders")});
            configs.push_back(
                {"coherent", drt::TraceWidth::Coherent, drt::RenderMode::Packet, -1.0f, drt::RayOrder::Type});
            configs.push_back({"coh-octant", drt::TraceWidth::Coherent, drt::RenderMode::Packet, -1.0f,
                               drt::RayOrder::Octant});
        }
        __builtin_cpu_init();
        std::printf(
            "cpu: %s, %s, %s\n", cpuModel().c_str(),
            __builtin_cpu_supports("avx512f") ? "AVX-512" : "AVX2 (no AVX-512)",
            drt::Tracer::widthName(drt::Renderer(drt::loadScene(scenes.front().path)).tracer().width()));
        nlohmann::json all = nlohmann::json::array();
        for (const BenchScene& bs : scenes)
            all.push_back(benchScene(bs, rs, ov, runs, configs));
        if (!json.empty()) drt::writeTextAtomically(json, all.dump(2) + "\n");
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "drt-bench: %s\n", e.what());
        return 2;
    }
}
