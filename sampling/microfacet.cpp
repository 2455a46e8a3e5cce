#include "sampling/microfacet.h"

#include <algorithm>

namespace drt {

glm::vec2 invertGgxVisibleNormal(glm::vec3 wo, glm::vec3 h, float alpha) {
    glm::vec3 vh = glm::normalize(glm::vec3(alpha * wo.x, alpha * wo.y, wo.z));
    glm::vec3 t1, t2;
    ggxVisibleFrame(vh, t1, t2);
    // The normal on the hemisphere of roughness 1, then its disc point, unsqueezed.
    glm::vec3 nh = glm::normalize(glm::vec3(h.x / alpha, h.y / alpha, h.z));
    float p1 = glm::dot(nh, t1), p2 = glm::dot(nh, t2);
    float k = 0.5f * (1.0f + vh.z);
    p2 = (p2 - (1.0f - k) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1))) / k;
    float phi = std::atan2(p2, p1) * (0.5f * kInvPi);
    return {std::min(p1 * p1 + p2 * p2, 0x1.fffffep-1f), phi < 0.0f ? phi + 1.0f : phi};
}

} // namespace drt
