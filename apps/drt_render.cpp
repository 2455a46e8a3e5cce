// drt-render: renders a scene (project JSON or glTF) to EXR/PNG, optionally with a JSON report.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <type_traits>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#ifdef DRT_WITH_MPI
#include <mpi.h>
#endif

#include "apps/options.h"
#include "common/error.h"
#include "renderer/film/background_writer.h"
#include "renderer/renderer.h"

namespace {

/// This process's place in an MPI job (size 1 when not started by mpirun).
struct Cluster {
    int rank = 0, size = 1;
    bool mpi = false;
    /// Sums a buffer (floats or 64-bit counts) onto rank 0 (tiles rendered elsewhere are zero here:
    /// the sum is exact).
    template <class T> void sumToRoot(T* data, size_t n) const {
        static_assert(std::is_same_v<T, float> || std::is_same_v<T, uint64_t>);
#ifdef DRT_WITH_MPI
        if (size > 1)
            MPI_Reduce(rank == 0 ? MPI_IN_PLACE : data, data, int(n),
                       std::is_same_v<T, float> ? MPI_FLOAT : MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
#else
        (void)data, (void)n;
#endif
    }
    void broadcast(std::vector<int>& v) const {
#ifdef DRT_WITH_MPI
        if (size == 1) return;
        int n = int(v.size());
        MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
        v.resize(size_t(n));
        if (n > 0) MPI_Bcast(v.data(), n, MPI_INT, 0, MPI_COMM_WORLD);
#else
        (void)v;
#endif
    }
};

Cluster cluster;

/// MPI only under a launcher (mpirun sets these): a plain run needs no MPI runtime at all.
void startCluster(int& argc, char**& argv) {
#ifdef DRT_WITH_MPI
    if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK")) {
        MPI_Init(&argc, &argv);
        MPI_Comm_rank(MPI_COMM_WORLD, &cluster.rank);
        MPI_Comm_size(MPI_COMM_WORLD, &cluster.size);
        cluster.mpi = true;
    }
#else
    (void)argc, (void)argv;
#endif
}

/// Ends the job: every rank returns `status`; an error on one rank aborts them all (no hang).
int finishCluster(int status) {
#ifdef DRT_WITH_MPI
    if (cluster.mpi) {
        if (status != 0 && cluster.size > 1) MPI_Abort(MPI_COMM_WORLD, status);
        MPI_Finalize();
    }
#endif
    return status;
}

/// One frame split into tiles across the ranks: each renders every size-th tile, rank 0 sums the
/// images (pixels of other ranks' tiles are zero) and the ray counts. Rank 0 gets the frame.
drt::Image renderShared(const drt::Renderer& renderer, drt::RenderSettings rs, drt::RenderStats& stats,
                        size_t& bytesSent) {
    rs.tileStride = cluster.size;
    rs.tileOffset = cluster.rank;
    drt::Image img = renderer.render(rs, &stats);
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
    cluster.sumToRoot(&img.pixels[0].x, img.pixels.size() * 3);
    cluster.sumToRoot(stats.rays.data(), stats.rays.size());
    bytesSent = cluster.size > 1 ? img.pixels.size() * sizeof(glm::vec3) * size_t(cluster.size - 1) : 0;
    return img;
}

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
    drt::Encoding encoding; // --exr-compression
    bool resume = false;    // --frames: skip frames whose outputs exist and read back whole
    std::string aov;        // "depth", "normal" or "depth,normal": EXR images beside each output
    std::string mp4;        // --frames: an MP4 of the PNG sequence (ffmpeg, when installed)
};

/// The AOV files of output `out`: <stem>_depth.exr and <stem>_normal.exr beside it.
void writeAovs(const Options& o, const drt::Aovs& a, const std::string& out) {
    std::filesystem::path p(out);
    auto beside = [&](const char* what) {
        return (p.parent_path() / (p.stem().string() + "_" + what + ".exr")).string();
    };
    if (o.aov.find("depth") != std::string::npos) drt::writeImage(a.depth, beside("depth"), {}, o.encoding);
    if (o.aov.find("normal") != std::string::npos)
        drt::writeImage(a.normal, beside("normal"), {}, o.encoding);
}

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
            if (img.width != o.render.width || img.height != o.render.height || !drt::allFinite(img))
                return false;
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
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
    return buf;
}

/// The batch's PNG sequence as an MP4 (--mp4), through ffmpeg.
void makeVideo(const Options& o, float fps, int firstFrame, int lastFrame) {
    // The PNG sequence as an MP4, through ffmpeg when it is installed.
    std::string png;
    for (const std::string& out : o.outputs)
        if (std::filesystem::path(out).extension() == ".png") png = out;
    std::filesystem::path pp(png);
    std::string pattern = pp.string().find('%') != std::string::npos
                              ? pp.string()
                              : (pp.parent_path() / (pp.stem().string() + "_%04d.png")).string();
    std::string cmd = "ffmpeg -y -loglevel error -framerate " + std::to_string(int(std::lround(fps))) +
                      " -start_number " + std::to_string(firstFrame) + " -i '" + pattern +
                      "' -pix_fmt yuv420p -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' '" + o.mp4 + "'";
    if (std::system(cmd.c_str()) != 0) throw drt::Error(o.mp4, "ffmpeg could not make the video");
    std::printf("%s: video of frames %d-%d\n", o.mp4.c_str(), firstFrame, lastFrame);
}

/// One line of a batch's progress: a bar redrawn in place on a terminal, a line per frame otherwise.
void printProgress(const Options& o, bool tty, int f, size_t done, size_t count, double seconds, double mrays,
                   double eta) {
    if (tty) {
        // One line redrawn in place: a bar, frames done, ETA and the rate.
        int width = 30, filled = int(double(width) * double(done) / double(count));
        std::printf("\r[%s%s] %zu/%zu frames, ETA %s, %.1f Mrays/s   ",
                    std::string(size_t(filled), '#').c_str(),
                    std::string(size_t(width - filled), '.').c_str(), done, count, clock(eta).c_str(), mrays);
        if (done == count) std::printf("\n");
    } else {
        std::printf("frame %d (%zu/%zu): %.3f s, %.2f Mrays/s, ETA %s -> %s\n", f, done, count, seconds,
                    mrays, clock(eta).c_str(), framePath(o.outputs.front(), f).c_str());
    }
}

/// A batch render of frames [firstFrame, lastFrame] along the animation path (--frames).
int renderBatch(const Options& o, drt::Scene scene, int firstFrame, int lastFrame) {
    // Batch render of an animation path: the BVH is built once, then only moving meshes change.
    // Each frame's images are written whole (temporary name, then rename), so a killed run
    // leaves only complete frames; --resume skips those. They are written on a writer thread while
    // the next frame renders. A CSV log beside the images gets a line per frame (render, pose and
    // write seconds); progress goes to stdout (a bar on a terminal, plain lines otherwise).
    // Across MPI ranks: with at least as many frames as ranks, frame k of the range goes to rank
    // k % size (static interleave; each rank writes its own frames); with fewer, every frame is
    // split into tiles across all ranks and rank 0 writes it.
    int count = lastFrame - firstFrame + 1;
    bool splitFrames = cluster.size > 1 && count < cluster.size;
    std::vector<int> todo;
    int skipped = 0;
    if (!splitFrames || cluster.rank == 0)
        for (int f = firstFrame; f <= lastFrame; ++f) {
            if (!splitFrames && (f - firstFrame) % cluster.size != cluster.rank) continue;
            if (o.resume && frameComplete(o, f))
                ++skipped;
            else
                todo.push_back(f);
        }
    if (splitFrames) cluster.broadcast(todo);
    bool writer = !splitFrames || cluster.rank == 0; // writes images, logs and progress
    std::filesystem::path first(o.outputs.front());
    std::string logName =
        first.stem().string() + "_frames" +
        (cluster.size > 1 && !splitFrames ? "_rank" + std::to_string(cluster.rank) : std::string()) + ".csv";
    std::string logPath = (first.parent_path() / logName).string();
    bool logExists = std::filesystem::exists(logPath);
    std::ofstream log;
    if (writer) {
        log.open(logPath, o.resume ? std::ios::app : std::ios::trunc);
        if (!log) throw drt::Error(logPath, "cannot write the frame log");
        if (!o.resume || !logExists)
            log << "frame,seconds,primary_rays,shadow_rays,reflection_rays,refraction_rays,mrays_per_"
                   "second,pose_seconds,write_seconds\n";
    }
    // Progress from rank 0 only (its share of the frames).
    bool talk = cluster.rank == 0;
    if (skipped > 0 && talk) std::printf("resume: %d of %d frames already complete\n", skipped, count);
    if (cluster.size > 1 && talk)
        std::printf("mpi: %d ranks, %s\n", cluster.size,
                    splitFrames ? "each frame split into tiles (rank 0 composites)"
                                : "frames interleaved across ranks");
    bool tty = isatty(fileno(stdout));
    size_t bytesSent = 0;
    float fps = scene.animation.fps;
    drt::Renderer renderer(std::move(scene), drt::parseTraceWidth(o.width));
    drt::Display display{0.0f, drt::parseToneMap(o.toneMap, "--tonemap")};
    double total = 0;
    uint64_t totalRays = 0;
    bool posed = true; // the renderer is at firstFrame
    drt::BackgroundWriter files(2);
    for (size_t i = 0; i < todo.size(); ++i) {
        int f = todo[i];
        auto poseStart = std::chrono::steady_clock::now();
        if (!(posed && f == firstFrame)) {
            renderer.setFrame(float(f));
            drt::applyCameraOverrides(renderer.camera(), o.overrides);
        }
        posed = false;
        double poseSeconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - poseStart).count();
        drt::RenderStats stats;
        drt::Aovs aovs;
        drt::Image img = splitFrames ? renderShared(renderer, o.render, stats, bytesSent)
                                     : renderer.render(o.render, &stats, o.aov.empty() ? nullptr : &aovs);
        display.exposure = renderer.camera().exposure;
        if (!writer) continue;
        total += stats.renderSeconds;
        totalRays += stats.totalRays();
        double mrays = double(stats.totalRays()) / stats.renderSeconds * 1e-6;
        // On the writer thread: the images under temporary names, the frame's log line, then the
        // images renamed into place. A run killed before the renames renders the frame again on
        // --resume (and may log it twice); one killed after has the frame whole and logged.
        bool withAovs = !o.aov.empty() && !splitFrames;
        files.submit([&o, &log, f, mrays, poseSeconds, withAovs, display, stats, img = std::move(img),
                      aovs = std::move(aovs)] {
            auto writeStart = std::chrono::steady_clock::now();
            if (withAovs) writeAovs(o, aovs, framePath(o.outputs.front(), f));
            std::vector<std::string> paths;
            for (const std::string& out : o.outputs)
                paths.push_back(framePath(out, f));
            std::vector<std::string> written = drt::writeImagesUnplaced(img, paths, display, o.encoding);
            double writeSeconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - writeStart).count();
            log << f << ',' << stats.renderSeconds << ',' << stats.rays[0] << ',' << stats.rays[1] << ','
                << stats.rays[2] << ',' << stats.rays[3] << ',' << mrays << ',' << poseSeconds << ','
                << writeSeconds << '\n';
            log.flush();
            for (size_t k = 0; k < written.size(); ++k)
                drt::placeImage(written[k], framePath(o.outputs[k], f));
        });
        size_t done = i + 1;
        double eta = total / double(done) * double(todo.size() - done);
        if (!talk) continue;
        printProgress(o, tty, f, done, todo.size(), stats.renderSeconds, mrays, eta);
        std::fflush(stdout);
    }
    files.finish();
    if (!talk) return 0;
    if (!todo.empty())
        std::printf("%zu frames%s, %.3f s per frame, %.2f Mrays/s; log %s\n", todo.size(),
                    cluster.size > 1 && !splitFrames ? " on rank 0" : "", total / double(todo.size()),
                    double(totalRays) / total * 1e-6, logPath.c_str());
    else
        std::printf("nothing to render: every frame is complete\n");
    if (splitFrames) std::printf("mpi: %zu bytes sent to rank 0 per frame\n", bytesSent);
    if (!o.mp4.empty() && cluster.size == 1) makeVideo(o, fps, firstFrame, lastFrame);
    return 0;
}

/// One image of the scene (at --frame, when given).
int renderOne(const Options& o, drt::Scene scene) {
    drt::Renderer renderer(std::move(scene), drt::parseTraceWidth(o.width));
    drt::RenderStats stats;
    if (cluster.rank == 0)
        std::fprintf(stderr, "drt-render: %s, %dx%d, %d spp, %s mode, trace width %s\n", o.scene.c_str(),
                     o.render.width, o.render.height, o.render.spp, o.mode.c_str(),
                     drt::Tracer::widthName(renderer.tracer().width()));
    size_t bytesSent = 0;
    drt::Aovs aovs;
    drt::Image img = cluster.size > 1 ? renderShared(renderer, o.render, stats, bytesSent)
                                      : renderer.render(o.render, &stats, o.aov.empty() ? nullptr : &aovs);
    if (cluster.rank != 0) return 0;
    if (!o.aov.empty() && cluster.size == 1) writeAovs(o, aovs, o.outputs.front());
    if (cluster.size > 1)
        std::fprintf(stderr, "drt-render: mpi: %d ranks, tiles split, %zu bytes sent to rank 0\n",
                     cluster.size, bytesSent);
    drt::Display display{renderer.camera().exposure, drt::parseToneMap(o.toneMap, "--tonemap")};
    drt::writeImages(img, o.outputs, display, o.encoding);
    double mrays = double(stats.totalRays()) / stats.renderSeconds * 1e-6;
    // The rays of every type (diffuse only when the render takes diffuse bounces).
    std::string perType;
    for (int t = 0; t < drt::kRayTypeCount; ++t)
        if (t < int(drt::RayType::Diffuse) || stats.rays[size_t(t)] > 0)
            perType += (t ? ", " : "") + std::to_string(stats.rays[size_t(t)]) + " " +
                       drt::rayTypeName(drt::RayType(t));
    std::printf("%s: build %.3f s, render %.3f s, %.2f Mrays/s (%llu rays: %s)\n", o.outputs.front().c_str(),
                renderer.buildSeconds(), stats.renderSeconds, mrays, (unsigned long long)stats.totalRays(),
                perType.c_str());
    if (!o.report.empty()) {
        nlohmann::json j = drt::makeReport(renderer, o.render, stats);
        drt::writeTextAtomically(o.report, j.dump(2) + "\n");
    }
    return 0;
}

int run(const Options& o) {
    drt::Scene scene = drt::loadScene(o.scene);
    for (const std::string& w : scene.warnings)
        std::fprintf(stderr, "drt-render: warning: %s\n", w.c_str());
    int firstFrame = o.frame, lastFrame = o.frame;
    if (!o.frames.empty()) {
        if (std::sscanf(o.frames.c_str(), "%d:%d", &firstFrame, &lastFrame) != 2 || firstFrame < 0 ||
            lastFrame < firstFrame)
            throw drt::Error("--frames", "expected A:B with 0 <= A <= B, got " + o.frames);
    }
    if (firstFrame >= 0) {
        if (scene.animation.frames == 0)
            throw drt::Error(o.scene, "the scene has no animation (--frame needs one)");
        if (lastFrame >= scene.animation.frames)
            throw drt::Error("--frame", "frame " + std::to_string(lastFrame) + " is past the scene's " +
                                            std::to_string(scene.animation.frames) + " frames");
        scene.setFrame(float(firstFrame));
    }
    drt::applyOverrides(scene, o.overrides);
    if (!o.frames.empty()) return renderBatch(o, std::move(scene), firstFrame, lastFrame);
    return renderOne(o, std::move(scene));
}

} // namespace

int runMain(int argc, char** argv);

int main(int argc, char** argv) {
    drt::stopIdleBlasThreads();
    startCluster(argc, argv);
    return finishCluster(runMain(argc, argv));
}

int runMain(int argc, char** argv) {
    Options o;
    CLI::App app{"drt-render: interactive distribution ray tracer, batch renderer"};
    app.add_option("scene", o.scene, "Scene file (.json, .gltf, .glb)")->required();
    app.add_option("-o,--output", o.outputs, "Output image (.exr or .png); repeat for several formats")
        ->required();
    drt::addRenderOptions(app, o.render, o.overrides, o.mode, o.width);
    app.add_option("--tonemap", o.toneMap, "Tone map of PNG output: filmic (default; never clips) or clamp")
        ->check(CLI::IsMember({"filmic", "clamp"}));
    app.add_option(
           "--exr-compression", o.encoding.exrCompression,
           "Lossless codec of EXR output: zip (default), piz (faster on noisy images), zips, rle, none")
        ->check(CLI::IsMember({"zip", "piz", "zips", "rle", "none"}));
    app.add_option("--report", o.report, "Write a JSON report of the render");
    auto* frameOpt = app.add_option("--frame", o.frame, "Render frame F of the scene's animation")
                         ->check(CLI::Range(0, 1000000));
    auto* framesOpt =
        app.add_option("--frames", o.frames,
                       "Render frames A:B of the animation path; outputs get _NNNN (or a %d pattern)")
            ->excludes(frameOpt);
    app.add_option("--aov", o.aov,
                   "Also write <output>_depth.exr and/or <output>_normal.exr (camera-ray hit distance, "
                   "facing geometric normal)")
        ->check(CLI::IsMember({"depth", "normal", "depth,normal", "normal,depth"}));
    app.add_option("--mp4", o.mp4, "With --frames and a .png output: an MP4 of the sequence (needs ffmpeg)")
        ->needs(framesOpt);
    app.add_flag("--resume", o.resume, "With --frames: skip frames whose outputs exist and read back whole")
        ->needs(framesOpt);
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
            if (!dir.empty() && !std::filesystem::is_directory(dir))
                throw drt::Error(out, "output folder does not exist");
        }
        if (!o.mp4.empty()) {
            bool png = false;
            for (const std::string& out : o.outputs)
                png |= std::filesystem::path(out).extension() == ".png";
            if (!png) throw drt::Error("--mp4", "needs a .png output to make the video from");
            if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0)
                throw drt::Error("--mp4", "ffmpeg is not installed (Debian package ffmpeg)");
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
