#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "renderer/camera.h"
#include "renderer/image.h"
#include "renderer/packet.h"
#include "renderer/scene.h"
#include "renderer/shading.h"
#include "renderer/tracer.h"
#include "sampling/registry.h"
#include "sampling/sampler.h"

namespace drt {

enum class RenderMode { Packet, Naive };

/// What one render does; scene-level overrides (aperture, light size, ...) are applied to the
/// Scene before the Renderer is made.
struct RenderSettings : ShadingSettings {
    int width = 512, height = 512;
    int spp = 16;                    // samples per pixel the sampler is made for
    int firstSample = 0, sampleCount = 0; // render samples [first, first + count) of those (0: all);
                                          // the image is their mean (progressive accumulation)
    RenderMode mode = RenderMode::Packet;
    int threads = 0;                 // 0 = all hardware threads
    bool pinhole = false;            // ignore the lens (testing: must equal aperture 0)
    bool timeRayTypes = false;       // time the Embree queries per ray type (RenderStats::traceSeconds)
    int timingStride = 16;           // time a random 1 in this many packets (a power of two; 1: every one)
    std::string sampler = "coop-sudoku";
    std::string tiling = "sudoku16"; // for pattern samplers: regular4 or sudoku16
    int tileStride = 1, tileOffset = 0; // render only the 16x16 tiles t with t % stride == offset (others
                                        // stay black): one frame split across processes (MPI)
    bool volumes = true;             // march the scene's volumes (false: render as if it had none)
    float volumeStepScale = 1.0f;    // march step relative to the volumes' own (< 1: a finer reference)
};

/// Counters of one render, summed over threads. Thread-seconds are measured with the TSC: always
/// in packet mode, per single ray in naive mode only with timeRayTypes; only a random 1 in
/// timingStride of the queries (and of the packets shaded) are timed and the sums scaled by their
/// counts (a TSC read costs ~20 ns on some VMs: a few percent of a frame if taken around every packet).
struct RenderStats {
    std::array<uint64_t, kRayTypeCount> rays{};
    std::array<uint64_t, kRayTypeCount> packets{};
    std::array<uint64_t, kRayTypeCount> activeLanes{}; // sum of active lanes over packets
    std::array<uint64_t, kRayTypeCount> triangleTests{}; // ray-triangle tests (instrumented renderers only)
    std::array<double, kRayTypeCount> traceSeconds{};  // thread-seconds inside Embree per ray type
    std::array<uint64_t, kRayTypeCount> timedQueries{}; // queries that were timed (the rest are estimated)
    double shadeSeconds = 0.0;   // thread-seconds shading packets (packet mode)
    double tileSeconds = 0.0;    // thread-seconds in tiles: Embree + shading + scheduling
    double renderSeconds = 0.0;  // wall-clock seconds of the render
    uint64_t nonfiniteSamples = 0; // samples whose radiance was NaN or Inf (written as black)
    uint64_t volumeRays = 0;     // volume marches (one per primary packet; one per ray in naive mode)
    uint64_t volumeSteps = 0;    // density lookups of those marches
    double volumeSeconds = 0.0;  // thread-seconds marching (packet mode; with its shadow packets)
    bool timed = false;          // traceSeconds were measured
    uint64_t totalRays() const { return rays[0] + rays[1] + rays[2] + rays[3]; }
    double embreeSeconds() const { return traceSeconds[0] + traceSeconds[1] + traceSeconds[2] + traceSeconds[3]; }
};

/// Arbitrary output variables of a render, box-filtered over each pixel's samples like the image:
/// the camera ray's hit distance (0 where it misses) and the unit geometric normal facing the camera
/// (zero where it misses).
struct Aovs {
    Image depth, normal;
};

/// Where a render's pixels go instead of a returned image (progressive accumulation, on the render
/// threads as each tile ends): `*sum` += pixel * weight, then `*mean` = `*sum` * scale. Both are
/// sized like the render; every tile is rendered (tileStride 1). With `rgba` (4 bytes per pixel,
/// rows as the image's), the mean through `display` goes there too, as toRgba8 makes it: the
/// window's texture, converted while the tile's pixels are in cache.
struct Accumulation {
    Image* sum = nullptr;
    Image* mean = nullptr;
    float weight = 1.0f, scale = 1.0f;
    unsigned char* rgba = nullptr;
    Display display{};
};

/// A scene made ready to render: light geometry added, Embree BVH built. Renders with either the
/// packet scheduler or the naive per-ray twin, from the same sample values.
class Renderer {
  public:
    /// `instrumented`: count ray-triangle tests per ray type (Tracer's instrumented mode; slower).
    Renderer(Scene scene, TraceWidth width = TraceWidth::Auto, bool instrumented = false);
    ~Renderer();
    Image render(const RenderSettings& settings, RenderStats* stats = nullptr, struct Aovs* aovs = nullptr) const;
    /// The same render, its pixels accumulated into `acc` instead of returned.
    void renderInto(const RenderSettings& settings, const Accumulation& acc, RenderStats* stats = nullptr) const;
    /// Poses the scene at an animation frame: only the moving meshes are rewritten and refitted.
    void setFrame(float frame);
    /// Lets the caller change camera settings between frames (aperture, focus, shutter).
    CameraDesc& camera() { return scene_.camera; }
    /// The materials shading reads (the viewer edits exponents between frames; geometry stays).
    std::vector<Material>& materials() { return scene_.materials; }
    /// Depth along the view direction of the surface seen through film position `film` (pixels)
    /// of a width x height image, through the lens centre; negative when the ray misses.
    float depthAt(glm::vec2 film, int width, int height) const;
    const Scene& scene() const { return scene_; }
    const Tracer& tracer() const { return *tracer_; }
    double buildSeconds() const { return buildSeconds_; }

  private:
    void renderTiles(const RenderSettings& settings, RenderStats* stats, Aovs* aovs, Image* img, const Accumulation* acc) const;
    Scene scene_;
    std::unique_ptr<Tracer> tracer_;
    std::vector<Volume> volumes_;         // the scene's media, made once (noise fields)
    std::unique_ptr<SkyModel> sky_;       // the analytic sky (aerial perspective of primary hits)
    std::vector<MarchLight> marchLights_; // the lights as the volume march sees them
    float farDistance_ = 1.0f;            // past the scene's bounds: distant lights' shadow ray origins
    float shutterDiameter_ = 0.0f;        // of the posed scene over its shutter (light selection)
    double buildSeconds_ = 0.0;
};

/// Progressive rendering: passes of `perPass` samples of a sampler made for `target` samples per
/// pixel, accumulated, so that after target / perPass passes the image is the render at `target`
/// spp (up to float summation order). restart() begins again (after any change of the view).
class Progressive {
  public:
    Progressive(RenderSettings settings, int perPass, int target);
    void restart() { done_ = 0; }
    /// Renders the next pass and writes the mean of the samples so far into `mean` (resized to the
    /// render; every pixel written, so a recycled buffer will do); false (and nothing done) once
    /// the target is reached.
    bool pass(const Renderer& renderer, Image& mean, RenderStats* stats = nullptr);
    /// The same pass, and the mean through `display` into `rgba` (resized; toRgba8's bytes).
    bool pass(const Renderer& renderer, Image& mean, std::vector<unsigned char>& rgba, const Display& display,
              RenderStats* stats = nullptr);
    int samples() const { return done_; }
    int target() const { return target_; }
    bool finished() const { return done_ >= target_; }
    RenderSettings& settings() { return rs_; }

  private:
    bool pass(const Renderer& renderer, Image& mean, unsigned char* rgba, const Display& display, RenderStats* stats);
    RenderSettings rs_;
    int perPass_, target_, done_ = 0;
    Image sum_;
};

/// Seconds to trace a render's primary rays (no shading) on one thread, as packets with the
/// renderer's trace width and as single rays: the traversal part of packet-vs-naive.
struct TraversalTimes {
    double packetSeconds = 0.0, singleSeconds = 0.0;
    uint64_t rays = 0;
};
TraversalTimes measurePrimaryTraversal(const Renderer& renderer, const RenderSettings& settings);

} // namespace drt
