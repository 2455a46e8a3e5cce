#pragma once
#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "renderer/integrator/packet/simd.h"
#include "renderer/integrator/path.h"
#include "renderer/trace/packet.h"

namespace drt {

/// What a queued shadow ray carries besides its fields: nothing (NoPayload).
struct NoPayload {};

/// Rays waiting for a packet, field by field (SoA): lanes join in compressed stores
/// (simd::compressStore), and a packet leaves in one 64-byte copy per field. Packets leave from the
/// back; room for a packet's lanes is made once per packet (makeRoom), so that lanes append without
/// a capacity check each. Each ray has 7 floats (origin, direction, time), with `OwnEnd` an 8th
/// (its tfar: a shadow ray's), then `Extras` floats (a shadow ray's radiance when unblocked), a
/// sample slot and a `Payload` (a child's path state).
template <int Extras, class Payload, bool OwnEnd = false> struct RayQueue {
    static constexpr int kRayFields = OwnEnd ? 8 : 7;
    static constexpr int kFields = kRayFields + Extras;
    std::vector<float> field[kFields];
    std::vector<uint16_t> slot;
    std::vector<Payload> payload;
    size_t n = 0; // the first n are queued
    size_t sorted =
        0; // the first `sorted` are in the ray order's order (ray_order.h); later ones arrived since

    /// Room for k more rays, and for a whole packet's stores past the last of them.
    void makeRoom(size_t k) {
        if (slot.size() >= n + k + kPacketSize) return;
        size_t c = std::max(n + k + kPacketSize, 2 * slot.size());
        for (auto& f : field)
            f.resize(c);
        slot.resize(c);
        if constexpr (!std::is_empty_v<Payload>) payload.resize(c);
    }
    /// Appends the lanes set in `lanes` (in lane order) of a packet's SoA fields src[f][lane] and
    /// slots (16 lanes readable each); returns the queue index of the first.
    size_t append(uint32_t lanes, const float* const (&src)[kFields], const uint16_t* slots) {
        assert(slot.size() >= n + kPacketSize);
        size_t j = n;
        for (int f = 0; f < kFields; ++f)
            simd::compressStore(&field[f][j], src[f], lanes);
        simd::compressStore(&slot[j], slots, lanes);
        n += size_t(__builtin_popcount(lanes));
        return j;
    }
    /// Appends lane `lane` of a packet's SoA fields and slots (room made for it).
    void appendLane(int lane, const float* const (&src)[kFields], const uint16_t* slots) {
        assert(slot.size() > n);
        for (int f = 0; f < kFields; ++f)
            field[f][n] = src[f][lane];
        slot[n++] = slots[lane];
    }
    /// The last m (<= 16) rays into lanes [0, m) of r, starting at t = 0 and ending at tfar (or
    /// their own ends, with OwnEnd), and their slots; lanes past m get the same constants (they are
    /// not traced).
    void copyBack(int m, Ray16& r, float tfar, uint16_t* slots) const {
        assert(m >= 1 && m <= kPacketSize && size_t(m) <= n);
        size_t j = n - size_t(m);
        float* to[7] = {r.orgX, r.orgY, r.orgZ, r.dirX, r.dirY, r.dirZ, r.time};
        for (int f = 0; f < 7; ++f)
            copyLanes(to[f], &field[f][j], m);
        for (int i = 0; i < m; ++i)
            slots[i] = slot[j + size_t(i)];
        // One loop per field: each is a vector store (in one loop, GCC 12 stored lane by lane).
        for (int i = 0; i < kPacketSize; ++i)
            r.tnear[i] = 0.0f;
        for (int i = 0; i < kPacketSize; ++i)
            r.tfar[i] = tfar;
        if constexpr (OwnEnd) copyLanes(r.tfar, &field[7][j], m);
        for (int i = 0; i < kPacketSize; ++i)
            r.mask[i] = 0xffffffffu;
        for (int i = 0; i < kPacketSize; ++i)
            r.id[i] = uint32_t(i);
        for (int i = 0; i < kPacketSize; ++i)
            r.flags[i] = 0;
    }
    /// Extra float e of the last m rays, in queue order.
    const float* extrasBack(int e, int m) const { return &field[kRayFields + e][n - size_t(m)]; }
    const Payload& payloadBack(size_t m) const { return payload[n - m]; }
    size_t size() const { return n; }
    bool empty() const { return n == 0; }
    void pop(size_t k) {
        n -= k;
        sorted = std::min(sorted, n);
    }
    void clear() { n = sorted = 0; }

  private:
    /// m floats, as one fixed 16-lane copy when the packet is full (the common case).
    static void copyLanes(float* dst, const float* src, int m) {
        if (m == kPacketSize)
            std::memcpy(dst, src, sizeof(float) * kPacketSize);
        else
            std::memcpy(dst, src, sizeof(float) * size_t(m));
    }
};
using ShadowQueue = RayQueue<3, NoPayload, true>; // extras: the radiance added when unblocked
using ChildQueue = RayQueue<0, PathState>;

} // namespace drt
