#include "renderer/camera.h"

#include <cmath>

#include "sampling/warps.h"

namespace drt {

Camera::Camera(const CameraDesc& desc, int width, int height) : desc_(desc), width_(width), height_(height) {
    forward_ = glm::normalize(desc.target - desc.position);
    right_ = glm::normalize(glm::cross(forward_, desc.up));
    up_ = glm::cross(right_, forward_);
    tanHalfY_ = std::tan(glm::radians(desc.fovY) * 0.5f);
    aspect_ = float(width) / float(height);
}

glm::vec3 Camera::filmDirection(glm::vec2 film) const {
    // Unnormalised direction with unit forward component: the point at depth 1 on the ray.
    float sx = (2.0f * film.x / float(width_) - 1.0f) * tanHalfY_ * aspect_;
    float sy = (1.0f - 2.0f * film.y / float(height_)) * tanHalfY_;
    return forward_ + right_ * sx + up_ * sy;
}

void Camera::generateRay(glm::vec2 film, glm::vec2 lens, float timeU, glm::vec3& org, glm::vec3& dir,
                         float& time) const {
    glm::vec3 d = filmDirection(film);
    // Lens point on a disc of radius aperture/2 (paper 3.1: theta = 2 pi u0, r = a sqrt(u1) / 2).
    glm::vec2 l = sampleUniformDisk(lens) * (0.5f * desc_.aperture);
    glm::vec3 offset = right_ * l.x + up_ * l.y;
    // The ray from the lens point through the focus-plane point position + d * focusDistance,
    // written so that a zero offset gives the pinhole direction bit for bit.
    org = desc_.position + offset;
    dir = glm::normalize(d - offset / desc_.focusDistance);
    time = desc_.shutterOpen + (desc_.shutterClose - desc_.shutterOpen) * timeU;
}

void Camera::generatePinholeRay(glm::vec2 film, float timeU, glm::vec3& org, glm::vec3& dir, float& time) const {
    org = desc_.position;
    dir = glm::normalize(filmDirection(film));
    time = desc_.shutterOpen + (desc_.shutterClose - desc_.shutterOpen) * timeU;
}

} // namespace drt
