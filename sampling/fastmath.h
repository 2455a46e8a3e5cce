#pragma once
// Deterministic, inlinable float functions used where SIMD loops and scalar code must give the same
// bits (the packet renderer and its naive twin): plain +, *, / and sqrt only, no library calls.
#include <cmath>
#include <cstdint>

namespace drt {

/// sin and cos of 2 pi u for u in [0, 1), to about 2e-7 absolute: the angle is split into the
/// nearest quarter turn and a remainder in [-pi/4, pi/4], where short Taylor series suffice.
inline void sinCos2Pi(float u, float& s, float& c) {
    float x = u * 4.0f;
    float q = std::floor(x + 0.5f);
    float a = (x - q) * 1.57079632679489662f;
    float a2 = a * a;
    float sa = a * (1.0f + a2 * (-1.0f / 6.0f + a2 * (1.0f / 120.0f + a2 * (-1.0f / 5040.0f + a2 * (1.0f / 362880.0f)))));
    float ca = 1.0f + a2 * (-0.5f + a2 * (1.0f / 24.0f + a2 * (-1.0f / 720.0f + a2 * (1.0f / 40320.0f))));
    int quadrant = int(q) & 3;
    // Rotate (cos a, sin a) by the quarter turns.
    s = quadrant == 0 ? sa : quadrant == 1 ? ca : quadrant == 2 ? -sa : -ca;
    c = quadrant == 0 ? ca : quadrant == 1 ? -sa : quadrant == 2 ? -ca : sa;
}

} // namespace drt
