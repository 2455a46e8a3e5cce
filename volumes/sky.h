#pragma once
#include <glm/glm.hpp>

namespace drt {

/// An analytic clear sky after Preetham, Shirley and Smits (1999): Perez et al.'s luminance and
/// chromaticity distributions with zenith values fitted to turbidity, plus a sun. Radiance in drt's
/// units (W/(sr m^2), Preetham's kcd/m^2 at 683 lm/W), linear sRGB; +y is up.
struct SkyDesc {
    glm::vec3 sunDirection{0.3f, 0.8f, 0.5f}; // toward the sun (normalised by the model)
    float turbidity = 3.0f;                   // 1.7 (very clear) .. 10 (hazy)
    float pollution = 0.0f;     // 0 .. 1: more haze in the sun's path and a grey-brown veil over the sky
    float intensity = 1.0f;     // scales sky and sun together
    float metersPerUnit = 1.0f; // scene scale, for aerial perspective
};

class SkyModel {
  public:
    explicit SkyModel(const SkyDesc& desc);
    /// Sky radiance seen in unit direction d (below the horizon: the horizon's, darkened: a
    /// neutral ground). Finite for any sun position, black with the sun below the horizon.
    glm::vec3 radiance(glm::vec3 d) const;
    /// Irradiance of the sun's disc on a surface facing it, W/m^2 (0 below the horizon): its
    /// extraterrestrial 128 klux dimmed along the air mass by Rayleigh and haze extinction.
    glm::vec3 sunIrradiance() const;
    glm::vec3 sunDirection() const { return sun_; }
    /// Aerial perspective (after Preetham et al.'s section 5, simplified): the air between the eye
    /// and a surface `distance` scene units away along unit direction d keeps transmittance T =
    /// exp(-(beta_R + beta_M) s) and adds (1 - T) times the sky's radiance toward the horizon in d's
    /// azimuth. beta_R is sea-level Rayleigh extinction, beta_M haze growing with turbidity and
    /// pollution; s is the distance in metres.
    void aerialPerspective(glm::vec3 d, float distance, glm::vec3& T, glm::vec3& S) const;
    bool sunUp() const { return sun_.y > 0.0f; }

  private:
    SkyDesc desc_;
    glm::vec3 sun_;
    float thetaS_;
    float perez_[3][5]; // Y, x, y coefficients A..E
    float zenith_[3];   // Y (kcd/m^2), x, y at the zenith
};

} // namespace drt
