#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/kernels/bsdf.h"
#include "renderer/kernels/common.h"
#include "renderer/kernels/light.h"
#include "renderer/scene/scene.h"
#include "sampling/distribution.h"
#include "sampling/warps.h"

namespace drt {

/// The environment as a light (after pbrt-v4's ImageInfiniteLight): radiance from every direction
/// off the scene, a constant colour or a lat-long map at full resolution (each texel's radiance
/// constant over it), sampled by importance: directions in proportion to radiance times the solid
/// angle of their texel (a 2D piecewise-constant density weighted by sin theta), a constant
/// colour uniformly over the sphere.
class EnvironmentLight {
  public:
    explicit EnvironmentLight(const Environment& env);
    /// Radiance arriving from unit direction d (the texel it falls in, times the intensity).
    glm::vec3 radiance(glm::vec3 d) const;
    /// A direction u in [0,1)^2 picks by importance, with its solid-angle density.
    glm::vec3 sample(glm::vec2 u, float* pdf) const;
    /// Solid-angle density of sample at unit direction d.
    float pdf(glm::vec3 d) const;
    /// Inverse of sample: the u that picks direction d.
    glm::vec2 invert(glm::vec3 d) const;
    /// Luminance of the irradiance a surface receives from a sky of the environment's mean radiance
    /// (2 pi the mean: half the sphere, its cosine): the environment's share in light choice.
    double irradiance() const;
    /// Radiance integrated over the sphere (per channel).
    glm::vec3 integral() const { return integral_; }
    /// The share of its samples environmentLane draws from the surface's lobes: all of them for a
    /// constant colour (its own density is uniform: the lobes are the better one everywhere), else
    /// kEnvironmentLobeFraction.
    float lobeFraction() const;
    /// A constant colour (then `color` is its radiance, times the intensity).
    bool constant() const { return constant_; }
    glm::vec3 color() const { return color_; }

  private:
    bool constant_ = true;
    glm::vec3 color_{0.0f};
    int width_ = 0, height_ = 0;
    std::vector<glm::vec3> map_; // times the intensity
    PiecewiseConstant2D distribution_;
    glm::vec3 integral_{0.0f};
};

/// The fraction of environment light samples drawn from the surface's own lobes (the diffuse cosine
/// about the shading normal and the Phong highlight about the mirror direction, by their albedos)
/// instead of the environment's density: a one-sample mixture of the techniques whose pdf is the
/// mixture's (the balance heuristic), so neither a uniform sky (that the lobes sample well) nor a
/// small sun in a map (that the map's density finds) nor a sharp highlight is noisy.
constexpr float kEnvironmentLobeFraction = 0.5f;

/// Lane's environment sample: a direction from the mixture (su picks the technique and is
/// stretched back onto [0,1)), the surface BRDF (diffuse and highlight; glossy reflection rays see
/// the environment themselves) times the radiance over the mixture's density and the probability
/// `choice` of picking the environment; the shadow ray an unbounded one along the direction. The
/// packet and naive twins both call it per lane.
inline LightLane environmentLane(const EnvironmentLight& env, float px, float py, float pz, float off,
                                 float nx, float ny, float nz, float gx, float gy, float gz, float dx,
                                 float dy, float dz, glm::vec3 weight, glm::vec3 kd, glm::vec3 ks,
                                 float phongN, glm::vec3 rf, float choice, float su, float sv,
                                 float lobeFraction) {
    glm::vec3 n(nx, ny, nz), d(dx, dy, dz);
    float ndotd = glm::dot(n, d);
    glm::vec3 m = d - n * (2.0f * ndotd); // mirror direction: the highlight's axis
    // The lobes' shares of the lobe fraction: diffuse and highlight by their albedos' luminance.
    float lumD = 0.2126f * kd.x + 0.7152f * kd.y + 0.0722f * kd.z;
    float lumS = 0.2126f * ks.x + 0.7152f * ks.y + 0.0722f * ks.z;
    float shareS = lumS > 0.0f ? lumS / (lumD + lumS) : 0.0f;
    float pickD = lobeFraction * (1.0f - shareS), pickS = lobeFraction * shareS;
    auto stretch = [](float u, float lo, float width) {
        float t = (u - lo) / width;
        return t < 0x1.fffffep-1f ? t : 0x1.fffffep-1f;
    };
    glm::vec3 w;
    if (su < pickD) {
        w = Frame::aroundDirection(n).toWorld(sampleCosineHemisphere({stretch(su, 0.0f, pickD), sv}));
    } else if (su < pickD + pickS) {
        w = Frame::aroundDirection(m).toWorld(samplePhongLobe({stretch(su, pickD, pickS), sv}, phongN));
    } else {
        float envPdf;
        w = env.sample({stretch(su, pickD + pickS, 1.0f - pickD - pickS), sv}, &envPdf);
    }
    float cosX = glm::dot(n, w), cosG = gx * w.x + gy * w.y + gz * w.z;
    float pdf = pickD * cosineHemispherePdf(cosX) +
                (pickS > 0.0f ? pickS * phongLobePdf(glm::dot(w, m), phongN) : 0.0f) +
                (1.0f - pickD - pickS) * env.pdf(w);
    LightLane o{};
    o.ok = 0;
    if (cosX > 0.0f && cosG > 0.0f && pdf > 0.0f && choice > 0.0f) {
        Rgb f = surfaceBrdf<true>(cosX, ndotd, glm::dot(w, d), kd.x, kd.y, kd.z, ks.x, ks.y, ks.z, phongN,
                                  rf.x, rf.y, rf.z);
        glm::vec3 c = weight * glm::vec3(f.r, f.g, f.b) * env.radiance(w) * (cosX / (pdf * choice));
        o.r = c.x, o.g = c.y, o.b = c.z;
        o.ok = int32_t((c.x > 0.0f) | (c.y > 0.0f) | (c.z > 0.0f)) &
               int32_t(std::isfinite(c.x) & std::isfinite(c.y) & std::isfinite(c.z));
    }
    o.ox = px + gx * off, o.oy = py + gy * off, o.oz = pz + gz * off;
    o.dx = w.x, o.dy = w.y, o.dz = w.z;
    o.tfar = INFINITY;
    return o;
}

/// environmentLane for a constant colour: its light sampled by the surface's lobes alone (the lobe
/// fraction 1: the colour's own density is uniform), both lobes' directions made and one selected,
/// so the arithmetic has no branch: the packet loop vectorises it over the lanes, the naive twin
/// calls it once per ray.
__attribute__((always_inline)) inline LightLane
constantEnvironmentLane(float lr, float lg, float lb, float px, float py, float pz, float off, float nx,
                        float ny, float nz, float gx, float gy, float gz, float dx, float dy, float dz,
                        float wR, float wG, float wB, float kdR, float kdG, float kdB, float ksR, float ksG,
                        float ksB, float phongN, float rfR, float rfG, float rfB, float choice, float su,
                        float sv) {
    float ndotd = nx * dx + ny * dy + nz * dz;
    float mx = dx - 2.0f * ndotd * nx, my = dy - 2.0f * ndotd * ny, mz = dz - 2.0f * ndotd * nz;
    // The lobes' shares by their albedos' luminance; su picks one and is stretched back onto [0,1).
    float lumD = 0.2126f * kdR + 0.7152f * kdG + 0.0722f * kdB;
    float lumS = 0.2126f * ksR + 0.7152f * ksG + 0.0722f * ksB;
    float shareS = lumS > 0.0f ? lumS / (lumD + lumS) : 0.0f, pickD = 1.0f - shareS;
    bool diffuse = su < pickD;
    float t = diffuse ? su / (pickD > 0.0f ? pickD : 1.0f) : (su - pickD) / (shareS > 0.0f ? shareS : 1.0f);
    t = t < 0x1.fffffep-1f ? t : 0x1.fffffep-1f;
    // The cosine lobe about n (Malley) or the highlight's Phong lobe about the mirror direction.
    float sn, cs;
    sinCos2Pi(t, sn, cs);
    float r = std::sqrt(sv), z2 = 1.0f - sv;
    float cz = std::sqrt(z2 > 0.0f ? z2 : 0.0f);
    float pz2 = fastPow(sv, 1.0f / (phongN + 1.0f)), ps2 = 1.0f - pz2 * pz2;
    float ps = std::sqrt(ps2 > 0.0f ? ps2 : 0.0f);
    float ax = diffuse ? nx : mx, ay = diffuse ? ny : my, az = diffuse ? nz : mz;
    float lx = diffuse ? cs * r : cs * ps, ly = diffuse ? sn * r : sn * ps, lz = diffuse ? cz : pz2;
    Frame f = Frame::aroundDirection({ax, ay, az});
    float wx = f.u.x * lx + f.v.x * ly + f.w.x * lz, wy = f.u.y * lx + f.v.y * ly + f.w.y * lz,
          wz = f.u.z * lx + f.v.z * ly + f.w.z * lz;
    float cosX = nx * wx + ny * wy + nz * wz, cosG = gx * wx + gy * wy + gz * wz;
    float cosM = mx * wx + my * wy + mz * wz;
    float pdf = pickD * (cosX > 0.0f ? cosX * kInvPi : 0.0f) +
                shareS * (cosM > 0.0f ? (phongN + 1.0f) * (0.5f * kInvPi) * fastPow(cosM, phongN) : 0.0f);
    Rgb b = surfaceBrdf<true>(cosX, ndotd, wx * dx + wy * dy + wz * dz, kdR, kdG, kdB, ksR, ksG, ksB, phongN,
                              rfR, rfG, rfB);
    float k = pdf > 0.0f ? cosX / (pdf * choice) : 0.0f;
    LightLane o;
    o.r = wR * b.r * lr * k;
    o.g = wG * b.g * lg * k;
    o.b = wB * b.b * lb * k;
    bool finite = (o.r - o.r == 0.0f) & (o.g - o.g == 0.0f) & (o.b - o.b == 0.0f);
    o.ok = int32_t((cosX > 0.0f) & (cosG > 0.0f) & (pdf > 0.0f) & finite &
                   ((o.r > 0.0f) | (o.g > 0.0f) | (o.b > 0.0f)));
    o.ox = px + gx * off, o.oy = py + gy * off, o.oz = pz + gz * off;
    o.dx = wx, o.dy = wy, o.dz = wz;
    o.tfar = INFINITY;
    return o;
}

} // namespace drt
