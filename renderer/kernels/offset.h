#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>

#include <glm/glm.hpp>

namespace drt {

/// One ulp of a >= 0 (0 when that is below 2^-126 x 2^23): read off the float's exponent field, less
/// the 23 mantissa bits. Plain integer and float arithmetic: packet loops vectorise it.
inline float ulpOf(float a) {
    int32_t bits;
    std::memcpy(&bits, &a, 4);
    int32_t ub = (bits & 0x7f800000) - (23 << 23);
    ub = ub > 0 ? ub : 0;
    float ulp;
    std::memcpy(&ulp, &ub, 4);
    return ulp;
}

/// How far rays leaving hit point p move along unit normal n so that they do not find its surface
/// again: the error bound of p along n, after Wächter and Binder and pbrt-v4's OffsetRayOrigin. Each
/// coordinate's error is a few ulps of the larger of its own magnitude (the rounding of org + t dir)
/// and the ray's reach, t times its direction's largest coordinate (t's own error, which grows with
/// the distance to the triangle in every coordinate, the more so at grazing angles), and only its
/// part along n counts: a floor far from the origin keeps the precision of its height (8 km away, a
/// 0.3-unit box still touches its shadow). A floor far below any scene's scale.
inline float originOffset(glm::vec3 p, glm::vec3 n, float reach) {
    constexpr float kOffsetUlps = 4.0f, kOffsetFloor = 1e-30f;
    float ax = std::abs(p.x), ay = std::abs(p.y), az = std::abs(p.z);
    float ex = ulpOf(ax > reach ? ax : reach), ey = ulpOf(ay > reach ? ay : reach),
          ez = ulpOf(az > reach ? az : reach);
    return kOffsetUlps * (std::abs(n.x) * ex + std::abs(n.y) * ey + std::abs(n.z) * ez) + kOffsetFloor;
}

/// The reach of a hit t along direction dir, for originOffset.
inline float hitReach(glm::vec3 dir, float t) {
    float m = std::abs(dir.x), ay = std::abs(dir.y), az = std::abs(dir.z);
    m = m > ay ? m : ay;
    m = m > az ? m : az;
    return t * m;
}

/// p moved off its surface along unit normal n by originOffset (a point computed from its own
/// coordinates, such as a light sample, has reach 0).
inline glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n, float reach = 0.0f) {
    return p + n * originOffset(p, n, reach);
}

} // namespace drt
