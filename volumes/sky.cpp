#include "volumes/sky.h"

#include <algorithm>
#include <cmath>

namespace drt {

namespace {

constexpr float kPi = 3.14159265358979323846f;

/// Perez et al.'s sky distribution at view zenith angle cos theta and angle gamma to the sun.
float perez(const float* c, float cosTheta, float gamma) {
    float cg = std::cos(gamma);
    return (1.0f + c[0] * std::exp(c[1] / std::max(cosTheta, 0.01f))) *
           (1.0f + c[2] * std::exp(c[3] * gamma) + c[4] * cg * cg);
}

glm::vec3 xyYToLinearSrgb(float x, float y, float Y) {
    if (!(y > 1e-6f) || !(Y > 0.0f)) return glm::vec3(0.0f);
    float X = x * Y / y, Z = (1.0f - x - y) * Y / y;
    glm::vec3 rgb(3.2406f * X - 1.5372f * Y - 0.4986f * Z, -0.9689f * X + 1.8758f * Y + 0.0415f * Z,
                  0.0557f * X - 0.2040f * Y + 1.0570f * Z);
    return glm::max(rgb, glm::vec3(0.0f));
}

} // namespace

SkyModel::SkyModel(const SkyDesc& desc) : desc_(desc) {
    float len = glm::length(desc.sunDirection);
    sun_ = len > 0.0f && std::isfinite(len) ? desc.sunDirection / len : glm::vec3(0.0f, 1.0f, 0.0f);
    thetaS_ = std::acos(std::clamp(sun_.y, -1.0f, 1.0f));
    float T = std::clamp(desc.turbidity, 1.7f, 10.0f);
    // Preetham et al. 1999, appendix A.2: distribution coefficients, linear in turbidity.
    const float coef[3][5][2] = {{{0.1787f, -1.4630f},
                                  {-0.3554f, 0.4275f},
                                  {-0.0227f, 5.3251f},
                                  {0.1206f, -2.5771f},
                                  {-0.0670f, 0.3703f}},
                                 {{-0.0193f, -0.2592f},
                                  {-0.0665f, 0.0008f},
                                  {-0.0004f, 0.2125f},
                                  {-0.0641f, -0.8989f},
                                  {-0.0033f, 0.0452f}},
                                 {{-0.0167f, -0.2608f},
                                  {-0.0950f, 0.0092f},
                                  {-0.0079f, 0.2102f},
                                  {-0.0441f, -1.6537f},
                                  {-0.0109f, 0.0529f}}};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 5; ++j)
            perez_[i][j] = coef[i][j][0] * T + coef[i][j][1];
    // Zenith luminance and chromaticity (the sun's zenith angle held at the horizon when below it).
    float ts = std::min(thetaS_, 0.5f * kPi), ts2 = ts * ts, ts3 = ts2 * ts;
    float chi = (4.0f / 9.0f - T / 120.0f) * (kPi - 2.0f * ts);
    zenith_[0] = std::max(0.0f, (4.0453f * T - 4.9710f) * std::tan(chi) - 0.2155f * T + 2.4192f);
    zenith_[1] = T * T * (0.00166f * ts3 - 0.00375f * ts2 + 0.00209f * ts) +
                 T * (-0.02903f * ts3 + 0.06377f * ts2 - 0.03202f * ts + 0.00394f) +
                 (0.11693f * ts3 - 0.21196f * ts2 + 0.06052f * ts + 0.25886f);
    zenith_[2] = T * T * (0.00275f * ts3 - 0.00610f * ts2 + 0.00317f * ts) +
                 T * (-0.04214f * ts3 + 0.08970f * ts2 - 0.04153f * ts + 0.00516f) +
                 (0.15346f * ts3 - 0.26756f * ts2 + 0.06670f * ts + 0.26688f);
}

glm::vec3 SkyModel::radiance(glm::vec3 d) const {
    if (!sunUp()) return glm::vec3(0.0f); // night: the model holds for the sun above the horizon only
    float len = glm::length(d);
    if (!(len > 0.0f) || !std::isfinite(len)) return glm::vec3(0.0f);
    d /= len;
    // Below the horizon: the horizon's radiance, fading toward the nadir (a dim neutral ground).
    float below = d.y < 0.0f ? -d.y : 0.0f;
    glm::vec3 v = d.y < 0.0f ? glm::normalize(glm::vec3(d.x, 0.0f, d.z) + glm::vec3(0.0f, 1e-3f, 0.0f)) : d;
    float cosTheta = v.y;
    float gamma = std::acos(std::clamp(glm::dot(v, sun_), -1.0f, 1.0f));
    float value[3];
    for (int i = 0; i < 3; ++i)
        value[i] = zenith_[i] * perez(perez_[i], cosTheta, gamma) / perez(perez_[i], 1.0f, thetaS_);
    // kcd/m^2 to W/(sr m^2).
    glm::vec3 rgb = xyYToLinearSrgb(value[1], value[2], value[0] * (1000.0f / 683.0f));
    // Pollution: a grey-brown veil with the sky's luminance.
    float lum = 0.2126f * rgb.x + 0.7152f * rgb.y + 0.0722f * rgb.z;
    float p = std::clamp(desc_.pollution, 0.0f, 1.0f);
    rgb = glm::mix(rgb, lum * glm::vec3(1.05f, 0.98f, 0.88f), 0.6f * p);
    rgb *= (1.0f - 0.7f * std::min(1.0f, below * 4.0f));
    return rgb * desc_.intensity;
}

glm::vec3 SkyModel::sunIrradiance() const {
    if (!sunUp()) return glm::vec3(0.0f);
    // Relative air mass (Kasten and Young 1989) and per-channel optical depths: Rayleigh (about
    // lambda^-4 at 610, 550, 465 nm), haze growing with turbidity and pollution (Angstrom-like, grey).
    float zenithDeg = thetaS_ * 180.0f / kPi;
    float m =
        1.0f / (std::cos(thetaS_) + 0.50572f * std::pow(std::max(96.07995f - zenithDeg, 1e-3f), -1.6364f));
    float T = std::clamp(desc_.turbidity, 1.7f, 10.0f);
    float haze = 0.04f * (T - 1.0f) + 0.5f * std::clamp(desc_.pollution, 0.0f, 1.0f);
    glm::vec3 tau = glm::vec3(0.065f, 0.098f, 0.196f) + glm::vec3(haze * 0.9f, haze, haze * 1.1f);
    glm::vec3 E0(128000.0f / 683.0f);
    return E0 * glm::exp(-tau * m) * desc_.intensity;
}

} // namespace drt

namespace drt {

void SkyModel::aerialPerspective(glm::vec3 d, float distance, glm::vec3& T, glm::vec3& S) const {
    float metres = std::max(0.0f, distance) * std::max(desc_.metersPerUnit, 0.0f);
    float turb = std::clamp(desc_.turbidity, 1.7f, 10.0f);
    // Per metre: Rayleigh at sea level (680, 550, 440 nm) and a grey haze.
    glm::vec3 beta = glm::vec3(5.8e-6f, 13.5e-6f, 33.1e-6f) +
                     glm::vec3(1.0e-5f * (turb - 1.0f) + 8.0e-5f * std::clamp(desc_.pollution, 0.0f, 1.0f));
    T = glm::exp(-beta * metres);
    // The in-scattered light: the sky just above the horizon in this azimuth.
    glm::vec3 h(d.x, 0.0f, d.z);
    float len = glm::length(h);
    h = len > 1e-6f ? h / len : glm::vec3(1.0f, 0.0f, 0.0f);
    S = radiance(glm::normalize(h + glm::vec3(0.0f, 0.05f, 0.0f))) * (glm::vec3(1.0f) - T);
}

} // namespace drt
