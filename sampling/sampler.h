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
enum class Dim : uint32_t {
    Pixel = 0,
    Lens = 1,
    Light = 2,
    Gloss = 3,
    Time = 4,
    Split = 5,
    LightChoice = 6,
    Roulette = 7,
    Ao = 8 // the rotation of a hit's ambient-occlusion pattern
};
constexpr uint32_t kDimCount = 9;

/// Which sample values a ray draws: the pixel, its sample index, the dimension and the bounce
/// (0 for the camera ray's own hit; deeper bounces draw decorrelated values).
struct SampleKey {
    glm::ivec2 pixel;
    uint32_t sample;
    uint32_t bounce;
};

constexpr int kSampleLanes = 16; // lanes of a packet

/// A packet's sample keys in SoA, with what they share found once per packet, so that a sampler's
/// lanes calls run loops without branches over the lanes (one call per dimension).
struct SampleLanes {
    alignas(64) int32_t x[kSampleLanes], y[kSampleLanes];
    alignas(64) uint32_t sample[kSampleLanes], bounce[kSampleLanes];
    int count = 0;
    bool bounced = false;     // some lane is past the camera ray
    bool onePixelRun = false; // every lane is a camera ray of lane 0's pixel, with sample sample[0] + i
    bool allBounced = false;  // no lane is a camera ray (the pattern tables have nothing for them)
    uint32_t maxSample = 0;   // the lanes' largest sample index

    /// Per lane, hashWords(x, y, sample): the start that every hashed value of the lane shares
    /// (hashedUniformAfter), computed on the first call after the keys are set.
    const uint32_t* hashPrefixes() const {
        if (!hasPrefix_) {
            for (int i = 0; i < count; ++i)
                prefix_[i] = hashWords(uint32_t(x[i]), uint32_t(y[i]), sample[i]);
            hasPrefix_ = true;
        }
        return prefix_;
    }

    /// The first n (<= 16) keys and what they share.
    void set(const SampleKey* keys, int n) {
        fill(n, [&](int i) -> const SampleKey& { return keys[i]; });
    }
    /// Camera-ray samples [first, first + n) of one pixel (n <= 16): set() of those keys, without
    /// comparing them.
    void setRun(glm::ivec2 pixel, uint32_t first, int n) {
        count = n;
        hasPrefix_ = false;
        for (int i = 0; i < n; ++i)
            x[i] = pixel.x, y[i] = pixel.y, sample[i] = first + uint32_t(i), bounce[i] = 0;
        bounced = allBounced = false;
        onePixelRun = n > 0;
        maxSample = n > 0 ? first + uint32_t(n - 1) : 0;
    }
    /// Lanes [0, n) from keyAt(i), with what they share found in the same pass (reading back lanes
    /// just written one by one would stall on store forwarding).
    template <class KeyAt> void fill(int n, KeyAt keyAt) {
        count = n;
        hasPrefix_ = false;
        uint32_t bounces = 0, apart = 0, camera = 0;
        maxSample = 0;
        if (n <= 0) return void(bounced = onePixelRun = allBounced = false);
        const SampleKey& k0 = keyAt(0);
        for (int i = 0; i < n; ++i) {
            const SampleKey& k = keyAt(i);
            x[i] = k.pixel.x, y[i] = k.pixel.y, sample[i] = k.sample, bounce[i] = k.bounce;
            bounces |= k.bounce;
            camera |= uint32_t(k.bounce == 0);
            apart |= uint32_t(k.pixel.x ^ k0.pixel.x) | uint32_t(k.pixel.y ^ k0.pixel.y) |
                     (k.sample ^ (k0.sample + uint32_t(i)));
            maxSample = maxSample > k.sample ? maxSample : k.sample;
        }
        bounced = bounces != 0;
        allBounced = camera == 0;
        onePixelRun = (bounces | apart) == 0;
    }
    /// What fill() finds, for n lanes whose x, y, sample and bounce the caller has written (with
    /// vector stores: reading lanes written one by one would stall on store forwarding).
    void summarize(int n) {
        count = n;
        hasPrefix_ = false;
        uint32_t bounces = 0, apart = 0, top = 0, camera = 0;
        for (int i = 0; i < n; ++i) {
            bounces |= bounce[i];
            camera |= uint32_t(bounce[i] == 0);
            apart |= uint32_t(x[i] ^ x[0]) | uint32_t(y[i] ^ y[0]) | (sample[i] ^ (sample[0] + uint32_t(i)));
            top = top > sample[i] ? top : sample[i];
        }
        maxSample = top;
        bounced = bounces != 0;
        allBounced = n > 0 && camera == 0;
        onePixelRun = n > 0 && (bounces | apart) == 0;
    }
    SampleKey key(int i) const { return {{x[i], y[i]}, sample[i], bounce[i]}; }

  private:
    alignas(64) mutable uint32_t prefix_[kSampleLanes];
    mutable bool hasPrefix_ = false;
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
    /// Values of a 2D dimension for samples [first, first + count) of one pixel at one bounce, in
    /// SoA (components u and v): the same values get2D gives one at a time, computed together (the
    /// packet renderer's path).
    virtual void get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                            float* u, float* v) const {
        for (uint32_t i = 0; i < count; ++i) {
            glm::vec2 p = get2D({pixel, first + i, bounce}, dim);
            u[i] = p.x, v[i] = p.y;
        }
    }
    /// 1D counterpart of get2DBatch.
    virtual void get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                            float* out) const {
        for (uint32_t i = 0; i < count; ++i)
            out[i] = get1D({pixel, first + i, bounce}, dim);
    }
    /// The camera-ray values of samples [first, first + count) of one pixel at bounce 0, in one call:
    /// Pixel into (pixelU, pixelV), Lens into (lensU, lensV) unless lensU is null, Time into `time`
    /// unless it is null; the values get2DBatch and get1DBatch give.
    virtual void getCameraBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, float* pixelU,
                                float* pixelV, float* lensU, float* lensV, float* time) const {
        get2DBatch(pixel, first, count, 0, Dim::Pixel, pixelU, pixelV);
        if (lensU) get2DBatch(pixel, first, count, 0, Dim::Lens, lensU, lensV);
        if (time) get1DBatch(pixel, first, count, 0, Dim::Time, time);
    }
    /// Values of a 2D dimension for a packet's lanes, in SoA: one call per dimension for a whole
    /// packet; the same values get2D gives.
    virtual void get2DLanes(const SampleLanes& lanes, Dim dim, float* u, float* v) const {
        for (int i = 0; i < lanes.count; ++i) {
            glm::vec2 p = get2D(lanes.key(i), dim);
            u[i] = p.x, v[i] = p.y;
        }
    }
    /// 1D counterpart of get2DLanes.
    virtual void get1DLanes(const SampleLanes& lanes, Dim dim, float* out) const {
        for (int i = 0; i < lanes.count; ++i)
            out[i] = get1D(lanes.key(i), dim);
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
    void get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim, float* u,
                    float* v) const override;
    void get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                    float* out) const override;

  private:
    uint32_t seed_;
    uint32_t gridSide_; // 0 when spp is not a perfect square
};

/// Hashed uniform value for dimension `dim` and component `component`; shared by samplers for
/// dimensions they do not stratify. Inline: packet loops over lanes vectorise it.
inline float hashedUniform(int32_t x, int32_t y, uint32_t sample, uint32_t bounce, uint32_t dim,
                           uint32_t component, uint32_t seed) {
    return bitsToUnitFloat(
        hashWords(uint32_t(x), uint32_t(y), sample, dim | (bounce << 8) | (component << 16), seed));
}
/// hashedUniform from its key's hash prefix (SampleLanes::hashPrefixes): the same value.
inline float hashedUniformAfter(uint32_t prefix, uint32_t bounce, uint32_t dim, uint32_t component,
                                uint32_t seed) {
    return bitsToUnitFloat(hashWordsAfter3(prefix, dim | (bounce << 8) | (component << 16), seed));
}
inline float hashedUniform(const SampleKey& key, uint32_t dim, uint32_t component, uint32_t seed) {
    return hashedUniform(key.pixel.x, key.pixel.y, key.sample, key.bounce, dim, component, seed);
}

} // namespace drt
