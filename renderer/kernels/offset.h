#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>

#include <glm/glm.hpp>

namespace drt {

/// Moves a surface point off its surface along unit normal n by a few ulps of its largest
/// coordinate, so that rays leaving it do not hit the surface again, near the origin or far from it.
/// Inline, plain integer and float arithmetic: packet loops vectorise it.
inline glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n) {
    constexpr float kOffsetUlps = 8.0f, kOffsetAbsolute = 1e-6f;
    // One ulp of the largest coordinate: its exponent, less the 23 mantissa bits (read off the bits).
    float ax = std::abs(p.x), ay = std::abs(p.y), az = std::abs(p.z);
    float m = ax > ay ? ax : ay;
    m = m > az ? m : az;
    int32_t bits;
    std::memcpy(&bits, &m, 4);
    // The exponent field less 23, in place (0 when that is below 1: the ulp of 0 or a tiny m).
    int32_t ub = (bits & 0x7f800000) - (23 << 23);
    ub = ub > 0 ? ub : 0;
    float ulp;
    std::memcpy(&ulp, &ub, 4);
    return p + n * (kOffsetUlps * ulp + kOffsetAbsolute);
}

} // namespace drt
