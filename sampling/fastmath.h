#pragma once
// Deterministic, inlinable float functions used where SIMD loops and scalar code must give the same
// bits (the packet renderer and its naive twin): plain +, *, / and sqrt only, no library calls.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace drt {

/// sin and cos of 2 pi u for u in [0, 1), to about 2e-7 absolute: the angle is split into the
/// nearest quarter turn and a remainder in [-pi/4, pi/4], where short Taylor series suffice.
inline void sinCos2Pi(float u, float& s, float& c) {
    float x = u * 4.0f;
    float q = std::floor(x + 0.5f);
    float a = (x - q) * 1.57079632679489662f;
    float a2 = a * a;
    float sa = a * (1.0f + a2 * (-1.0f / 6.0f +
                                 a2 * (1.0f / 120.0f + a2 * (-1.0f / 5040.0f + a2 * (1.0f / 362880.0f)))));
    float ca = 1.0f + a2 * (-0.5f + a2 * (1.0f / 24.0f + a2 * (-1.0f / 720.0f + a2 * (1.0f / 40320.0f))));
    int quadrant = int(q) & 3;
    // Rotate (cos a, sin a) by the quarter turns.
    s = quadrant == 0 ? sa : quadrant == 1 ? ca : quadrant == 2 ? -sa : -ca;
    c = quadrant == 0 ? ca : quadrant == 1 ? -sa : quadrant == 2 ? -ca : sa;
}

} // namespace drt

namespace drt {

/// log2(x) for finite x > 0, to about 1e-7 relative: x = m 2^e with m in [sqrt(1/2), sqrt(2)),
/// log2(m) = 2 atanh(s) / ln 2 with s = (m - 1) / (m + 1) (m - 1 is exact, so values near 1 keep
/// their relative accuracy, which pow with large exponents needs).
inline float fastLog2(float x) {
    int32_t bits;
    std::memcpy(&bits, &x, 4);
    // e and m in one subtraction: less the bits of the first float above sqrt(1/2) (0x3f3504f4),
    // the exponent field is e, one more when the mantissa reaches sqrt(2) (from 0x3fb504f4 on).
    int32_t e = (bits - 0x3f3504f4) >> 23;
    bits -= int32_t(uint32_t(e) << 23);
    float m;
    std::memcpy(&m, &bits, 4);
    float s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
    float atanh =
        s * (1.0f + s2 * (1.0f / 3.0f + s2 * (1.0f / 5.0f + s2 * (1.0f / 7.0f + s2 * (1.0f / 9.0f)))));
    return float(e) + atanh * 2.88539008177792681f; // 2 / ln 2
}

/// 2^z to about 2e-7 relative; 0 below -126 (no denormals), +inf above 128.
inline float fastExp2(float z) {
    z = z < -126.0f ? -127.0f : (z > 128.0f ? 128.0f : z);
    float i = std::floor(z + 0.5f);
    float f = (z - i) * 0.693147180559945309f; // 2^(z - i) = e^f, |f| <= ln2 / 2
    float p =
        1.0f + f * (1.0f + f * (0.5f + f * (1.0f / 6.0f +
                                            f * (1.0f / 24.0f + f * (1.0f / 120.0f + f * (1.0f / 720.0f))))));
    // The exponent field, clamped: 0 gives 0 (below -126), 255 gives +inf (above 127); two integer
    // min/max instead of nested selects.
    int ie = int(i) + 127;
    ie = ie < 0 ? 0 : (ie > 255 ? 255 : ie);
    uint32_t bits = uint32_t(ie) << 23;
    float scale;
    std::memcpy(&scale, &bits, 4);
    return p * scale;
}

/// x^y for x >= 0 and y > 0 (0 for x = 0): the pow of the Phong lobes, written with plain float
/// arithmetic so packet loops vectorise and the naive twin computes the same bits.
inline float fastPow(float x, float y) {
    return x > 0.0f ? fastExp2(y * fastLog2(x)) : 0.0f;
}

/// True when none of the n floats at v is NaN or infinite: an OR over comparisons (NaN compares
/// false), so the loop vectorises.
inline bool allFinite(const float* v, size_t n) {
    int32_t bad = 0;
    for (size_t i = 0; i < n; ++i)
        bad |= int32_t(!(std::fabs(v[i]) <= 3.40282347e38f));
    return bad == 0;
}

} // namespace drt
