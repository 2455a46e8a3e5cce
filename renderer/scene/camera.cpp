#include "renderer/scene/camera.h"

#include <cmath>

#include "sampling/warps.h"

namespace drt {

Camera::Camera(const CameraDesc& desc, int width, int height) : desc_(desc) {
    forward_ = glm::normalize(desc.target - desc.position);
    // An up vector (nearly) parallel to the view has no right vector: fall back to the world axis
    // least aligned with the view (documented in docs/scene-format.md; loaders refuse such an up).
    glm::vec3 up = desc.up;
    glm::vec3 c = glm::cross(forward_, up);
    if (!(glm::dot(c, c) > 1e-12f * glm::dot(up, up))) {
        glm::vec3 a = glm::abs(forward_);
        up = a.y <= a.x && a.y <= a.z ? glm::vec3(0, 1, 0)
                                      : (a.z <= a.x ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0));
    }
    right_ = glm::normalize(glm::cross(forward_, up));
    up_ = glm::cross(right_, forward_);
    tanHalfY_ = std::tan(glm::radians(desc.fovY) * 0.5f);
    aspect_ = float(width) / float(height);
    tanHalfX_ = tanHalfY_ * aspect_;
    invWidth2_ = 2.0f / float(width);
    invHeight2_ = 2.0f / float(height);
    halfAperture_ = 0.5f * desc.aperture;
    invFocus_ = 1.0f / desc.focusDistance;
    shutterLength_ = desc.shutterClose - desc.shutterOpen;
}

void Camera::generatePinholeRay(glm::vec2 film, float timeU, glm::vec3& org, glm::vec3& dir,
                                float& time) const {
    org = desc_.position;
    glm::vec3 v = filmDirection(film);
    float inv = 1.0f / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    dir = v * inv;
    time = desc_.shutterOpen + shutterLength_ * timeU;
}

} // namespace drt
