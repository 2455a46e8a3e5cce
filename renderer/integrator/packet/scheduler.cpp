#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstddef>

#include "renderer/integrator/packet/media_lanes.h"
#include "renderer/integrator/packet/simd.h"
#include "renderer/integrator/wave.h"
#include "renderer/integrator/worker.h"

/// The packet scheduler (paper 3): camera packets of 16 samples, each traced, shaded over its lanes,
/// and what it spawns queued by ray type (shadow rays by light); queues leave in packets of 16.
namespace drt {

namespace {

/// The 144 words of 16 consecutive camera-ray path states as restart() writes them, with each
/// state's sample index for its sample word (0 to 15) and the pixel left out (simd::storeWordRun
/// fills them in).
constexpr simd::WordRun<9> stateRun() {
    static_assert(sizeof(PathState) == 9 * 4 && offsetof(PathState, key) == 12 &&
                      offsetof(PathState, depth) == 28 && offsetof(PathState, lobePdf) == 32,
                  "a PathState: weight 0-2, pixel 3-4, sample 5, bounce 6, counts 7, pdf 8");
    simd::WordRun<9> r{};
    for (int v = 0; v < 9; ++v)
        for (int j = 0; j < 16; ++j) {
            int w = 16 * v + j, state = w / 9, field = w % 9;
            r.word[v][j] = field <= 2 ? 0x3f800000 : (field == 5 ? state : 0); // 1.0f, sample offset, zeros
            if (field == 5) r.count[v] = uint16_t(r.count[v] | (1u << j));
            if (field == 3) r.a[v] = uint16_t(r.a[v] | (1u << j));
            if (field == 4) r.b[v] = uint16_t(r.b[v] | (1u << j));
        }
    return r;
}
constexpr simd::WordRun<9> kStateRun = stateRun();

/// The path states of camera rays for samples s0, s0 + 1, ... of one pixel, as restart() makes them:
/// a full packet in nine vector stores (AVX-512), otherwise state by state.
inline void restartRun(PathState* states, glm::ivec2 pixel, uint32_t s0, int n) {
    if (simd::kPermutes && n == kPacketSize)
        return simd::storeWordRun(states, kStateRun, int32_t(s0), pixel.x, pixel.y);
    for (int i = 0; i < n; ++i)
        states[i].restart(SampleKey{pixel, s0 + uint32_t(i), 0});
}

/// Adds the colours of n (<= 16) lanes, in SoA (64-byte aligned), to n consecutive vec3s at dst: a
/// full packet by interleaved vector adds, otherwise lane by lane. The same sums either way.
inline void addColorRun(glm::vec3* dst, const float* r, const float* g, const float* b, int n) {
    if (simd::kPermutes && n == kPacketSize) return simd::addInterleaved3(&dst[0].x, r, g, b);
    for (int i = 0; i < n; ++i)
        dst[i] += glm::vec3(r[i], g[i], b[i]);
}

} // namespace

void tracePacketWave(Worker& w, const CameraSetup& setup, const CameraWave& wave) {
    const int count = wave.count, block = wave.block,
              perBlock = block * block * count; // samples per full block
    const uint32_t first = wave.first;
    uint64_t k = wave.begin;
    // The (pixel, sample) of sample k, advanced as k moves (no division per sample).
    size_t pixelAt = size_t(k / uint64_t(count));
    int sampleAt = int(k % uint64_t(count));
    while (k < wave.end) {
        // Samples up to the end of the current block or 16, whichever comes first.
        uint64_t blockEnd = std::min<uint64_t>(wave.end, (k / uint64_t(perBlock) + 1) * uint64_t(perBlock));
        int n = int(std::min<uint64_t>(kPacketSize, blockEnd - k));
        glm::ivec2 p0 = wave.pixels[pixelAt];
        PathState states[kPacketSize];
        uint16_t slots[kPacketSize];
        for (int i = 0; i < n; ++i)
            slots[i] = uint16_t(k + uint64_t(i) - wave.begin);
        // The packet's keys in SoA, once for the camera and the shading of its hits.
        SampleLanes lanes;
        if (block == 1) {
            // One pixel's consecutive samples (a packet never leaves its block).
            uint32_t s0 = first + uint32_t(sampleAt);
            restartRun(states, p0, s0, n);
            lanes.setRun(p0, s0, n);
            sampleAt += n;
            if (sampleAt == count) sampleAt = 0, ++pixelAt;
        } else {
            SampleKey keys[kPacketSize];
            for (int i = 0; i < n; ++i) {
                keys[i] = SampleKey{wave.pixels[pixelAt], first + uint32_t(sampleAt), 0};
                if (++sampleAt == count) sampleAt = 0, ++pixelAt;
            }
            for (int i = 0; i < n; ++i)
                states[i].restart(keys[i]);
            lanes.set(keys, n);
        }
        CameraSamples cs;
        drawCameraSamples(setup.sampler, setup.options, lanes, cs);
        if (setup.options.filter && setup.options.filter->signedLobes())
            for (int i = 0; i < n; ++i) // the film weighs these samples (negative lobes)
                w.filterWeight[slots[i]] = cs.weight[i];
        alignas(64) RayHit16 rh;
        makePrimaryRays(setup.camera, setup.options, cs, rh.ray);
        if (setup.marching) {
            // The volume ray goes through the centre of the packet's pixel block.
            glm::ivec2 b0 = p0 - glm::ivec2(p0.x % block, p0.y % block);
            w.marchFilm = glm::vec2(b0) + 0.5f * float(block);
            w.marchPixel = b0;
        }
        w.tracePacket(RayType::Primary, rh, states, slots, n, &lanes);
        k += uint64_t(n);
    }
    w.drain();
}

void Worker::tracePacket(RayType type, RayHit16& rh, PathState* states, const uint16_t* slots, int n,
                         const SampleLanes* cameraKeys, bool coherent) {
    bool timed = pickTimed(); // the query, the march and the shading of this packet, or none
    uint64_t c0 = tsc(timed);
    Tracer::countAs(type);
    tracer.intersect(rh, n, type == RayType::Primary || coherent);
    uint64_t c1 = tsc(timed);
    traceTime[size_t(type)].add(timed, c1 - c0);
    count(type, n);
    if (marchesMedia(type)) {
        // A reflection or refraction ray marches the media itself (their in-scattered light, then
        // their transmittance to its hit).
        const Ray16& r = rh.ray;
        for (int i = 0; i < n; ++i)
            marchSecondary({r.orgX[i], r.orgY[i], r.orgZ[i]}, {r.dirX[i], r.dirY[i], r.dirZ[i]},
                           rh.hit.geomID[i] == kInvalidId ? INFINITY : r.tfar[i], r.time[i], states[i],
                           radiance[slots[i]], true);
        uint64_t c2 = tsc(timed);
        marchTime.add(timed, c2 - c1);
        c1 = c2;
    } else if (type != RayType::Primary && shading.media) {
        // A ray that left a surface: its path dimmed by the media up to its hit (or out of the scene).
        alignas(64) float t[kPacketSize];
        const Ray16& r = rh.ray;
        uint32_t all = (1u << n) - 1u; // (n <= 16)
        for (uint32_t m = mediaLanes(*shading.media, n, all,
                                     {r.orgX, r.orgY, r.orgZ, r.dirX, r.dirY, r.dirZ, r.tfar}, t);
             m; m &= m - 1)
            states[__builtin_ctz(m)].weight *= t[__builtin_ctz(m)];
    }
    if (type == RayType::Primary && volume) {
        marchPacket(rh, states, slots, n);
        uint64_t c2 = tsc(timed);
        marchTime.add(timed, c2 - c1); // includes the march's shadow packets (also in the shadow time)
        c1 = c2;
    }
    if (type == RayType::Primary && aov)
        for (int i = 0; i < n; ++i)
            recordAov(slots[i], rh.hit.geomID[i] != kInvalidId, rh.ray.tfar[i],
                      {rh.ray.dirX[i], rh.ray.dirY[i], rh.ray.dirZ[i]},
                      {rh.hit.ngX[i], rh.hit.ngY[i], rh.hit.ngZ[i]});
    if (type == RayType::Primary && aerial)
        for (int i = 0; i < n; ++i)
            if (rh.hit.geomID[i] != kInvalidId)
                applyAerial({rh.ray.dirX[i], rh.ray.dirY[i], rh.ray.dirZ[i]}, rh.ray.tfar[i], states[i],
                            radiance[slots[i]]);
    alignas(64) PacketShade res;
    shadePacket(shading, rh, states, n, res, cameraKeys);
    queue[size_t(RayType::Reflection)].makeRoom(size_t(n));
    queue[size_t(RayType::Refraction)].makeRoom(size_t(n));
    queue[size_t(RayType::Diffuse)].makeRoom(size_t(n));
    // Camera packets' samples are consecutive slots (tracePacketWave): one run; others scatter.
    if (type == RayType::Primary) {
        assert(slots[n - 1] == slots[0] + n - 1);
        addColorRun(&radiance[slots[0]], res.r, res.g, res.b, n);
    } else {
        addToSlots(slots, res.r, res.g, res.b, n);
    }
    // The lanes with a shadow ray and with a child as bit masks (vectorised), queued by light and
    // by type in lane order.
    uint32_t shadows = 0, reflections = 0, refractions = 0, diffuse = 0;
    for (int i = 0; i < n; ++i) {
        shadows |= uint32_t(res.shadow[i] != 0) << i;
        reflections |= uint32_t((res.child[i] != 0) & (res.childType[i] == RayType::Reflection)) << i;
        refractions |= uint32_t((res.child[i] != 0) & (res.childType[i] == RayType::Refraction)) << i;
        diffuse |= uint32_t((res.child[i] != 0) & (res.childType[i] == RayType::Diffuse)) << i;
    }
    // The shadow rays as records, each into its light's queue in lane order.
    if (shadows) {
        const ShadowRecords records({res.sox, res.soy, res.soz, res.sdx, res.sdy, res.sdz, rh.ray.time,
                                     res.stf, res.scr, res.scg, res.scb},
                                    slots);
        for (uint32_t m = shadows; m; m &= m - 1) {
            const int i = __builtin_ctz(m);
            shadowQueue[shadowQueueOf(res.shadowLight[i])].push(records.lane[i]);
        }
    }
    if (res.aoCount > 0) queueOcclusion(rh, res, slots);
    const float* childFields[ChildQueue::kFields] = {res.cox, res.coy, res.coz,    res.cdx,
                                                     res.cdy, res.cdz, rh.ray.time};
    for (RayType t : kChildTypes) {
        uint32_t lanes =
            t == RayType::Reflection ? reflections : (t == RayType::Refraction ? refractions : diffuse);
        if (!lanes) continue;
        ChildQueue& q = queue[size_t(t)];
        size_t j = q.append(lanes, childFields, slots);
        for (uint32_t m = lanes; m; m &= m - 1)
            q.payload[j++] = res.childState[__builtin_ctz(m)];
    }
    shadeTime.add(timed, tsc(timed) - c1);
}

void Worker::queueOcclusion(const RayHit16& rh, const PacketShade& res, const uint16_t* slots) {
    // Sixteen at a time: each ray's time and slot are its lane's, its end the AO distance.
    for (int c = 0; c < res.aoCount; c += kPacketSize) {
        int m = std::min(kPacketSize, res.aoCount - c);
        alignas(64) float time[kPacketSize] = {}, tfar[kPacketSize] = {};
        uint16_t aoSlots[kPacketSize] = {};
        for (int i = 0; i < m; ++i) {
            time[i] = rh.ray.time[res.aoLane[c + i]];
            tfar[i] = shading.settings.aoDistance;
            aoSlots[i] = slots[res.aoLane[c + i]];
        }
        const ShadowRecords records({res.aox + c, res.aoy + c, res.aoz + c, res.aodx + c, res.aody + c,
                                     res.aodz + c, time, tfar, res.aor + c, res.aog + c, res.aob + c},
                                    aoSlots);
        for (int i = 0; i < m; ++i)
            aoQueue.push(records.lane[i]);
    }
}

void Worker::flushShadows(ShadowQueue& q, RayType type) {
    int n = std::min<int>(kPacketSize, int(q.size()));
    alignas(64) Ray16 sh;
    alignas(64) float cr[kPacketSize], cg[kPacketSize], cb[kPacketSize];
    uint16_t slots[kPacketSize];
    q.copyBack(n, sh, cr, cg, cb, slots);
    bool timed = pickTimed();
    uint64_t c0 = tsc(timed);
    Tracer::countAs(type);
    tracer.occluded(sh, n, false); // incoherent traversal: 1.6x faster than coherent here
    traceTime[size_t(type)].add(timed, tsc(timed) - c0);
    count(type, n);
    // The unblocked lanes' radiance, zero for the blocked ones (each lane's bits under its
    // visibility mask: a branch per lane on visibility mispredicts), then added to every lane's sample.
    alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize];
    for (int i = 0; i < n; ++i) {
        const uint32_t open = sh.tfar[i] != -INFINITY ? ~0u : 0u;
        r[i] = std::bit_cast<float>(std::bit_cast<uint32_t>(cr[i]) & open);
        g[i] = std::bit_cast<float>(std::bit_cast<uint32_t>(cg[i]) & open);
        b[i] = std::bit_cast<float>(std::bit_cast<uint32_t>(cb[i]) & open);
    }
    addToSlots(slots, r, g, b, n);
    q.pop(size_t(n));
}

void Worker::flushRays(RayType type) {
    ChildQueue& q = queue[size_t(type)];
    if (rayOrder != RayOrder::Type && q.size() - q.sorted >= kMinSortRun) {
        sortQueueTail(q, q.sorted, rayOrder, buffers.sortScratch);
        q.sorted = q.size();
    }
    int n = std::min<int>(kPacketSize, int(q.size()));
    // With TraceWidth::Coherent, a full packet whose directions agree (a mirror's or glass's rays)
    // takes Embree's packet traversal (the coherent flag); others the incoherent one, which goes
    // single-ray as soon as the rays part.
    const size_t j = q.size() - size_t(n);
    const bool coherent = tracer.width() == TraceWidth::Coherent && n == kPacketSize &&
                          type != RayType::Diffuse &&
                          coherentDirections(&q.field[3][j], &q.field[4][j], &q.field[5][j], kPacketSize);
    alignas(64) RayHit16 rh;
    PathState states[kPacketSize];
    uint16_t slots[kPacketSize];
    q.copyBack(n, rh.ray, INFINITY, slots);
    for (int i = 0; i < n; ++i)
        states[i] = q.payloadBack(size_t(n - i));
    q.pop(size_t(n));
    tracePacket(type, rh, states, slots, n, nullptr, coherent);
}

void Worker::drain() {
    for (;;) {
        bool any = false, full = false;
        for (auto& q : shadowQueue)
            while (q.size() >= size_t(kPacketSize))
                flushShadows(q), full = true;
        while (aoQueue.size() >= size_t(kPacketSize))
            flushShadows(aoQueue, RayType::Ao), full = true;
        for (RayType t : kChildTypes)
            while (queue[size_t(t)].size() >= size_t(kPacketSize))
                flushRays(t), full = true;
        if (full) continue;
        for (auto& q : shadowQueue)
            if (!q.empty()) flushShadows(q), any = true;
        if (!aoQueue.empty()) flushShadows(aoQueue, RayType::Ao), any = true;
        for (RayType t : kChildTypes)
            if (!queue[size_t(t)].empty()) flushRays(t), any = true;
        if (!any) return;
    }
}

} // namespace drt
