#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "hash.h"

namespace drt {

/// The sample dimensions a distribution ray tracer consumes. Each 2D pair gets its own values;
/// Time is 1D, Split is the 1D choice between reflection and refraction at a dielectric, and
/// LightChoice the 1D choice of one light among several (by power); Roulette decides whether a weak
/// reflection ray is traced.
enum class Dim : uint32_t { Pixel = 0, Lens = 1, Light = 2, Gloss = 3, Time = 4, Split = 5, LightChoice = 6, Roulette = 7 };
constexpr uint32_t kDimCount = 8;

/// Which sample values a ray draws: the pixel, its sample index, the dimension and the bounce
/// (0 for the camera ray's own hit; deeper bounces draw decorrelated values).
struct SampleKey {
    glm::ivec2 pixel;
    uint32_t sample;
    uint32_t bounce;
};

/// Source of sample values: a pure function of (pixel, sample, dimension, bounce), so a still
/// camera renders identical frames and no value depends on thread count or work order.
class Sampler {
  public:
    virtual ~Sampler() = default;
    /// Name as used on the command line and in CSV.
    virtual std::string name() const = 0;
    /// A value in [0,1)^2 for a 2D dimension (Pixel, Lens, Light, Gloss).
    virtual glm::vec2 get2D(const SampleKey& key, Dim dim) const = 0;
    /// A value in [0,1) for a 1D dimension (Time, Split).
    virtual float get1D(const SampleKey& key, Dim dim) const = 0;
    /// Values of a 2D dimension for samples [first, first + count) of one pixel at one bounce: the
    /// same values get2D gives one at a time, computed together (the packet renderer's path).
    virtual void get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                            glm::vec2* out) const {
        for (uint32_t i = 0; i < count; ++i) out[i] = get2D({pixel, first + i, bounce}, dim);
    }
    /// 1D counterpart of get2DBatch.
    virtual void get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                            float* out) const {
        for (uint32_t i = 0; i < count; ++i) out[i] = get1D({pixel, first + i, bounce}, dim);
    }
    /// Values of a 2D dimension for `count` arbitrary keys (a packet's lanes): one call per
    /// dimension for a whole packet; the same values get2D gives.
    virtual void get2DLanes(const SampleKey* keys, int count, Dim dim, glm::vec2* out) const {
        for (int i = 0; i < count; ++i) out[i] = get2D(keys[i], dim);
    }
    /// 1D counterpart of get2DLanes.
    virtual void get1DLanes(const SampleKey* keys, int count, Dim dim, float* out) const {
        for (int i = 0; i < count; ++i) out[i] = get1D(keys[i], dim);
    }
    /// Samples per pixel this sampler was made for.
    uint32_t samplesPerPixel() const { return spp_; }

  protected:
    explicit Sampler(uint32_t spp) : spp_(spp) {}
    uint32_t spp_;
};

/// Independent uniform values from a hash of (pixel, sample, dimension, bounce, seed).
class RandomSampler final : public Sampler {
  public:
    RandomSampler(uint32_t spp, uint32_t seed = 0) : Sampler(spp), seed_(seed) {}
    std::string name() const override { return "random"; }
    glm::vec2 get2D(const SampleKey& key, Dim dim) const override;
    float get1D(const SampleKey& key, Dim dim) const override;

  private:
    uint32_t seed_;
};

/// Stratified jittered values per pixel: a jittered sqrt(N) x sqrt(N) grid when N is a square,
/// N-rooks otherwise; strata are shuffled per (pixel, dimension) so dimensions do not correlate.
/// Bounces past the first fall back to hashed uniform values.
class JitteredSampler final : public Sampler {
  public:
    JitteredSampler(uint32_t spp, uint32_t seed = 0);
    std::string name() const override { return "jittered-pixel"; }
    glm::vec2 get2D(const SampleKey& key, Dim dim) const override;
    float get1D(const SampleKey& key, Dim dim) const override;
    void get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                    glm::vec2* out) const override;
    void get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                    float* out) const override;

  private:
    uint32_t seed_;
    uint32_t gridSide_; // 0 when spp is not a perfect square
};

/// Hashed uniform value for dimension `dim` and component `component`; shared by samplers for
/// dimensions they do not stratify. Inline: packet loops over lanes vectorise it.
inline float hashedUniform(const SampleKey& key, uint32_t dim, uint32_t component, uint32_t seed) {
    uint32_t h = hashWords(uint32_t(key.pixel.x), uint32_t(key.pixel.y), key.sample,
                           dim | (key.bounce << 8) | (component << 16), seed);
    return bitsToUnitFloat(h);
}

} // namespace drt
