// drt-error: speed against error for every sampler x tiling x spp on one scene, as CSV (and a plot).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <CLI/CLI.hpp>

#include "apps/options.h"
#include "common/error.h"
#include "renderer/film/metrics.h"
#include "renderer/renderer.h"
#include "sampling/patterns.h"

namespace {

struct Options {
    std::string scene, csv, reference, plot, feature;
    std::string samplers = "all", tilings = "all", sppList = "1,4,16,64";
    int referenceSpp = 1024, seeds = 1, frame = -1;
    drt::RenderSettings render;
};

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

// The plot: error against seconds per sampler x tiling, log-log, one panel per metric.
const char* kPlotScript = R"PY(
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
fig, axes = plt.subplots(1, 2, figsize=(13, 5))
for ax, metric in zip(axes, ["rmse", "lowfreq_power"]):
    keys = sorted({(r["sampler"], r["tiling"]) for r in rows})
    samplers = sorted({s for s, _ in keys})
    for s, t in keys:
        pts = sorted((float(r["seconds"]), float(r[metric])) for r in rows if r["sampler"] == s and r["tiling"] == t)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", linestyle="-" if t != "regular4" else "--",
                color=f"C{samplers.index(s) % 10}", label=f"{s} / {t}")
    ax.set_xscale("log"); ax.set_yscale("log")
    ax.set_xlabel("render seconds"); ax.set_ylabel(metric); ax.grid(True, which="both", alpha=0.3)
axes[0].legend(fontsize=7, ncol=2)
fig.suptitle(sys.argv[3])
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
)PY";

int run(const Options& o) {
    std::vector<std::string> samplers = o.samplers == "all" ? drt::samplerNames() : splitList(o.samplers);
    std::vector<std::string> tilings =
        o.tilings == "all" ? std::vector<std::string>{"regular4", "sudoku16"} : splitList(o.tilings);
    std::vector<int> spps;
    for (const std::string& s : splitList(o.sppList)) {
        try {
            size_t used = 0;
            int v = std::stoi(s, &used);
            if (used != s.size() || v < 1 || v > 65536) throw std::invalid_argument(s);
            spps.push_back(v);
        } catch (const std::exception&) {
            throw drt::Error("--spp",
                             "expected a comma-separated list of sample counts, got \"" + o.sppList + "\"");
        }
    }
    for (const auto& s : samplers)
        drt::findSampler(s);
    for (const auto& t : tilings)
        drt::parseTiling(t);
    std::filesystem::path csvDir = std::filesystem::path(o.csv).parent_path();
    if (!csvDir.empty() && !std::filesystem::is_directory(csvDir))
        throw drt::Error(o.csv, "output folder does not exist");

    drt::Scene scene = drt::loadScene(o.scene);
    if (o.frame >= 0 && o.frame >= std::max(scene.animation.frames, 1))
        throw drt::Error("--frame", "past the scene's " + std::to_string(scene.animation.frames) + " frames");
    if (!o.feature.empty())
        drt::isolateFeature(scene, o.feature, o.frame);
    else if (o.frame >= 0)
        scene.setFrame(float(o.frame));
    drt::Renderer renderer(scene);
    // The reference: a high-spp render with per-pixel jittered samples of another seed (the same
    // seed shares its hashed values, bounces' above all, with every render it judges: their errors
    // then partly cancel and the measured error is too low), cached as EXR.
    std::string refPath = o.reference;
    if (refPath.empty()) {
        std::string stem = std::filesystem::path(o.scene).stem().string();
        if (!o.feature.empty()) stem += "-" + o.feature;
        if (o.frame >= 0) stem += "-frame" + std::to_string(o.frame);
        refPath = ((csvDir.empty() ? std::filesystem::path(".") : csvDir) /
                   (stem + "-ref-" + std::to_string(o.render.width) + "x" + std::to_string(o.render.height) +
                    "-" + std::to_string(o.referenceSpp) + "-seed1.exr"))
                      .string();
    }
    drt::Image ref;
    if (std::filesystem::exists(refPath)) {
        ref = drt::readImage(refPath);
        if (ref.width != o.render.width || ref.height != o.render.height)
            throw drt::Error(refPath, "reference is " + std::to_string(ref.width) + "x" +
                                          std::to_string(ref.height) + ", not the requested resolution");
        std::fprintf(stderr, "drt-error: reference %s (cached)\n", refPath.c_str());
    } else {
        drt::RenderSettings rs = o.render;
        rs.spp = o.referenceSpp;
        rs.sampler = "jittered-pixel";
        rs.samplerSeed = drt::kReferenceSeed;
        std::fprintf(stderr, "drt-error: rendering reference at %d spp...\n", rs.spp);
        ref = renderer.render(rs);
        drt::writeImage(ref, refPath);
        std::fprintf(stderr, "drt-error: reference written to %s\n", refPath.c_str());
    }

    std::ostringstream csv;
    csv << "sampler,tiling,spp,seconds,rmse,relmse,ssim,lowfreq_power,tile_periodicity,spectral_peak,seeds\n";
    size_t total = 0, done = 0;
    for (const auto& s : samplers)
        total += drt::findSampler(s).tiled ? tilings.size() : 1;
    total *= spps.size();
    for (const std::string& sampler : samplers) {
        bool tiled = drt::findSampler(sampler).tiled;
        for (const std::string& tiling : tiled ? tilings : std::vector<std::string>{"none"})
            for (int spp : spps) {
                drt::RenderSettings rs = o.render;
                rs.spp = spp;
                rs.sampler = sampler;
                rs.tiling = tiled ? tiling : "sudoku16";
                // Each metric's median over the sampler seeds 0 .. seeds - 1 (one render's RMSE
                // swings with its seed where a few fireflies decide it).
                std::vector<double> seconds, rmse, relmse, ssim, lowfreq, periodicity, peak;
                for (int seed = 0; seed < o.seeds; ++seed) {
                    rs.samplerSeed = uint32_t(seed);
                    drt::RenderStats st;
                    drt::Image img = renderer.render(rs, &st);
                    drt::ImageError e = drt::compareImages(img, ref);
                    seconds.push_back(st.renderSeconds), rmse.push_back(e.rmse), relmse.push_back(e.relmse);
                    ssim.push_back(e.ssim), lowfreq.push_back(e.lowfreqPower);
                    periodicity.push_back(e.tilePeriodicity), peak.push_back(e.spectralPeak);
                }
                char line[512];
                std::snprintf(line, sizeof line, "%s,%s,%d,%.4f,%.6g,%.6g,%.6f,%.6g,%.1f,%.1f,%d\n",
                              sampler.c_str(), tiling.c_str(), spp, drt::median(seconds), drt::median(rmse),
                              drt::median(relmse), drt::median(ssim), drt::median(lowfreq),
                              drt::median(periodicity), drt::median(peak), o.seeds);
                csv << line;
                std::fprintf(stderr, "[%zu/%zu] %s", ++done, total, line);
            }
    }
    drt::writeTextAtomically(o.csv, csv.str());
    std::printf("%s: %zu rows\n", o.csv.c_str(), done);
    if (!o.plot.empty()) drt::runPlotScript(kPlotScript, o.csv, o.plot, o.scene);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    drt::stopIdleBlasThreads();
    Options o;
    o.render.width = o.render.height = 256;
    CLI::App app{"drt-error: error against render time for each sampler, tiling and sample count"};
    app.add_option("scene", o.scene, "Scene file")->required();
    app.add_option(
           "--csv", o.csv,
           "CSV output: "
           "sampler,tiling,spp,seconds,rmse,relmse,ssim,lowfreq_power,tile_periodicity,spectral_peak,seeds "
           "(medians over the seeds)")
        ->required();
    drt::addResolutionOption(app, o.render, "Resolution WxH (default 256x256)");
    app.add_option("--spp", o.sppList, "Comma-separated sample counts (default 1,4,16,64)");
    app.add_option("--samplers", o.samplers,
                   "all, or a comma-separated list (see drt-render --list-samplers)");
    app.add_option("--tilings", o.tilings, "all, or a comma-separated list of regular4, sudoku16");
    auto* ref =
        app.add_option("--reference", o.reference, "Reference EXR (rendered and cached there when missing)");
    app.add_option("--reference-spp", o.referenceSpp, "Samples per pixel of the reference (default 1024)")
        ->check(CLI::Range(1, 1 << 20))
        ->excludes(ref);
    app.add_option("--threads", o.render.threads, "Render threads (default: all)")
        ->check(CLI::Range(1, 1024));
    app.add_option("--seeds", o.seeds, "Sampler seeds 0..N-1 per row, metrics their medians (default 1)")
        ->check(CLI::Range(1, 1000));
    app.add_option(
        "--feature", o.feature,
        "Keep one distribution effect alone: dof, soft-shadows, gloss or motion-blur (the others off)");
    app.add_option("--frame", o.frame, "Frame of the scene's animation (default: as loaded)")
        ->check(CLI::Range(0, 1 << 20));
    app.add_option("--plot", o.plot, "PNG plot of error against seconds (python3-matplotlib)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return drt::reportParseError(app, e, "drt-error");
    }
    try {
        return run(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "drt-error: %s\n", e.what());
        return 2;
    }
}
