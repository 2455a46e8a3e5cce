#pragma once
// The closed-form side of render tests that look straight down at the plane y = 0: which plane
// point a film position sees, and the box filter's exact pixel value of a function over it.
#include <cmath>
#include <functional>

#include <glm/glm.hpp>

#include "renderer/scene/scene.h"

namespace drt::test {

/// The point of the plane y = 0 that film position (fx, fy) (pixels) of a w x h camera straight
/// above it sees: the camera looks down -y with up -z (right = +x) and vertical field of view fovY.
inline glm::dvec3 groundPoint(const Scene& s, double fx, double fy, int w, int h) {
    double t = std::tan(glm::radians(double(s.camera.fovY)) * 0.5);
    double sx = (2.0 * fx / w - 1.0) * t, sy = (1.0 - 2.0 * fy / h) * t;
    glm::dvec3 o(s.camera.position), d(sx, -1.0, -sy);
    return o + d * (o.y / -d.y);
}

/// Mean of f over the plane points seen by pixel (x, y) (16 x 16 points): the box filter's exact answer.
inline double pixelMean(const Scene& s, int x, int y, int w, int h,
                        const std::function<double(glm::dvec3)>& f) {
    double sum = 0;
    const int n = 16;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
            sum += f(groundPoint(s, x + (i + 0.5) / n, y + (j + 0.5) / n, w, h));
    return sum / (n * n);
}

} // namespace drt::test
