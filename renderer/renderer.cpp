#include "renderer/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <pmmintrin.h>
#include <x86intrin.h>
#include <xmmintrin.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "common/error.h"
#include "renderer/integrator/camera_stage.h"
#include "renderer/integrator/shading.h"
#include "renderer/integrator/wave.h"
#include "renderer/integrator/worker.h"
#include "renderer/kernels/environment_light.h"
#include "renderer/kernels/light.h"
#include "renderer/kernels/material.h"
#include "sampling/hash.h"
#include "sampling/registry.h"

namespace drt {

namespace {

constexpr int kTileSize = 16;
/// Samples shaded together (one wave): a tile at 16 spp. The ray queues collect the secondary
/// rays of a whole wave, so they leave in full packets.
constexpr int kWaveSamples = kTileSize * kTileSize * 16;

using Clock = std::chrono::steady_clock;

/// The settings a render checks before it starts (one error naming what is wrong).
void checkSettings(const RenderSettings& rs) {
    if (rs.width <= 0 || rs.height <= 0 || rs.spp <= 0 || rs.sampleCount < 0 ||
        uint64_t(rs.firstSample) + uint64_t(rs.sampleCount) > uint64_t(rs.spp))
        throw Error("render", "resolution and spp must be positive, and the sample range within spp");
    if (rs.tileStride < 1 || rs.tileOffset < 0 || rs.tileOffset >= rs.tileStride)
        throw Error("render", "tile share must satisfy 0 <= offset < stride");
    if (rs.timingStride < 1 || rs.timingStride > 256 || (rs.timingStride & (rs.timingStride - 1)) != 0)
        throw Error("render", "timing stride must be a power of two from 1 to 256");
    if (!(rs.aoDistance >= 0.0f) || !std::isfinite(rs.aoDistance) || rs.aoSamples < 1 ||
        rs.aoSamples > kMaxAoSamples)
        throw Error("render", "ambient occlusion needs a finite distance >= 0 and 1 to " +
                                  std::to_string(kMaxAoSamples) + " samples");
    if (rs.diffuseBounces > kMaxDiffuseBounces)
        throw Error("render", "diffuse bounces must be at most " + std::to_string(kMaxDiffuseBounces));
}

} // namespace

/// What every tile of one render shares: settings, sampler, camera, the lights and material records
/// shading reads, the volume pass, and where the pixels go.
struct Renderer::Frame {
    const RenderSettings& rs;
    ShadingSettings shadingSettings; // rs's, the scene's diffuse bounces where rs leaves them to it
    int count;                       // samples this render takes of each pixel
    uint32_t first;                  // the first of them, of the spp its sampler is made for
    int block; // pixel blocks that make 16-sample primary packets: 4x4 at 1 spp, 2x2 at 4, 1 at 16
    int tilesX;
    std::unique_ptr<Sampler> sampler;
    const Camera& camera;
    PrimaryOptions popt;
    LightSelection lightSelection;
    const std::vector<ShadeMaterial>& shadeRecords; // (materials may change between renders)
    ShadeMaterialLanes shadeLanes;
    bool marching;
    VolumePass volumePass;
    float pixelSpread; // spacing of the samples' camera rays (a pixel's angle over sqrt(spp))
    Aovs* aovs;
    Image* out;
    const Accumulation* acc;
};

/// The tiles' counters, summed under a lock as each tile ends, and the TSC cycles of its parts.
struct Renderer::Totals {
    std::mutex mutex;
    RenderStats stats;
    SampledCycles trace[kRayTypeCount], shade, volume;
    uint64_t tileCycles = 0;

    void add(const Worker& w, const uint64_t (&testsBefore)[kRayTypeCount], uint64_t cycles) {
        std::lock_guard<std::mutex> lock(mutex);
        for (int t = 0; t < kRayTypeCount; ++t) {
            stats.triangleTests[size_t(t)] += Tracer::triangleTests(RayType(t)) - testsBefore[t];
            stats.rays[size_t(t)] += w.stats.rays[size_t(t)];
            stats.packets[size_t(t)] += w.stats.packets[size_t(t)];
            stats.activeLanes[size_t(t)] += w.stats.activeLanes[size_t(t)];
            trace[t] += w.traceTime[t];
        }
        stats.nonfiniteSamples += w.stats.nonfiniteSamples;
        stats.volumeRays += w.stats.volumeRays;
        stats.volumeSteps += w.stats.volumeSteps;
        volume += w.marchTime;
        shade += w.shadeTime;
        tileCycles += cycles;
    }
};

Renderer::Renderer(Scene scene, TraceWidth width, bool instrumented) : scene_(std::move(scene)) {
    auto t0 = Clock::now();
    scene_.addLightGeometry();
    for (Mesh& m : scene_.meshes)
        m.cacheCornerNormals(); // (static meshes: they never change after this)
    tracer_ = std::make_unique<Tracer>(scene_, width, true, instrumented);
    shutterDiameter_ = shutterDiameter(scene_); // once per pose, not per render
    for (const VolumeDesc& d : scene_.volumes)
        volumes_.emplace_back(d);
    if (scene_.hasSky) sky_ = std::make_unique<SkyModel>(scene_.sky);
    // The environment as a light, unless the scene says it lights nothing or it is black.
    if (scene_.environment.lights) {
        environmentLight_ = std::make_unique<EnvironmentLight>(scene_.environment);
        if (!(maxComponent(environmentLight_->integral()) > 0.0f)) environmentLight_.reset();
    }
    // The lights for the march, brightest first (the first kMaxVisibilityLights cast shadows on it).
    glm::vec3 lo, hi;
    scene_.bounds(lo, hi);
    float diameter = glm::length(hi - lo);
    std::vector<Light> lights = scene_.lights;
    std::stable_sort(lights.begin(), lights.end(), [&](const Light& a, const Light& b) {
        return a.power(0.5f * diameter) > b.power(0.5f * diameter);
    });
    for (const Light& l : lights) {
        MarchLight m;
        m.distant = l.type == LightType::Distant;
        m.position = m.distant ? -l.normal : l.center;
        m.normal = l.normal;
        m.intensity = l.intensity;
        m.lambert = l.type == LightType::Rect;
        SpotRamp ramp =
            l.type == LightType::Spot ? SpotRamp::of(l.spotInner, l.spotOuter) : SpotRamp{0.0f, 1.0f};
        m.spotScale = ramp.scale;
        m.spotOffset = ramp.offset;
        marchLights_.push_back(m);
    }
    buildSeconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
}

Renderer::~Renderer() = default;

void Renderer::setFrame(float frame) {
    scene_.setFrame(frame);
    tracer_->updateMovingGeometry(scene_);
    shutterDiameter_ = shutterDiameter(scene_);
}

Image Renderer::render(const RenderSettings& rs, RenderStats* stats, Aovs* aovs) const {
    Image img(rs.width, rs.height);
    renderTiles(rs, stats, aovs, &img, nullptr);
    return img;
}

void Renderer::renderInto(const RenderSettings& rs, const Accumulation& acc, RenderStats* stats) const {
    auto sized = [&](const Image* im) { return im && im->width == rs.width && im->height == rs.height; };
    if (!sized(acc.sum) || !sized(acc.mean))
        throw Error("render", "accumulation images must be sized like the render");
    if (rs.tileStride != 1) throw Error("render", "an accumulated render renders every tile (tile stride 1)");
    renderTiles(rs, stats, nullptr, nullptr, &acc);
}

namespace {

/// Whether a packet's volume ray (Worker::marchPacket's: pinhole, through a film point of the
/// tile's rectangle) can meet a volume.
bool tileMayMarch(const std::vector<Volume>& volumes, const Camera& cam, int x0, int y0, int x1, int y1) {
    const glm::vec2 film[4] = {
        {float(x0), float(y0)}, {float(x1), float(y0)}, {float(x1), float(y1)}, {float(x0), float(y1)}};
    glm::vec3 eye, edges[4];
    float time;
    for (int i = 0; i < 4; ++i)
        cam.generateRay(film[i], {0.0f, 0.0f}, 0.5f, eye, edges[i], time);
    return pyramidMayMeetVolumes(volumes, eye, edges);
}

PrimaryOptions primaryOptions(const CameraDesc& camera, const RenderSettings& rs, const Filter& filter) {
    PrimaryOptions popt;
    popt.filter = filter.kind() == FilterKind::Box ? nullptr : &filter; // (the box: positions as drawn)
    popt.useLens = camera.aperture > 0.0f && !rs.pinhole;
    popt.useTime = camera.shutterClose > camera.shutterOpen;
    popt.pinhole = rs.pinhole;
    return popt;
}

} // namespace

void Renderer::renderTile(const Frame& f, int tile, Totals& totals) const {
    const RenderSettings& rs = f.rs;
    uint64_t tileStart = __rdtsc();
    uint64_t testsBefore[kRayTypeCount];
    for (int t = 0; t < kRayTypeCount; ++t)
        testsBefore[t] = Tracer::triangleTests(RayType(t));
    // Flush denormals on every render thread.
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    // One set of buffers per render thread, kept across tiles and renders (emptied here, in case a
    // render ended by an exception; waves leave them drained).
    static thread_local Worker::Buffers buffers;
    for (auto& q : buffers.queue)
        q.clear();
    for (auto& q : buffers.shadowQueue)
        q.clear();
    ShadingContext shading{scene_,           *f.sampler,    f.shadingSettings,
                           f.lightSelection, f.pixelSpread, f.shadeRecords.data(),
                           &f.shadeLanes};
    shading.media = f.marching ? &volumes_ : nullptr;
    Worker w{*tracer_,
             shading,
             {},
             rs.timeRayTypes,
             uint32_t(rs.timingStride - 1),
             hashWords(uint32_t(tile), 0x74696d65u),
             {},
             {},
             {},
             buffers};
    int x0 = (tile % f.tilesX) * kTileSize, y0 = (tile / f.tilesX) * kTileSize;
    int x1 = std::min(x0 + kTileSize, rs.width), y1 = std::min(y0 + kTileSize, rs.height);
    // Packets march one volume ray each, from the eye through a point of the tile: none where
    // the pyramid of those rays misses every volume (the naive twin marches every ray).
    if (f.marching) w.pass = &f.volumePass;
    if (f.marching && (rs.mode != RenderMode::Packet || tileMayMarch(volumes_, f.camera, x0, y0, x1, y1)))
        w.volume = &f.volumePass;
    if (sky_ && scene_.hasSky) w.aerial = sky_.get();
    if (rs.mode == RenderMode::Packet) w.rayOrder = rs.rayOrder;
    w.shadowQueue.resize(std::min(std::max<size_t>(1, f.lightSelection.choices()), Worker::kShadowQueues));
    TileFilm film(x0, y0, x1, y1, f.block, f.count, f.aovs != nullptr, buffers.pixels, buffers.sum);
    std::vector<glm::vec4> aovSlots;
    if (f.aovs) w.aov = &aovSlots;
    // The tile's (pixel, sample) pairs in waves; a primary packet never crosses a block, and a wave
    // holds whole packets.
    const CameraSetup setup{*f.sampler, f.popt, f.camera, f.marching};
    for (uint64_t k = 0; k < film.samples();) {
        uint64_t waveEnd = std::min<uint64_t>(film.samples(), k + kWaveSamples);
        w.radiance.assign(size_t(waveEnd - k), glm::vec3(0.0f));
        bool signedFilter = f.popt.filter && f.popt.filter->signedLobes();
        if (signedFilter) w.filterWeight.assign(size_t(waveEnd - k), 1.0f);
        if (f.aovs) aovSlots.assign(size_t(waveEnd - k), glm::vec4(0.0f));
        const CameraWave wave{film.pixels(), k, waveEnd, f.count, f.first, f.block};
        if (rs.mode == RenderMode::Packet)
            tracePacketWave(w, setup, wave);
        else
            traceNaiveWave(w, setup, wave);
        if (signedFilter) // filter importance sampling's weights: the sign of the filter's lobe
            for (size_t j = 0; j < w.radiance.size(); ++j)
                w.radiance[j] *= w.filterWeight[j];
        w.stats.nonfiniteSamples += film.addWave(k, w.radiance, aovSlots);
        k = waveEnd;
    }
    film.write(rs.width, f.out, f.acc, f.aovs, buffers.rgba);
    totals.add(w, testsBefore, __rdtsc() - tileStart);
}

LightSelection Renderer::lightsFor(const RenderSettings& rs) const {
    // Ambient occlusion carries the environment's light instead of its light samples.
    bool ao = rs.aoDistance > 0.0f;
    LightSelection lights(scene_, shutterDiameter_, ao ? nullptr : environmentLight_.get());
    if (ao) lights.ambient = environmentLight_.get();
    return lights;
}

void Renderer::renderTiles(const RenderSettings& rs, RenderStats* statsOut, Aovs* aovs, Image* out,
                           const Accumulation* acc) const {
    checkSettings(rs);
    auto t0 = Clock::now();
    uint64_t tsc0 = __rdtsc();
    const int count = rs.sampleCount > 0 ? rs.sampleCount : rs.spp;
    const std::vector<ShadeMaterial> records = shadeMaterials(scene_.materials);
    const Camera camera(scene_.camera, rs.width, rs.height);
    const Filter filter(rs.filter.value_or(scene_.filter));
    ShadingSettings shadingSettings = rs;
    if (shadingSettings.diffuseBounces < 0) shadingSettings.diffuseBounces = scene_.diffuseBounces;
    const Frame f{rs,
                  shadingSettings,
                  count,
                  uint32_t(rs.firstSample),
                  count == 1 ? 4 : (count <= 4 ? 2 : 1),
                  (rs.width + kTileSize - 1) / kTileSize,
                  makeSampler(rs.sampler, rs.spp, rs.tiling, rs.samplerSeed),
                  camera,
                  primaryOptions(scene_.camera, rs, filter),
                  lightsFor(rs),
                  records,
                  ShadeMaterialLanes(records),
                  rs.volumes && !volumes_.empty(),
                  VolumePass{volumes_, marchLights_, camera, scene_.seconds(),
                             uint32_t(int32_t(std::floor(scene_.frame))),
                             std::max(rs.volumeStepScale, 1e-3f)},
                  2.0f * std::tan(glm::radians(scene_.camera.fovY) * 0.5f) / float(rs.height) /
                      std::sqrt(float(rs.spp)),
                  aovs,
                  out,
                  acc};
    if (aovs) aovs->depth = aovs->normal = Image(rs.width, rs.height);
    const int tiles = f.tilesX * ((rs.height + kTileSize - 1) / kTileSize);
    Totals totals;
    int threads = rs.threads > 0 ? rs.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& r) {
            for (int t = r.begin(); t != r.end(); ++t)
                if (t % rs.tileStride == rs.tileOffset) renderTile(f, t, totals); // this process's share
        });
    });
    RenderStats& total = totals.stats;
    total.renderSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    // TSC cycles to seconds, calibrated over this render.
    double secondsPerCycle = total.renderSeconds / double(std::max<uint64_t>(1, __rdtsc() - tsc0));
    total.timed = rs.mode == RenderMode::Packet || rs.timeRayTypes;
    for (int t = 0; t < kRayTypeCount; ++t) {
        total.traceSeconds[size_t(t)] = totals.trace[t].estimate() * secondsPerCycle;
        total.timedQueries[size_t(t)] = totals.trace[t].timed;
    }
    total.shadeSeconds = totals.shade.estimate() * secondsPerCycle;
    total.volumeSeconds = totals.volume.estimate() * secondsPerCycle;
    total.tileSeconds = double(totals.tileCycles) * secondsPerCycle;
    if (statsOut) *statsOut = total;
}

float Renderer::depthAt(glm::vec2 film, int width, int height) const {
    Camera camera(scene_.camera, width, height);
    glm::vec3 org, dir;
    float time;
    camera.generateRay(film, {0.0f, 0.0f}, 0.5f, org, dir, time);
    RayHit1 r{};
    r.orgX = org.x;
    r.orgY = org.y;
    r.orgZ = org.z;
    r.dirX = dir.x;
    r.dirY = dir.y;
    r.dirZ = dir.z;
    r.tfar = INFINITY;
    r.time = time;
    r.mask = ~0u;
    tracer_->intersect1(r);
    if (r.geomID == kInvalidId) return -1.0f;
    // Focus distance is measured along the view direction.
    glm::vec3 forward = glm::normalize(scene_.camera.target - scene_.camera.position);
    return r.tfar * glm::dot(dir, forward);
}

} // namespace drt
