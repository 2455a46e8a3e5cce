#include "warps.h"

#include "fastmath.h"

#include <algorithm>
#include <cmath>

namespace drt {

glm::vec2 invertUniformDisk(glm::vec2 p) {
    float theta = std::atan2(p.y, p.x);
    if (theta < 0.0f) theta += 2.0f * kPi;
    return {theta / (2.0f * kPi), p.x * p.x + p.y * p.y};
}

float phongLobePdf(float cosTheta, float exponent) {
    if (cosTheta <= 0.0f) return 0.0f;
    return (exponent + 1.0f) * (0.5f * kInvPi) * std::pow(cosTheta, exponent);
}

glm::vec2 invertPhongLobe(glm::vec3 w, float exponent) {
    float phi = std::atan2(w.y, w.x);
    if (phi < 0.0f) phi += 2.0f * kPi;
    return {phi / (2.0f * kPi), std::pow(std::clamp(w.z, 0.0f, 1.0f), exponent + 1.0f)};
}

float uniformConePdf(float vers, float versMax) {
    return vers <= versMax ? 1.0f / (2.0f * kPi * versMax) : 0.0f;
}

glm::vec2 invertUniformCone(glm::vec3 w, float versMax) {
    float phi = std::atan2(w.y, w.x);
    if (phi < 0.0f) phi += 2.0f * kPi;
    return {phi / (2.0f * kPi), versineOf(w) / versMax};
}

glm::vec2 invertCosineHemisphere(glm::vec3 w) {
    return invertUniformDisk({w.x, w.y});
}

glm::vec3 sampleUniformSphere(glm::vec2 u) {
    float s, c;
    sinCos2Pi(u.x, s, c);
    float z = 1.0f - 2.0f * u.y;
    float r2 = 1.0f - z * z;
    float r = std::sqrt(r2 > 0.0f ? r2 : 0.0f);
    return {r * c, r * s, z};
}

glm::vec2 invertUniformSphere(glm::vec3 w) {
    float phi = std::atan2(w.y, w.x);
    if (phi < 0.0f) phi += 2.0f * kPi;
    return {phi / (2.0f * kPi), 0.5f * (1.0f - std::clamp(w.z, -1.0f, 1.0f))};
}

bool refractDirection(glm::vec3 d, glm::vec3 n, float eta, glm::vec3& out) {
    float cosI = -glm::dot(n, d);
    float sin2T = eta * eta * std::max(0.0f, 1.0f - cosI * cosI);
    if (sin2T >= 1.0f) return false;
    float cosT = std::sqrt(1.0f - sin2T);
    out = glm::normalize(d * eta + n * (eta * cosI - cosT));
    return true;
}

} // namespace drt
