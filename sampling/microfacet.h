#pragma once
#include <cmath>

#include <glm/glm.hpp>

#include "sampling/warps.h"

namespace drt {

/// The GGX (Trowbridge-Reitz) microfacet distribution of an isotropic surface of roughness alpha
/// (glTF: alpha = roughness^2) about the normal +z, with Smith's masking: what glTF's
/// metallic-roughness BRDF (its specification's appendix B) and Heitz 2018's sampling of the visible
/// normals need. Inline, plain float arithmetic.

/// Normal distribution D(h) for the cosine of the microfacet normal h with +z:
/// alpha^2 / (pi ((cos^2 (alpha^2 - 1) + 1)^2), 0 below the surface.
inline float ggxD(float cosH, float alpha) {
    float a2 = alpha * alpha;
    float d = cosH * cosH * (a2 - 1.0f) + 1.0f;
    return cosH > 0.0f ? a2 / (kPi * d * d) : 0.0f;
}

/// sqrt(alpha^2 + (1 - alpha^2) cos^2): the term Smith's Lambda and the glTF visibility share
/// (Lambda(w) = (ggxSmithRoot / |cos| - 1) / 2).
inline float ggxSmithRoot(float cosTheta, float alpha) {
    float a2 = alpha * alpha;
    return std::sqrt(a2 + (1.0f - a2) * cosTheta * cosTheta);
}

/// Smith's masking G1(w) = 1 / (1 + Lambda(w)) for a direction at cosine cosTheta > 0 off +z.
inline float ggxG1(float cosTheta, float alpha) {
    return 2.0f * cosTheta / (cosTheta + ggxSmithRoot(cosTheta, alpha));
}

/// Smith's height-correlated masking-shadowing G2(o, i) = 1 / (1 + Lambda(o) + Lambda(i)) for the
/// view and light cosines cosO, cosI > 0.
inline float ggxG2(float cosO, float cosI, float alpha) {
    return 2.0f * cosO * cosI / (cosI * ggxSmithRoot(cosO, alpha) + cosO * ggxSmithRoot(cosI, alpha));
}

/// The glTF specification's visibility V = G2 / (4 cosO cosI) (height-correlated):
/// 0.5 / (cosI root(cosO) + cosO root(cosI)).
inline float ggxVisibility(float cosO, float cosI, float alpha) {
    return 0.5f / (cosI * ggxSmithRoot(cosO, alpha) + cosO * ggxSmithRoot(cosI, alpha));
}

/// The frame of a view direction vh stretched to roughness 1: t1 in the tangent plane perpendicular
/// to vh's tangent part (any tangent at normal incidence), t2 = vh x t1.
__attribute__((always_inline)) inline void ggxVisibleFrame(glm::vec3 vh, glm::vec3& t1, glm::vec3& t2) {
    float len2 = vh.x * vh.x + vh.y * vh.y;
    float inv = 1.0f / std::sqrt(len2 > 0.0f ? len2 : 1.0f);
    t1 = len2 > 0.0f ? glm::vec3(-vh.y * inv, vh.x * inv, 0.0f) : glm::vec3(1.0f, 0.0f, 0.0f);
    t2 = glm::cross(vh, t1);
}

/// A microfacet normal visible from direction wo (wo.z > 0), drawn with density
/// ggxVisibleNormalPdf (Heitz 2018: the hemisphere stretched to roughness 1, a point on its projected
/// disc, lifted and stretched back). Inline, branch-free: packet loops vectorise it.
__attribute__((always_inline)) inline glm::vec3 sampleGgxVisibleNormal(glm::vec3 wo, float alpha,
                                                                       glm::vec2 u) {
    // The view direction on the hemisphere of roughness 1.
    glm::vec3 v(alpha * wo.x, alpha * wo.y, wo.z);
    glm::vec3 vh = v * (1.0f / std::sqrt(glm::dot(v, v)));
    glm::vec3 t1, t2;
    ggxVisibleFrame(vh, t1, t2);
    // A uniform point on the disc the hemisphere projects to along vh, its t2 half squeezed by the
    // part of the disc that the hemisphere's lower side hides.
    float r = std::sqrt(u.x), s, c;
    sinCos2Pi(u.y, s, c);
    float p1 = r * c, p2 = r * s;
    float k = 0.5f * (1.0f + vh.z);
    float q = 1.0f - p1 * p1;
    p2 = (1.0f - k) * std::sqrt(q > 0.0f ? q : 0.0f) + k * p2;
    // Lifted onto the hemisphere, then stretched back to roughness alpha.
    float lift = 1.0f - p1 * p1 - p2 * p2;
    glm::vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(lift > 0.0f ? lift : 0.0f);
    glm::vec3 h(alpha * nh.x, alpha * nh.y, nh.z > 1e-7f ? nh.z : 1e-7f);
    return h * (1.0f / std::sqrt(glm::dot(h, h)));
}
/// Density (solid angle of h) of sampleGgxVisibleNormal: G1(wo) max(0, wo.h) D(h) / wo.z.
inline float ggxVisibleNormalPdf(glm::vec3 wo, glm::vec3 h, float alpha) {
    float oh = glm::dot(wo, h);
    return oh > 0.0f ? ggxG1(wo.z, alpha) * oh * ggxD(h.z, alpha) / wo.z : 0.0f;
}
/// Inverse of sampleGgxVisibleNormal: the u that draws the visible normal h from wo.
glm::vec2 invertGgxVisibleNormal(glm::vec3 wo, glm::vec3 h, float alpha);

/// Density (solid angle) of the mirror direction wi = reflect(-wo, h) of a visible normal drawn
/// from wo: ggxVisibleNormalPdf / (4 wo.h) = G1(wo) D(h) / (4 wo.z), h the half vector of wo and wi.
inline float ggxReflectionPdf(float cosO, float cosH, float alpha) {
    return cosO > 0.0f ? ggxG1(cosO, alpha) * ggxD(cosH, alpha) / (4.0f * cosO) : 0.0f;
}

} // namespace drt
