#pragma once
#include <cstdint>
#include <string>

#include "sampler.h"

namespace drt {

/// Owen-scrambled Sobol points laid on pixels in Morton (Z) order (Ahmed and Wonka 2020, the idea
/// behind pbrt-v4's ZSobolSampler). Sample s of pixel (x, y) is point (morton(x, y) << log2(spp)) | s
/// of the first two Sobol dimensions (one for a 1D dimension), after the index's base-4 digits are
/// shuffled, each by a random permutation picked by a hash of the digits above it, the dimension and
/// the bounce. So each pixel's samples are a scrambled (0, m, 2)-net of their own (stratified in every
/// elementary interval, for every dimension) and neighbouring pixels' nets together form larger ones:
/// the error spreads as blue noise across the image. Pixels are numbered within 16x16 tiles whose
/// shuffles and scrambles are seeded by the tile; samples past the power of two at or above spp start
/// a new round with seeds of its own.
class ZSobolSampler final : public Sampler {
  public:
    ZSobolSampler(uint32_t spp, uint32_t seed = 0);
    std::string name() const override { return "zsobol"; }
    glm::vec2 get2D(const SampleKey& key, Dim dim) const override;
    float get1D(const SampleKey& key, Dim dim) const override;
    void get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim, float* u,
                    float* v) const override;
    void get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                    float* out) const override;
    void get2DLanes(const SampleLanes& lanes, Dim dim, float* u, float* v) const override;
    void get1DLanes(const SampleLanes& lanes, Dim dim, float* out) const override;

  private:
    uint32_t seed_;
    uint32_t log2Spp_; // samples a round: the power of two at or above spp
};

} // namespace drt
