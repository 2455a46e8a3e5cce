#pragma once
#include <cstdint>

namespace drt {

/// The bits of x in reverse order (bit 0 becomes bit 31): a binary fraction's digits from an integer's.
inline uint32_t reverseBits(uint32_t x) {
    x = (x << 16) | (x >> 16);
    x = ((x & 0x00ff00ffU) << 8) | ((x & 0xff00ff00U) >> 8);
    x = ((x & 0x0f0f0f0fU) << 4) | ((x & 0xf0f0f0f0U) >> 4);
    x = ((x & 0x33333333U) << 2) | ((x & 0xccccccccU) >> 2);
    x = ((x & 0x55555555U) << 1) | ((x & 0xaaaaaaaaU) >> 1);
    return x;
}

/// A hash-based permutation of bit-reversed integers in which each bit depends only on the bits
/// below it (carries and multiplications by even numbers only move information upward); applied to
/// reversed bits it is a nested uniform (Owen) scramble.
inline uint32_t scrambleReversed(uint32_t x, uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cU;
    x ^= x * 0xb82f1e52U;
    x ^= x * 0xc7afe638U;
    x ^= x * 0x8d22f6e6U;
    return x;
}

/// Second Sobol dimension (generator matrix of the primitive polynomial x + 1: Pascal's triangle
/// mod 2) of index i, with its binary digits reversed (bit j is the fraction's digit j + 1). By
/// Lucas' theorem digit j is the parity of the index bits k whose bit sets contain j's, a superset
/// sum computed in five shift steps (no loop over the index's bits).
inline uint32_t sobolDim1Reversed(uint32_t i) {
    i ^= (i >> 1) & 0x55555555U;
    i ^= (i >> 2) & 0x33333333U;
    i ^= (i >> 4) & 0x0f0f0f0fU;
    i ^= (i >> 8) & 0x00ff00ffU;
    i ^= (i >> 16) & 0x0000ffffU;
    return i;
}

/// Spreads the low 16 bits of x to the even bits (a Morton code's x half).
inline uint32_t spreadBits(uint32_t x) {
    x &= 0xffffU;
    x = (x | (x << 8)) & 0x00ff00ffU;
    x = (x | (x << 4)) & 0x0f0f0f0fU;
    x = (x | (x << 2)) & 0x33333333U;
    x = (x | (x << 1)) & 0x55555555U;
    return x;
}

/// The Morton (Z-order) code of (x, y): x's bits on the even positions, y's on the odd.
inline uint32_t mortonCode(uint32_t x, uint32_t y) {
    return spreadBits(x) | (spreadBits(y) << 1);
}

} // namespace drt
