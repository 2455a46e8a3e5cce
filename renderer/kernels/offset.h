#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>

#include <glm/glm.hpp>

namespace drt {

/// One ulp of the largest of |x|, |y|, |z| and `reach` (0 when that is below 2^-126 x 2^23: read off
/// the float's exponent field, less the 23 mantissa bits). Plain integer and float arithmetic:
/// packet loops vectorise it.
inline float ulpOfLargest(glm::vec3 p, float reach) {
    float m = std::abs(p.x);
    float ay = std::abs(p.y), az = std::abs(p.z);
    m = m > ay ? m : ay;
    m = m > az ? m : az;
    m = m > reach ? m : reach;
    int32_t bits;
    std::memcpy(&bits, &m, 4);
    int32_t ub = (bits & 0x7f800000) - (23 << 23);
    ub = ub > 0 ? ub : 0;
    float ulp;
    std::memcpy(&ulp, &ub, 4);
    return ulp;
}

/// How far rays leaving hit point p move off its surface so that they do not find it again: 8 ulps of
/// the larger of p's largest coordinate and the ray's reach to it (t times its direction's largest
/// coordinate), the two sources of p's error (the rounding of org + t dir, and of t itself, which
/// grows with the distance travelled); a floor far below any scene's scale. At 1e-5 scale the offset
/// is 7e-12, at 1e6 0.5.
inline float originOffset(glm::vec3 p, float reach) {
    constexpr float kOffsetUlps = 8.0f, kOffsetFloor = 1e-30f;
    return kOffsetUlps * ulpOfLargest(p, reach) + kOffsetFloor;
}

/// The reach of a hit t along direction dir, for originOffset.
inline float hitReach(glm::vec3 dir, float t) {
    float m = std::abs(dir.x), ay = std::abs(dir.y), az = std::abs(dir.z);
    m = m > ay ? m : ay;
    m = m > az ? m : az;
    return t * m;
}

/// p moved off its surface along unit normal n by originOffset(p, reach) (a point computed from its
/// own coordinates, such as a light sample, has reach 0).
inline glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n, float reach = 0.0f) {
    return p + n * originOffset(p, reach);
}

} // namespace drt
