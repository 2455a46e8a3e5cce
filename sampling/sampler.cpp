#include "sampler.h"

#include <cmath>

#include "hash.h"

namespace drt {

float hashedUniform(const SampleKey& key, uint32_t dim, uint32_t component, uint32_t seed) {
    uint32_t h = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), key.sample,
                           dim | (key.bounce << 8) | (component << 16), seed);
    return bitsToUnitFloat(h);
}

glm::vec2 RandomSampler::get2D(const SampleKey& key, Dim dim) const {
    return {hashedUniform(key, uint32_t(dim), 0, seed_), hashedUniform(key, uint32_t(dim), 1, seed_)};
}

float RandomSampler::get1D(const SampleKey& key, Dim dim) const {
    return hashedUniform(key, uint32_t(dim), 0, seed_);
}

JitteredSampler::JitteredSampler(uint32_t spp, uint32_t seed) : Sampler(spp), seed_(seed), gridSide_(0) {
    uint32_t side = uint32_t(std::lround(std::sqrt(double(spp))));
    if (side * side == spp) gridSide_ = side;
}

glm::vec2 JitteredSampler::get2D(const SampleKey& key, Dim dim) const {
    uint32_t d = uint32_t(dim);
    if (key.bounce > 0 || key.sample >= spp_)
        return {hashedUniform(key, d, 0, seed_), hashedUniform(key, d, 1, seed_)};
    uint32_t pixelSeed = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), d, seed_, 0x5eed);
    float jx = hashedUniform(key, d, 0, seed_);
    float jy = hashedUniform(key, d, 1, seed_);
    if (gridSide_ > 0) {
        // Jittered grid: a shuffled stratum index, then a jitter inside the cell.
        uint32_t s = permuteIndex(key.sample, spp_, pixelSeed);
        float inv = 1.0f / float(gridSide_);
        return {std::fmin((float(s % gridSide_) + jx) * inv, 0x1.fffffep-1f),
                std::fmin((float(s / gridSide_) + jy) * inv, 0x1.fffffep-1f)};
    }
    // N-rooks: independent shuffles of the two axes.
    uint32_t sx = permuteIndex(key.sample, spp_, pixelSeed);
    uint32_t sy = permuteIndex(key.sample, spp_, mixBits(pixelSeed ^ 0xa511e9b3U));
    float inv = 1.0f / float(spp_);
    return {std::fmin((float(sx) + jx) * inv, 0x1.fffffep-1f), std::fmin((float(sy) + jy) * inv, 0x1.fffffep-1f)};
}

float JitteredSampler::get1D(const SampleKey& key, Dim dim) const {
    uint32_t d = uint32_t(dim);
    if (key.bounce > 0 || key.sample >= spp_ || dim == Dim::Split) return hashedUniform(key, d, 0, seed_);
    uint32_t pixelSeed = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), d, seed_, 0x1d);
    uint32_t s = permuteIndex(key.sample, spp_, pixelSeed);
    return std::fmin((float(s) + hashedUniform(key, d, 0, seed_)) / float(spp_), 0x1.fffffep-1f);
}

} // namespace drt
