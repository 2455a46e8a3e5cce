#pragma once
#include <glm/glm.hpp>

#include "renderer/scene.h"

namespace drt {

/// Thin-lens camera (paper 3.1). Rays leave a disc of diameter `aperture` and meet on the focus
/// plane; with aperture 0 the thin-lens formula reduces exactly to the pinhole one.
class Camera {
  public:
    Camera(const CameraDesc& desc, int width, int height);
    /// Ray through image position `film` (pixels, y down) from lens sample `lens` in [0,1)^2,
    /// at shutter sample `timeU` in [0,1). `dir` is unit length.
    void generateRay(glm::vec2 film, glm::vec2 lens, float timeU, glm::vec3& org, glm::vec3& dir, float& time) const;
    /// The pinhole ray through the same film position (no lens sample).
    void generatePinholeRay(glm::vec2 film, float timeU, glm::vec3& org, glm::vec3& dir, float& time) const;

  private:
    glm::vec3 filmDirection(glm::vec2 film) const;
    CameraDesc desc_;
    glm::vec3 forward_, right_, up_;
    float tanHalfY_, aspect_;
    int width_, height_;
};

} // namespace drt
