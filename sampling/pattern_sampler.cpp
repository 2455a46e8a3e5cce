#include "pattern_sampler.h"

#include <algorithm>
#include <cstring>

#include "hash.h"

namespace drt {

namespace {

/// Bit-reversed Morton index of the 4x4 block holding p: sorting a pattern by it puts one point of
/// every quadrant in each aligned group of four.
int blockOrderKey(glm::vec2 p) {
    int bx = std::min(int(p.x * 4), 3), by = std::min(int(p.y * 4), 3);
    int m = (bx & 1) | ((by & 1) << 1) | ((bx & 2) << 1) | ((by & 2) << 2);
    return ((m & 1) << 3) | ((m & 2) << 1) | ((m & 4) >> 1) | ((m & 8) >> 3);
}

float toroidal(float v, float shift) {
    float r = v + shift;
    r -= std::floor(r);
    return std::min(r, kOneMinusEpsilon);
}

} // namespace

PatternSampler::PatternSampler(const std::string& strategy, Tiling tiling, uint32_t spp, uint32_t seed)
    : Sampler(spp), strategy_(strategy), tiling_(tiling), seed_(seed) {
    jitter_ = strategy == "coop-sudoku";
    for (uint32_t d = 0; d < 4; ++d)
        sets_[d] = makePatternSet(strategy, hashWords(seed, d, 0x5e7));
    // Sample order within a pattern, from the pixel dimension's set (the others share its layout).
    for (int k = 0; k < 16; ++k) {
        std::array<uint8_t, 16> idx;
        for (int j = 0; j < 16; ++j)
            idx[size_t(j)] = uint8_t(j);
        std::stable_sort(idx.begin(), idx.end(), [&](uint8_t a, uint8_t b) {
            return blockOrderKey(sets_[0].points[size_t(k)][a]) <
                   blockOrderKey(sets_[0].points[size_t(k)][b]);
        });
        order_[size_t(k)] = idx;
    }
    // Each pattern's points in block order, and the 256 jittered strata of the 1D sets.
    for (uint32_t d = 0; d < 4; ++d)
        for (size_t p = 0; p < 16; ++p)
            for (size_t k = 0; k < 16; ++k)
                ordered_[d][p][k] = sets_[d].points[p][order_[p][k]];
    for (uint32_t stratum = 0; stratum < 256; ++stratum) {
        strata1D_[0][stratum] = stratumValue(stratum, uint32_t(Dim::Time));
        strata1D_[1][stratum] = stratumValue(stratum, uint32_t(Dim::LightChoice));
    }
    // Where each dimension's tiling starts: fixed and different per dimension. Below 16 spp the group
    // of four a pixel takes is fixed by its place in its 2x2 block (XOR a per-dimension constant).
    for (uint32_t d = 0; d < kDimCount; ++d) {
        uint32_t h = hashWords(d, 0x7111e);
        if (tiling_ == Tiling::Sudoku16 && spp_ <= 4) {
            // Below 16 spp a 4x4 (1 spp) or 2x2 (4 spp) pixel block is one packet: a different sudoku
            // box per dimension (5 is coprime with 16) keeps every aligned block on distinct patterns.
            uint32_t box = (d * 5u) % 16u;
            offset_[d] = glm::ivec2(int(box % 4) * 4, int(box / 4) * 4);
        } else {
            // A pixel uses its whole pattern (or any 4x4 window of the regular tiling holds all 16):
            // any offset keeps the cooperation, and arbitrary ones decorrelate the dimensions best.
            offset_[d] = d == 0 ? glm::ivec2(0) : glm::ivec2(int(h % 16), int((h >> 8) % 16));
        }
        groupXor_[d] = d == 0 ? 0u : (h >> 16) & 3u;
        // The tiling is 16-periodic: tabulate it with the dimension's offset (x & 15 is x mod 16).
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x)
                tileOf_[d][y][x] = uint8_t(tilePattern(tiling_, x + offset_[d].x, y + offset_[d].y));
    }
    // The camera-ray value tables, filled from the values' definition: above 4 spp the rounds the
    // samples reach (at most 16), below it the one round for each group of four.
    tableLimit_ = spp_ > 4 ? std::min(256u, (spp_ + 15u) / 16u * 16u) : spp_;
    uint32_t entries = spp_ > 4 ? tableLimit_ * 16u : 4u * 16u * 4u;
    for (uint32_t d = 0; d < kDimCount; ++d) {
        bool is2D = d < 4, is1D = d == uint32_t(Dim::Time) || d == uint32_t(Dim::LightChoice);
        if (!is2D && !is1D) continue;
        bool v2 = is2D;
        std::vector<float>* v1 = is1D ? &values1D_[d == uint32_t(Dim::Time) ? 0 : 1] : nullptr;
        if (v2) valuesU_[d].assign(entries, 0.0f), valuesV_[d].assign(entries, 0.0f);
        if (v1) v1->assign(entries, 0.0f);
        // A pixel of each group (the group is the pixel's position in a 2x2 block).
        glm::ivec2 ofGroup[4];
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x)
                ofGroup[groupOf({x, y}, d)] = {x, y};
        for (uint32_t s = 0; s < tableLimit_; ++s)
            for (uint32_t g = 0; g < (spp_ > 4 ? 1u : 4u); ++g)
                for (int base = 0; base < 16; ++base) {
                    SampleKey key{ofGroup[g], s, 0};
                    uint32_t k = tableIndex(base, key.pixel, s, d);
                    if (v2) {
                        glm::vec2 p = patternValueSlow(base, key, d);
                        valuesU_[d][k] = p.x, valuesV_[d][k] = p.y;
                    }
                    if (v1) (*v1)[k] = cooperative1DSlow(base, key, d);
                }
    }
    for (uint32_t d = 0; d < kDimCount; ++d)
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x)
                cellBase_[d][y * 16 + x] =
                    uint32_t(spp_ > 4 ? tileOf_[d][y][x] : tableIndex(tileOf_[d][y][x], {x, y}, 0, d));
}

float PatternSampler::stratumValue(uint32_t stratum, uint32_t d) const {
    // Time keeps its original jitter seed.
    uint32_t salt = d == uint32_t(Dim::Time) ? 0x71eu : 0x71eu + d;
    float jitter = bitsToUnitFloat(hashWords(stratum, seed_, salt));
    return std::min((float(stratum) + jitter) / 256.0f, kOneMinusEpsilon);
}

uint32_t PatternSampler::computeSlot(uint32_t j, uint32_t d, uint32_t pattern, uint32_t round) const {
    // A pseudo-random pairing of sample indices with pattern points, different per dimension,
    // pattern and round, so that dimensions do not correlate within a pixel. Below 16 spp only the
    // order within the pixel's group of four (see patternValue).
    uint32_t h = hashWords(d, pattern, round, seed_, 0x51075);
    if (spp_ <= 4) return permuteIndex(j, 4, h);
    return permuteIndex(j, 16, h);
}

glm::vec2 PatternSampler::patternValueSlow(int basePattern, const SampleKey& key, uint32_t d) const {
    uint32_t round = key.sample / 16, pattern = (uint32_t(basePattern) + round * 7u) % 16u;
    uint32_t j = computeSlot(key.sample % 16, d, pattern, round);
    if (key.sample < 256) return ordered_[d][pattern][spp_ > 4 ? j : groupOf(key.pixel, d) * 4u + j];
    // Past 256 samples (so spp > 4: whole patterns) the set repeats: each point jittered within a
    // cell-sized neighbourhood, which turns a lattice into jittered strata.
    glm::vec2 p = ordered_[d][pattern][j];
    uint32_t h = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), key.sample, d, seed_ ^ 0x5417u);
    return {toroidal(p.x, (bitsToUnitFloat(h) - 0.5f) / 16.0f),
            toroidal(p.y, (bitsToUnitFloat(mixBits(h)) - 0.5f) / 16.0f)};
}

float PatternSampler::cooperative1DSlow(int basePattern, const SampleKey& key, uint32_t d) const {
    uint32_t round = key.sample / 16, p = (uint32_t(basePattern) + round * 7u) % 16u;
    uint32_t j = computeSlot(key.sample % 16, d, p, round);
    const float* strata = strata1D_[d == uint32_t(Dim::Time) ? 0 : 1];
    // Coarse interval c of 16 holds one value of each of the block's 16 patterns, at fine stratum
    // fine(c) of its 16. From 16 spp a permutation of the patterns per interval: a fixed p gave each
    // pixel a regular comb, (c + p / 16) / 16, which aliased with the light index (with 64 lights a
    // pixel chose only every fourth, all with the same offset: 2.7x jittered-pixel's error). Below,
    // a pixel has at most 4 values and the block's distinct fine strata p do better (measured on
    // many-lights: 1 spp error 0.25 against 0.42 permuted).
    auto fine = [&](uint32_t c) {
        return c * 16u + (spp_ > 4 ? permuteIndex(p, 16, hashWords(c, d, round, seed_, 0xc0b1u)) : p);
    };
    if (key.sample < 256) return strata[fine(spp_ > 4 ? j : j * 4u + groupOf(key.pixel, d))];
    // Past 256 samples the strata repeat, shifted toroidally by up to half a stratum.
    uint32_t shiftSalt = d == uint32_t(Dim::Time) ? 0x7u : 0x70u + d;
    return toroidal(strata[fine(j)], (bitsToUnitFloat(hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y),
                                                                key.sample, shiftSalt)) -
                                      0.5f) /
                                         256.0f);
}

namespace {

/// count floats from src to dst; a packet's 16 as one fixed-size copy (vector moves, not a call).
inline void copyFloats(float* dst, const float* src, uint32_t count) {
    if (count == 16)
        std::memcpy(dst, src, sizeof(float) * 16);
    else
        std::memcpy(dst, src, sizeof(float) * count);
}

} // namespace

void PatternSampler::batch2D(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t d, float* u,
                             float* v) const {
    int base = patternOf(pixel.x, pixel.y, Dim(d)); // one pixel: one tile lookup
    if (contiguous(first, count)) {
        uint32_t k = tableIndex(base, pixel, first, d);
        copyFloats(u, &valuesU_[d][k], count);
        copyFloats(v, &valuesV_[d][k], count);
        return jitterRun(pixel, first, count, d, u, v);
    }
    for (uint32_t i = 0; i < count; ++i) {
        glm::vec2 p = patternValue(base, {pixel, first + i, 0}, d);
        u[i] = p.x, v[i] = p.y;
    }
    jitterRun(pixel, first, count, d, u, v);
}

void PatternSampler::batch1D(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t d, float* out,
                             const uint32_t* prefix) const {
    int base = patternOf(pixel.x, pixel.y, Dim(d));
    if (contiguous(first, count)) {
        copyFloats(out, &values1D_[d == uint32_t(Dim::Time) ? 0 : 1][tableIndex(base, pixel, first, d)],
                   count);
    } else {
        for (uint32_t i = 0; i < count; ++i)
            out[i] = cooperative1D(base, {pixel, first + i, 0}, d);
    }
    if (jittersChoice(d))
        for (uint32_t i = 0; i < count; ++i)
            out[i] = choiceJittered(
                out[i], prefix ? prefix[i] : hashWords(uint32_t(pixel.x), uint32_t(pixel.y), first + i),
                first + i);
}

glm::vec2 PatternSampler::get2D(const SampleKey& key, Dim dim) const {
    uint32_t d = uint32_t(dim);
    if (key.bounce > 0 || d > 3) return {hashedUniform(key, d, 0, seed_), hashedUniform(key, d, 1, seed_)};
    glm::vec2 p = patternValue(patternOf(key.pixel.x, key.pixel.y, dim), key, d);
    if (!jitters(d)) return p;
    return {jittered(p.x, key.pixel.x, key.pixel.y, key.sample, d, 0),
            jittered(p.y, key.pixel.x, key.pixel.y, key.sample, d, 1)};
}

void PatternSampler::get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                                float* u, float* v) const {
    uint32_t d = uint32_t(dim);
    if (bounce > 0 || d > 3) return Sampler::get2DBatch(pixel, first, count, bounce, dim, u, v);
    if (count > 0) batch2D(pixel, first, count, d, u, v);
}

void PatternSampler::getCameraBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, float* pixelU,
                                    float* pixelV, float* lensU, float* lensV, float* time) const {
    if (count == 0) return;
    // Samples in one round of the value tables (a packet's at 16 spp and any count below): a table
    // copy per component; otherwise one value at a time, through batch2D and batch1D.
    if (!contiguous(first, count))
        return Sampler::getCameraBatch(pixel, first, count, pixelU, pixelV, lensU, lensV, time);
    auto index = [&](Dim d) { return cameraIndex(pixel.x, pixel.y, first, uint32_t(d)); };
    uint32_t k = index(Dim::Pixel);
    copyFloats(pixelU, &valuesU_[0][k], count);
    copyFloats(pixelV, &valuesV_[0][k], count);
    if (lensU) {
        k = index(Dim::Lens);
        copyFloats(lensU, &valuesU_[1][k], count);
        copyFloats(lensV, &valuesV_[1][k], count);
    }
    if (time) copyFloats(time, &values1D_[0][index(Dim::Time)], count);
}

float PatternSampler::get1D(const SampleKey& key, Dim dim) const {
    uint32_t d = uint32_t(dim);
    if (key.bounce > 0 || (dim != Dim::Time && dim != Dim::LightChoice))
        return hashedUniform(key, d, 0, seed_);
    float c = cooperative1D(patternOf(key.pixel.x, key.pixel.y, dim), key, d);
    if (!jittersChoice(d)) return c;
    return choiceJittered(c, hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), key.sample), key.sample);
}

void PatternSampler::get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                                float* out) const {
    if (bounce > 0 || (dim != Dim::Time && dim != Dim::LightChoice))
        return Sampler::get1DBatch(pixel, first, count, bounce, dim, out);
    if (count > 0) batch1D(pixel, first, count, uint32_t(dim), out);
}

template <class Put, class Slow>
void PatternSampler::cameraLanes(const SampleLanes& lanes, uint32_t d, Put put, Slow slow) const {
    int n = lanes.count;
    if (!lanes.bounced && lanes.maxSample < tableLimit_) {
        // Camera rays only, all in the table: a loop without branches (vectorised gathers).
        for (int i = 0; i < n; ++i)
            put(i, cameraIndex(lanes.x[i], lanes.y[i], lanes.sample[i], d));
        return;
    }
    for (int i = 0; i < n; ++i) {
        if (lanes.bounce[i] != 0) continue;
        if (lanes.sample[i] < tableLimit_)
            put(i, cameraIndex(lanes.x[i], lanes.y[i], lanes.sample[i], d));
        else
            slow(i, patternOf(lanes.x[i], lanes.y[i], Dim(d)));
    }
}

void PatternSampler::get2DLanes(const SampleLanes& lanes, Dim dim, float* u, float* v) const {
    uint32_t d = uint32_t(dim);
    int n = lanes.count;
    if (n <= 0) return;
    if (lanes.onePixelRun && d <= 3)
        return batch2D({lanes.x[0], lanes.y[0]}, lanes.sample[0], uint32_t(n), d, u, v);
    // Hashed values for every lane (a loop without branches over SoA keys, vectorised), then the
    // pattern values of the camera-ray lanes (one table lookup each below the table limit).
    if (lanes.bounced || d > 3) {
        const uint32_t* prefix = lanes.hashPrefixes(); // (shared by the lane's hashed dimensions)
        for (int i = 0; i < n; ++i) {
            u[i] = hashedUniformAfter(prefix[i], lanes.bounce[i], d, 0, seed_);
            v[i] = hashedUniformAfter(prefix[i], lanes.bounce[i], d, 1, seed_);
        }
    }
    if (d > 3 || lanes.allBounced) return; // (the pattern serves camera rays only)
    const float* __restrict tu = valuesU_[d].data();
    const float* __restrict tv = valuesV_[d].data();
    float* __restrict ou = u;
    float* __restrict ov = v;
    cameraLanes(
        lanes, d, [=](int i, uint32_t k) { ou[i] = tu[int32_t(k)], ov[i] = tv[int32_t(k)]; },
        [&](int i, int base) {
            glm::vec2 p = patternValueSlow(base, lanes.key(i), d);
            u[i] = p.x, v[i] = p.y;
        });
    if (!jitters(d)) return;
    for (int i = 0; i < n; ++i) { // (a select per lane: the loop vectorises)
        float ju = jittered(u[i], lanes.x[i], lanes.y[i], lanes.sample[i], d, 0);
        float jv = jittered(v[i], lanes.x[i], lanes.y[i], lanes.sample[i], d, 1);
        bool camera = lanes.bounce[i] == 0;
        u[i] = camera ? ju : u[i];
        v[i] = camera ? jv : v[i];
    }
}

void PatternSampler::get1DLanes(const SampleLanes& lanes, Dim dim, float* out) const {
    uint32_t d = uint32_t(dim);
    int n = lanes.count;
    if (n <= 0) return;
    bool cooperative = dim == Dim::Time || dim == Dim::LightChoice;
    if (lanes.onePixelRun && cooperative)
        return batch1D({lanes.x[0], lanes.y[0]}, lanes.sample[0], uint32_t(n), d, out,
                       jittersChoice(d) ? lanes.hashPrefixes() : nullptr);
    if (lanes.bounced || !cooperative) {
        const uint32_t* prefix = lanes.hashPrefixes();
        for (int i = 0; i < n; ++i)
            out[i] = hashedUniformAfter(prefix[i], lanes.bounce[i], d, 0, seed_);
    }
    if (!cooperative || lanes.allBounced) return;
    const float* __restrict t = values1D_[dim == Dim::Time ? 0 : 1].data();
    float* __restrict o = out;
    cameraLanes(
        lanes, d, [=](int i, uint32_t k) { o[i] = t[int32_t(k)]; },
        [&](int i, int base) { out[i] = cooperative1DSlow(base, lanes.key(i), d); });
    if (!jittersChoice(d)) return;
    const uint32_t* prefix = lanes.hashPrefixes();
    for (int i = 0; i < n; ++i) { // (a select per lane: the loop vectorises)
        float j = choiceJittered(out[i], prefix[i], lanes.sample[i]);
        out[i] = lanes.bounce[i] == 0 ? j : out[i];
    }
}

} // namespace drt
