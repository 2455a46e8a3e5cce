#include "renderer/camera.h"

#include <cmath>

#include "sampling/warps.h"

namespace drt {

Camera::Camera(const CameraDesc& desc, int width, int height) : desc_(desc) {
    forward_ = glm::normalize(desc.target - desc.position);
    right_ = glm::normalize(glm::cross(forward_, desc.up));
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

void Camera::generatePinholeRay(glm::vec2 film, float timeU, glm::vec3& org, glm::vec3& dir, float& time) const {
    org = desc_.position;
    glm::vec3 v = filmDirection(film);
    float inv = 1.0f / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    dir = v * inv;
    time = desc_.shutterOpen + shutterLength_ * timeU;
}

} // namespace drt
