#include "zsobol.h"

#include "hash.h"
#include "sobol.h"

namespace drt {

namespace {

constexpr uint32_t kTileLog2 = 4;    // pixels are numbered within 16x16 tiles
constexpr uint32_t kMaxLog2Spp = 16; // at most 65,536 samples a round: 24 index bits

/// The six invertible 2x2 matrices over GF(2), 4 bits each: the image of digit 1, then of digit 2.
constexpr uint32_t kLinearMaps = 0x9u | 0x6u << 4 | 0xdu << 8 | 0x7u << 12 | 0xeu << 16 | 0xbu << 20;

/// Base-4 digit d under the permutation that h picks: d -> M d + a over GF(2)^2 with M one of the six
/// invertible matrices and a one of four offsets, the 24 affine maps, which are all permutations of
/// four digits, each as likely as the others (to 2^-16). Arithmetic only, so lane loops vectorise.
inline uint32_t permuteDigit(uint32_t d, uint32_t h) {
    uint32_t m = kLinearMaps >> (4u * (((h >> 14) & 0xffffu) * 6u >> 16));
    return ((m & 3u) & (0u - (d & 1u))) ^ (((m >> 2) & 3u) & (0u - (d >> 1))) ^ (h >> 30);
}

/// Up to 16 keys in SoA; lanes past the count repeat lane 0, so the loops below run all 16 lanes
/// (a fixed trip count vectorises without a scalar remainder) and padding never parts the lanes.
struct Keys {
    alignas(64) uint32_t x[16], y[16], sample[16], bounce[16];
    int count = 0;
    /// Samples [first, first + n) of one pixel at one bounce (1 <= n <= 16).
    Keys(glm::ivec2 pixel, uint32_t first, int n, uint32_t b) : count(n) {
        for (int i = 0; i < 16; ++i)
            x[i] = uint32_t(pixel.x), y[i] = uint32_t(pixel.y), sample[i] = first + uint32_t(i < n ? i : 0),
            bounce[i] = b;
    }
    explicit Keys(const SampleLanes& lanes) : count(lanes.count) {
        for (int i = 0; i < 16; ++i) {
            int j = i < lanes.count ? i : 0;
            x[i] = uint32_t(lanes.x[j]), y[i] = uint32_t(lanes.y[j]);
            sample[i] = lanes.sample[j], bounce[i] = lanes.bounce[j];
        }
    }
};

/// The first two Sobol dimensions (u, v) of the keys' points for one dimension, in SoA. Sample s
/// of pixel (x, y) in round r takes Morton-ordered index (morton(x, y) << log2Spp) | s within its
/// 16x16 tile, whose base-4 digits are shuffled from the top: each by the permutation that a hash
/// of the key (tile, dimension, bounce, round, seed), the digits above it and its level picks (with
/// an odd bit count the lowest digit is binary and flips by a hash bit). The shuffled index is then
/// point `index` of the Sobol dimensions, each Owen-scrambled with a seed of its own. v may be null
/// (1D). The digit levels loop outside, the lanes inside, so every loop vectorises.
void zsobolPoints(const Keys& k, uint32_t dim, uint32_t log2Spp, uint32_t seed, float* u, float* v) {
    constexpr uint32_t kTileMask = (1u << kTileLog2) - 1u;
    const uint32_t bits = 2u * kTileLog2 + log2Spp, odd = bits & 1u;
    const uint32_t seedBits = mixBits(seed ^ 0x632be5abU);
    auto keyOf = [&](uint32_t x, uint32_t y, uint32_t bounce, uint32_t round) {
        uint32_t tile = (x >> kTileLog2) * 0x9e3779b1U ^ (y >> kTileLog2) * 0x85ebca77U;
        return mixBits(mixBits(seedBits ^ dim ^ (bounce << 8) ^ (round << 16)) ^ tile);
    };
    auto digitAt = [](uint32_t key, uint32_t morton, uint32_t shift) {
        return permuteDigit((morton >> shift) & 3u, mixBits(key ^ ((morton >> (shift + 2u)) << 5 | shift)))
               << shift;
    };
    // Lanes of one pixel, bounce and round (a camera batch, most packets) share their key and the
    // digits above the sample's: those are found once, the sample's own digits per lane.
    uint32_t apart = 0;
    for (int i = 0; i < 16; ++i)
        apart |= (k.x[i] ^ k.x[0]) | (k.y[i] ^ k.y[0]) | (k.bounce[i] ^ k.bounce[0]) |
                 ((k.sample[i] ^ k.sample[0]) >> log2Spp);
    uint32_t laneLevels = bits >> 1, sharedKey = 0, sharedDigits = 0;
    if (apart == 0) {
        sharedKey = keyOf(k.x[0], k.y[0], k.bounce[0], k.sample[0] >> log2Spp);
        uint32_t pixelMorton = mortonCode(k.x[0] & kTileMask, k.y[0] & kTileMask) << log2Spp;
        laneLevels = log2Spp >> 1;
        // The tile's pixel levels side by side (independent hashes: one short vector).
        for (uint32_t j = 0; j < kTileLog2; ++j)
            sharedDigits |= digitAt(sharedKey, pixelMorton, 2u * (laneLevels + j) + odd);
    }
    alignas(64) uint32_t key[16], morton[16], index[16];
    if (apart == 0)
        for (int i = 0; i < 16; ++i)
            key[i] = sharedKey;
    else
        for (int i = 0; i < 16; ++i)
            key[i] = keyOf(k.x[i], k.y[i], k.bounce[i], k.sample[i] >> log2Spp);
    for (int i = 0; i < 16; ++i) {
        uint32_t s = k.sample[i] & ((1u << log2Spp) - 1u);
        morton[i] = (mortonCode(k.x[i] & kTileMask, k.y[i] & kTileMask) << log2Spp) | s;
        index[i] = sharedDigits |
                   (odd ? (morton[i] & 1u) ^ (mixBits(key[i] ^ ((morton[i] >> 1) << 5 | 31u)) & 1u) : 0u);
    }
    for (uint32_t level = laneLevels; level-- > 0;)
        for (int i = 0; i < 16; ++i)
            index[i] |= digitAt(key[i], morton[i], 2u * level + odd);
    alignas(64) float out[16];
    for (int i = 0; i < 16; ++i)
        out[i] = bitsToUnitFloat(reverseBits(scrambleReversed(index[i], key[i] * 0x2545f491U)));
    for (int i = 0; i < k.count; ++i)
        u[i] = out[i];
    if (!v) return;
    for (int i = 0; i < 16; ++i)
        out[i] = bitsToUnitFloat(
            reverseBits(scrambleReversed(sobolDim1Reversed(index[i]), key[i] * 0x9e3779b9U + 0x7f4a7c15U)));
    for (int i = 0; i < k.count; ++i)
        v[i] = out[i];
}

} // namespace

ZSobolSampler::ZSobolSampler(uint32_t spp, uint32_t seed) : Sampler(spp), seed_(seed), log2Spp_(0) {
    while (log2Spp_ < kMaxLog2Spp && (1u << log2Spp_) < spp)
        ++log2Spp_;
}

glm::vec2 ZSobolSampler::get2D(const SampleKey& key, Dim dim) const {
    float u, v;
    zsobolPoints(Keys(key.pixel, key.sample, 1, key.bounce), uint32_t(dim), log2Spp_, seed_, &u, &v);
    return {u, v};
}

float ZSobolSampler::get1D(const SampleKey& key, Dim dim) const {
    float u;
    zsobolPoints(Keys(key.pixel, key.sample, 1, key.bounce), uint32_t(dim), log2Spp_, seed_, &u, nullptr);
    return u;
}

void ZSobolSampler::get2DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                               float* u, float* v) const {
    for (uint32_t at = 0; at < count; at += 16)
        zsobolPoints(Keys(pixel, first + at, int(count - at < 16u ? count - at : 16u), bounce), uint32_t(dim),
                     log2Spp_, seed_, u + at, v + at);
}

void ZSobolSampler::get1DBatch(glm::ivec2 pixel, uint32_t first, uint32_t count, uint32_t bounce, Dim dim,
                               float* out) const {
    for (uint32_t at = 0; at < count; at += 16)
        zsobolPoints(Keys(pixel, first + at, int(count - at < 16u ? count - at : 16u), bounce), uint32_t(dim),
                     log2Spp_, seed_, out + at, nullptr);
}

void ZSobolSampler::get2DLanes(const SampleLanes& lanes, Dim dim, float* u, float* v) const {
    zsobolPoints(Keys(lanes), uint32_t(dim), log2Spp_, seed_, u, v);
}

void ZSobolSampler::get1DLanes(const SampleLanes& lanes, Dim dim, float* out) const {
    zsobolPoints(Keys(lanes), uint32_t(dim), log2Spp_, seed_, out, nullptr);
}

} // namespace drt
