#pragma once
#include <glm/glm.hpp>

#include "fastmath.h"

namespace drt {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.31830988618379067154f;

/// Polar map of [0,1)^2 onto the unit disc (paper 3.1: theta = 2 pi u0, r = sqrt(u1)); uniform in area.
/// Inline, plain float arithmetic: packet loops vectorise it.
inline glm::vec2 sampleUniformDisk(glm::vec2 u) {
    float s, c;
    sinCos2Pi(u.x, s, c);
    float r = std::sqrt(u.y);
    return {r * c, r * s};
}
/// Density of sampleUniformDisk with respect to area on the unit disc.
inline float uniformDiskPdf() {
    return kInvPi;
}
/// Inverse of sampleUniformDisk: the [0,1)^2 point that maps onto p.
glm::vec2 invertUniformDisk(glm::vec2 p);

/// Maps [0,1)^2 onto the centred unit square [-1/2, 1/2)^2 (the rectangle light's local coordinates).
inline glm::vec2 sampleCenteredSquare(glm::vec2 u) {
    return u - 0.5f;
}
/// Density of sampleCenteredSquare with respect to area.
inline float centeredSquarePdf() {
    return 1.0f;
}
inline glm::vec2 invertCenteredSquare(glm::vec2 p) {
    return p + 0.5f;
}

/// Phong lobe around +z (paper 3.3): phi = 2 pi u0, cos(theta) = u1^(1/(n+1)). Inline, plain
/// float arithmetic: packet loops vectorise it.
inline glm::vec3 samplePhongLobe(glm::vec2 u, float exponent) {
    float s, c;
    sinCos2Pi(u.x, s, c);
    float cosTheta = fastPow(u.y, 1.0f / (exponent + 1.0f));
    float sin2 = 1.0f - cosTheta * cosTheta;
    float sinTheta = std::sqrt(sin2 > 0.0f ? sin2 : 0.0f);
    return {c * sinTheta, s * sinTheta, cosTheta};
}
/// Solid-angle density of samplePhongLobe: (n+1)/(2 pi) cos^n(theta) on the upper hemisphere.
float phongLobePdf(float cosTheta, float exponent);
/// Inverse of samplePhongLobe for a direction on the upper hemisphere.
glm::vec2 invertPhongLobe(glm::vec3 w, float exponent);

/// Uniform directions in a cone around +z (a sun's disc seen from the ground) given by the versine
/// of its half-angle, versMax = 1 - cos(thetaMax) (in this form a sun-sized cone keeps its
/// precision in float: 1 - cos of 0.27 degrees is 1.1e-5, 180 ulps below 1): phi = 2 pi u0,
/// 1 - cos(theta) = u1 versMax. Inline, plain float arithmetic: packet loops vectorise it.
inline glm::vec3 sampleUniformCone(glm::vec2 u, float versMax) {
    float s, c;
    sinCos2Pi(u.x, s, c);
    float vers = u.y * versMax;
    float sin2 = vers * (2.0f - vers);
    float sinTheta = std::sqrt(sin2 > 0.0f ? sin2 : 0.0f);
    return {c * sinTheta, s * sinTheta, 1.0f - vers};
}
/// 1 - cos(theta) of unit direction w, from its tangent-plane part (precise near the axis).
inline float versineOf(glm::vec3 w) {
    return (w.x * w.x + w.y * w.y) / (1.0f + w.z);
}
/// Solid-angle density of sampleUniformCone at a direction of versine vers: 1 / (2 pi versMax)
/// inside the cone, 0 outside.
float uniformConePdf(float vers, float versMax);
/// Inverse of sampleUniformCone for a direction inside the cone.
glm::vec2 invertUniformCone(glm::vec3 w, float versMax);

/// Cosine-weighted directions on the hemisphere around +z (Malley's method: the uniform disc lifted
/// onto the hemisphere); the diffuse lobe's own sampling. Inline: packet loops vectorise it.
inline glm::vec3 sampleCosineHemisphere(glm::vec2 u) {
    glm::vec2 d = sampleUniformDisk(u);
    float z2 = 1.0f - d.x * d.x - d.y * d.y;
    return {d.x, d.y, std::sqrt(z2 > 0.0f ? z2 : 0.0f)};
}
/// Solid-angle density of sampleCosineHemisphere: cos(theta) / pi above the plane, 0 below.
inline float cosineHemispherePdf(float cosTheta) {
    return cosTheta > 0.0f ? cosTheta * kInvPi : 0.0f;
}
/// Inverse of sampleCosineHemisphere for a direction on the upper hemisphere.
glm::vec2 invertCosineHemisphere(glm::vec3 w);

/// Uniform directions on the unit sphere: z = 1 - 2 u1, phi = 2 pi u0.
glm::vec3 sampleUniformSphere(glm::vec2 u);
/// Solid-angle density of sampleUniformSphere.
inline float uniformSpherePdf() {
    return 0.25f * kInvPi;
}
/// Inverse of sampleUniformSphere.
glm::vec2 invertUniformSphere(glm::vec3 w);

/// Orthonormal frame (u, v, w) around a unit vector w, built as in paper 3.3:
/// u = w x e0, or w x e1 when w is nearly parallel to e0; v = w x u.
struct Frame {
    glm::vec3 u, v, w;
    static Frame aroundDirection(glm::vec3 w) {
        // w x e0 = (0, w.z, -w.y); its length is sqrt(1 - w.x^2), near zero when w is along e0,
        // where w x e1 = (-w.z, 0, w.x) is used instead.
        bool alongX = std::abs(w.x) >= 0.9f;
        glm::vec3 u(alongX ? -w.z : 0.0f, alongX ? 0.0f : w.z, alongX ? w.x : -w.y);
        u *= 1.0f / std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
        return {u, glm::cross(w, u), w};
    }
    glm::vec3 toWorld(glm::vec3 a) const { return u * a.x + v * a.y + w * a.z; }
    glm::vec3 toLocal(glm::vec3 a) const { return {glm::dot(u, a), glm::dot(v, a), glm::dot(w, a)}; }
};

/// Perfect mirror direction of incident direction d about unit normal n: d - 2 n (n . d).
inline glm::vec3 reflectDirection(glm::vec3 d, glm::vec3 n) {
    return d - n * (2.0f * glm::dot(n, d));
}

/// Refracted direction of unit incident d through unit normal n (facing against d) for the ratio
/// eta = n_incident / n_transmitted. Returns false on total internal reflection.
bool refractDirection(glm::vec3 d, glm::vec3 n, float eta, glm::vec3& out);

/// Schlick's approximation to the Fresnel reflectance: r0 + (1 - r0)(1 - cos)^5, for cos in [0,1].
inline float schlick(float cosTheta, float r0) {
    float m = 1.0f - (cosTheta < 0.0f ? 0.0f : (cosTheta > 1.0f ? 1.0f : cosTheta));
    float m2 = m * m;
    return r0 + (1.0f - r0) * (m2 * m2 * m);
}
/// Normal-incidence reflectance of an interface between indices n1 and n2.
inline float fresnelR0(float n1, float n2) {
    float r = (n1 - n2) / (n1 + n2);
    return r * r;
}

/// Fresnel reflectance of unpolarised light at a smooth interface, for the cosines of the incident
/// and the transmitted angle (both in [0, 1]) and eta = n_incident / n_transmitted: the mean of the s
/// and p reflectances. Exactly 0 for matched indices at any angle (Schlick's approximation is not).
inline float fresnelDielectric(float cosI, float cosT, float eta) {
    float rs = (eta * cosI - cosT) / (eta * cosI + cosT);
    float rp = (cosI - eta * cosT) / (cosI + eta * cosT);
    return 0.5f * (rs * rs + rp * rp);
}

} // namespace drt
