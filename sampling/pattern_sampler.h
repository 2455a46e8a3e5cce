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
    float stratumValue(uint32_t stratum, uint32_t d) const;
    uint32_t computeSlot(uint32_t j, uint32_t d, uint32_t pattern, uint32_t round) const;
    // Samples past 256 (rare, spp > 256): the repeated set jittered (2D) or shifted (1D); out of line.
    [[gnu::cold]] glm::vec2 patternValuePast256(int basePattern, const SampleKey& key, uint32_t d) const;
    [[gnu::cold]] float cooperative1DPast256(const SampleKey& key, uint32_t d) const;

    /// The group of four (below 16 spp) a pixel takes for dimension d.
    uint32_t groupOf(glm::ivec2 pixel, uint32_t d) const {
        glm::ivec2 o = offset_[d];
        return ((uint32_t(pixel.x + o.x) & 1u) << 1 | (uint32_t(pixel.y + o.y) & 1u)) ^ groupXor_[d];
    }
    /// A 2D dimension's value: round r of 16 samples uses another pattern of the same set (7 is
    /// coprime with 16), the sample's slot in it (tabulated for the first 16 rounds). Below 16 spp
    /// a pixel takes one aligned group of four of the block order (one point per quadrant; the four
    /// pixels of a 2x2 block take the four groups, so together they fill every 4x4 cell). Inline
    /// and without branches below 256 samples: the lanes and batch loops run it over every lane.
    glm::vec2 patternValue(int basePattern, const SampleKey& key, uint32_t d) const {
        if (key.sample >= 256) [[unlikely]]
            return patternValuePast256(basePattern, key, d);
        uint32_t round = key.sample >> 4, pattern = (uint32_t(basePattern) + round * 7u) & 15u;
        uint32_t j = slots_[d][round][pattern][key.sample & 15u];
        return ordered_[d][pattern][spp_ > 4 ? j : groupOf(key.pixel, d) * 4u + j];
    }
    /// Cooperative 1D set: pattern p owns strata p, 16 + p, 32 + p, ... of 256, so each pixel's own
    /// 16 values are stratified and the tile's 256 values are too; below 16 spp a pixel takes every
    /// fourth stratum of its pattern's, offset by its group.
    float cooperative1D(const SampleKey& key, uint32_t d) const {
        if (key.sample >= 256) [[unlikely]]
            return cooperative1DPast256(key, d);
        uint32_t round = key.sample >> 4, p = (uint32_t(patternOf(key.pixel.x, key.pixel.y, Dim(d))) + round * 7u) & 15u;
        uint32_t j = slots_[d][round][p][key.sample & 15u];
        return strata1D_[d == uint32_t(Dim::Time) ? 0 : 1][(spp_ > 4 ? j : j * 4u + groupOf(key.pixel, d)) * 16u + p];
    }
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
