#pragma once
#include <cmath>

#include <glm/glm.hpp>

#include "renderer/kernels/surface.h"
#include "renderer/scene/scene.h"
#include "sampling/microfacet.h"

namespace drt {

/// glTF's metallic-roughness BSDF (the glTF 2.0 specification, appendix B) as drt evaluates and
/// samples it: f = mix(dielectric, metal, metallic) with
/// - dielectric = fresnel_mix(diffuse = base / pi, specular = D V), reflectance f0d at normal
///   incidence and f90d at grazing (0.04 and 1, times KHR_materials_specular's factor);
/// - metal = the specular term D V with the base colour as its Schlick reflectance;
/// D the GGX distribution of alpha = roughness^2, V Smith's height-correlated visibility, both
/// Fresnel terms at the half vector. The diffuse part gives up only what the dielectric's Fresnel
/// takes (not the metal's). Surfaces of alpha below kMirrorAlpha reflect as mirrors.

/// One hit's metallic-roughness parameters (textures applied).
struct PbrSurface {
    glm::vec3 kd;    // (1 - metallic) base colour: the diffuse part's albedo
    glm::vec3 f0;    // specular reflectance at normal incidence: mix(f0d, base, metallic)
    glm::vec3 f90;   // and at grazing: mix(f90d, 1, metallic)
    float f0d, f90d; // the dielectric part's (what its diffuse gives up)
    float alpha;     // GGX roughness
    bool mirror() const { return alpha < kMirrorAlpha; }
};

/// The surface of a metallic-roughness material at a hit with colours col (texturedColors: col.diffuse
/// is (1 - metallic) base, col.reflect mix(f0d, base, metallic)).
inline PbrSurface pbrSurface(const Material& m, const SurfaceColors& col) {
    PbrSurface s;
    s.kd = col.diffuse;
    s.f0 = col.reflect;
    s.f0d = m.dielectricReflect;
    s.f90d = m.dielectricGrazing;
    s.f90 = glm::vec3((1.0f - m.metallic) * s.f90d + m.metallic);
    s.alpha = m.roughness * m.roughness;
    return s;
}

/// (1 - c)^5, c clamped to [0, 1]: Schlick's weight toward the grazing reflectance.
inline float schlickWeight(float c) {
    float m = 1.0f - (c < 0.0f ? 0.0f : (c > 1.0f ? 1.0f : c));
    float m2 = m * m;
    return m2 * m2 * m;
}

/// The specular Fresnel term at cos(view, half vector) voh.
inline glm::vec3 pbrFresnel(const PbrSurface& s, float voh) {
    return s.f0 + (s.f90 - s.f0) * schlickWeight(voh);
}

/// What the diffuse part keeps at voh: 1 - the dielectric's Fresnel.
inline float pbrDiffuseShare(const PbrSurface& s, float voh) {
    return 1.0f - (s.f0d + (s.f90d - s.f0d) * schlickWeight(voh));
}

/// The BRDF for unit view direction wo and light direction wi (both away from the surface) about the
/// shading normal n, its diffuse and specular parts apart (not times the cosine), and the density of
/// samplePbrReflection choosing wi (for MIS against light samples).
struct PbrEval {
    glm::vec3 diffuse{0.0f}, specular{0.0f};
    float specularPdf = 0.0f;
};

inline PbrEval evalPbr(const PbrSurface& s, glm::vec3 n, glm::vec3 wo, glm::vec3 wi) {
    PbrEval e;
    float cosO = glm::dot(n, wo), cosI = glm::dot(n, wi);
    if (!(cosO > 0.0f) || !(cosI > 0.0f)) return e;
    glm::vec3 h = wo + wi;
    float hl = glm::length(h);
    if (!(hl > 0.0f)) return e;
    h /= hl;
    float voh = glm::dot(wo, h);
    e.diffuse = s.kd * (kInvPi * pbrDiffuseShare(s, voh));
    if (s.mirror()) return e;
    float cosH = glm::dot(n, h);
    float d = ggxD(cosH, s.alpha);
    e.specular = pbrFresnel(s, voh) * (d * ggxVisibility(cosO, cosI, s.alpha));
    e.specularPdf = ggxReflectionPdf(cosO, cosH, s.alpha);
    return e;
}

/// The specular part's continuation ray: a visible microfacet normal (Heitz 2018) and the view's
/// mirror image in it, with its throughput f cos / pdf = F G2 / G1 and pdf (a mirror: the mirror
/// direction, weight F(cosO), pdf 0: no MIS). Directions below the shading or the geometric surface
/// are dropped (ok = false).
struct PbrReflection {
    glm::vec3 dir{0.0f}, weight{0.0f};
    float pdf = 0.0f;
    bool ok = false;
};

inline PbrReflection samplePbrReflection(const PbrSurface& s, glm::vec3 n, glm::vec3 g, glm::vec3 wo,
                                         glm::vec2 u) {
    PbrReflection r;
    float cosO = glm::dot(n, wo);
    if (!(cosO > 0.0f)) return r;
    if (s.mirror()) {
        r.dir = n * (2.0f * cosO) - wo;
        r.weight = pbrFresnel(s, cosO);
    } else {
        Frame f = Frame::aroundDirection(n);
        glm::vec3 o = f.toLocal(wo);
        glm::vec3 h = sampleGgxVisibleNormal(o, s.alpha, u);
        float voh = glm::dot(o, h);
        glm::vec3 i = h * (2.0f * voh) - o;
        if (!(i.z > 0.0f)) return r;
        r.dir = f.toWorld(i);
        r.weight = pbrFresnel(s, voh) * (ggxG2(o.z, i.z, s.alpha) / ggxG1(o.z, s.alpha));
        r.pdf = ggxReflectionPdf(o.z, h.z, s.alpha);
    }
    r.ok = glm::dot(r.dir, g) > 0.0f;
    return r;
}

/// The specular part's expected throughput for the view (its Fresnel at the normal's angle): what
/// a lane's choice between a diffuse bounce and the reflection weighs the reflection by.
inline glm::vec3 pbrReflectionEstimate(const PbrSurface& s, float cosO) {
    return pbrFresnel(s, cosO);
}

} // namespace drt
