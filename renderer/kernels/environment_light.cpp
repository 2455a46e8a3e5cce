#include "renderer/kernels/environment_light.h"

#include <algorithm>
#include <cmath>

namespace drt {

namespace {

/// Lat-long coordinates of unit direction d, in environmentRadiance's layout: u from atan2(x, -z),
/// v from acos(y).
glm::vec2 latLongOf(glm::vec3 d) {
    float u = 0.5f + std::atan2(d.x, -d.z) * (0.5f * kInvPi);
    float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) * kInvPi;
    return {std::clamp(u, 0.0f, 0x1.fffffep-1f), std::clamp(v, 0.0f, 0x1.fffffep-1f)};
}

glm::vec3 directionOf(glm::vec2 uv, float* sinTheta) {
    float phi = (uv.x - 0.5f) * 2.0f * kPi, theta = uv.y * kPi;
    float st = std::sin(theta);
    *sinTheta = st;
    return {std::sin(phi) * st, std::cos(theta), -std::cos(phi) * st};
}

float luminance(glm::vec3 c) {
    return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

} // namespace

EnvironmentLight::EnvironmentLight(const Environment& env) {
    float k = env.intensity;
    if (env.lightMap.empty() || env.lightWidth <= 0 || env.lightHeight <= 0) {
        color_ = env.color * k;
        integral_ = color_ * (4.0f * kPi);
        return;
    }
    constant_ = false;
    width_ = env.lightWidth;
    height_ = env.lightHeight;
    map_.resize(env.lightMap.size());
    // Each texel's weight: its luminance times sin theta at its row's centre (its solid angle);
    // a texel with any radiance gets a weight (luminance is positive for any positive colour).
    std::vector<float> weights(map_.size());
    glm::dvec3 sum(0.0);
    for (int y = 0; y < height_; ++y) {
        float st = std::sin((float(y) + 0.5f) / float(height_) * kPi);
        for (int x = 0; x < width_; ++x) {
            size_t i = size_t(y) * size_t(width_) + size_t(x);
            map_[i] = env.lightMap[i] * k;
            weights[i] = luminance(map_[i]) * st;
            sum += glm::dvec3(map_[i]) * double(st);
        }
    }
    // Each texel spans (2 pi / w) (pi / h) in (phi, theta); its solid angle sin theta times that.
    integral_ = glm::vec3(sum * (2.0 * double(kPi) * double(kPi) / double(width_) / double(height_)));
    distribution_ = PiecewiseConstant2D(weights, width_, height_);
}

glm::vec3 EnvironmentLight::radiance(glm::vec3 d) const {
    if (constant_) return color_;
    glm::vec2 uv = latLongOf(d);
    int x = std::min(int(uv.x * float(width_)), width_ - 1),
        y = std::min(int(uv.y * float(height_)), height_ - 1);
    return map_[size_t(y) * size_t(width_) + size_t(x)];
}

glm::vec3 EnvironmentLight::sample(glm::vec2 u, float* pdf) const {
    if (constant_) {
        *pdf = uniformSpherePdf();
        glm::vec3 s = sampleUniformSphere(u);
        return {s.x, s.z, s.y}; // (any fixed axes: the density is uniform)
    }
    float p2 = 0.0f, st = 0.0f;
    glm::vec2 uv = distribution_.sample(u, &p2);
    glm::vec3 d = directionOf(uv, &st);
    // The lat-long map's Jacobian: dA(u, v) = d omega / (2 pi^2 sin theta).
    *pdf = st > 0.0f ? p2 / (2.0f * kPi * kPi * st) : 0.0f;
    return d;
}

float EnvironmentLight::pdf(glm::vec3 d) const {
    if (constant_) return uniformSpherePdf();
    glm::vec2 uv = latLongOf(d);
    float st = std::sqrt(d.x * d.x + d.z * d.z); // sin theta (precise near the poles)
    return st > 0.0f ? distribution_.pdf(uv) / (2.0f * kPi * kPi * st) : 0.0f;
}

glm::vec2 EnvironmentLight::invert(glm::vec3 d) const {
    if (constant_) return invertUniformSphere({d.x, d.z, d.y});
    return distribution_.invert(latLongOf(d));
}

float EnvironmentLight::lobeFraction() const {
    return constant_ ? 1.0f : kEnvironmentLobeFraction;
}

double EnvironmentLight::irradiance() const {
    double meanLuminance = double(luminance(integral_)) / (4.0 * double(kPi));
    return 2.0 * double(kPi) * meanLuminance;
}

} // namespace drt
