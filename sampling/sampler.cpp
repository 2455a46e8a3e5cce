#include "sampler.h"

#include <cmath>

#include "hash.h"

namespace drt {

namespace {

/// Two hashed uniforms for one (pixel, sample, dimension, bounce): one full hash, one extra round.
glm::vec2 hashedPair(const SampleKey& key, uint32_t dim, uint32_t seed) {
    uint32_t h =
        hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), key.sample, dim | (key.bounce << 8), seed);
    return {bitsToUnitFloat(h), bitsToUnitFloat(mixBits(h ^ 0x632be5abU))};
}

} // namespace

glm::vec2 RandomSampler::get2D(const SampleKey& key, Dim dim) const {
    return hashedPair(key, uint32_t(dim), seed_);
}

float RandomSampler::get1D(const SampleKey& key, Dim dim) const {
    return hashedUniform(key, uint32_t(dim), 0, seed_);
}

JitteredSampler::JitteredSampler(uint32_t spp, uint32_t seed) : Sampler(spp), seed_(seed), gridSide_(0) {
    uint32_t side = uint32_t(std::lround(std::sqrt(double(spp))));
    if (side * side == spp) gridSide_ = side;
}

namespace {

inline float minf(float a, float b) {
    return a < b ? a : b;
}

uint32_t pixelDimSeed(glm::ivec2 pixel, uint32_t dim, uint32_t seed) {
    return hashWords(uint32_t(pixel.x), uint32_t(pixel.y), dim | (seed << 8));
}

/// Jitter bits of one sample from its pixel's seed.
inline uint32_t sampleBits(uint32_t pixelSeed, uint32_t sample) {
    return mixBits(pixelSeed ^ (sample * 0x9e3779b9U + 0x7f4a7c15U));
}

/// One jittered-grid (or N-rooks) value; inline so batch loops vectorise.
inline glm::vec2 jittered2D(uint32_t pixelSeed, uint32_t sample, uint32_t spp, uint32_t side) {
    uint32_t h = sampleBits(pixelSeed, sample);
    float jx = bitsToUnitFloat(h), jy = bitsToUnitFloat(mixBits(h ^ 0x632be5abU));
    if (side > 0) {
        // A shuffled stratum index, then the jitter inside the cell.
        uint32_t s = permuteIndex(sample, spp, pixelSeed);
        float inv = 1.0f / float(side);
        return {minf((float(s % side) + jx) * inv, kOneMinusEpsilon),
                minf((float(s / side) + jy) * inv, kOneMinusEpsilon)};
    }
    // N-rooks: independent shuffles of the two axes.
    uint32_t sx = permuteIndex(sample, spp, pixelSeed);
    uint32_t sy = permuteIndex(sample, spp, mixBits(pixelSeed ^ 0xa511e9b3U));
    float inv = 1.0f / float(spp);
    return {minf((float(sx) + jx) * inv, kOneMinusEpsilon), minf((float(sy) + jy) * inv, kOneMinusEpsilon)};
}

inline float jittered1D(uint32_t pixelSeed, uint32_t sample, uint32_t spp) {
    uint32_t s = permuteIndex(sample, spp, pixelSeed);
    return minf((float(s) + bitsToUnitFloat(sampleBits(pixelSeed, sample))) / float(spp), kOneMinusEpsilon);
}

} // namespace

glm::vec2 JitteredSampler::get2D(const SampleKey& key, Dim dim) const {
    uint32_t d = uint32_t(dim);
    if (key.bounce > 0 || key.sample >= spp_) return hashedPair(key, d, seed_);
    return jittered2D(pixelDimSeed(key.pixel, d, seed_), key.sample, spp_, gridSide_);
}

float JitteredSampler::get1D(const SampleKey& key, Dim dim) const {
    uint32_t d = uint32_t(dim);
    if (key.bounce > 0 || key.sample >= spp_ || dim == Dim::Split) return hashedUniform(key, d, 0, seed_);
    return jittered1D(pixelDimSeed(key.pixel, d, seed_), key.sample, spp_);
}

void JitteredSampler::get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                                 float* u, float* v) const {
    if (bounce > 0 || first + count > spp_)
        return Sampler::get2DBatch(pixel, first, count, bounce, dim, u, v);
    uint32_t seed = pixelDimSeed(pixel, uint32_t(dim), seed_);
    for (uint32_t i = 0; i < count; ++i) {
        glm::vec2 p = jittered2D(seed, first + i, spp_, gridSide_);
        u[i] = p.x, v[i] = p.y;
    }
}

void JitteredSampler::get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                                 float* out) const {
    if (bounce > 0 || first + count > spp_ || dim == Dim::Split)
        return Sampler::get1DBatch(pixel, first, count, bounce, dim, out);
    uint32_t seed = pixelDimSeed(pixel, uint32_t(dim), seed_);
    for (uint32_t i = 0; i < count; ++i)
        out[i] = jittered1D(seed, first + i, spp_);
}

} // namespace drt
