#pragma once
#include <array>
#include <string>

#include "patterns.h"
#include "sampler.h"

namespace drt {

/// Sample values from 16-pattern sets laid on pixels by a tiling (section 4 of the paper).
/// Each 2D dimension (pixel, lens, light, gloss) draws from its own pattern set with its own tile
/// offset and sample order, so dimensions do not correlate within a pixel; time and the light choice
/// are each one cooperative 1D set of 256 values over the 16 patterns of a tile (Keller and
/// Heidrich's interleaved sampling).
/// At 16 spp a pixel uses its whole pattern; at fewer, a prefix that stays stratified by quadrant;
/// at more, further patterns of the same set (and toroidal shifts after 16 of them).
class PatternSampler final : public Sampler {
  public:
    PatternSampler(const std::string& strategy, Tiling tiling, uint32_t spp, uint32_t seed = 0);
    std::string name() const override { return strategy_; }
    Tiling tiling() const { return tiling_; }
    glm::vec2 get2D(const SampleKey& key, Dim dim) const override;
    float get1D(const SampleKey& key, Dim dim) const override;
    void get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                    glm::vec2* out) const override;
    void get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                    float* out) const override;
    void get2DLanes(const SampleKey* keys, int count, Dim dim, glm::vec2* out) const override;
    void get1DLanes(const SampleKey* keys, int count, Dim dim, float* out) const override;
    /// The pattern (0..15) pixel (x, y) uses for 2D dimension `dim` in its first 16 samples.
    int patternOf(int x, int y, Dim dim) const { return tileOf_[size_t(dim)][y & 15][x & 15]; }

  private:
    static constexpr uint32_t kSlotRounds = 16; // rounds of 16 samples whose slots are tabulated
    float cooperative1D(const SampleKey& key, uint32_t d) const;
    float stratumValue(uint32_t stratum, uint32_t d) const;
    uint32_t groupOf(glm::ivec2 pixel, uint32_t d) const;
    uint32_t slotOf(const SampleKey& key, uint32_t d, uint32_t pattern, bool oneD) const;
    uint32_t computeSlot(uint32_t j, uint32_t d, uint32_t pattern, uint32_t round) const;
    uint32_t sampleSlot(uint32_t j, uint32_t d, uint32_t pattern, uint32_t round) const;
    glm::vec2 patternValue(int basePattern, const SampleKey& key, uint32_t d) const;
    std::string strategy_;
    Tiling tiling_;
    uint32_t seed_;
    std::array<PatternSet, 4> sets_;                    // per 2D dimension
    std::array<std::array<uint8_t, 16>, 16> order_;     // per pattern: prefix-stratified sample order
    std::array<glm::ivec2, kDimCount> offset_;                  // per dimension: tile offset
    uint8_t tileOf_[kDimCount][16][16];                         // per dimension: pattern of pixel (x, y) mod 16
    uint8_t slots_[kDimCount][kSlotRounds][16][16];             // per dimension, round, pattern: sample slot
    std::array<uint32_t, kDimCount> groupXor_;                  // per dimension: group permutation below 16 spp
    glm::vec2 ordered_[4][16][16]; // per 2D dimension and pattern: the points in block order
    float strata1D_[2][256];       // Time and LightChoice: the jittered value of each of 256 strata
};

} // namespace drt
