#include "sampler.h"

#include <cmath>

#include "hash.h"

namespace drt {

float hashedUniform(const SampleKey& key, uint32_t dim, uint32_t component, uint32_t seed) {
    uint32_t h = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), key.sample,
                           dim | (key.bounce << 8) | (component << 16), seed);
    return bitsToUnitFloat(h);
}

namespace {

/// Two hashed uniforms for one (pixel, sample, dimension, bounce): one full hash, one extra round.
glm::vec2 hashedPair(const SampleKey& key, uint32_t dim, uint32_t seed) {
    uint32_t h = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), key.sample, dim | (key.bounce << 8), seed);
    return {bitsToUnitFloat(h), bitsToUnitFloat(mixBits(h ^ 0x632be5abU))};
}

} // namespace

glm::vec2 RandomSampler::get2D(const SampleKey& key, Dim dim) const { return hashedPair(key, uint32_t(dim), seed_); }

float RandomSampler::get1D(const SampleKey& key, Dim dim) const {
    return hashedUniform(key, uint32_t(dim), 0, seed_);
}

JitteredSampler::JitteredSampler(uint32_t spp, uint32_t seed) : Sampler(spp), seed_(seed), gridSide_(0) {
    uint32_t side = uint32_t(std::lround(std::sqrt(double(spp))));
    if (side * side == spp) gridSide_ = side;
}

glm::vec2 JitteredSampler::get2D(const SampleKey& key, Dim dim) const {
    uint32_t d = uint32_t(dim);
    if (key.bounce > 0 || key.sample >= spp_) return hashedPair(key, d, seed_);
    // One hash per (pixel, dimension) shuffles the strata; one more per sample jitters inside.
    uint32_t pixelSeed = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), d | (seed_ << 8));
    uint32_t h = mixBits(pixelSeed ^ (key.sample * 0x9e3779b9U + 0x7f4a7c15U));
    float jx = bitsToUnitFloat(h), jy = bitsToUnitFloat(mixBits(h ^ 0x632be5abU));
    constexpr float kOneMinus = 0x1.fffffep-1f;
    if (gridSide_ > 0) {
        uint32_t s = permuteIndex(key.sample, spp_, pixelSeed);
        float inv = 1.0f / float(gridSide_);
        return {std::fmin((float(s % gridSide_) + jx) * inv, kOneMinus),
                std::fmin((float(s / gridSide_) + jy) * inv, kOneMinus)};
    }
    // N-rooks: independent shuffles of the two axes.
    uint32_t sx = permuteIndex(key.sample, spp_, pixelSeed);
    uint32_t sy = permuteIndex(key.sample, spp_, mixBits(pixelSeed ^ 0xa511e9b3U));
    float inv = 1.0f / float(spp_);
    return {std::fmin((float(sx) + jx) * inv, kOneMinus), std::fmin((float(sy) + jy) * inv, kOneMinus)};
}

float JitteredSampler::get1D(const SampleKey& key, Dim dim) const {
    uint32_t d = uint32_t(dim);
    if (key.bounce > 0 || key.sample >= spp_ || dim == Dim::Split) return hashedUniform(key, d, 0, seed_);
    uint32_t pixelSeed = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), d | (seed_ << 8));
    uint32_t s = permuteIndex(key.sample, spp_, pixelSeed);
    float j = bitsToUnitFloat(mixBits(pixelSeed ^ (key.sample * 0x9e3779b9U + 0x7f4a7c15U)));
    return std::fmin((float(s) + j) / float(spp_), 0x1.fffffep-1f);
}

} // namespace drt
