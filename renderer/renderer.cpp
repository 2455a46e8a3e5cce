#include "renderer/renderer.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <immintrin.h>
#include <mutex>
#include <pmmintrin.h>
#include <type_traits>
#include <x86intrin.h>
#include <xmmintrin.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "renderer/primary.h"
#include "renderer/shading.h"
#include "sampling/error.h"
#include "sampling/fastmath.h"
#include "sampling/hash.h"
#include "sampling/registry.h"

namespace drt {

namespace {

constexpr int kTileSize = 16;
/// Samples shaded together (one wave): a tile at 16 spp. The ray queues collect the secondary
/// rays of a whole wave, so they leave in full packets.
constexpr int kWaveSamples = kTileSize * kTileSize * 16;

using Clock = std::chrono::steady_clock;

/// For each 8-bit lane mask, the lanes it sets in order (then zeros): the permutation that moves
/// them to the front of an 8-lane vector (the queues' AVX2 compress).
struct CompressTable {
    alignas(32) uint32_t index[256][8];
    constexpr CompressTable() : index{} {
        for (uint32_t m = 0; m < 256; ++m) {
            uint32_t k = 0;
            for (uint32_t i = 0; i < 8; ++i)
                if (m & (1u << i)) index[m][k++] = i;
        }
    }
};
[[maybe_unused]] constexpr CompressTable kCompress8{};

/// Where the 48 floats of 16 consecutive vec3s come from in three SoA channels: for each 16-float
/// vector of the run, the lane of each float and which of its floats are green and blue.
struct Interleave3 {
    alignas(64) int32_t lane[3][16];
    uint16_t green[3], blue[3];
    constexpr Interleave3() : lane{}, green{}, blue{} {
        for (int v = 0; v < 3; ++v)
            for (int j = 0; j < 16; ++j) {
                int p = 16 * v + j;
                lane[v][j] = p / 3;
                if (p % 3 == 1) green[v] = uint16_t(green[v] | (1u << j));
                if (p % 3 == 2) blue[v] = uint16_t(blue[v] | (1u << j));
            }
    }
};
[[maybe_unused]] constexpr Interleave3 kInterleave3{};

/// Adds the colours of n (<= 16) lanes, in SoA (64-byte aligned), to n consecutive vec3s at dst: a
/// full packet with AVX-512 in three vector adds, its channels interleaved by permutes; otherwise
/// lane by lane. The same sums either way.
inline void addColorRun(glm::vec3* dst, const float* r, const float* g, const float* b, int n) {
#if defined(__AVX512F__)
    if (n == kPacketSize) {
        float* d = &dst[0].x;
        const __m512 vr = _mm512_load_ps(r), vg = _mm512_load_ps(g), vb = _mm512_load_ps(b);
        for (int v = 0; v < 3; ++v) {
            const __m512i lane = _mm512_load_si512(kInterleave3.lane[v]);
            __m512 x = _mm512_maskz_permutexvar_ps(0xffff, lane, vr); // (zero-masked: see append)
            x = _mm512_mask_permutexvar_ps(x, __mmask16(kInterleave3.green[v]), lane, vg);
            x = _mm512_mask_permutexvar_ps(x, __mmask16(kInterleave3.blue[v]), lane, vb);
            _mm512_storeu_ps(d + 16 * v, _mm512_add_ps(_mm512_loadu_ps(d + 16 * v), x));
        }
        return;
    }
#endif
    for (int i = 0; i < n; ++i) dst[i] += glm::vec3(r[i], g[i], b[i]);
}

/// The 144 words of 16 consecutive camera-ray path states as restart() writes them, with each
/// state's sample index for its sample word (0 to 15) and the pixel left out: per 16-word vector,
/// the words and which of them are the sample, the pixel's x and its y.
struct StateRun {
    static constexpr int kWords = 9; // a PathState: weight 0-2, pixel 3-4, sample 5, bounce 6, counts 7, pdf 8
    alignas(64) int32_t word[kWords][16];
    uint16_t sample[kWords], x[kWords], y[kWords];
    constexpr StateRun() : word{}, sample{}, x{}, y{} {
        for (int v = 0; v < kWords; ++v)
            for (int j = 0; j < 16; ++j) {
                int w = 16 * v + j, state = w / kWords, field = w % kWords;
                word[v][j] = field <= 2 ? 0x3f800000 : (field == 5 ? state : 0); // 1.0f, sample offset, zeros
                if (field == 5) sample[v] = uint16_t(sample[v] | (1u << j));
                if (field == 3) x[v] = uint16_t(x[v] | (1u << j));
                if (field == 4) y[v] = uint16_t(y[v] | (1u << j));
            }
    }
};
[[maybe_unused]] constexpr StateRun kStateRun{};

/// The path states of camera rays for samples s0, s0 + 1, ... of one pixel, as restart() makes them:
/// a full packet with AVX-512 in nine vector stores, otherwise state by state.
inline void restartRun(PathState* states, glm::ivec2 pixel, uint32_t s0, int n) {
#if defined(__AVX512F__)
    static_assert(sizeof(PathState) == StateRun::kWords * 4 && offsetof(PathState, key) == 12 &&
                      offsetof(PathState, depth) == 28 && offsetof(PathState, lobePdf) == 32,
                  "StateRun lays a PathState out as 9 words");
    if (n == kPacketSize) {
        const __m512i first = _mm512_set1_epi32(int32_t(s0)), px = _mm512_set1_epi32(pixel.x),
                      py = _mm512_set1_epi32(pixel.y);
        char* out = reinterpret_cast<char*>(states);
        for (int v = 0; v < StateRun::kWords; ++v) {
            __m512i w = _mm512_load_si512(kStateRun.word[v]);
            w = _mm512_mask_add_epi32(w, __mmask16(kStateRun.sample[v]), w, first);
            w = _mm512_mask_mov_epi32(w, __mmask16(kStateRun.x[v]), px);
            w = _mm512_mask_mov_epi32(w, __mmask16(kStateRun.y[v]), py);
            _mm512_storeu_si512(out + 64 * v, w);
        }
        return;
    }
#endif
    for (int i = 0; i < n; ++i) states[i].restart(SampleKey{pixel, s0 + uint32_t(i), 0});
}

/// What a queued shadow ray carries besides its fields: nothing (NoPayload).
struct NoPayload {};

/// Rays waiting for a packet, field by field (SoA): lanes join in compressed vector stores
/// (AVX-512), permuted ones (AVX2) or one lane at a time, and a packet leaves in one 64-byte copy
/// per field. Packets leave from the back; room for a packet's lanes is made once per packet
/// (makeRoom), so that lanes append without a capacity check each. Each ray has 7 + `Extras` floats
/// (origin, direction, time, then the extras: a shadow ray's radiance when unblocked), a sample slot
/// and a `Payload` (a child's path state).
template <int Extras, class Payload> struct RayQueue {
    static constexpr int kFields = 7 + Extras;
    std::vector<float> field[kFields];
    std::vector<uint16_t> slot;
    std::vector<Payload> payload;
    size_t n = 0; // the first n are queued

    /// Room for k more rays, and for a whole packet's stores past the last of them.
    void makeRoom(size_t k) {
        if (slot.size() >= n + k + kPacketSize) return;
        size_t c = std::max(n + k + kPacketSize, 2 * slot.size());
        for (auto& f : field) f.resize(c);
        slot.resize(c);
        if constexpr (!std::is_empty_v<Payload>) payload.resize(c);
    }
    /// Appends the lanes set in `lanes` (in lane order) of a packet's SoA fields src[f][lane] and
    /// slots (16 lanes readable each); returns the queue index of the first.
    size_t append(uint32_t lanes, const float* const (&src)[kFields], const uint16_t* slots) {
        assert(slot.size() >= n + kPacketSize);
        size_t j = n;
#if defined(__AVX512F__)
        const __mmask16 k = __mmask16(lanes);
        for (int f = 0; f < kFields; ++f) _mm512_storeu_ps(&field[f][j], _mm512_maskz_compress_ps(k, _mm512_loadu_ps(src[f])));
        // (the zero-masked conversions: GCC 12's unmasked ones warn of an undefined operand)
        __m512i s = _mm512_maskz_cvtepu16_epi32(0xffff, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(slots)));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(&slot[j]),
                            _mm512_maskz_cvtepi32_epi16(0xffff, _mm512_maskz_compress_epi32(k, s)));
        n += size_t(__builtin_popcount(lanes));
#elif defined(__AVX2__)
        // No compress instruction: each half's lanes moved to its front by the permutation its 8-bit
        // mask looks up (stores past the last lane land in the room makeRoom left).
        const uint32_t lo = lanes & 0xffu, hi = (lanes >> 8) & 0xffu;
        const __m256i permLo = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress8.index[lo]));
        const __m256i permHi = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress8.index[hi]));
        const size_t nLo = size_t(__builtin_popcount(lo));
        for (int f = 0; f < kFields; ++f) {
            _mm256_storeu_ps(&field[f][j], _mm256_permutevar8x32_ps(_mm256_loadu_ps(src[f]), permLo));
            _mm256_storeu_ps(&field[f][j + nLo],
                             _mm256_permutevar8x32_ps(_mm256_loadu_ps(src[f] + 8), permHi));
        }
        for (uint32_t m = lanes; m; m &= m - 1) slot[n++] = slots[__builtin_ctz(m)];
#else
        for (uint32_t m = lanes; m; m &= m - 1, ++n) {
            int i = __builtin_ctz(m);
            for (int f = 0; f < kFields; ++f) field[f][n] = src[f][i];
            slot[n] = slots[i];
        }
#endif
        return j;
    }
    /// The last m (<= 16) rays into lanes [0, m) of r, starting at t = 0 and ending at tfar, and
    /// their slots; lanes past m get the same constants (they are not traced).
    void copyBack(int m, Ray16& r, float tfar, uint16_t* slots) const {
        assert(m >= 1 && m <= kPacketSize && size_t(m) <= n);
        size_t j = n - size_t(m);
        float* to[7] = {r.orgX, r.orgY, r.orgZ, r.dirX, r.dirY, r.dirZ, r.time};
        for (int f = 0; f < 7; ++f) copyLanes(to[f], &field[f][j], m);
        for (int i = 0; i < m; ++i) slots[i] = slot[j + size_t(i)];
        // One loop per field: each is a vector store (in one loop, GCC 12 stored lane by lane).
        for (int i = 0; i < kPacketSize; ++i) r.tnear[i] = 0.0f;
        for (int i = 0; i < kPacketSize; ++i) r.tfar[i] = tfar;
        for (int i = 0; i < kPacketSize; ++i) r.mask[i] = 0xffffffffu;
        for (int i = 0; i < kPacketSize; ++i) r.id[i] = uint32_t(i);
        for (int i = 0; i < kPacketSize; ++i) r.flags[i] = 0;
    }
    /// Extra float e of the last m rays, in queue order.
    const float* extrasBack(int e, int m) const { return &field[7 + e][n - size_t(m)]; }
    const Payload& payloadBack(size_t m) const { return payload[n - m]; }
    size_t size() const { return n; }
    bool empty() const { return n == 0; }
    void pop(size_t k) { n -= k; }
    void clear() { n = 0; }

  private:
    /// m floats, as one fixed 16-lane copy when the packet is full (the common case).
    static void copyLanes(float* dst, const float* src, int m) {
        if (m == kPacketSize) std::memcpy(dst, src, sizeof(float) * kPacketSize);
        else std::memcpy(dst, src, sizeof(float) * size_t(m));
    }
};
using ShadowQueue = RayQueue<3, NoPayload>; // extras: the radiance added when unblocked
using ChildQueue = RayQueue<0, PathState>;

/// What primary rays need to march the scene's volumes (paper 3.6): one volume ray per primary
/// packet, through the pixel's (16 spp) or the pixel block's (4, 1 spp) centre; in naive mode, one
/// per ray.
struct VolumePass {
    const std::vector<Volume>& volumes;
    const std::vector<MarchLight>& lights;
    const Camera& camera;
    float seconds;       // animation time of the frame (the media drift with it)
    uint32_t frameKey;   // the frame, for the march's jitter: still frames stay still
    float farDistance;   // distant lights' shadow rays start this far away
    float stepScale;
};

constexpr int kMaxVisibilityLights = 4; // lights whose shadows fall on the media (the brightest first)

/// TSC cycles of one kind of work (a ray type's queries, shading, marching) measured on some of its
/// occurrences: the estimate scales the measured cycles by all occurrences over the timed ones.
struct SampledCycles {
    /// Longer than any packet's work: an interval past it was cut by the system (the thread was
    /// descheduled, the VM paused), and one such sample, scaled up, would swamp the estimate.
    static constexpr uint64_t kInterrupted = 2'000'000;
    uint64_t cycles = 0, timed = 0, count = 0;
    void add(bool isTimed, uint64_t c) {
        count += 1;
        if (isTimed && c < kInterrupted) timed += 1, cycles += c;
    }
    void operator+=(const SampledCycles& o) { cycles += o.cycles, timed += o.timed, count += o.count; }
    double estimate() const { return timed ? double(cycles) * double(count) / double(timed) : 0.0; }
};

/// Per-thread state of a render. Time is counted in TSC cycles on a random 1 in timingStride of the
/// packets (picked by the hash of a counter seeded per tile, so timing never touches the image) and
/// converted to seconds once per render.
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
        ChildQueue queue[kRayTypeCount];
        std::vector<ShadowQueue> shadowQueue; // per light
        std::vector<float> visibility; // a march's light visibility per point
        std::vector<unsigned char> rgba; // the tile's display words (Accumulation::rgba)
    };
    Buffers& buffers;
    std::vector<glm::vec3>& radiance = buffers.radiance;
    ChildQueue (&queue)[kRayTypeCount] = buffers.queue;
    std::vector<ShadowQueue>& shadowQueue = buffers.shadowQueue;
    const VolumePass* volume = nullptr; // set when the scene's volumes are marched
    const SkyModel* aerial = nullptr;   // set when the analytic sky's aerial perspective applies
    std::vector<glm::vec4>* aov = nullptr; // per sample slot: camera-ray depth and normal (when asked for)

    /// The camera ray's depth and facing geometric normal into its slot's AOV.
    void recordAov(uint16_t slot, bool hit, float t, glm::vec3 dir, glm::vec3 ng) {
        if (!hit) return;
        float len = glm::length(ng);
        glm::vec3 n = len > 0.0f ? ng / len : glm::vec3(0.0f);
        if (glm::dot(n, dir) > 0.0f) n = -n;
        (*aov)[slot] = glm::vec4(n, t);
    }

    /// The air between the eye and a primary ray's hit (the sky's aerial perspective).
    void applyAerial(glm::vec3 dir, float t, PathState& state, glm::vec3& acc) const {
        glm::vec3 T, S;
        aerial->aerialPerspective(dir, t, T, S);
        acc += state.weight * S;
        state.weight *= T;
    }
    glm::vec2 marchFilm{0.0f};          // film position of the next primary packet's volume ray
    glm::ivec2 marchPixel{0};           // and the pixel that keys its jitter
    uint16_t aovSlot = 0;               // naive mode: the slot of the camera ray being traced

    /// Geometry's shadow on the media: for each light, whether the march's visibility points see it
    /// (one shadow packet per light, or single rays in naive mode).
    void marchVisibility(glm::vec3 org, glm::vec3 dir, float t0, float t1, float time, bool packet, float* vis) {
        float tv[kVisibilityPoints];
        visibilityPoints(t0, t1, tv);
        for (size_t l = 0; l < volume->lights.size() && l < size_t(kMaxVisibilityLights); ++l) {
            const MarchLight& L = volume->lights[l];
            alignas(64) Ray16 sh;
            for (int j = 0; j < kVisibilityPoints; ++j) {
                glm::vec3 p = org + dir * tv[j];
                glm::vec3 from = L.distant ? p + L.position * volume->farDistance : L.position;
                storeRay(sh, j, from, p - from, time, kShadowTfar);
            }
            bool timed = pickTimed();
            uint64_t c0 = tsc(timed);
            Tracer::countAs(RayType::Shadow);
            if (packet) {
                tracer.occluded(sh, kVisibilityPoints, false);
                count(RayType::Shadow, kVisibilityPoints);
            } else {
                for (int j = 0; j < kVisibilityPoints; ++j) {
                    RayHit1 s{};
                    s.orgX = sh.orgX[j]; s.orgY = sh.orgY[j]; s.orgZ = sh.orgZ[j];
                    s.dirX = sh.dirX[j]; s.dirY = sh.dirY[j]; s.dirZ = sh.dirZ[j];
                    s.tfar = kShadowTfar; s.time = time; s.mask = ~0u;
                    sh.tfar[j] = tracer.occluded1(s) ? -INFINITY : kShadowTfar;
                }
                stats.rays[size_t(RayType::Shadow)] += kVisibilityPoints;
            }
            if (packet || timedSingle) traceTime[size_t(RayType::Shadow)].add(timed, tsc(timed) - c0);
            for (int j = 0; j < kVisibilityPoints; ++j) vis[l * kVisibilityPoints + size_t(j)] = sh.tfar[j] == -INFINITY ? 0.0f : 1.0f;
        }
        for (size_t l = size_t(kMaxVisibilityLights); l < volume->lights.size(); ++l)
            for (int j = 0; j < kVisibilityPoints; ++j) vis[l * kVisibilityPoints + size_t(j)] = 1.0f;
    }

    /// Marches one volume ray from org along dir up to tMax (jittered by `pixel` and the frame).
    March marchRay(glm::vec3 org, glm::vec3 dir, float tMax, float time, glm::ivec2 pixel, bool packet) {
        float t0, t1;
        if (!marchInterval(volume->volumes, org, dir, tMax, t0, t1)) return March{};
        return marchSpan(org, dir, t0, t1, time, pixel, packet);
    }

    /// Marches one volume ray over [t0, t1] (marchInterval's span, t0 < t1).
    March marchSpan(glm::vec3 org, glm::vec3 dir, float t0, float t1, float time, glm::ivec2 pixel, bool packet) {
        std::vector<float>& vis = buffers.visibility; // reused: no allocation per march
        vis.assign(volume->lights.size() * kVisibilityPoints, 1.0f);
        marchVisibility(org, dir, t0, t1, time, packet, vis.data());
        float jitter = bitsToUnitFloat(hashWords(uint32_t(pixel.x), uint32_t(pixel.y), volume->frameKey, 0x766f6cu));
        March m = marchVolumes(volume->volumes, org, dir, t0, t1, volume->seconds, jitter, volume->lights, vis.data(),
                               volume->stepScale);
        stats.volumeRays += 1;
        stats.volumeSteps += uint64_t(m.stepsTaken);
        return m;
    }

    /// The packet's volume ray, composited into every lane at its own hit distance (the whole march
    /// for lanes that miss): the in-scattered light is added now, the transmittance scales the path.
    void marchPacket(const RayHit16& rh, PathState* states, const uint16_t* slots, int n) {
        glm::vec3 org, dir;
        float time;
        volume->camera.generateRay(marchFilm, {0.0f, 0.0f}, 0.5f, org, dir, time);
        // The volumes' span along the ray first (most packets miss them), then cut at the farthest hit.
        float t0, t1;
        if (!marchInterval(volume->volumes, org, dir, INFINITY, t0, t1)) return;
        float tMax = 0.0f;
        for (int i = 0; i < n; ++i) tMax = std::max(tMax, rh.hit.geomID[i] == kInvalidId ? INFINITY : rh.ray.tfar[i]);
        t1 = std::min(t1, tMax); // what marchInterval does with tMax
        if (!(t0 < t1)) return;
        March m = marchSpan(org, dir, t0, t1, time, marchPixel, true);
        if (m.empty()) return;
        for (int i = 0; i < n; ++i) {
            float T;
            glm::vec3 S;
            m.at(rh.hit.geomID[i] == kInvalidId ? INFINITY : rh.ray.tfar[i], T, S);
            radiance[slots[i]] += states[i].weight * S;
            states[i].weight *= T;
        }
    }

    /// Adds n lanes' colours (SoA) to their samples' radiance.
    void addToSlots(const uint16_t* slots, const float* r, const float* g, const float* b, int n) {
        for (int i = 0; i < n; ++i) radiance[slots[i]] += glm::vec3(r[i], g[i], b[i]);
    }

    void count(RayType t, int active) {
        stats.rays[size_t(t)] += uint64_t(active);
        stats.packets[size_t(t)] += 1;
        stats.activeLanes[size_t(t)] += uint64_t(active);
    }

    // --- packet scheduler -------------------------------------------------------------------

    /// Traces a packet of one ray type, shades its hits over all lanes and queues what they spawn:
    /// shadow rays by light, reflection and refraction rays by type.
    void tracePacket(RayType type, RayHit16& rh, PathState* states, const uint16_t* slots, int n,
                     const SampleLanes* cameraKeys = nullptr) {
        bool timed = pickTimed(); // the query, the march and the shading of this packet, or none
        uint64_t c0 = tsc(timed);
        Tracer::countAs(type);
        tracer.intersect(rh, n, type == RayType::Primary);
        uint64_t c1 = tsc(timed);
        traceTime[size_t(type)].add(timed, c1 - c0);
        count(type, n);
        if (type == RayType::Primary && volume) {
            marchPacket(rh, states, slots, n);
            uint64_t c2 = tsc(timed);
            marchTime.add(timed, c2 - c1); // includes the march's shadow packets (also in the shadow time)
            c1 = c2;
        }
        if (type == RayType::Primary && aov)
            for (int i = 0; i < n; ++i)
                recordAov(slots[i], rh.hit.geomID[i] != kInvalidId, rh.ray.tfar[i], {rh.ray.dirX[i], rh.ray.dirY[i], rh.ray.dirZ[i]},
                          {rh.hit.ngX[i], rh.hit.ngY[i], rh.hit.ngZ[i]});
        if (type == RayType::Primary && aerial)
            for (int i = 0; i < n; ++i)
                if (rh.hit.geomID[i] != kInvalidId)
                    applyAerial({rh.ray.dirX[i], rh.ray.dirY[i], rh.ray.dirZ[i]}, rh.ray.tfar[i], states[i], radiance[slots[i]]);
        alignas(64) PacketShade res;
        shadePacket(shading, rh, states, n, res, cameraKeys);
        for (auto& q : shadowQueue) q.makeRoom(size_t(n));
        queue[size_t(RayType::Reflection)].makeRoom(size_t(n));
        queue[size_t(RayType::Refraction)].makeRoom(size_t(n));
        // Camera packets' samples are consecutive slots (renderTiles): one run; others scatter.
        if (type == RayType::Primary) {
            assert(slots[n - 1] == slots[0] + n - 1);
            addColorRun(&radiance[slots[0]], res.r, res.g, res.b, n);
        } else {
            addToSlots(slots, res.r, res.g, res.b, n);
        }
        // The lanes with a shadow ray and with a child as bit masks (vectorised), queued by light and
        // by type in lane order.
        uint32_t shadows = 0, reflections = 0, refractions = 0;
        for (int i = 0; i < n; ++i) {
            shadows |= uint32_t(res.shadow[i] != 0) << i;
            reflections |= uint32_t((res.child[i] != 0) & (res.childType[i] == RayType::Reflection)) << i;
            refractions |= uint32_t((res.child[i] != 0) & (res.childType[i] == RayType::Refraction)) << i;
        }
        const float* shadowFields[ShadowQueue::kFields] = {res.sox, res.soy, res.soz, res.sdx, res.sdy,
                                                           res.sdz, rh.ray.time, res.scr, res.scg, res.scb};
        for (uint32_t rest = shadows; rest;) {
            // The lanes of the first remaining lane's light (one pass per light in the packet).
            uint32_t light = res.shadowLight[__builtin_ctz(rest)], same = 0;
            for (int i = 0; i < n; ++i) same |= uint32_t(res.shadowLight[i] == light) << i;
            same &= rest;
            shadowQueue[light].append(same, shadowFields, slots);
            rest &= ~same;
        }
        const float* childFields[ChildQueue::kFields] = {res.cox, res.coy, res.coz, res.cdx, res.cdy, res.cdz, rh.ray.time};
        for (RayType t : {RayType::Reflection, RayType::Refraction}) {
            uint32_t lanes = t == RayType::Reflection ? reflections : refractions;
            if (!lanes) continue;
            ChildQueue& q = queue[size_t(t)];
            size_t j = q.append(lanes, childFields, slots);
            for (uint32_t m = lanes; m; m &= m - 1) q.payload[j++] = res.childState[__builtin_ctz(m)];
        }
        shadeTime.add(timed, tsc(timed) - c1);
    }

    /// Traces up to 16 shadow rays of one light from the back of its queue.
    void flushShadows(ShadowQueue& q) {
        int n = std::min<int>(kPacketSize, int(q.size()));
        alignas(64) Ray16 sh;
        uint16_t slots[kPacketSize];
        q.copyBack(n, sh, kShadowTfar, slots);
        bool timed = pickTimed();
        uint64_t c0 = tsc(timed);
        Tracer::countAs(RayType::Shadow);
        tracer.occluded(sh, n, false); // incoherent traversal: 1.6x faster than coherent here
        traceTime[size_t(RayType::Shadow)].add(timed, tsc(timed) - c0);
        count(RayType::Shadow, n);
        // The unblocked lanes' radiance, zero for the blocked ones (selects over the lanes: a branch per
        // lane on visibility mispredicts), then added to every lane's sample.
        const float* cr = q.extrasBack(0, n);
        const float* cg = q.extrasBack(1, n);
        const float* cb = q.extrasBack(2, n);
        alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize];
        for (int i = 0; i < n; ++i) {
            bool open = sh.tfar[i] != -INFINITY;
            r[i] = open ? cr[i] : 0.0f;
            g[i] = open ? cg[i] : 0.0f;
            b[i] = open ? cb[i] : 0.0f;
        }
        addToSlots(slots, r, g, b, n);
        q.pop(size_t(n));
    }

    /// Traces up to 16 queued rays of one type from the back of its queue.
    void flushRays(RayType type) {
        ChildQueue& q = queue[size_t(type)];
        int n = std::min<int>(kPacketSize, int(q.size()));
        alignas(64) RayHit16 rh;
        PathState states[kPacketSize];
        uint16_t slots[kPacketSize];
        q.copyBack(n, rh.ray, INFINITY, slots);
        for (int i = 0; i < n; ++i) states[i] = q.payloadBack(size_t(n - i));
        q.pop(size_t(n));
        tracePacket(type, rh, states, slots, n);
    }

    /// Empties every queue: full packets first, partial ones only when no queue holds 16.
    void drain() {
        for (;;) {
            bool any = false, full = false;
            for (auto& q : shadowQueue)
                while (q.size() >= size_t(kPacketSize)) flushShadows(q), full = true;
            for (RayType t : {RayType::Reflection, RayType::Refraction})
                while (queue[size_t(t)].size() >= size_t(kPacketSize)) flushRays(t), full = true;
            if (full) continue;
            for (auto& q : shadowQueue)
                if (!q.empty()) flushShadows(q), any = true;
            for (RayType t : {RayType::Reflection, RayType::Refraction})
                if (!queue[size_t(t)].empty()) flushRays(t), any = true;
            if (!any) return;
        }
    }

    // --- naive per-ray twin -----------------------------------------------------------------

    template <class F> void timeSingle(RayType t, F&& f) {
        if (!timedSingle) return f();
        bool timed = pickTimed();
        uint64_t c0 = tsc(timed);
        f();
        traceTime[size_t(t)].add(timed, tsc(timed) - c0);
    }

    /// One ray at a time, recursion per ray.
    void traceRay(RayType type, glm::vec3 org, glm::vec3 dir, float time, const PathState& st, glm::vec3& acc) {
        RayHit1 r;
        r.orgX = org.x; r.orgY = org.y; r.orgZ = org.z; r.tnear = 0.0f;
        r.dirX = dir.x; r.dirY = dir.y; r.dirZ = dir.z; r.time = time;
        r.tfar = INFINITY; r.mask = 0xffffffffu; r.id = 0; r.flags = 0;
        Tracer::countAs(type);
        timeSingle(type, [&] { tracer.intersect1(r); });
        stats.rays[size_t(type)] += 1;
        PathState state = st;
        if (type == RayType::Primary && aov)
            recordAov(aovSlot, r.geomID != kInvalidId, r.tfar, dir, {r.ngX, r.ngY, r.ngZ});
        if (type == RayType::Primary && volume) {
            // The naive twin marches every ray itself, jittered by its own pixel.
            float tHit = r.geomID == kInvalidId ? INFINITY : r.tfar;
            March m = marchRay(org, dir, tHit, time, state.key.pixel, false);
            float T;
            glm::vec3 S;
            m.at(tHit, T, S);
            acc += state.weight * S;
            state.weight *= T;
        }
        if (type == RayType::Primary && aerial && r.geomID != kInvalidId) applyAerial(dir, r.tfar, state, acc);
        ShadeResult res;
        shade(shading, r, state, res);
        acc += res.radiance;
        if (res.shadow) {
            RayHit1 s;
            s.orgX = res.shadowOrg.x; s.orgY = res.shadowOrg.y; s.orgZ = res.shadowOrg.z; s.tnear = 0.0f;
            s.dirX = res.shadowDir.x; s.dirY = res.shadowDir.y; s.dirZ = res.shadowDir.z; s.time = time;
            s.tfar = kShadowTfar; s.mask = 0xffffffffu; s.id = 0; s.flags = 0;
            stats.rays[size_t(RayType::Shadow)] += 1;
            bool blocked = false;
            Tracer::countAs(RayType::Shadow);
            timeSingle(RayType::Shadow, [&] { blocked = tracer.occluded1(s); });
            if (!blocked) acc += res.shadowContribution;
        }
        if (res.child) traceRay(res.childType, res.childOrg, res.childDir, time, res.childState, acc);
    }
};

} // namespace

Renderer::Renderer(Scene scene, TraceWidth width, bool instrumented) : scene_(std::move(scene)) {
    auto t0 = Clock::now();
    scene_.addLightGeometry();
    for (Mesh& m : scene_.meshes) m.cacheCornerNormals(); // (static meshes: they never change after this)
    tracer_ = std::make_unique<Tracer>(scene_, width, true, instrumented);
    shutterDiameter_ = shutterDiameter(scene_); // once per pose, not per render
    for (const VolumeDesc& d : scene_.volumes) volumes_.emplace_back(d);
    if (scene_.hasSky) sky_ = std::make_unique<SkyModel>(scene_.sky);
    // The lights for the march, brightest first (the first kMaxVisibilityLights cast shadows on it).
    glm::vec3 lo, hi;
    scene_.bounds(lo, hi);
    float diameter = glm::length(hi - lo);
    farDistance_ = std::max(2.0f * diameter, 1e-3f);
    std::vector<Light> lights = scene_.lights;
    std::stable_sort(lights.begin(), lights.end(),
                     [&](const Light& a, const Light& b) { return a.power(0.5f * diameter) > b.power(0.5f * diameter); });
    for (const Light& l : lights) {
        MarchLight m;
        m.distant = l.type == LightType::Distant;
        m.position = m.distant ? -l.normal : l.center;
        m.normal = l.normal;
        m.intensity = l.intensity;
        m.lambert = l.type == LightType::Rect;
        SpotRamp ramp = l.type == LightType::Spot ? SpotRamp::of(l.spotInner, l.spotOuter) : SpotRamp{0.0f, 1.0f};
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
    if (!sized(acc.sum) || !sized(acc.mean)) throw Error("render", "accumulation images must be sized like the render");
    if (rs.tileStride != 1) throw Error("render", "an accumulated render renders every tile (tile stride 1)");
    renderTiles(rs, stats, nullptr, nullptr, &acc);
}

void Renderer::renderTiles(const RenderSettings& rs, RenderStats* statsOut, Aovs* aovs, Image* out,
                           const Accumulation* acc) const {
    if (rs.width <= 0 || rs.height <= 0 || rs.spp <= 0 || rs.sampleCount < 0 ||
        uint64_t(rs.firstSample) + uint64_t(rs.sampleCount) > uint64_t(rs.spp))
        throw Error("render", "resolution and spp must be positive, and the sample range within spp");
    if (rs.tileStride < 1 || rs.tileOffset < 0 || rs.tileOffset >= rs.tileStride)
        throw Error("render", "tile share must satisfy 0 <= offset < stride");
    if (rs.timingStride < 1 || rs.timingStride > 256 || (rs.timingStride & (rs.timingStride - 1)) != 0)
        throw Error("render", "timing stride must be a power of two from 1 to 256");
    // The samples this render takes of each pixel: [first, first + count) of the spp its sampler is made for.
    const int count = rs.sampleCount > 0 ? rs.sampleCount : rs.spp;
    const uint32_t first = uint32_t(rs.firstSample);
    auto t0 = Clock::now();
    uint64_t tsc0 = __rdtsc();
    std::unique_ptr<Sampler> sampler = makeSampler(rs.sampler, rs.spp, rs.tiling);
    Camera camera(scene_.camera, rs.width, rs.height);
    PrimaryOptions popt;
    popt.useLens = scene_.camera.aperture > 0.0f && !rs.pinhole;
    popt.useTime = scene_.camera.shutterClose > scene_.camera.shutterOpen;
    popt.pinhole = rs.pinhole;
    if (aovs) aovs->depth = aovs->normal = Image(rs.width, rs.height);
    int tilesX = (rs.width + kTileSize - 1) / kTileSize, tilesY = (rs.height + kTileSize - 1) / kTileSize;
    // Pixel blocks that make 16-sample primary packets: 4x4 pixels at 1 spp, 2x2 at 4 spp, one pixel at 16.
    int block = count == 1 ? 4 : (count <= 4 ? 2 : 1);
    std::mutex statsMutex;
    RenderStats total;
    SampledCycles totalTrace[kRayTypeCount], totalShade, totalVolume;
    uint64_t totalTile = 0;
    LightSelection lightSelection(scene_, shutterDiameter_);
    const std::vector<ShadeMaterial> shadeRecords = shadeMaterials(scene_.materials); // (materials may change between renders)
    const ShadeMaterialLanes shadeLanes(shadeRecords);
    bool marching = rs.volumes && !volumes_.empty();
    VolumePass volumePass{volumes_, marchLights_, camera, scene_.seconds(), uint32_t(int32_t(std::floor(scene_.frame))),
                          farDistance_, std::max(rs.volumeStepScale, 1e-3f)};
    // Spacing of the samples' camera rays (a pixel's angle over the square root of its samples).
    float pixelSpread = 2.0f * std::tan(glm::radians(scene_.camera.fovY) * 0.5f) / float(rs.height) /
                        std::sqrt(float(rs.spp));

    // Whether a packet's volume ray (Worker::marchPacket's: pinhole, through a film point of the
    // tile's rectangle) can meet a volume.
    auto tileMayMarch = [&](const Camera& cam, int x0, int y0, int x1, int y1) {
        const glm::vec2 film[4] = {{float(x0), float(y0)}, {float(x1), float(y0)}, {float(x1), float(y1)}, {float(x0), float(y1)}};
        glm::vec3 eye, edges[4];
        float time;
        for (int i = 0; i < 4; ++i) cam.generateRay(film[i], {0.0f, 0.0f}, 0.5f, eye, edges[i], time);
        return pyramidMayMeetVolumes(volumes_, eye, edges);
    };
    auto renderTile = [&](int tile) {
        uint64_t tileStart = __rdtsc();
        uint64_t testsBefore[kRayTypeCount];
        for (int t = 0; t < kRayTypeCount; ++t) testsBefore[t] = Tracer::triangleTests(RayType(t));
        // Flush denormals on every render thread.
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
        // One set of buffers per render thread, kept across tiles and renders (emptied here, in case a
        // render ended by an exception; waves leave them drained).
        static thread_local Worker::Buffers buffers;
        for (auto& q : buffers.queue) q.clear();
        for (auto& q : buffers.shadowQueue) q.clear();
        ShadingContext shading{scene_, *sampler, rs, lightSelection, pixelSpread, shadeRecords.data(),
                               &shadeLanes};
        Worker w{*tracer_, shading, {}, rs.timeRayTypes, uint32_t(rs.timingStride - 1),
                 hashWords(uint32_t(tile), 0x74696d65u), {}, {}, {}, buffers};
        int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
        int x1 = std::min(x0 + kTileSize, rs.width), y1 = std::min(y0 + kTileSize, rs.height);
        // Packets march one volume ray each, from the eye through a point of the tile: none where
        // the pyramid of those rays misses every volume (the naive twin marches every ray).
        if (marching && (rs.mode != RenderMode::Packet || tileMayMarch(camera, x0, y0, x1, y1))) w.volume = &volumePass;
        if (sky_ && scene_.hasSky) w.aerial = sky_.get();
        w.shadowQueue.resize(std::max<size_t>(1, scene_.lights.size()));
        // The tile's pixels in block order: each block's pixels row by row, blocks row by row.
        std::vector<glm::ivec2>& pix = buffers.pixels;
        pix.clear();
        for (int by = y0; by < y1; by += block)
            for (int bx = x0; bx < x1; bx += block)
                for (int y = by; y < std::min(by + block, y1); ++y)
                    for (int x = bx; x < std::min(bx + block, x1); ++x) pix.push_back({x, y});
        std::vector<glm::vec3>& sum = buffers.sum;
        sum.assign(pix.size(), glm::vec3(0.0f));
        std::vector<glm::vec4> aovSlots, aovSum(aovs ? pix.size() : 0, glm::vec4(0.0f));
        if (aovs) w.aov = &aovSlots;
        // (pixel, sample) pairs in pixel-major, sample-ascending order; a primary packet never
        // crosses a block, and a wave holds whole packets.
        uint64_t totalSamples = uint64_t(pix.size()) * uint64_t(count);
        int perBlock = block * block * count; // samples per full block
        uint64_t k = 0;
        while (k < totalSamples) {
            uint64_t waveEnd = std::min<uint64_t>(totalSamples, k + kWaveSamples);
            int waveSize = int(waveEnd - k);
            w.radiance.assign(size_t(waveSize), glm::vec3(0.0f));
            if (aovs) aovSlots.assign(size_t(waveSize), glm::vec4(0.0f));
            uint64_t waveStart = k;
            // The (pixel, sample) of sample k, advanced as k moves (no division per sample).
            size_t pixelAt = size_t(k / uint64_t(count));
            int sampleAt = int(k % uint64_t(count));
            if (rs.mode == RenderMode::Packet) {
                while (k < waveEnd) {
                    // Samples up to the end of the current block or 16, whichever comes first.
                    uint64_t blockEnd = std::min<uint64_t>(waveEnd, (k / uint64_t(perBlock) + 1) * uint64_t(perBlock));
                    int n = int(std::min<uint64_t>(kPacketSize, blockEnd - k));
                    glm::ivec2 p0 = pix[pixelAt];
                    PathState states[kPacketSize];
                    uint16_t slots[kPacketSize];
                    for (int i = 0; i < n; ++i) slots[i] = uint16_t(k + uint64_t(i) - waveStart);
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
                            keys[i] = SampleKey{pix[pixelAt], first + uint32_t(sampleAt), 0};
                            if (++sampleAt == count) sampleAt = 0, ++pixelAt;
                        }
                        for (int i = 0; i < n; ++i) states[i].restart(keys[i]);
                        lanes.set(keys, n);
                    }
                    CameraSamples cs;
                    drawCameraSamples(*sampler, popt, lanes, cs);
                    alignas(64) RayHit16 rh;
                    makePrimaryRays(camera, popt, cs, rh.ray);
                    if (marching) {
                        // The volume ray goes through the centre of the packet's pixel block.
                        glm::ivec2 b0 = p0 - glm::ivec2(p0.x % block, p0.y % block);
                        w.marchFilm = glm::vec2(b0) + 0.5f * float(block);
                        w.marchPixel = b0;
                    }
                    w.tracePacket(RayType::Primary, rh, states, slots, n, &lanes);
                    k += uint64_t(n);
                }
                w.drain();
            } else {
                for (; k < waveEnd; ++k) {
                    size_t pi = pixelAt;
                    uint32_t si = first + uint32_t(sampleAt);
                    if (++sampleAt == count) sampleAt = 0, ++pixelAt;
                    CameraSamples cs;
                    cs.count = 1;
                    drawCameraSamples(*sampler, popt, pix[pi], si, 1, 0, cs);
                    alignas(64) Ray16 ray;
                    makePrimaryRays(camera, popt, cs, ray);
                    w.aovSlot = uint16_t(k - waveStart);
                    w.traceRay(RayType::Primary, {ray.orgX[0], ray.orgY[0], ray.orgZ[0]},
                               {ray.dirX[0], ray.dirY[0], ray.dirZ[0]}, ray.time[0],
                               PathState::start(SampleKey{pix[pi], si, 0}), w.radiance[size_t(k - waveStart)]);
                }
            }
            // Box filter, part one: sum each pixel's samples in sample order.
            size_t sumPixel = size_t(waveStart / uint64_t(count));
            int sumSample = int(waveStart % uint64_t(count));
            // No NaN or Inf reaches a pixel: such samples count as black (and in the report). Looked
            // for over the wave's floats first (a vectorised OR), sample by sample only if found.
            if (!allFinite(&w.radiance[0].x, 3 * size_t(waveSize)))
                for (glm::vec3& c : w.radiance)
                    if (!(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z))) {
                        c = glm::vec3(0.0f);
                        ++w.stats.nonfiniteSamples;
                    }
            // (The pixel's running sum in a register, stored when the pixel ends: adding into memory
            // chained every sample through a store and a load. The same additions in the same order.)
            glm::vec3 running = sum[sumPixel];
            for (int i = 0; i < waveSize; ++i) {
                running += w.radiance[size_t(i)];
                if (aovs) aovSum[sumPixel] += aovSlots[size_t(i)];
                if (++sumSample == count) {
                    sum[sumPixel] = running;
                    sumSample = 0;
                    if (++sumPixel < sum.size()) running = sum[sumPixel];
                }
            }
            if (sumSample != 0) sum[sumPixel] = running;
        }
        // Box filter: the mean of the pixel's samples.
        for (size_t i = 0; i < pix.size(); ++i) {
            glm::vec3 v = sum[i] / float(count);
            if (!acc) {
                out->at(pix[i].x, pix[i].y) = v;
                continue;
            }
            glm::vec3& s = acc->sum->at(pix[i].x, pix[i].y);
            s += v * acc->weight;
            sum[i] = s * acc->scale; // the accumulated mean, kept for the display conversion
            acc->mean->at(pix[i].x, pix[i].y) = sum[i];
        }
        if (acc && acc->rgba) {
            // The tile's means through the display transform, then each pixel's word to its place.
            std::vector<unsigned char>& words = buffers.rgba;
            words.resize(4 * pix.size());
            toRgba8(sum.data(), sum.size(), acc->display, words.data());
            for (size_t i = 0; i < pix.size(); ++i)
                std::memcpy(acc->rgba + 4 * (size_t(pix[i].y) * size_t(rs.width) + size_t(pix[i].x)), &words[4 * i], 4);
        }
        if (aovs)
            for (size_t i = 0; i < pix.size(); ++i) {
                glm::vec4 a = aovSum[i] / float(count);
                aovs->depth.at(pix[i].x, pix[i].y) = glm::vec3(a.w);
                aovs->normal.at(pix[i].x, pix[i].y) = glm::vec3(a);
            }
        uint64_t tileCycles = __rdtsc() - tileStart;
        std::lock_guard<std::mutex> lock(statsMutex);
        for (int t = 0; t < kRayTypeCount; ++t) {
            total.triangleTests[size_t(t)] += Tracer::triangleTests(RayType(t)) - testsBefore[t];
            total.rays[size_t(t)] += w.stats.rays[size_t(t)];
            total.packets[size_t(t)] += w.stats.packets[size_t(t)];
            total.activeLanes[size_t(t)] += w.stats.activeLanes[size_t(t)];
            totalTrace[t] += w.traceTime[t];
        }
        total.nonfiniteSamples += w.stats.nonfiniteSamples;
        total.volumeRays += w.stats.volumeRays;
        total.volumeSteps += w.stats.volumeSteps;
        totalVolume += w.marchTime;
        totalShade += w.shadeTime;
        totalTile += tileCycles;
    };

    int threads = rs.threads > 0 ? rs.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1), [&](const tbb::blocked_range<int>& r) {
            for (int t = r.begin(); t != r.end(); ++t)
                if (t % rs.tileStride == rs.tileOffset) renderTile(t); // this process's share of the tiles
        });
    });
    total.renderSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    // TSC cycles to seconds, calibrated over this render.
    double secondsPerCycle = total.renderSeconds / double(std::max<uint64_t>(1, __rdtsc() - tsc0));
    total.timed = rs.mode == RenderMode::Packet || rs.timeRayTypes;
    for (int t = 0; t < kRayTypeCount; ++t) {
        total.traceSeconds[size_t(t)] = totalTrace[t].estimate() * secondsPerCycle;
        total.timedQueries[size_t(t)] = totalTrace[t].timed;
    }
    total.shadeSeconds = totalShade.estimate() * secondsPerCycle;
    total.volumeSeconds = totalVolume.estimate() * secondsPerCycle;
    total.tileSeconds = double(totalTile) * secondsPerCycle;
    if (statsOut) *statsOut = total;
}

float Renderer::depthAt(glm::vec2 film, int width, int height) const {
    Camera camera(scene_.camera, width, height);
    glm::vec3 org, dir;
    float time;
    camera.generateRay(film, {0.0f, 0.0f}, 0.5f, org, dir, time);
    RayHit1 r{};
    r.orgX = org.x; r.orgY = org.y; r.orgZ = org.z;
    r.dirX = dir.x; r.dirY = dir.y; r.dirZ = dir.z;
    r.tfar = INFINITY; r.time = time; r.mask = ~0u;
    tracer_->intersect1(r);
    if (r.geomID == kInvalidId) return -1.0f;
    // Focus distance is measured along the view direction.
    glm::vec3 forward = glm::normalize(scene_.camera.target - scene_.camera.position);
    return r.tfar * glm::dot(dir, forward);
}

Progressive::Progressive(RenderSettings settings, int perPass, int target)
    : rs_(std::move(settings)), perPass_(std::max(1, perPass)), target_(std::max(target, std::max(1, perPass))) {
    target_ -= target_ % perPass_; // whole passes
    rs_.spp = target_;
}

bool Progressive::pass(const Renderer& renderer, Image& mean, RenderStats* stats) {
    return pass(renderer, mean, nullptr, Display{}, stats);
}

bool Progressive::pass(const Renderer& renderer, Image& mean, std::vector<unsigned char>& rgba, const Display& display,
                       RenderStats* stats) {
    rgba.resize(size_t(rs_.width) * size_t(rs_.height) * 4);
    return pass(renderer, mean, rgba.data(), display, stats);
}

bool Progressive::pass(const Renderer& renderer, Image& mean, unsigned char* rgba, const Display& display,
                       RenderStats* stats) {
    if (finished()) return false;
    if (done_ == 0 || sum_.width != rs_.width || sum_.height != rs_.height) {
        sum_ = Image(rs_.width, rs_.height);
        done_ = 0;
    }
    if (mean.width != rs_.width || mean.height != rs_.height) mean = Image(rs_.width, rs_.height);
    rs_.spp = target_;
    rs_.firstSample = done_;
    rs_.sampleCount = perPass_;
    // Accumulated on the render threads as each tile ends (a serial pass over the image was a few
    // percent of a 1-spp frame, a parallel one still ~2%); each pixel's arithmetic is the same
    // whichever thread does it.
    renderer.renderInto(rs_, Accumulation{&sum_, &mean, float(perPass_), 1.0f / float(done_ + perPass_), rgba, display},
                        stats);
    done_ += perPass_;
    return true;
}

TraversalTimes measurePrimaryTraversal(const Renderer& renderer, const RenderSettings& rs) {
    std::unique_ptr<Sampler> sampler = makeSampler(rs.sampler, rs.spp, rs.tiling);
    const Scene& scene = renderer.scene();
    Camera camera(scene.camera, rs.width, rs.height);
    PrimaryOptions popt;
    popt.useLens = scene.camera.aperture > 0.0f && !rs.pinhole;
    popt.useTime = scene.camera.shutterClose > scene.camera.shutterOpen;
    popt.pinhole = rs.pinhole;
    // The render's own primary packets (pixel blocks below 16 spp), each traced once as a packet
    // and once ray by ray; only the queries are timed (TSC, calibrated over the whole run).
    int block = rs.spp == 1 ? 4 : (rs.spp <= 4 ? 2 : 1);
    uint64_t packetCycles = 0, singleCycles = 0;
    TraversalTimes t;
    auto w0 = Clock::now();
    uint64_t tsc0 = __rdtsc();
    for (int by = 0; by < rs.height; by += block)
        for (int bx = 0; bx < rs.width; bx += block) {
            std::vector<glm::ivec2> pix;
            for (int y = by; y < std::min(by + block, rs.height); ++y)
                for (int x = bx; x < std::min(bx + block, rs.width); ++x) pix.push_back({x, y});
            int total = int(pix.size()) * rs.spp;
            for (int k = 0; k < total; k += kPacketSize) {
                CameraSamples cs;
                cs.count = std::min(kPacketSize, total - k);
                for (int i = 0; i < cs.count;) {
                    int pi = (k + i) / rs.spp, s0 = (k + i) % rs.spp;
                    int run = std::min(cs.count - i, rs.spp - s0);
                    drawCameraSamples(*sampler, popt, pix[size_t(pi)], uint32_t(s0), run, i, cs);
                    i += run;
                }
                alignas(64) RayHit16 p;
                makePrimaryRays(camera, popt, cs, p.ray);
                RayHit1 single[kPacketSize];
                for (int i = 0; i < cs.count; ++i) {
                    RayHit1& r = single[i];
                    r = RayHit1{};
                    r.orgX = p.ray.orgX[i]; r.orgY = p.ray.orgY[i]; r.orgZ = p.ray.orgZ[i];
                    r.dirX = p.ray.dirX[i]; r.dirY = p.ray.dirY[i]; r.dirZ = p.ray.dirZ[i];
                    r.tfar = INFINITY; r.time = p.ray.time[i]; r.mask = ~0u;
                }
                uint64_t c0 = __rdtsc();
                renderer.tracer().intersect(p, cs.count, true);
                uint64_t c1 = __rdtsc();
                for (int i = 0; i < cs.count; ++i) renderer.tracer().intersect1(single[i]);
                uint64_t c2 = __rdtsc();
                packetCycles += c1 - c0;
                singleCycles += c2 - c1;
                t.rays += uint64_t(cs.count);
            }
        }
    double secondsPerCycle = std::chrono::duration<double>(Clock::now() - w0).count() / double(std::max<uint64_t>(1, __rdtsc() - tsc0));
    t.packetSeconds = double(packetCycles) * secondsPerCycle;
    t.singleSeconds = double(singleCycles) * secondsPerCycle;
    return t;
}

} // namespace drt
