#include "renderer/integrator/packet/ray_order.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "sampling/hash.h"

namespace drt {

namespace {

/// The low `bits` bits of each of `dims` coordinates interleaved, coordinate 0's in the lowest bit.
uint32_t interleave(const uint32_t* c, int dims, int bits) {
    uint32_t k = 0;
    for (int b = 0; b < bits; ++b)
        for (int d = 0; d < dims; ++d)
            k |= ((c[d] >> b) & 1u) << (b * dims + d);
    return k;
}

/// A coordinate in [0, 1) quantised to `cells` cells (clamped: origins on the bounds' faces).
uint32_t cellOf(float u, uint32_t cells) {
    float c = std::floor(u * float(cells));
    return uint32_t(std::clamp(c, 0.0f, float(cells - 1)));
}

/// The octahedral map of a unit direction to [0, 1)^2 (the lower hemisphere folded out).
glm::vec2 octahedral(glm::vec3 d) {
    float s = std::abs(d.x) + std::abs(d.y) + std::abs(d.z);
    glm::vec2 p = s > 0.0f ? glm::vec2(d.x, d.y) / s : glm::vec2(0.0f);
    if (d.z < 0.0f)
        p = glm::vec2((1.0f - std::abs(p.y)) * (p.x >= 0.0f ? 1.0f : -1.0f),
                      (1.0f - std::abs(p.x)) * (p.y >= 0.0f ? 1.0f : -1.0f));
    return 0.5f * p + 0.5f;
}

/// One counting-sort pass of `index` by one byte of its rays' keys into `out` (stable).
void radixPass(const std::vector<uint32_t>& keys, const std::vector<uint32_t>& index, int shift,
               std::vector<uint32_t>& out) {
    uint32_t count[257] = {};
    for (uint32_t i : index)
        ++count[((keys[i] >> shift) & 0xffu) + 1];
    for (int b = 0; b < 256; ++b)
        count[b + 1] += count[b];
    for (uint32_t i : index)
        out[count[(keys[i] >> shift) & 0xffu]++] = i;
}

/// v[from + i] = (old v)[from + index[i]] for every i, through tmp.
template <class T>
void permuteTail(std::vector<T>& v, size_t from, const std::vector<uint32_t>& index, std::vector<T>& tmp) {
    tmp.resize(index.size());
    for (size_t i = 0; i < index.size(); ++i)
        tmp[i] = v[from + index[i]];
    std::copy(tmp.begin(), tmp.end(), v.begin() + ptrdiff_t(from));
}

} // namespace

const std::vector<std::string>& rayOrderNames() {
    static const std::vector<std::string> names{"type", "octant", "morton", "hash"};
    return names;
}

RayOrder parseRayOrder(const std::string& name, const std::string& what) {
    const auto& names = rayOrderNames();
    auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
        throw Error(what, "unknown ray order \"" + name + "\" (type, octant, morton or hash)");
    return RayOrder(it - names.begin());
}

RayOrdering::RayOrdering(RayOrder o, glm::vec3 boundsLo, glm::vec3 boundsHi)
    : order(o), lo(boundsLo), scale(0.0f) {
    // A cube over the bounds' longest side (cells stay cubes), a little larger so origins on the far
    // faces fall inside.
    float side = std::max({boundsHi.x - boundsLo.x, boundsHi.y - boundsLo.y, boundsHi.z - boundsLo.z});
    scale = glm::vec3(side > 0.0f && std::isfinite(side) ? 1.0f / (side * 1.0001f) : 0.0f);
}

uint32_t RayOrdering::key(glm::vec3 origin, glm::vec3 dir) const {
    glm::vec3 u = (origin - lo) * scale;
    uint32_t octant = uint32_t(dir.x < 0.0f) | uint32_t(dir.y < 0.0f) << 1 | uint32_t(dir.z < 0.0f) << 2;
    switch (order) {
    case RayOrder::Octant: {
        const uint32_t c[3] = {cellOf(u.x, 16), cellOf(u.y, 16), cellOf(u.z, 16)};
        return octant << 12 | interleave(c, 3, 4);
    }
    case RayOrder::Morton: {
        glm::vec2 o = octahedral(dir);
        const uint32_t c[5] = {cellOf(o.x, 8), cellOf(o.y, 8), cellOf(u.x, 8), cellOf(u.y, 8),
                               cellOf(u.z, 8)};
        return interleave(c, 5, 3);
    }
    case RayOrder::Hash: {
        // Coarse cells: a wave's few thousand rays fall in groups of several packets' worth.
        const uint32_t c[3] = {cellOf(u.x, 4), cellOf(u.y, 4), cellOf(u.z, 4)};
        return mixBits(octant << 6 | interleave(c, 3, 2)) & 0xffffu;
    }
    case RayOrder::Type:
        break;
    }
    return 0;
}

void sortQueueTail(ChildQueue& q, size_t from, RayOrder order, RaySortScratch& s) {
    const size_t m = q.size() - from;
    if (m < 2 || order == RayOrder::Type) return;
    s.keys.resize(m);
    s.index.resize(m);
    s.tmpIndex.resize(m);
    // Cells over the rays' own origins (a wave's rays leave a small part of the scene).
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (size_t j = from; j < q.size(); ++j) {
        glm::vec3 o(q.field[0][j], q.field[1][j], q.field[2][j]);
        lo = glm::min(lo, o);
        hi = glm::max(hi, o);
    }
    const RayOrdering keys(order, lo, hi);
    for (size_t i = 0; i < m; ++i) {
        size_t j = from + i;
        s.keys[i] = keys.key({q.field[0][j], q.field[1][j], q.field[2][j]},
                             {q.field[3][j], q.field[4][j], q.field[5][j]});
        s.index[i] = uint32_t(i);
    }
    // Two byte passes over the 16-bit keys: index ends in key order, stable within a key.
    radixPass(s.keys, s.index, 0, s.tmpIndex);
    radixPass(s.keys, s.tmpIndex, 8, s.index);
    // Every field, slot and path state to its ray's new place.
    for (auto& f : q.field)
        permuteTail(f, from, s.index, s.floats);
    permuteTail(q.slot, from, s.index, s.slots);
    permuteTail(q.payload, from, s.index, s.states);
}

} // namespace drt
