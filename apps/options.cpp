#include "apps/options.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <dlfcn.h>
#include <filesystem>
#include <fstream>
#include <thread>
#include <unistd.h>

#include "common/error.h"

namespace drt {

void stopIdleBlasThreads() {
    // Looked up at run time: drt does not link OpenBLAS itself (it comes in with OpenImageIO).
    using Shutdown = int (*)();
    if (auto shutdown = reinterpret_cast<Shutdown>(dlsym(RTLD_DEFAULT, "blas_thread_shutdown_"))) shutdown();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

void addResolutionOption(CLI::App& app, RenderSettings& rs, const std::string& help) {
    app.add_option_function<std::string>(
        "--res",
        [&rs](const std::string& v) {
            int w = 0, h = 0;
            char x = 0;
            if (std::sscanf(v.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X') || w <= 0 ||
                h <= 0 || w > 16384 || h > 16384)
                throw CLI::ValidationError("--res", "expected WxH with 1 <= W, H <= 16384, got " + v);
            rs.width = w;
            rs.height = h;
        },
        help);
}

CLI::Validator floatRange(float lo, float hi) {
    std::string range = "[" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]";
    return CLI::Validator(
        [lo, hi, range](std::string& text) {
            char* end = nullptr;
            double d = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0') return std::string("expected a number, got " + text);
            float f = float(d);
            if (!std::isfinite(d) || !std::isfinite(f))
                return std::string("expected a finite number, got " + text);
            if (f < lo || f > hi) return "value " + text + " not in range " + range;
            return std::string();
        },
        "FLOAT in " + range);
}

void addRenderOptions(CLI::App& app, RenderSettings& rs, SceneOverrides& ov, std::string& mode,
                      std::string& width) {
    addResolutionOption(app, rs, "Resolution WxH (default 512x512)");
    app.add_option("--spp", rs.spp, "Samples per pixel (default 16)")->check(CLI::Range(1, 65536));
    app.add_option("--mode", mode, "packet (Embree 16-ray packets) or naive (one ray at a time)")
        ->check(CLI::IsMember({"packet", "naive"}));
    app.add_option("--threads", rs.threads, "Render threads (default: all)")->check(CLI::Range(1, 1024));
    app.add_option("--sampler", rs.sampler, "Sample pattern (default coop-sudoku; see --list-samplers)");
    app.add_option("--tiling", rs.tiling, "Pattern tiling: regular4 or sudoku16 (default)")
        ->check(CLI::IsMember({"regular4", "sudoku16"}));
    app.add_option(
           "--seed", rs.samplerSeed,
           "Sampler seed: another seed gives other sample values, the same image statistics (default 0)")
        ->check(CLI::Range(0u, 1000000u));
    app.add_flag_callback(
        "--list-samplers",
        [] {
            for (const SamplerInfo& s : samplerRegistry())
                std::printf("%-18s %s%s\n", s.name.c_str(), s.description.c_str(), s.tiled ? " [tiled]" : "");
            throw CLI::Success();
        },
        "Print the sampler names and exit");
    app.add_option_function<std::string>(
           "--filter", [&rs](const std::string& v) { rs.filter = parseFilter(v, "--filter"); },
           "Reconstruction filter: box, gaussian, mitchell or blackman-harris (default: the scene's, box)")
        ->check(CLI::IsMember({"box", "gaussian", "mitchell", "blackman-harris"}));
    app.add_option_function<std::string>(
           "--ray-order", [&rs](const std::string& v) { rs.rayOrder = parseRayOrder(v, "--ray-order"); },
           "Packet mode: child rays sorted before they leave in packets: type (the paper's: ray type only, "
           "the default), octant, morton or hash")
        ->check(CLI::IsMember(rayOrderNames()));
    app.add_option(
           "--trace-width", width,
           "Packet query width: auto, 16, 2x8, adaptive, or coherent (16, and secondary packets whose "
           "directions agree take Embree's coherent traversal; 2x8 without AVX-512)")
        ->check(CLI::IsMember({"auto", "16", "2x8", "adaptive", "coherent"}));
    app.add_option("--time", ov.time, "Shutter open time in [0,1] (default: the scene's)")
        ->check(floatRange(0.0f, 1.0f));
    app.add_option("--shutter", ov.shutter, "Shutter length in [0,1] (0 = no motion blur)")
        ->check(floatRange(0.0f, 1.0f));
    app.add_option("--aperture", ov.aperture, "Lens diameter (0 = pinhole)")->check(floatRange(0.0f, 1e6f));
    app.add_option("--focus", ov.focus, "Focus distance")->check(floatRange(1e-6f, 1e9f));
    app.add_option("--light-size", ov.lightSize, "Side length of every light (0 = point light)")
        ->check(floatRange(0.0f, 1e6f));
    app.add_option("--phong-exp", ov.phongExp, "Phong-lobe exponent of every glossy reflection")
        ->check(floatRange(1.0f, 1e7f));
    app.add_flag_callback(
        "--no-volumes", [&rs] { rs.volumes = false; }, "Render without the scene's volumes");
    app.add_option("--volume-step", rs.volumeStepScale,
                   "March step relative to the volumes' own (< 1: finer; default 1)")
        ->check(floatRange(1e-3f, 100.0f));
    app.add_flag("--no-sky", ov.noSky, "Replace the analytic sky by its mean colour (the sun stays)");
    app.add_option("--exposure", ov.exposure,
                   "Exposure of PNG output in EV, replacing the scene's (default 0)")
        ->check(floatRange(-30.0f, 30.0f));
    app.add_flag("--time-rays", rs.timeRayTypes,
                 "Time Embree queries per ray type (reported under traversal)");
    app.add_option("--timing-stride", rs.timingStride,
                   "Time a random 1 in N packets and scale up (a power of two, 1 = every packet; default 16)")
        ->check(CLI::Range(1, 256) &
                CLI::Validator(
                    [](std::string& v) {
                        char* end = nullptr; // the text may be anything: the range check reports it too
                        long n = std::strtol(v.c_str(), &end, 10);
                        bool power = end != v.c_str() && *end == '\0' && n > 0 && (n & (n - 1)) == 0;
                        return power ? std::string() : std::string("must be a power of two");
                    },
                    "POWER OF TWO"));
    app.add_option("--max-depth", rs.maxDepth, "Reflection/refraction bounces (default 5)")
        ->check(CLI::Range(0, 64));
    app.add_option("--diffuse-bounces", rs.diffuseBounces,
                   "Diffuse interreflection bounces (default: the scene's \"render\": {\"diffuse_bounces\"}, "
                   "0 for JSON "
                   "scenes, 4 for glTF files)")
        ->check(CLI::Range(0, kMaxDiffuseBounces));
    app.add_option("--ao", rs.aoDistance,
                   "Ambient occlusion: rays of this length from diffuse hits carry the environment's light "
                   "(instead of its light samples; 0 = off, the default)")
        ->check(floatRange(0.0f, 1e30f));
    app.add_option("--ao-samples", rs.aoSamples, "Ambient-occlusion rays per diffuse hit (default 4)")
        ->check(CLI::Range(1, kMaxAoSamples));
    app.add_option(
           "--roulette", rs.rouletteWeight,
           "Reflection rays with throughput below this go through Russian roulette (0 = off; default 0.1)")
        ->check(floatRange(0.0f, 1.0f));
}

void runPlotScript(const std::string& script, const std::string& csv, const std::string& png,
                   const std::string& title) {
    std::string tmpScript = png + ".plot.py";
    writeTextAtomically(tmpScript, script);
    // Debian's python3 has python3-matplotlib; another python3 earlier on PATH may not.
    std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    std::string cmd = python + " '" + tmpScript + "' '" + csv + "' '" + png + ".tmp.png' '" + title + "'";
    int rc = std::system(cmd.c_str());
    std::filesystem::remove(tmpScript);
    if (rc != 0) throw Error(png, "plotting failed (python3 with matplotlib is needed)");
    std::filesystem::rename(png + ".tmp.png", png);
    std::printf("%s: plot written\n", png.c_str());
}

void finishRenderOptions(RenderSettings& rs, const std::string& mode) {
    rs.mode = mode == "naive" ? RenderMode::Naive : RenderMode::Packet;
    findSampler(rs.sampler); // validates the name (the render builds the sampler, once)
    parseTiling(rs.tiling);
}

TraceWidth parseTraceWidth(const std::string& s) {
    if (s == "16") return TraceWidth::W16;
    if (s == "2x8") return TraceWidth::W8x2;
    if (s == "adaptive") return TraceWidth::Adaptive;
    if (s == "coherent") return TraceWidth::Coherent;
    return TraceWidth::Auto;
}

void applyCameraOverrides(CameraDesc& c, const SceneOverrides& ov) {
    if (ov.aperture >= 0.0f) c.aperture = ov.aperture;
    if (ov.focus > 0.0f) c.focusDistance = ov.focus;
    if (ov.time >= 0.0f) {
        float len = c.shutterClose - c.shutterOpen;
        c.shutterOpen = ov.time;
        c.shutterClose = std::min(1.0f, ov.time + len);
    }
    if (!std::isnan(ov.exposure)) c.exposure = ov.exposure;
    if (ov.shutter >= 0.0f) c.shutterClose = std::min(1.0f, c.shutterOpen + ov.shutter);
}

void applyOverrides(Scene& scene, const SceneOverrides& ov) {
    applyCameraOverrides(scene.camera, ov);
    if (ov.lightSize >= 0.0f)
        for (Light& l : scene.lights)
            l.size = glm::vec2(ov.lightSize);
    if (ov.noSky && scene.hasSky && !scene.environment.map.empty()) {
        glm::vec3 mean(0.0f);
        for (const glm::vec3& c : scene.environment.map)
            mean += c;
        scene.environment.color = mean / float(scene.environment.map.size());
        scene.environment.map.clear();
        scene.hasSky = false;
    }
    if (ov.phongExp > 0.0f)
        for (Material& m : scene.materials)
            if (m.reflects()) m.glossExponent = ov.phongExp;
}

const std::vector<std::string>& featureNames() {
    static const std::vector<std::string> names = {"dof", "soft-shadows", "gloss", "motion-blur"};
    return names;
}

void isolateFeature(Scene& s, const std::string& f, int frame) {
    const std::vector<std::string>& names = featureNames();
    if (std::find(names.begin(), names.end(), f) == names.end())
        throw Error("--feature",
                    "unknown feature \"" + f + "\" (known: dof, soft-shadows, gloss, motion-blur)");
    if (f != "soft-shadows")
        for (Light& l : s.lights)
            l.size = glm::vec2(0.0f);
    if (f != "gloss")
        for (Material& m : s.materials)
            m.glossExponent = 0.0f;
    if (f != "motion-blur") s.animation.shutter = 0.0f;
    if (frame >= 0) s.setFrame(float(frame));
    // After posing: the camera path sets the lens and shutter again.
    if (f != "motion-blur") s.camera.shutterClose = s.camera.shutterOpen;
    if (f != "dof") s.camera.aperture = 0.0f;
}

nlohmann::json makeReport(const Renderer& r, const RenderSettings& rs, const RenderStats& st) {
    nlohmann::json j;
    j["scene"] = r.scene().source;
    j["width"] = rs.width;
    j["height"] = rs.height;
    j["spp"] = rs.spp;
    j["mode"] = rs.mode == RenderMode::Packet ? "packet" : "naive";
    j["threads"] = rs.threads > 0 ? rs.threads : int(std::thread::hardware_concurrency());
    j["sampler"] = rs.sampler;
    j["tiling"] = rs.tiling;
    j["trace_width"] = Tracer::widthName(r.tracer().width());
    j["seconds"] = {{"build", r.buildSeconds()}, {"render", st.renderSeconds}};
    // Per ray type: rays, packets, mean active lanes and thread-seconds inside Embree; then where
    // the rest of the time went, so that embree_fraction = Embree / all thread-seconds in tiles.
    nlohmann::json rays, packets, traversal;
    for (int t = 0; t < kRayTypeCount; ++t) {
        const char* name = rayTypeName(RayType(t));
        rays[name] = st.rays[size_t(t)];
        double mean =
            st.packets[size_t(t)] ? double(st.activeLanes[size_t(t)]) / double(st.packets[size_t(t)]) : 0.0;
        packets[name] = {{"count", st.packets[size_t(t)]}, {"mean_active", mean}};
        if (st.timed) {
            double s = st.traceSeconds[size_t(t)];
            traversal[name] = {
                {"thread_seconds", s},
                {"mrays_per_thread_second", s > 0 ? double(st.rays[size_t(t)]) / s * 1e-6 : 0.0}};
        }
    }
    j["rays"] = rays;
    j["packets"] = packets;
    j["nonfinite_samples"] = st.nonfiniteSamples;
    if (st.volumeRays > 0)
        j["volumes"] = {{"rays", st.volumeRays},
                        {"steps", st.volumeSteps},
                        {"steps_per_ray", double(st.volumeSteps) / double(st.volumeRays)}};
    if (st.timed) {
        j["traversal"] = traversal;
        double embree = st.embreeSeconds();
        nlohmann::json time = {{"embree", embree}, {"tiles", st.tileSeconds}};
        if (rs.mode == RenderMode::Packet) {
            time["shading"] = st.shadeSeconds;
            if (st.volumeRays > 0) time["volumes"] = st.volumeSeconds; // marching, with its shadow packets
            time["scheduling"] = std::max(0.0, st.tileSeconds - embree - st.shadeSeconds - st.volumeSeconds);
        } else {
            time["shading_and_scheduling"] = std::max(0.0, st.tileSeconds - embree);
        }
        j["thread_seconds"] = time;
        j["embree_fraction"] = st.tileSeconds > 0 ? embree / st.tileSeconds : 0.0;
        j["timing_stride"] =
            rs.timingStride; // thread-seconds other than tiles are estimates from 1 in this many
    }
    j["mrays_per_second"] = double(st.totalRays()) / st.renderSeconds * 1e-6;
    const Scene& sc = r.scene();
    j["triangles"] = {{"static", sc.triangleCount(false)},
                      {"moving", sc.triangleCount(true)},
                      {"instanced", sc.instancedTriangleCount()},
                      {"prototypes", sc.prototypeTriangleCount()}};
    j["instances"] = sc.instances.size();
    Scene::Memory mem = sc.memory();
    size_t embree = r.tracer().embreeBytes(), buffers = r.tracer().geometryBufferBytes();
    j["memory_bytes"] = {{"embree", embree},
                         {"embree_geometry", buffers},
                         {"embree_bvh", embree > buffers ? embree - buffers : 0},
                         {"scene_geometry", mem.vertexBytes},
                         {"corner_normals", mem.cornerNormalBytes},
                         {"instances", mem.instanceBytes}};
    j["features"] = r.scene().features();
    glm::vec3 lo, hi;
    r.scene().bounds(lo, hi);
    j["bounds"] = {{"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}};
    return j;
}

int reportParseError(const CLI::App& app, const CLI::ParseError& e, const std::string& program) {
    if (e.get_exit_code() == 0) {
        if (e.get_name() == "CallForHelp" || e.get_name() == "CallForAllHelp")
            std::fputs(app.help().c_str(), stdout);
        return 0;
    }
    std::fprintf(stderr, "%s: %s (see --help)\n", program.c_str(), e.what());
    return 2;
}

void writeTextAtomically(const std::string& path, const std::string& text) {
    std::string tmp = path + ".tmp" + std::to_string(getpid());
    {
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        if (!out) throw Error(path, "cannot write file");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Error(path, "cannot write file");
    }
}

} // namespace drt
