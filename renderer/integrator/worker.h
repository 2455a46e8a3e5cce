#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>
#include <x86intrin.h>

#include "renderer/integrator/packet/ray_order.h"
#include "renderer/integrator/packet/ray_queue.h"
#include "renderer/integrator/shading.h"
#include "renderer/integrator/stats.h"
#include "renderer/scene/camera.h"
#include "renderer/trace/tracer.h"
#include "sampling/hash.h"
#include "volumes/sky.h"
#include "volumes/volume.h"

namespace drt {

/// What primary rays need to march the scene's volumes (paper 3.6): one volume ray per primary
/// packet, through the pixel's (16 spp) or the pixel block's (4, 1 spp) centre; in naive mode, one
/// per ray.
struct VolumePass {
    const std::vector<Volume>& volumes;
    const std::vector<MarchLight>& lights;
    const Camera& camera;
    float seconds;     // animation time of the frame (the media drift with it)
    uint32_t frameKey; // the frame, for the march's jitter: still frames stay still
    float stepScale;
};

/// Reflection and refraction rays march with steps this many times the camera rays': what they bring
/// is seen through a reflection or refraction, mostly blurred (billiards frame 0: 1.46x the frame's
/// time with the camera rays' steps, for a change of 4e-6 of its mean).
constexpr float kSecondaryMarchCoarser = 4.0f;
constexpr int kMaxVisibilityLights = 4; // lights whose shadows fall on the media (the brightest first)

/// One render thread's integrator state: the tracer and shading it calls, its counters, its sample
/// radiance and ray queues. Both twins run on it: the packet scheduler (integrator/packet: trace,
/// shade, queue by type and light, drain) and the naive per-ray recursion (integrator/naive), with
/// the volume stage (integrator/volume_stage.cpp) shared. Time is counted in TSC cycles on a random
/// 1 in timingStride of the packets (picked by the hash of a counter seeded per tile, so timing never
/// touches the image) and converted to seconds once per render.
struct Worker {
    const Tracer& tracer;
    ShadingContext shading;
    RenderStats stats;
    bool timedSingle = false; // time single-ray queries too (naive mode with --time-rays)
    uint32_t timingMask = 0;  // timingStride - 1
    uint32_t timingState = 0; // counter whose hash picks the timed packets
    SampledCycles traceTime[kRayTypeCount], shadeTime, marchTime;

    /// Whether to time the next packet (or single ray).
    bool pickTimed() { return (mixBits(++timingState) & timingMask) == 0; }
    static uint64_t tsc(bool timed) { return timed ? __rdtsc() : 0; }

    // The wave's radiance per sample slot and the ray queues (reflection, refraction; shadow per light):
    // the thread's buffers, kept across tiles so that they are allocated once.
    struct Buffers {
        std::vector<glm::ivec2> pixels; // the tile's pixels in block order
        std::vector<glm::vec3> sum;     // per pixel: the sum of its samples
        std::vector<glm::vec3> radiance;
        std::vector<float> filterWeight; // per sample slot: its filter weight (signed filters only)
        ChildQueue queue[kRayTypeCount];
        std::vector<ShadowQueue> shadowQueue; // per light
        ShadowQueue aoQueue;                  // ambient-occlusion rays
        std::vector<float> visibility;        // a march's light visibility per point
        std::vector<unsigned char> rgba;      // the tile's display words (Accumulation::rgba)
        RaySortScratch sortScratch;           // the child queues' sort (ray_order.h)
    };
    /// Shadow rays queue by light, up to this many lights; lights past it share: light l in queue
    /// l mod kShadowQueues. (With 256 lights a queue each, a packet's shadow rays scattered over 256
    /// queues' fields.)
    static constexpr size_t kShadowQueues = 32;
    static uint32_t shadowQueueOf(uint32_t light) { return light & uint32_t(kShadowQueues - 1); }
    Buffers& buffers;
    std::vector<glm::vec3>& radiance = buffers.radiance;
    std::vector<float>& filterWeight = buffers.filterWeight;
    ChildQueue (&queue)[kRayTypeCount] = buffers.queue;
    std::vector<ShadowQueue>& shadowQueue = buffers.shadowQueue;
    ShadowQueue& aoQueue = buffers.aoQueue;
    const VolumePass* pass = nullptr;      // the scene's volumes when they are marched
    const VolumePass* volume = nullptr;    // the same where this tile's camera rays may meet them
    RayOrder rayOrder = RayOrder::Type;    // packet mode: how child queues are sorted before packets leave
    const SkyModel* aerial = nullptr;      // set when the analytic sky's aerial perspective applies
    std::vector<glm::vec4>* aov = nullptr; // per sample slot: camera-ray depth and normal (when asked for)
    glm::vec2 marchFilm{0.0f};             // film position of the next primary packet's volume ray
    glm::ivec2 marchPixel{0};              // and the pixel that keys its jitter
    uint16_t aovSlot = 0;                  // naive mode: the slot of the camera ray being traced

    /// The camera ray's depth and facing geometric normal into its slot's AOV.
    void recordAov(uint16_t slot, bool hit, float t, glm::vec3 dir, glm::vec3 ng) {
        if (!hit) return;
        float len = glm::length(ng);
        glm::vec3 n = len > 0.0f ? ng / len : glm::vec3(0.0f);
        if (glm::dot(n, dir) > 0.0f) n = -n;
        (*aov)[slot] = glm::vec4(n, t);
    }
    /// Adds n lanes' colours (SoA) to their samples' radiance.
    void addToSlots(const uint16_t* slots, const float* r, const float* g, const float* b, int n) {
        for (int i = 0; i < n; ++i)
            radiance[slots[i]] += glm::vec3(r[i], g[i], b[i]);
    }
    void count(RayType t, int active) {
        stats.rays[size_t(t)] += uint64_t(active);
        stats.packets[size_t(t)] += 1;
        stats.activeLanes[size_t(t)] += uint64_t(active);
    }

    // --- volume stage (volume_stage.cpp) -----------------------------------------------------

    /// The air between the eye and a primary ray's hit (the sky's aerial perspective).
    void applyAerial(glm::vec3 dir, float t, PathState& state, glm::vec3& acc) const;
    /// Geometry's shadow on the media: for each light, whether the march's visibility points see it
    /// (one shadow packet per light, or single rays in naive mode).
    void marchVisibility(glm::vec3 org, glm::vec3 dir, float t0, float t1, float time, bool packet,
                         float* vis);
    /// Marches one volume ray from org along dir up to tMax (jittered by `pixel` and the frame), with
    /// steps `coarser` times the scene's.
    March marchRay(glm::vec3 org, glm::vec3 dir, float tMax, float time, glm::ivec2 pixel, bool packet,
                   float coarser = 1.0f);
    /// Marches one volume ray over [t0, t1] (marchInterval's span, t0 < t1).
    March marchSpan(glm::vec3 org, glm::vec3 dir, float t0, float t1, float time, glm::ivec2 pixel,
                    bool packet, float coarser = 1.0f);
    /// Whether rays of this type march the media themselves (marchSecondary): reflection and refraction
    /// rays, when the scene's volumes are marched; other secondary rays are only dimmed by them.
    bool marchesMedia(RayType type) const {
        return pass && (type == RayType::Reflection || type == RayType::Refraction);
    }
    /// A reflection or refraction ray through the media, marched as a camera ray is but one march per
    /// ray (a packet's secondary rays part ways: one shared march would not stand for them): the light
    /// the media scatter into it up to its hit (tHit, +inf for a miss) is added to acc, and its
    /// throughput dimmed by their transmittance.
    void marchSecondary(glm::vec3 org, glm::vec3 dir, float tHit, float time, PathState& state,
                        glm::vec3& acc, bool packet);
    /// The packet's volume ray, composited into every lane at its own hit distance (the whole march
    /// for lanes that miss): the in-scattered light is added now, the transmittance scales the path.
    void marchPacket(const RayHit16& rh, PathState* states, const uint16_t* slots, int n);

    // --- packet scheduler (packet/scheduler.cpp) ---------------------------------------------

    /// Traces a packet of one ray type, shades its hits over all lanes and queues what they spawn:
    /// shadow rays by light, reflection and refraction rays by type.
    /// `coherent`: a secondary packet traced with Embree's coherent flag (primary packets always are).
    void tracePacket(RayType type, RayHit16& rh, PathState* states, const uint16_t* slots, int n,
                     const SampleLanes* cameraKeys = nullptr, bool coherent = false);
    /// Traces up to 16 shadow rays of one light (or ambient-occlusion rays) from the back of its queue.
    void flushShadows(ShadowQueue& q, RayType type = RayType::Shadow);
    /// Queues a shaded packet's ambient-occlusion rays.
    void queueOcclusion(const RayHit16& rh, const PacketShade& res, const uint16_t* slots);
    /// Traces up to 16 queued rays of one type from the back of its queue (sorting the rays that
    /// arrived since the last sort first, when there are enough and rayOrder sorts; with
    /// TraceWidth::Coherent, coherent packets with the coherent flag).
    void flushRays(RayType type);
    /// Empties every queue: full packets first, partial ones only when no queue holds 16.
    void drain();

    // --- naive per-ray twin (naive/recursion.cpp) --------------------------------------------

    /// One ray at a time, recursion per ray.
    void traceRay(RayType type, glm::vec3 org, glm::vec3 dir, float time, const PathState& st,
                  glm::vec3& acc);
    /// Runs f, timing it as a query of type t when single rays are timed.
    template <class F> void timeSingle(RayType t, F&& f) {
        if (!timedSingle) return f();
        bool timed = pickTimed();
        uint64_t c0 = tsc(timed);
        f();
        traceTime[size_t(t)].add(timed, tsc(timed) - c0);
    }
};

} // namespace drt
