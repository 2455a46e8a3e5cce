#pragma once
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "renderer/kernels/common.h"
#include "sampling/fastmath.h"
#include "sampling/warps.h"

namespace drt {

/// The surface BSDF of drt's plain materials, as lane formulas (paper 3.2, 3.3): a Lambertian diffuse
/// term and a Phong highlight under a Schlick-weighted reflection, whose ray follows a Phong lobe of
/// exponent glossN around the mirror direction (0: a mirror). Three pieces, each plain float
/// arithmetic that the packet loops vectorise and the naive twin calls once per ray:
/// - surfaceBrdf: what light sampling evaluates (diffuse and highlight, less what reflection takes);
/// - glossLane: the reflection's sampled direction and weight;
/// - foldedLobePdf: the lobe's density (for MIS against light samples).
/// A GGX lobe is the next BSDF to sit beside it with the same three pieces.

/// Density (solid angle) of the folded glossy lobe at direction w above the surface: the Phong
/// lobe of exponent n around the unit mirror direction m, plus its part below the surface that
/// glossLane folds onto w (the lobe at w mirrored in the tangent plane of unit normal g).
__attribute__((always_inline)) inline float foldedLobePdf(float wx, float wy, float wz, float mx, float my,
                                                          float mz, float gx, float gy, float gz, float n) {
    float wg = wx * gx + wy * gy + wz * gz;
    float c1 = wx * mx + wy * my + wz * mz;
    float c2 = c1 - 2.0f * wg * (gx * mx + gy * my + gz * mz); // (w - 2 (w.g) g) . m
    float k = (n + 1.0f) * 0.5f * kInvPi;
    return k * ((c1 > 0.0f ? fastPow(c1, n) : 0.0f) + (c2 > 0.0f ? fastPow(c2, n) : 0.0f));
}

/// The direct-lighting BRDF, per channel: (1 - F) (kd / pi + ks (n + 2) / (2 pi) cos^n(alpha)),
/// alpha between the mirrored light direction (-wi + 2 cosX nf) and the view direction (-dir), and F
/// the Schlick weight the reflection ray takes (0 for a material without reflection), so diffuse and
/// highlight get only what reflection leaves. cosX = nf.wi, ndotd = nf.dir, wdotd = wi.dir.
/// Spec = false: the caller knows ks = 0 (the highlight term is exactly zero then, so skipping it
/// gives the same bits).
template <bool Spec = true>
__attribute__((always_inline)) inline Rgb surfaceBrdf(float cosX, float ndotd, float wdotd, float kdR,
                                                      float kdG, float kdB, float ksR, float ksG, float ksB,
                                                      float phongN, float rfR, float rfG, float rfB) {
    float spec = 0.0f;
    if constexpr (Spec) {
        float ca = wdotd - 2.0f * cosX * ndotd;
        ca = ca > 0.0f ? ca : 0.0f;
        spec = (phongN + 2.0f) * 0.5f * kInvPi * fastPow(ca, phongN);
    }
    bool reflects = (rfR > 0.0f) | (rfG > 0.0f) | (rfB > 0.0f);
    float cosO = -ndotd;
    float fR = reflects ? schlick(cosO, rfR) : 0.0f, fG = reflects ? schlick(cosO, rfG) : 0.0f,
          fB = reflects ? schlick(cosO, rfB) : 0.0f;
    return {(1.0f - fR) * (kdR * kInvPi + ksR * spec), (1.0f - fG) * (kdG * kInvPi + ksG * spec),
            (1.0f - fB) * (kdB * kInvPi + ksB * spec)};
}

/// A lane's glossy reflection (paper 3.3): the mirror direction perturbed by a Phong lobe
/// (exponent 0: the mirror itself) and its Schlick-weighted throughput.
struct GlossLane {
    float x, y, z, r, g, b;
    float pdf; // folded-lobe density of the direction (0 for a mirror: no MIS)
    int32_t ok;
};

__attribute__((always_inline)) inline GlossLane glossLane(float nx, float ny, float nz, float gx, float gy,
                                                          float gz, float dx, float dy, float dz, float wR,
                                                          float wG, float wB, float rfR, float rfG, float rfB,
                                                          float glossN, float su, float sv) {
    float ndotd = nx * dx + ny * dy + nz * dz;
    glm::vec3 m(dx - 2.0f * ndotd * nx, dy - 2.0f * ndotd * ny, dz - 2.0f * ndotd * nz);
    glm::vec3 w = m * (1.0f / std::sqrt(m.x * m.x + m.y * m.y + m.z * m.z));
    Frame frame = Frame::aroundDirection(w);
    bool glossy = glossN > 0.0f;
    glm::vec3 lobe = frame.toWorld(samplePhongLobe({su, sv}, glossy ? glossN : 1.0f));
    GlossLane o;
    o.x = glossy ? lobe.x : m.x;
    o.y = glossy ? lobe.y : m.y;
    o.z = glossy ? lobe.z : m.z;
    float cosI = -ndotd;
    o.r = wR * schlick(cosI, rfR);
    o.g = wG * schlick(cosI, rfG);
    o.b = wB * schlick(cosI, rfB);
    // A lobe sample below the surface is folded back above it (mirrored in the tangent plane), so
    // the lobe keeps all its energy at grazing angles and low exponents: the weight stays F.
    float below = o.x * gx + o.y * gy + o.z * gz;
    float fold = below < 0.0f ? -2.0f * below : 0.0f;
    o.x += fold * gx;
    o.y += fold * gy;
    o.z += fold * gz;
    o.pdf = glossy ? foldedLobePdf(o.x, o.y, o.z, w.x, w.y, w.z, gx, gy, gz, glossN) : 0.0f;
    int32_t reflects = (rfR > 0.0f) | (rfG > 0.0f) | (rfB > 0.0f);
    int32_t strong = (o.r >= kMinWeight) | (o.g >= kMinWeight) | (o.b >= kMinWeight);
    o.ok = reflects & strong;
    return o;
}

/// A lane's diffuse bounce (diffuse interreflection): a cosine-weighted direction about the shading
/// normal and its throughput, the diffuse albedo less what reflection takes (f cos / pdf of the
/// diffuse term of surfaceBrdf); directions below the geometric surface are dropped.
struct DiffuseLane {
    float x, y, z, r, g, b;
    int32_t ok;
};

__attribute__((always_inline)) inline DiffuseLane diffuseLane(float nx, float ny, float nz, float gx,
                                                              float gy, float gz, float dx, float dy,
                                                              float dz, float wR, float wG, float wB,
                                                              float kdR, float kdG, float kdB, float rfR,
                                                              float rfG, float rfB, float su, float sv) {
    glm::vec3 w = Frame::aroundDirection({nx, ny, nz}).toWorld(sampleCosineHemisphere({su, sv}));
    bool reflects = (rfR > 0.0f) | (rfG > 0.0f) | (rfB > 0.0f);
    float cosO = -(nx * dx + ny * dy + nz * dz);
    DiffuseLane o;
    o.x = w.x, o.y = w.y, o.z = w.z;
    o.r = wR * kdR * (reflects ? 1.0f - schlick(cosO, rfR) : 1.0f);
    o.g = wG * kdG * (reflects ? 1.0f - schlick(cosO, rfG) : 1.0f);
    o.b = wB * kdB * (reflects ? 1.0f - schlick(cosO, rfB) : 1.0f);
    int32_t above = int32_t(w.x * gx + w.y * gy + w.z * gz > 0.0f);
    o.ok = above & int32_t((o.r >= kMinWeight) | (o.g >= kMinWeight) | (o.b >= kMinWeight));
    return o;
}

/// Probability that a lane with both a diffuse bounce (throughput d) and a glossy reflection
/// (throughput g) follows the diffuse one: by their luminances (1 without a reflection, 0 without
/// a bounce); the chosen ray's throughput is divided by it.
__attribute__((always_inline)) inline float diffuseChoice(glm::vec3 d, glm::vec3 g) {
    float ld = 0.2126f * d.x + 0.7152f * d.y + 0.0722f * d.z,
          lg = 0.2126f * g.x + 0.7152f * g.y + 0.0722f * g.z;
    float sum = ld + lg;
    float q = ld / (sum > 0.0f ? sum : 1.0f); // (no division under a branch: lane loops vectorise it)
    return sum > 0.0f ? q : 0.0f;
}

} // namespace drt
