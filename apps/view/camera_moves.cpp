#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

#include "apps/view/view.h"

namespace drt::view {

void orbit(CameraDesc& c, float dx, float dy) {
    glm::vec3 offset = c.position - c.target;
    glm::vec3 up = glm::normalize(c.up);
    glm::mat4 yaw = glm::rotate(glm::mat4(1.0f), -dx * 0.01f, up);
    offset = glm::vec3(yaw * glm::vec4(offset, 0.0f));
    glm::vec3 right = glm::normalize(glm::cross(offset, up));
    glm::vec3 pitched = glm::vec3(glm::rotate(glm::mat4(1.0f), -dy * 0.01f, right) * glm::vec4(offset, 0.0f));
    if (std::abs(glm::dot(glm::normalize(pitched), up)) < 0.98f) offset = pitched;
    c.position = c.target + offset;
}

void fly(CameraDesc& c, glm::vec3 move, float dx, float dy) {
    glm::vec3 fwd = glm::normalize(c.target - c.position), up = glm::normalize(c.up);
    glm::vec3 right = glm::normalize(glm::cross(fwd, up));
    float dist = glm::length(c.target - c.position);
    float speed = 0.02f * dist;
    glm::vec3 d = right * move.x + up * move.y + fwd * move.z;
    c.position += d * speed;
    c.target += d * speed;
    if (dx != 0.0f || dy != 0.0f) {
        glm::vec3 f = glm::vec3(glm::rotate(glm::mat4(1.0f), -dx * 0.005f, up) * glm::vec4(fwd, 0.0f));
        glm::vec3 r2 = glm::normalize(glm::cross(f, up));
        glm::vec3 g = glm::vec3(glm::rotate(glm::mat4(1.0f), -dy * 0.005f, r2) * glm::vec4(f, 0.0f));
        if (std::abs(glm::dot(g, up)) < 0.98f) f = g;
        c.target = c.position + f * dist;
    }
}

void saveScreenshot(const Image& img, const std::string& path, float exposure) {
    writeImage(img, path, Display{exposure, ToneMap::Filmic});
    std::printf("drt-view: saved %s\n", path.c_str());
    std::fflush(stdout);
}

} // namespace drt::view
