#pragma once
#include <cmath>

#include <glm/glm.hpp>

#include "renderer/scene/scene.h"
#include "sampling/fastmath.h"

namespace drt {

/// Thin-lens camera (paper 3.1). Rays leave a disc of diameter `aperture` and meet on the focus
/// plane; with aperture 0 the thin-lens formula reduces exactly to the pinhole one.
class Camera {
  public:
    Camera(const CameraDesc& desc, int width, int height);
    /// Ray through image position `film` (pixels, y down) from lens sample `lens` in [0,1)^2,
    /// at shutter sample `timeU` in [0,1). `dir` is unit length. Inline, with plain float arithmetic,
    /// so a loop over a packet's lanes vectorises and gives the same bits as one call.
    void generateRay(glm::vec2 film, glm::vec2 lens, float timeU, glm::vec3& org, glm::vec3& dir,
                     float& time) const {
        glm::vec3 d = filmDirection(film);
        // Lens point on a disc of radius aperture/2 (paper 3.1: theta = 2 pi u0, r = a sqrt(u1) / 2).
        float s, c;
        sinCos2Pi(lens.x, s, c);
        float r = std::sqrt(lens.y) * halfAperture_;
        glm::vec3 offset = right_ * (r * c) + up_ * (r * s);
        // The ray from the lens point through the focus-plane point position + d * focusDistance,
        // written so that a zero offset gives the pinhole direction bit for bit.
        org = desc_.position + offset;
        glm::vec3 v = d - offset * invFocus_;
        float inv = 1.0f / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
        dir = v * inv;
        time = desc_.shutterOpen + shutterLength_ * timeU;
    }
    /// The pinhole ray through the same film position (no lens sample).
    void generatePinholeRay(glm::vec2 film, float timeU, glm::vec3& org, glm::vec3& dir, float& time) const;

  private:
    glm::vec3 filmDirection(glm::vec2 film) const {
        // Unnormalised direction with unit forward component: the point at depth 1 on the ray.
        float sx = (film.x * invWidth2_ - 1.0f) * tanHalfX_;
        float sy = (1.0f - film.y * invHeight2_) * tanHalfY_;
        return forward_ + right_ * sx + up_ * sy;
    }
    CameraDesc desc_;
    float halfAperture_, invFocus_, shutterLength_, invWidth2_, invHeight2_, tanHalfX_;
    glm::vec3 forward_, right_, up_;
    float tanHalfY_, aspect_;
};

} // namespace drt
