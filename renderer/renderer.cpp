#include "renderer/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "renderer/shading.h"
#include "sampling/error.h"
#include "sampling/pattern_sampler.h"

namespace drt {

namespace {

constexpr int kTileSize = 16;

using Clock = std::chrono::steady_clock;

/// Writes lane i of a packet: origin, direction, time, [0, tfar], all mask bits.
void storeRay(Ray16& r, int i, glm::vec3 org, glm::vec3 dir, float time, float tfar) {
    r.orgX[i] = org.x; r.orgY[i] = org.y; r.orgZ[i] = org.z;
    r.dirX[i] = dir.x; r.dirY[i] = dir.y; r.dirZ[i] = dir.z;
    r.tnear[i] = 0.0f;
    r.tfar[i] = tfar;
    r.time[i] = time;
    r.mask[i] = 0xffffffffu;
    r.id[i] = uint32_t(i);
    r.flags[i] = 0;
}

/// One ray's place in the work: its sample slot in the primary packet and its path state.
struct Lane {
    PathState state;
    uint8_t slot;
};

/// A packet of rays of one type with its lanes' bookkeeping; active lanes are packed at the front.
struct Batch {
    RayHit16 rh;
    Lane lanes[kPacketSize];
    int count = 0;
    RayType type = RayType::Primary;

    void push(glm::vec3 org, glm::vec3 dir, float time, const Lane& lane) {
        storeRay(rh.ray, count, org, dir, time, INFINITY);
        lanes[count++] = lane;
    }
};

/// Per-thread state of a render.
struct Worker {
    const Tracer& tracer;
    ShadingContext shading;
    RenderStats stats;
    bool timed = false;

    /// Runs an Embree query, timing it per ray type when asked.
    template <class F> void query(RayType t, F&& f) {
        if (!timed) return f();
        auto t0 = Clock::now();
        f();
        stats.traceSeconds[size_t(t)] += std::chrono::duration<double>(Clock::now() - t0).count();
    }

    void count(RayType t, int active) {
        stats.rays[size_t(t)] += uint64_t(active);
        stats.packets[size_t(t)] += 1;
        stats.activeLanes[size_t(t)] += uint64_t(active);
    }

    // --- packet scheduler -------------------------------------------------------------------

    /// Traces a packet, shades its hits, traces the shadow packet they spawn, then recurses into
    /// the reflection and refraction packets. Radiance accumulates per sample slot.
    void tracePacket(Batch& b, glm::vec3* radiance) {
        query(b.type, [&] { tracer.intersect(b.rh, b.count, b.type == RayType::Primary); });
        count(b.type, b.count);
        ShadeResult res[kPacketSize];
        const Ray16& r = b.rh.ray;
        const Hit16& h = b.rh.hit;
        for (int i = 0; i < b.count; ++i) {
            shade(shading, {r.dirX[i], r.dirY[i], r.dirZ[i]}, r.time[i], r.tfar[i],
                  h.geomID[i], h.primID[i], h.u[i], h.v[i], b.lanes[i].state, res[i]);
            radiance[b.lanes[i].slot] += res[i].radiance;
        }
        // Shadow packet: at most one shadow ray per shaded ray, from the light toward the hit.
        alignas(64) Ray16 sh;
        int ns = 0;
        uint8_t shadowOf[kPacketSize];
        for (int i = 0; i < b.count; ++i) {
            if (!res[i].shadow) continue;
            storeRay(sh, ns, res[i].shadowOrg, res[i].shadowDir, r.time[i], kShadowTfar);
            shadowOf[ns++] = uint8_t(i);
        }
        if (ns > 0) {
            query(RayType::Shadow, [&] { tracer.occluded(sh, ns, true); });
            count(RayType::Shadow, ns);
            for (int j = 0; j < ns; ++j)
                if (sh.tfar[j] != -INFINITY) radiance[b.lanes[shadowOf[j]].slot] += res[shadowOf[j]].shadowContribution;
        }
        // Child packets, one per ray type (none built when no lane needs one).
        bool any[kRayTypeCount] = {};
        for (int i = 0; i < b.count; ++i)
            if (res[i].child) any[size_t(res[i].childType)] = true;
        for (RayType type : {RayType::Reflection, RayType::Refraction}) {
            if (!any[size_t(type)]) continue;
            Batch child;
            child.type = type;
            for (int i = 0; i < b.count; ++i)
                if (res[i].child && res[i].childType == type)
                    child.push(res[i].childOrg, res[i].childDir, r.time[i], {res[i].childState, b.lanes[i].slot});
            if (child.count > 0) tracePacket(child, radiance);
        }
    }

    // --- naive per-ray twin -----------------------------------------------------------------

    /// One ray at a time, recursion per ray; adds to `acc` in the same order as tracePacket.
    void traceRay(RayType type, glm::vec3 org, glm::vec3 dir, float time, const PathState& st, glm::vec3& acc) {
        RayHit1 r;
        r.orgX = org.x; r.orgY = org.y; r.orgZ = org.z; r.tnear = 0.0f;
        r.dirX = dir.x; r.dirY = dir.y; r.dirZ = dir.z; r.time = time;
        r.tfar = INFINITY; r.mask = 0xffffffffu; r.id = 0; r.flags = 0;
        query(type, [&] { tracer.intersect1(r); });
        stats.rays[size_t(type)] += 1;
        ShadeResult res;
        shade(shading, dir, time, r.tfar, r.geomID, r.primID, r.u, r.v, st, res);
        acc += res.radiance;
        if (res.shadow) {
            RayHit1 s;
            s.orgX = res.shadowOrg.x; s.orgY = res.shadowOrg.y; s.orgZ = res.shadowOrg.z; s.tnear = 0.0f;
            s.dirX = res.shadowDir.x; s.dirY = res.shadowDir.y; s.dirZ = res.shadowDir.z; s.time = time;
            s.tfar = kShadowTfar; s.mask = 0xffffffffu; s.id = 0; s.flags = 0;
            stats.rays[size_t(RayType::Shadow)] += 1;
            bool blocked = false;
            query(RayType::Shadow, [&] { blocked = tracer.occluded1(s); });
            if (!blocked) acc += res.shadowContribution;
        }
        if (res.child) traceRay(res.childType, res.childOrg, res.childDir, time, res.childState, acc);
    }
};

/// Replaces a non-finite sample by black so that no NaN or Inf reaches a pixel.
glm::vec3 finiteOrBlack(glm::vec3 c) {
    return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z) ? c : glm::vec3(0.0f);
}

} // namespace

std::unique_ptr<Sampler> makeSampler(const std::string& name, int spp, const std::string& tiling) {
    parseTiling(tiling); // validates the tiling even for samplers that ignore it
    if (name == "random") return std::make_unique<RandomSampler>(uint32_t(spp));
    if (name == "jittered-pixel") return std::make_unique<JitteredSampler>(uint32_t(spp));
    const auto& strategies = patternStrategies();
    if (std::find(strategies.begin(), strategies.end(), name) == strategies.end()) {
        std::string known;
        for (const auto& n : samplerNames()) known += (known.empty() ? "" : ", ") + n;
        throw Error("--sampler", "unknown sampler \"" + name + "\" (known: " + known + ")");
    }
    return std::make_unique<PatternSampler>(name, parseTiling(tiling), uint32_t(spp));
}

std::vector<std::string> samplerNames() {
    std::vector<std::string> n = patternStrategies();
    n.push_back("jittered-pixel");
    return n;
}

Renderer::Renderer(Scene scene, TraceWidth width) : scene_(std::move(scene)) {
    auto t0 = Clock::now();
    scene_.addLightGeometry();
    tracer_ = std::make_unique<Tracer>(scene_, width);
    buildSeconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
}

Renderer::~Renderer() = default;

void Renderer::setFrame(float frame) {
    scene_.setFrame(frame);
    tracer_->updateMovingGeometry(scene_);
}

Image Renderer::render(const RenderSettings& rs, RenderStats* statsOut) const {
    if (rs.width <= 0 || rs.height <= 0 || rs.spp <= 0) throw Error("render", "resolution and spp must be positive");
    auto t0 = Clock::now();
    std::unique_ptr<Sampler> sampler = makeSampler(rs.sampler, rs.spp, rs.tiling);
    Camera camera(scene_.camera, rs.width, rs.height);
    bool useLens = scene_.camera.aperture > 0.0f && !rs.pinhole;
    bool useTime = scene_.camera.shutterClose > scene_.camera.shutterOpen;
    Image img(rs.width, rs.height);
    int tilesX = (rs.width + kTileSize - 1) / kTileSize, tilesY = (rs.height + kTileSize - 1) / kTileSize;
    // Pixel blocks that make 16-sample primary packets: 4x4 pixels at 1 spp, 2x2 at 4 spp, one pixel at 16.
    int block = rs.spp == 1 ? 4 : (rs.spp <= 4 ? 2 : 1);
    std::mutex statsMutex;
    RenderStats total;
    std::vector<glm::vec3> lightEdges;
    for (const RectLight& l : scene_.lights) {
        lightEdges.push_back(l.edgeU());
        lightEdges.push_back(l.edgeV());
    }

    auto renderTile = [&](int tile) {
        // Flush denormals on every render thread.
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
        Worker w{*tracer_, ShadingContext{scene_, *sampler, rs, lightEdges}, {}, rs.timeRayTypes};
        int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
        int x1 = std::min(x0 + kTileSize, rs.width), y1 = std::min(y0 + kTileSize, rs.height);
        for (int by = y0; by < y1; by += block)
            for (int bx = x0; bx < x1; bx += block) {
                // The block's (pixel, sample) pairs in pixel-major, sample-ascending order.
                glm::vec3 sum[16] = {};
                int pixels = 0;
                glm::ivec2 pix[16];
                for (int y = by; y < std::min(by + block, y1); ++y)
                    for (int x = bx; x < std::min(bx + block, x1); ++x) pix[pixels++] = {x, y};
                int total = pixels * rs.spp;
                // One primary ray from its own sample values: the naive twin's path.
                auto primary = [&](int k, glm::vec3& org, glm::vec3& dir, float& time, PathState& st) {
                    int pi = k / rs.spp;
                    st = PathState::start(SampleKey{pix[pi], uint32_t(k % rs.spp), 0});
                    glm::vec2 film = glm::vec2(pix[pi]) + sampler->get2D(st.key, Dim::Pixel);
                    float tu = useTime ? sampler->get1D(st.key, Dim::Time) : 0.0f;
                    if (rs.pinhole)
                        camera.generatePinholeRay(film, tu, org, dir, time);
                    else
                        camera.generateRay(film, useLens ? sampler->get2D(st.key, Dim::Lens) : glm::vec2(0.0f), tu,
                                           org, dir, time);
                    return pi;
                };
                for (int start = 0; start < total; start += kPacketSize) {
                    int n = std::min(kPacketSize, total - start);
                    glm::vec3 radiance[kPacketSize] = {};
                    int pixelOf[kPacketSize];
                    if (rs.mode == RenderMode::Packet) {
                        // Sample values for the packet's lanes, one batch per pixel run, then the
                        // camera rays in one loop over the lanes.
                        glm::vec2 filmU[kPacketSize], lensU[kPacketSize];
                        float timeU[kPacketSize];
                        for (int i = 0; i < n;) {
                            int k = start + i, pi = k / rs.spp, s0 = k % rs.spp;
                            int run = std::min(n - i, rs.spp - s0);
                            sampler->get2DBatch(pix[pi], uint32_t(s0), uint32_t(run), 0, Dim::Pixel, filmU + i);
                            if (useLens) sampler->get2DBatch(pix[pi], uint32_t(s0), uint32_t(run), 0, Dim::Lens, lensU + i);
                            if (useTime) sampler->get1DBatch(pix[pi], uint32_t(s0), uint32_t(run), 0, Dim::Time, timeU + i);
                            for (int j = 0; j < run; ++j) pixelOf[i + j] = pi;
                            i += run;
                        }
                        if (!useLens) std::fill(lensU, lensU + n, glm::vec2(0.0f));
                        if (!useTime) std::fill(timeU, timeU + n, 0.0f);
                        Batch b;
                        b.type = RayType::Primary;
                        for (int i = 0; i < n; ++i) {
                            glm::vec3 org, dir;
                            float time;
                            glm::vec2 film = glm::vec2(pix[pixelOf[i]]) + filmU[i];
                            if (rs.pinhole)
                                camera.generatePinholeRay(film, timeU[i], org, dir, time);
                            else
                                camera.generateRay(film, lensU[i], timeU[i], org, dir, time);
                            SampleKey key{pix[pixelOf[i]], uint32_t((start + i) % rs.spp), 0};
                            b.push(org, dir, time, {PathState::start(key), uint8_t(i)});
                        }
                        w.tracePacket(b, radiance);
                    } else {
                        for (int i = 0; i < n; ++i) {
                            glm::vec3 org, dir;
                            float time;
                            PathState st;
                            pixelOf[i] = primary(start + i, org, dir, time, st);
                            w.traceRay(RayType::Primary, org, dir, time, st, radiance[i]);
                        }
                    }
                    for (int i = 0; i < n; ++i) sum[pixelOf[i]] += finiteOrBlack(radiance[i]);
                }
                // Box filter: the mean of the pixel's samples.
                for (int i = 0; i < pixels; ++i) img.at(pix[i].x, pix[i].y) = sum[i] / float(rs.spp);
            }
        std::lock_guard<std::mutex> lock(statsMutex);
        for (int t = 0; t < kRayTypeCount; ++t) {
            total.rays[size_t(t)] += w.stats.rays[size_t(t)];
            total.packets[size_t(t)] += w.stats.packets[size_t(t)];
            total.activeLanes[size_t(t)] += w.stats.activeLanes[size_t(t)];
            total.traceSeconds[size_t(t)] += w.stats.traceSeconds[size_t(t)];
        }
    };

    int threads = rs.threads > 0 ? rs.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1), [&](const tbb::blocked_range<int>& r) {
            for (int t = r.begin(); t != r.end(); ++t) renderTile(t);
        });
    });
    total.renderSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    if (statsOut) *statsOut = total;
    return img;
}

TraversalTimes measurePrimaryTraversal(const Renderer& renderer, const RenderSettings& rs) {
    std::unique_ptr<Sampler> sampler = makeSampler(rs.sampler, rs.spp, rs.tiling);
    const Scene& scene = renderer.scene();
    Camera camera(scene.camera, rs.width, rs.height);
    // Generate every primary packet first, so only traversal is timed.
    std::vector<RayHit16> packets;
    for (int y = 0; y < rs.height; ++y)
        for (int x = 0; x < rs.width; ++x)
            for (int s0 = 0; s0 < rs.spp; s0 += kPacketSize) {
                RayHit16 p;
                for (int i = 0; i < kPacketSize; ++i) {
                    SampleKey key{{x, y}, uint32_t((s0 + i) % rs.spp), 0};
                    glm::vec3 org, dir;
                    float time;
                    camera.generateRay(glm::vec2(x, y) + sampler->get2D(key, Dim::Pixel), sampler->get2D(key, Dim::Lens),
                                       sampler->get1D(key, Dim::Time), org, dir, time);
                    storeRay(p.ray, i, org, dir, time, INFINITY);
                }
                packets.push_back(p);
            }
    std::vector<RayHit16> work = packets;
    TraversalTimes t;
    t.rays = uint64_t(packets.size()) * kPacketSize;
    auto t0 = Clock::now();
    for (RayHit16& p : work) renderer.tracer().intersect(p, kPacketSize, true);
    t.packetSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    t0 = Clock::now();
    for (const RayHit16& p : packets)
        for (int i = 0; i < kPacketSize; ++i) {
            RayHit1 r{};
            r.orgX = p.ray.orgX[i]; r.orgY = p.ray.orgY[i]; r.orgZ = p.ray.orgZ[i];
            r.dirX = p.ray.dirX[i]; r.dirY = p.ray.dirY[i]; r.dirZ = p.ray.dirZ[i];
            r.tfar = INFINITY; r.time = p.ray.time[i]; r.mask = ~0u;
            renderer.tracer().intersect1(r);
        }
    t.singleSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return t;
}

} // namespace drt
