// drt-stats: the paper's coherence measurements (section 5) as CSV: per swept setting, frame and ray
// type, rays, packets, mean active lanes, ray-triangle tests per ray (an instrumented renderer whose
// meshes are Embree user geometry with the project's own triangle test), and ns per ray inside
// Embree in packet and naive mode.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "apps/options.h"
#include "common/error.h"
#include "renderer/renderer.h"

namespace {

struct Options {
    std::string scene, sweep, values, frames, csv, plot;
    drt::RenderSettings render;
    int referenceSpp = 1024; // --sweep features: the converged reference
};

/// A setting applied to a fresh copy of the scene (value v of the sweep).
void applySetting(drt::Scene& s, const std::string& sweep, float v, drt::RenderSettings& rs) {
    if (sweep == "aperture")
        s.camera.aperture = v;
    else if (sweep == "light-size") {
        for (drt::Light& l : s.lights)
            if (l.type == drt::LightType::Rect) l.size = glm::vec2(v);
    } else if (sweep == "phong-exp") {
        for (drt::Material& m : s.materials)
            if (m.reflects()) m.glossExponent = v;
    } else if (sweep == "motion-blur") {
        if (v == 0.0f) s.animation.shutter = 0.0f;
    } else if (sweep == "volumes") {
        rs.volumes = v != 0.0f;
    } else if (sweep == "sky") {
        if (v == 0.0f && s.hasSky) {
            glm::vec3 mean(0.0f);
            for (const glm::vec3& c : s.environment.map)
                mean += c;
            if (!s.environment.map.empty()) s.environment.color = mean / float(s.environment.map.size());
            s.environment.map.clear();
            s.hasSky = false;
        }
    } else if (sweep == "diffuse-bounces") {
        rs.diffuseBounces = int(v);
    } else if (sweep == "ao-distance") {
        rs.aoDistance = v;
    } else if (sweep == "whitted") {
        // 0: what Whitted traces: pinhole, point lights, perfect mirrors, no motion blur. 1: DRT.
        if (v == 0.0f) {
            s.camera.aperture = 0.0f;
            s.animation.shutter = 0.0f;
            s.camera.shutterClose = s.camera.shutterOpen;
            for (drt::Light& l : s.lights)
                l.size = glm::vec2(0.0f);
            for (drt::Material& m : s.materials)
                m.glossExponent = 0.0f;
        }
    }
}

/// The camera's part of a setting (the camera path resets it when a frame is posed).
void applyCameraSetting(drt::CameraDesc& c, const std::string& sweep, float v) {
    if (sweep == "aperture") c.aperture = v;
    if ((sweep == "motion-blur" || sweep == "whitted") && v == 0.0f) c.shutterClose = c.shutterOpen;
    if (sweep == "whitted" && v == 0.0f) c.aperture = 0.0f;
}

/// The sweep's default values: around the scene's own setting.
std::vector<float> defaultValues(const std::string& sweep, const drt::Scene& s) {
    if (sweep == "aperture") {
        float a = s.camera.aperture > 0.0f ? s.camera.aperture : 0.01f * s.camera.focusDistance;
        return {0.0f, 0.5f * a, a, 2.0f * a, 4.0f * a, 8.0f * a};
    }
    if (sweep == "light-size") {
        float l = 0.0f;
        for (const drt::Light& x : s.lights)
            l = std::max(l, std::max(x.size.x, x.size.y));
        glm::vec3 lo, hi;
        s.bounds(lo, hi);
        float scene = glm::length(hi - lo);
        return {0.0f, 0.25f * l, 0.5f * l, l, 2.0f * l, 0.25f * scene, 0.5f * scene};
    }
    if (sweep == "phong-exp") return {32, 64, 128, 256, 512, 1024, 2048, 4096};
    if (sweep == "diffuse-bounces") return {0, 1, 2, 4};
    if (sweep == "ao-distance") {
        // From a hundredth of the scene to all of it.
        glm::vec3 lo, hi;
        s.bounds(lo, hi);
        float scene = glm::length(hi - lo);
        return {0.01f * scene, 0.03f * scene, 0.1f * scene, 0.3f * scene, scene};
    }
    return {0.0f, 1.0f};
}

std::vector<float> parseValues(const std::string& text) {
    std::vector<float> v;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
        try {
            size_t used = 0;
            v.push_back(std::stof(item, &used));
            if (used != item.size()) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw drt::Error("--values", "expected numbers separated by commas, got \"" + text + "\"");
        }
    }
    if (v.empty()) throw drt::Error("--values", "no values");
    return v;
}

const char* kPlot = R"PY(
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
sweep = rows[0]["sweep"]
fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
for ray in ["primary", "shadow", "reflection", "refraction", "diffuse", "ao"]:
    pts = {}
    for r in rows:
        if r["ray_type"] != ray or float(r["rays"]) == 0:
            continue
        pts.setdefault(float(r["value"]), []).append((float(r["triangle_tests_per_ray"]), float(r["mean_active_lanes"])))
    if not pts:
        continue
    xs = sorted(pts)
    axes[0].plot(xs, [sum(p[0] for p in pts[x]) / len(pts[x]) for x in xs], marker="o", label=ray)
    axes[1].plot(xs, [sum(p[1] for p in pts[x]) / len(pts[x]) for x in xs], marker="o", label=ray)
axes[0].set_ylabel("triangle tests per ray")
axes[1].set_ylabel("mean active lanes per packet")
for ax in axes:
    ax.set_xlabel(sweep)
    ax.grid(True, alpha=0.3)
    ax.legend()
fig.suptitle(sys.argv[3] + ": " + sweep + " (mean over frames)")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
)PY";

/// Speed against error per feature: each distribution effect alone (the others off: pinhole, point
/// lights, mirrors, no motion blur) at every spp of the list, timed, and its RMSE against the same
/// scene at the reference spp with independent per-pixel jittered samples.
int runFeatures(const Options& o, const drt::Scene& base, int frame) {
    std::vector<float> spps = o.values.empty() ? std::vector<float>{1, 4, 16, 64} : parseValues(o.values);
    std::string tmp = o.csv + ".tmp";
    std::ofstream csv(tmp);
    if (!csv) throw drt::Error(o.csv, "cannot write");
    csv << "feature,spp,seconds,rmse,relative_rmse,reference_spp\n";
    for (const std::string& feature : drt::featureNames()) {
        drt::Scene s = base;
        std::string f = feature;
        drt::isolateFeature(s, f, frame);
        drt::Renderer r(s);
        drt::RenderSettings rs = o.render;
        // The reference: many samples from an independent per-pixel jittered sampler of another seed
        // (as drt-error's: the same seed shares hashed values with the renders it judges).
        drt::RenderSettings refSettings = rs;
        refSettings.spp = o.referenceSpp;
        refSettings.sampler = "jittered-pixel";
        refSettings.samplerSeed = drt::kReferenceSeed;
        drt::Image ref = r.render(refSettings);
        double mean = drt::meanValue(ref);
        for (float spp : spps) {
            rs.spp = int(spp);
            drt::RenderStats st;
            drt::Image img = r.render(rs, &st);
            double e = drt::rmse(img, ref);
            csv << f << ',' << rs.spp << ',' << st.renderSeconds << ',' << e << ','
                << (mean > 0 ? e / mean : 0.0) << ',' << o.referenceSpp << '\n';
            std::printf("%s at %d spp: %.3f s, rmse %.5f\n", feature.c_str(), rs.spp, st.renderSeconds, e);
            std::fflush(stdout);
        }
    }
    csv.close();
    std::filesystem::rename(tmp, o.csv);
    std::printf("%s written\n", o.csv.c_str());
    return 0;
}

int run(const Options& o) {
    drt::Scene base = drt::loadScene(o.scene);
    for (const std::string& w : base.warnings)
        std::fprintf(stderr, "drt-stats: warning: %s\n", w.c_str());
    std::vector<int> frames;
    if (!o.frames.empty()) {
        int a = 0, b = 0, step = 1;
        int n = std::sscanf(o.frames.c_str(), "%d:%d:%d", &a, &b, &step);
        if (n < 2 || a < 0 || b < a || step < 1)
            throw drt::Error("--frames", "expected A:B or A:B:STEP, got " + o.frames);
        if (base.animation.frames == 0)
            throw drt::Error(o.scene, "the scene has no animation (--frames needs one)");
        if (b >= base.animation.frames)
            throw drt::Error("--frames",
                             "past the scene's " + std::to_string(base.animation.frames) + " frames");
        for (int f = a; f <= b; f += step)
            frames.push_back(f);
    } else {
        frames.push_back(base.animation.frames > 0 ? 0 : -1);
    }
    if (o.sweep == "features") return runFeatures(o, base, frames.front());
    std::vector<float> values = o.values.empty() ? defaultValues(o.sweep, base) : parseValues(o.values);
    std::string tmp = o.csv + ".tmp";
    std::ofstream csv(tmp);
    if (!csv) throw drt::Error(o.csv, "cannot write");
    csv << "sweep,value,frame,ray_type,rays,packets,mean_active_lanes,triangle_tests_per_ray,bvh_node_visits_"
           "per_ray,"
           "ns_per_ray_packet,ns_per_ray_naive,packet_speedup\n";
    size_t done = 0, total = values.size() * frames.size();
    for (float v : values) {
        drt::Scene s = base;
        drt::RenderSettings rs = o.render;
        applySetting(s, o.sweep, v, rs);
        if (frames.front() >= 0) s.setFrame(float(frames.front()));
        drt::Renderer counted(s, drt::TraceWidth::Auto, true), timed(s);
        bool warm = false;
        for (int f : frames) {
            if (f >= 0) {
                counted.setFrame(float(f));
                timed.setFrame(float(f));
            }
            // Posing a frame sets the camera from its path: the camera's part of the setting again.
            for (drt::Renderer* r : {&counted, &timed})
                applyCameraSetting(r->camera(), o.sweep, v);
            if (!warm) {
                // One untimed render of each mode first (page faults, caches).
                drt::RenderSettings w = rs;
                timed.render(w);
                w.mode = drt::RenderMode::Naive;
                timed.render(w);
                warm = true;
            }
            drt::RenderStats c, p, n;
            rs.mode = drt::RenderMode::Packet;
            counted.render(rs, &c);
            timed.render(rs, &p);
            drt::RenderSettings naive = rs;
            naive.mode = drt::RenderMode::Naive;
            naive.timeRayTypes = true;
            timed.render(naive, &n);
            for (int t = 0; t < drt::kRayTypeCount; ++t) {
                size_t i = size_t(t);
                double rays = double(c.rays[i]);
                double lanes = c.packets[i] ? double(c.activeLanes[i]) / double(c.packets[i]) : 0.0;
                double tests = rays > 0 ? double(c.triangleTests[i]) / rays : 0.0;
                double nsP = p.rays[i] ? p.traceSeconds[i] * 1e9 / double(p.rays[i]) : 0.0;
                double nsN = n.rays[i] ? n.traceSeconds[i] * 1e9 / double(n.rays[i]) : 0.0;
                csv << o.sweep << ',' << v << ',' << f << ',' << drt::rayTypeName(drt::RayType(t)) << ','
                    << c.rays[i] << ',' << c.packets[i] << ',' << lanes << ',' << tests << ",," << nsP << ','
                    << nsN << ',' << (nsP > 0 ? nsN / nsP : 0.0) << '\n';
            }
            ++done;
            std::printf(
                "%s = %g, frame %d (%zu/%zu): primary %.1f, shadow %.1f, reflection %.1f tests per ray\n",
                o.sweep.c_str(), double(v), f, done, total,
                c.rays[0] ? double(c.triangleTests[0]) / double(c.rays[0]) : 0.0,
                c.rays[1] ? double(c.triangleTests[1]) / double(c.rays[1]) : 0.0,
                c.rays[2] ? double(c.triangleTests[2]) / double(c.rays[2]) : 0.0);
            std::fflush(stdout);
        }
    }
    csv.close();
    std::filesystem::rename(tmp, o.csv);
    std::printf("%s: %zu rows\n", o.csv.c_str(), total * size_t(drt::kRayTypeCount));
    if (!o.plot.empty())
        drt::runPlotScript(kPlot, o.csv, o.plot, std::filesystem::path(o.scene).filename().string());
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    drt::stopIdleBlasThreads();
    Options o;
    o.render.width = o.render.height = 128;
    CLI::App app{"drt-stats: coherence statistics (triangle tests per ray, active lanes, ns per ray) over a "
                 "sweep, as CSV"};
    app.add_option("scene", o.scene, "Scene file (.json, .gltf, .glb)")->required()->check(CLI::ExistingFile);
    app.add_option("--sweep", o.sweep, "What to sweep")
        ->required()
        ->check(CLI::IsMember({"aperture", "light-size", "phong-exp", "motion-blur", "volumes", "sky",
                               "whitted", "diffuse-bounces", "ao-distance", "features"}));
    app.add_option("--reference-spp", o.referenceSpp,
                   "--sweep features: spp of the converged reference (jittered per pixel; default 1024)")
        ->check(CLI::Range(1, 65536));
    app.add_option("--values", o.values,
                   "Values of the swept setting, comma-separated (default: around the scene's; "
                   "on/off sweeps take 0,1; features: the spp list, default 1,4,16,64)");
    app.add_option("--frames", o.frames, "Frames A:B[:STEP] of the animation (default: frame 0)");
    drt::addResolutionOption(app, o.render, "Resolution WxH (default 128x128)");
    app.add_option("--spp", o.render.spp, "Samples per pixel (default 16)")->check(CLI::Range(1, 65536));
    app.add_option("--threads", o.render.threads, "Render threads (default: all)")
        ->check(CLI::Range(1, 1024));
    app.add_option("--csv", o.csv, "CSV output (columns in docs/stats.md)")->required();
    app.add_option("--plot", o.plot,
                   "PNG plot: tests per ray and active lanes against the swept value, a line per ray type");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return drt::reportParseError(app, e, "drt-stats");
    }
    try {
        return run(o);
    } catch (const drt::Error& e) {
        std::fprintf(stderr, "drt-stats: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "drt-stats: %s: %s\n", o.scene.c_str(), e.what());
        return 2;
    }
}
