#pragma once
#include <algorithm>
#include <bit>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <vector>

#include "renderer/integrator/packet/simd.h"
#include "renderer/integrator/path.h"
#include "renderer/trace/packet.h"

namespace drt {

/// What every queued packet's query starts from, on all 16 lanes: t from 0, every ray mask, the
/// lane ids and no flags (one loop per field: each is a vector store; in one loop GCC 12 stored lane
/// by lane).
inline void startQueries(Ray16& r) {
    for (int i = 0; i < kPacketSize; ++i)
        r.tnear[i] = 0.0f;
    for (int i = 0; i < kPacketSize; ++i)
        r.mask[i] = 0xffffffffu;
    for (int i = 0; i < kPacketSize; ++i)
        r.id[i] = uint32_t(i);
    for (int i = 0; i < kPacketSize; ++i)
        r.flags[i] = 0;
}

/// Child rays (reflection, refraction, diffuse) waiting for a packet, field by field (SoA): lanes
/// join in compressed stores (simd::compressStore), and a packet leaves in one 64-byte copy per
/// field. Packets leave from the back; room for a packet's lanes is made once per packet
/// (makeRoom), so that lanes append without a capacity check each. Each ray has 7 floats (origin,
/// direction, time), a sample slot and its path state.
struct ChildQueue {
    static constexpr int kFields = 7;
    std::vector<float> field[kFields];
    std::vector<uint16_t> slot;
    std::vector<PathState> payload;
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
        payload.resize(c);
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
    /// The last m (<= 16) rays into lanes [0, m) of r, starting at t = 0 and ending at tfar, and
    /// their slots; lanes past m get the same constants (they are not traced).
    void copyBack(int m, Ray16& r, float tfar, uint16_t* slots) const {
        assert(m >= 1 && m <= kPacketSize && size_t(m) <= n);
        size_t j = n - size_t(m);
        float* to[7] = {r.orgX, r.orgY, r.orgZ, r.dirX, r.dirY, r.dirZ, r.time};
        for (int f = 0; f < 7; ++f)
            copyLanes(to[f], &field[f][j], m);
        for (int i = 0; i < m; ++i)
            slots[i] = slot[j + size_t(i)];
        for (int i = 0; i < kPacketSize; ++i)
            r.tfar[i] = tfar;
        startQueries(r);
    }
    const PathState& payloadBack(size_t m) const { return payload[n - m]; }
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

/// A shadow (or ambient-occlusion) ray waiting for a packet in one 48-byte record: origin,
/// direction, time, its end, the radiance it adds when unblocked, and its sample slot's bits as the
/// last word. A lane joining any of a packet's many lights' queues writes one place (field by
/// field, 32 queues' appends kept 384 cache lines in play).
struct ShadowRecord {
    float word[12]; // ox, oy, oz, dx, dy, dz, time, tfar, r, g, b, slot
};
static_assert(sizeof(ShadowRecord) == 12 * sizeof(float), "a shadow record is 12 words");

/// A packet's 16 lanes as shadow records, from its SoA fields (the slots' bits as the 12th).
struct ShadowRecords {
    alignas(64) ShadowRecord lane[kPacketSize];
    ShadowRecords(const float* const (&field)[11], const uint16_t* slots) {
        alignas(64) float slotWords[kPacketSize];
        for (int i = 0; i < kPacketSize; ++i)
            slotWords[i] = std::bit_cast<float>(uint32_t(slots[i]));
        const float* all[12] = {field[0], field[1], field[2], field[3], field[4],  field[5],
                                field[6], field[7], field[8], field[9], field[10], slotWords};
        simd::fieldsToRecords(all, lane[0].word);
    }
};

/// Shadow rays waiting for a packet, record by record; packets leave from the back.
struct ShadowQueue {
    std::vector<ShadowRecord> record;
    size_t n = 0; // the first n are queued

    void push(const ShadowRecord& r) {
        if (n == record.size()) record.resize(std::max<size_t>(2 * record.size(), 4 * kPacketSize));
        record[n++] = r;
    }
    /// The last m (<= 16) rays into lanes [0, m) of r (from t = 0 to their own ends), the radiance
    /// each adds when unblocked into cr, cg, cb, and their slots; lanes past m get the constants
    /// only (they are not traced).
    void copyBack(int m, Ray16& r, float* cr, float* cg, float* cb, uint16_t* slots) const {
        assert(m >= 1 && m <= kPacketSize && size_t(m) <= n);
        const ShadowRecord* rec = &record[n - size_t(m)];
        alignas(64) float slotWords[kPacketSize];
        float* const to[12] = {r.orgX, r.orgY, r.orgZ, r.dirX, r.dirY, r.dirZ,
                               r.time, r.tfar, cr,     cg,     cb,     slotWords};
        if (m == kPacketSize) {
            simd::recordsToFields(rec[0].word, to);
        } else {
            for (int i = 0; i < m; ++i)
                for (int f = 0; f < 12; ++f)
                    to[f][i] = rec[i].word[f];
        }
        for (int i = 0; i < m; ++i)
            slots[i] = uint16_t(std::bit_cast<uint32_t>(slotWords[i]));
        startQueries(r);
    }
    size_t size() const { return n; }
    bool empty() const { return n == 0; }
    void pop(size_t k) { n -= k; }
    void clear() { n = 0; }
};

} // namespace drt
