#pragma once
#include <array>
#include <cmath>
#include <string>
#include <vector>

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
    void get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim, float* u,
                    float* v) const override;
    void get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                    float* out) const override;
    void getCameraBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, float* pixelU, float* pixelV,
                        float* lensU, float* lensV, float* time) const override;
    void get2DLanes(const SampleLanes& lanes, Dim dim, float* u, float* v) const override;
    void get1DLanes(const SampleLanes& lanes, Dim dim, float* out) const override;
    /// The pattern (0..15) pixel (x, y) uses for 2D dimension `dim` in its first 16 samples.
    int patternOf(int x, int y, Dim dim) const {
        int tiled = tileOf_[size_t(dim)][y & 15][x & 15];
        return spp_ > 4 ? int(relabel(uint32_t(tiled), x, y, uint32_t(dim))) : tiled;
    }

  private:
    /// Coop-sudoku's cell centre c of a light or gloss value moved uniformly within its 1/16-wide
    /// cell by a hash of (pixel, sample, dimension, component): the pattern keeps its cells (each
    /// pixel's strata, the tile's 16x16 grid), and pixels no longer share their values' positions
    /// inside them. Unjittered, every tile's light samples were the same 256 points: one fixed
    /// quadrature whose error the image's pixels all shared (a small sun in an environment map lit a
    /// ground 5.6% too bright at any spp; jittered, within 0.5%).
    bool jitters(uint32_t d) const {
        return jitter_ && (d == uint32_t(Dim::Light) || d == uint32_t(Dim::Gloss));
    }
    /// (Past 256 samples the repeated sets are jittered already: those values are kept.)
    float jittered(float c, int x, int y, uint32_t s, uint32_t d, uint32_t component) const {
        float j = c + (hashedUniform(x, y, s, 0, d + 32u, component, seed_) - 0.5f) * 0.0625f;
        j = j < 0.0f ? 0.0f : (j < 0x1.fffffep-1f ? j : 0x1.fffffep-1f);
        return s < 256u ? j : c;
    }
    void jitterRun(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t d, float* u, float* v) const {
        if (!jitters(d)) return;
        for (uint32_t i = 0; i < count; ++i) {
            u[i] = jittered(u[i], pixel.x, pixel.y, first + i, d, 0);
            v[i] = jittered(v[i], pixel.x, pixel.y, first + i, d, 1);
        }
    }
    bool jitter_ = false;
    /// Coop-sudoku's light choice c moved to a point of its own inside its 1/256 stratum by a hash of
    /// (pixel, sample): each pixel keeps its strata (one per sixteenth) and the tile its 256, and
    /// pixels no longer share the strata's points. Shared, each pattern chose among lights of unequal
    /// power by one fixed quadrature image-wide (many-lights: RMSE 0.0838 -> 0.0784 over 32 seeds,
    /// relMSE 0.121 -> 0.098 over 16; equal lights and the other scenes as before). Time keeps its
    /// points (jittered, billiards' motion blur came out no better).
    /// (prefix: the sample's hashWords(x, y, s), SampleLanes::hashPrefixes.)
    float choiceJittered(float c, uint32_t prefix, uint32_t s) const {
        float k = std::floor(c * 256.0f);
        k = k < 255.0f ? k : 255.0f;
        float h = hashedUniformAfter(prefix, 0, uint32_t(Dim::LightChoice) + 48u, 0, seed_);
        float j = (k + h) * (1.0f / 256.0f);
        j = j < 0x1.fffffep-1f ? j : 0x1.fffffep-1f;
        return s < 256u ? j : c;
    }
    bool jittersChoice(uint32_t d) const { return jitter_ && d == uint32_t(Dim::LightChoice); }
    float stratumValue(uint32_t stratum, uint32_t d) const;
    uint32_t computeSlot(uint32_t j, uint32_t d, uint32_t pattern, uint32_t round) const;
    // The values from their definition (slot, then point or stratum; past 256 samples the repeated
    // set jittered or shifted): out of line, for samples past the value tables and to fill them.
    [[gnu::cold]] glm::vec2 patternValueSlow(int basePattern, const SampleKey& key, uint32_t d) const;
    [[gnu::cold]] float cooperative1DSlow(int basePattern, const SampleKey& key, uint32_t d) const;

    /// The group of four (below 16 spp) a pixel takes for dimension d.
    uint32_t groupOf(glm::ivec2 pixel, uint32_t d) const {
        glm::ivec2 o = offset_[d];
        return ((uint32_t(pixel.x + o.x) & 1u) << 1 | (uint32_t(pixel.y + o.y) & 1u)) ^ groupXor_[d];
    }
    /// Where sample s (below tableLimit_) of a pixel whose base pattern is `basePattern` sits in the
    /// value tables: by round, pattern and slot; below 16 spp (one round) by group, pattern and slot.
    uint32_t tableIndex(int basePattern, glm::ivec2 pixel, uint32_t s, uint32_t d) const {
        if (spp_ > 4)
            return ((s >> 4) * 16u + ((uint32_t(basePattern) + (s >> 4) * 7u) & 15u)) * 16u + (s & 15u);
        return (groupOf(pixel, d) * 16u + uint32_t(basePattern)) * 4u + s;
    }
    /// From 16 spp the patterns of each 16x16-pixel tile are relabelled by a cyclic shift of the tile's
    /// own (a hash of the tile, the same for every dimension): a bijection, so each aligned block still
    /// holds all 16 patterns and each pixel's dimensions keep their pairing, but pixels 16 apart no
    /// longer share their values. They did, and each pattern's own error repeated with the tile: a
    /// lattice (engine: tile periodicity 482 -> 256, its chi-square mean), and on many-lights and
    /// billiards 29% and 22% more error over six seeds.
    /// The light dimension takes a shift of its own. With the light choice's, the pair of a pixel's light
    /// and choice patterns came back in every tile whose shift was equal, and with it their error: a
    /// lattice on outdoor and forest (tile periodicity 364 and 317; 271 and 239 apart, within 2% of the
    /// RMSE everywhere, over 8-32 seeds). The light choice keeps the shared shift: alone on its own it
    /// made many-lights' error 1.7x.
    uint32_t relabel(uint32_t pattern, int x, int y, uint32_t d) const {
        uint32_t h = (uint32_t(x >> 4) * 0x9e3779b1u) ^ (uint32_t(y >> 4) * 0x85ebca77u) ^ seed_ ^
                     (d == uint32_t(Dim::Light) ? 0x777ec18du : 0u);
        h ^= h >> 15;
        h *= 0x2c1b3c6du;
        h ^= h >> 12;
        return (pattern + h) & 15u;
    }
    /// tableIndex of sample s of pixel (x, y), its pattern and group read from one per-cell table.
    uint32_t cameraIndex(int x, int y, uint32_t s, uint32_t d) const {
        uint32_t cell = cellBase_[d][uint32_t(y & 15) * 16u + uint32_t(x & 15)];
        return spp_ > 4 ? tableIndex(int(relabel(cell, x, y, d)), {x, y}, s, d) : cell + s;
    }
    /// A 2D dimension's value: round r of 16 samples uses another pattern of the same set (7 is
    /// coprime with 16), the sample's slot in it. Below 16 spp a pixel takes one aligned group of
    /// four of the block order (one point per quadrant; the four pixels of a 2x2 block take the four
    /// groups, so together they fill every 4x4 cell). Below the table limit one lookup, inline: the
    /// lanes and batch loops run it over every lane.
    glm::vec2 patternValue(int basePattern, const SampleKey& key, uint32_t d) const {
        if (key.sample >= tableLimit_) [[unlikely]]
            return patternValueSlow(basePattern, key, d);
        uint32_t k = tableIndex(basePattern, key.pixel, key.sample, d);
        return {valuesU_[d][k], valuesV_[d][k]};
    }
    /// Cooperative 1D set: pattern p owns one of the 16 strata of 256 in each sixteenth (which one:
    /// a permutation of the patterns per sixteenth), so each pixel's own 16 values are stratified
    /// and the tile's 256 values are too; below 16 spp a pixel takes every fourth sixteenth of its
    /// pattern's, offset by its group. basePattern: the pixel's pattern for d.
    float cooperative1D(int basePattern, const SampleKey& key, uint32_t d) const {
        if (key.sample >= tableLimit_) [[unlikely]]
            return cooperative1DSlow(basePattern, key, d);
        return values1D_[d == uint32_t(Dim::Time) ? 0 : 1][tableIndex(basePattern, key.pixel, key.sample, d)];
    }
    /// Camera-ray values of samples [first, first + count) of one pixel (count > 0): a copy from
    /// the value table when they lie in one round of it, one value at a time otherwise.
    void batch2D(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t d, float* u, float* v) const;
    void batch1D(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t d, float* out,
                 const uint32_t* prefix = nullptr) const;
    /// The camera-ray lanes of dimension d (the others are left alone): put(i, k) takes lane i's
    /// value from entry k of the value tables below their limit, slow(i, basePattern) past it.
    template <class Put, class Slow>
    void cameraLanes(const SampleLanes& lanes, uint32_t d, Put put, Slow slow) const;
    /// True when samples [first, first + count) sit next to each other in the value tables.
    bool contiguous(uint32_t first, uint32_t count) const {
        uint32_t last = first + count - 1;
        return last < tableLimit_ && (spp_ <= 4 || (first >> 4) == (last >> 4));
    }
    std::string strategy_;
    Tiling tiling_;
    uint32_t seed_;
    std::array<PatternSet, 4> sets_;                // per 2D dimension
    std::array<std::array<uint8_t, 16>, 16> order_; // per pattern: prefix-stratified sample order
    std::array<glm::ivec2, kDimCount> offset_;      // per dimension: tile offset
    uint8_t tileOf_[kDimCount][16][16];             // per dimension: pattern of pixel (x, y) mod 16
    std::array<uint32_t, kDimCount> groupXor_;      // per dimension: group permutation below 16 spp
    glm::vec2 ordered_[4][16][16];                  // per 2D dimension and pattern: the points in block order
    float strata1D_[2][256]; // Time and LightChoice: the jittered value of each of 256 strata
    // Camera-ray values of samples below tableLimit_ (256 above 4 spp, else spp) by tableIndex: the
    // slot and point (or stratum) lookups folded into one, the same values.
    uint32_t tableLimit_ = 0;
    uint32_t cellBase_[kDimCount][256]; // per pixel (x, y) mod 16, row by row: its pattern (> 4 spp) or
                                        // tableIndex(.., 0)
    std::vector<float> valuesU_[4], valuesV_[4]; // Pixel, Lens, Light, Gloss: the values' components
    std::vector<float> values1D_[2];             // Time, LightChoice
};

} // namespace drt
