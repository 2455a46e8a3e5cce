#include "sampling/microfacet.h"

#include <algorithm>

namespace drt {

namespace {

/// The frame of the stretched view direction vh (roughness 1): t1 in the tangent plane
/// perpendicular to vh's tangent part (any tangent at normal incidence), t2 = vh x t1.
void visibleFrame(glm::vec3 vh, glm::vec3& t1, glm::vec3& t2) {
    float len2 = vh.x * vh.x + vh.y * vh.y;
    t1 = len2 > 0.0f ? glm::vec3(-vh.y, vh.x, 0.0f) / std::sqrt(len2) : glm::vec3(1.0f, 0.0f, 0.0f);
    t2 = glm::cross(vh, t1);
}

} // namespace

glm::vec3 sampleGgxVisibleNormal(glm::vec3 wo, float alpha, glm::vec2 u) {
    // The view direction on the hemisphere of roughness 1.
    glm::vec3 vh = glm::normalize(glm::vec3(alpha * wo.x, alpha * wo.y, wo.z));
    glm::vec3 t1, t2;
    visibleFrame(vh, t1, t2);
    // A uniform point on the disc the hemisphere projects to along vh: its t2 half squeezed by
    // the part of the disc that the hemisphere's lower side hides.
    float r = std::sqrt(u.x), s, c;
    sinCos2Pi(u.y, s, c);
    float p1 = r * c, p2 = r * s;
    float k = 0.5f * (1.0f + vh.z);
    p2 = (1.0f - k) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + k * p2;
    // Lifted onto the hemisphere, then stretched back to roughness alpha.
    glm::vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2));
    return glm::normalize(glm::vec3(alpha * nh.x, alpha * nh.y, std::max(1e-7f, nh.z)));
}

glm::vec2 invertGgxVisibleNormal(glm::vec3 wo, glm::vec3 h, float alpha) {
    glm::vec3 vh = glm::normalize(glm::vec3(alpha * wo.x, alpha * wo.y, wo.z));
    glm::vec3 t1, t2;
    visibleFrame(vh, t1, t2);
    // The normal on the hemisphere of roughness 1, then its disc point, unsqueezed.
    glm::vec3 nh = glm::normalize(glm::vec3(h.x / alpha, h.y / alpha, h.z));
    float p1 = glm::dot(nh, t1), p2 = glm::dot(nh, t2);
    float k = 0.5f * (1.0f + vh.z);
    p2 = (p2 - (1.0f - k) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1))) / k;
    float phi = std::atan2(p2, p1) * (0.5f * kInvPi);
    return {std::min(p1 * p1 + p2 * p2, 0x1.fffffep-1f), phi < 0.0f ? phi + 1.0f : phi};
}

} // namespace drt
