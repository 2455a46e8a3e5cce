#pragma once
#include <cstdint>

namespace drt {

/// A 32-bit integer finaliser with full avalanche (xor-shift-multiply rounds).
constexpr uint32_t mixBits(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

/// Hashes a sequence of words into one; order matters. One mixing round per word.
constexpr uint32_t hashWords(uint32_t a) {
    return mixBits(a + 0x9e3779b9U);
}
constexpr uint32_t hashWords(uint32_t a, uint32_t b) {
    return mixBits(hashWords(a) ^ (b + 0x85ebca6bU));
}
constexpr uint32_t hashWords(uint32_t a, uint32_t b, uint32_t c) {
    return mixBits(hashWords(a, b) ^ (c + 0xc2b2ae35U));
}
constexpr uint32_t hashWords(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    return mixBits(hashWords(a, b, c) ^ (d + 0x27d4eb2fU));
}
/// hashWords(a, b, c, d, e) continued from h = hashWords(a, b, c): the same bits, so that hashes
/// sharing their first three words compute those once.
constexpr uint32_t hashWordsAfter3(uint32_t h, uint32_t d, uint32_t e) {
    return mixBits(mixBits(h ^ (d + 0x27d4eb2fU)) ^ (e + 0x165667b1U));
}
constexpr uint32_t hashWords(uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t e) {
    return hashWordsAfter3(hashWords(a, b, c), d, e);
}

/// The largest float below 1: sample values are clamped to it so they stay in [0,1).
constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;

/// Maps 32 random bits to a float in [0,1), never 1.
inline float bitsToUnitFloat(uint32_t bits) {
    return float(bits >> 8) * 0x1p-24f;
}

/// One round of the bijection on [0, mask] behind permuteIndex.
inline uint32_t permuteRound(uint32_t i, uint32_t mask, uint32_t seed) {
    i ^= seed & mask;
    i = (i * (seed | 1u)) & mask;
    i ^= (seed >> 7) & mask;
    i = (i * ((seed >> 13) | 1u)) & mask;
    i = (i + (seed >> 21)) & mask;
    i ^= (i >> 1) & (seed >> 3) & (mask >> 1);
    return i;
}

/// A pseudo-random bijection on [0, n): xor/multiply rounds on the next power of two, with cycle
/// walking when n is not a power of two.
inline uint32_t permuteIndex(uint32_t i, uint32_t n, uint32_t seed) {
    if (n <= 1) return 0;
    uint32_t mask = n - 1;
    mask |= mask >> 1;
    mask |= mask >> 2;
    mask |= mask >> 4;
    mask |= mask >> 8;
    mask |= mask >> 16;
    if (mask + 1 == n) return permuteRound(i, mask, seed);
    do {
        i = permuteRound(i, mask, seed);
    } while (i >= n);
    return i;
}

} // namespace drt
