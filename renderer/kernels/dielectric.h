#pragma once
#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "sampling/microfacet.h"
#include "sampling/warps.h"

namespace drt {

/// What a dielectric hit does to its path (paper 3.5): the ray's new direction, whether it reflects,
/// and its throughput after Beer's law inside and the probabilistic reflect/refract split.
struct DielectricSplit {
    glm::vec3 weight, dir;
    bool reflect;
};

/// The dielectric's split for a ray along unit `dir` that travelled t to the hit, with shading normal
/// nf facing it (`front`: it arrives from outside): total internal reflection reflects with
/// probability 1; otherwise it reflects when split < R, the Fresnel reflectance, and refracts
/// otherwise, each with weight 1 (R / R, (1 - R) / (1 - R)). The paper's constant probability
/// (0.25, weights R / P and (1 - R) / (1 - P)) adds noise wherever R is far from it: an ior-1 slab,
/// which should be invisible, came out 12.6% noisier at 64 spp. Scalar: few lanes take it.
inline DielectricSplit dielectricSplit(glm::vec3 weight, glm::vec3 dir, float t, glm::vec3 nf, bool front,
                                       float ior, glm::vec3 absorption, float split) {
    // Beer's law over the distance travelled inside (the ray is leaving through a back face).
    if (!front) weight *= glm::exp(-absorption * t);
    float eta = front ? 1.0f / ior : ior;
    float cosI = std::clamp(-glm::dot(dir, nf), 0.0f, 1.0f);
    glm::vec3 refr;
    bool canRefract = refractDirection(dir, nf, eta, refr);
    // Fresnel's reflectance (exact: an interface of matched indices reflects nothing at any angle,
    // where Schlick's reflects up to 1 at grazing angles).
    float R = canRefract ? fresnelDielectric(cosI, std::clamp(-glm::dot(refr, nf), 0.0f, 1.0f), eta) : 1.0f;
    // Total internal reflection (R = 1) reflects with probability 1.
    bool reflectRay = !canRefract || split < R;
    return {weight, reflectRay ? reflectDirection(dir, nf) : refr, reflectRay};
}

/// A rough dielectric's split (glTF's KHR_materials_transmission with roughness; Walter et al. 2007):
/// a microfacet normal m visible from the ray, drawn from GGX of roughness `alpha` (u, Heitz 2018),
/// Fresnel's reflectance at m choosing between the reflection and the refraction about m with
/// weight 1 each, times Smith's G1 of the new direction (the shadowing the visible-normal sample
/// leaves out; single scattering: light the microsurface would scatter again is lost). A new
/// direction on the wrong side of the surface (possible at grazing angles) ends the path (weight 0).
inline DielectricSplit roughDielectricSplit(glm::vec3 weight, glm::vec3 dir, float t, glm::vec3 nf,
                                            bool front, float ior, glm::vec3 absorption, float alpha,
                                            float split, glm::vec2 u) {
    if (!front) weight *= glm::exp(-absorption * t);
    float eta = front ? 1.0f / ior : ior;
    Frame f = Frame::aroundDirection(nf);
    glm::vec3 wo = f.toLocal(-dir);
    wo.z = std::max(wo.z, 1e-6f);
    glm::vec3 m = f.toWorld(sampleGgxVisibleNormal(glm::normalize(wo), alpha, u));
    float cosI = std::clamp(-glm::dot(dir, m), 0.0f, 1.0f);
    glm::vec3 refr;
    bool canRefract = refractDirection(dir, m, eta, refr);
    float R = canRefract ? fresnelDielectric(cosI, std::clamp(-glm::dot(refr, m), 0.0f, 1.0f), eta) : 1.0f;
    bool reflectRay = !canRefract || split < R;
    glm::vec3 out = reflectRay ? reflectDirection(dir, m) : refr;
    float cosOut = glm::dot(out, nf);
    bool wrongSide = reflectRay ? !(cosOut > 0.0f) : !(cosOut < 0.0f);
    return {wrongSide ? glm::vec3(0.0f) : weight * ggxG1(std::abs(cosOut), alpha), out, reflectRay};
}

/// What rough glass sends toward a light sample's direction: f cos, and the density with which the
/// split's ray takes that direction (for MIS with the light sample).
struct RoughGlassLobe {
    float fCos = 0.0f, pdf = 0.0f;
};

/// Rough glass's reflection off its outside toward wi for the view wo (unit, away from the surface
/// about the facing normal nf), as roughDielectricSplit realises it: f cos(wi) = R D G1(wo) G1(wi) /
/// (4 cos(wo)) (R Fresnel's reflectance entering at the half vector), and the density with which the
/// split's reflection ray takes wi, R G1(wo) D / (4 cos(wo)). Zero below.

inline RoughGlassLobe roughGlassReflection(glm::vec3 wo, glm::vec3 wi, glm::vec3 nf, float ior, float alpha) {
    float cosO = glm::dot(nf, wo), cosI = glm::dot(nf, wi);
    glm::vec3 h = wo + wi;
    float len = glm::length(h);
    if (!(cosO > 0.0f) || !(cosI > 0.0f) || !(len > 0.0f)) return {};
    h *= 1.0f / len;
    float voh = std::clamp(glm::dot(wo, h), 0.0f, 1.0f);
    float eta = 1.0f / ior, sin2T = eta * eta * (1.0f - voh * voh);
    float R = sin2T >= 1.0f ? 1.0f : fresnelDielectric(voh, std::sqrt(1.0f - sin2T), eta);
    float co = std::max(cosO, 1e-6f); // (as the split clamps it)
    float pdf = R * ggxReflectionPdf(co, glm::dot(nf, h), alpha);
    return {pdf * ggxG1(cosI, alpha), pdf};
}

/// Rough glass's refraction from wo on the facing normal nf's side (index etaO) to wi across the
/// surface (index etaI), as roughDielectricSplit realises it (Walter et al. 2007): the microfacet
/// normal is the generalised half vector m = normalize(etaO wo + etaI wi), and the split's density of
/// wi is (1 - R) times the visible normal's density G1(wo) (wo.m) D(m) / cos(wo) times the refraction's
/// Jacobian etaI^2 |wi.m| / (etaO wo.m + etaI wi.m)^2; its weight G1(wi) makes f cos = pdf G1(wi) (no
/// etaI^2 / etaO^2 radiance scaling: the split's weight has none). Zero for wi on nf's side and for
/// directions the microfacet normal cannot refract into.
inline RoughGlassLobe roughGlassTransmission(glm::vec3 wo, glm::vec3 wi, glm::vec3 nf, float etaO, float etaI,
                                             float alpha) {
    float cosO = glm::dot(nf, wo), cosI = glm::dot(nf, wi);
    if (!(cosO > 0.0f) || !(cosI < 0.0f) || etaO == etaI) return {};
    glm::vec3 m = etaO * wo + etaI * wi;
    float len = glm::length(m);
    if (!(len > 0.0f)) return {};
    m *= 1.0f / len;
    if (glm::dot(m, nf) < 0.0f) m = -m;
    float om = glm::dot(wo, m), im = glm::dot(wi, m);
    if (!(om > 0.0f) || !(im < 0.0f)) return {};
    float eta = etaO / etaI, sin2T = eta * eta * (1.0f - om * om);
    if (sin2T >= 1.0f) return {};
    float R = fresnelDielectric(om, std::sqrt(1.0f - sin2T), eta);
    float co = std::max(cosO, 1e-6f); // (as the split clamps it)
    float denom = etaO * om + etaI * im;
    float pdf = (1.0f - R) * ggxG1(co, alpha) * om * ggxD(glm::dot(nf, m), alpha) / co * etaI * etaI * (-im) /
                (denom * denom);
    if (!std::isfinite(pdf)) return {};
    return {pdf * ggxG1(-cosI, alpha), pdf};
}

} // namespace drt
