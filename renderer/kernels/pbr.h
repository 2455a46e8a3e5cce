#pragma once
#include <cmath>

#include <glm/glm.hpp>

#include "renderer/kernels/light.h"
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
/// takes (not the metal's), or nothing for Material::additiveSpecular (Blender's Principled layering).
/// Surfaces of alpha below kMirrorAlpha reflect as mirrors.

/// One hit's metallic-roughness parameters (textures applied).
struct PbrSurface {
    glm::vec3 kd;    // (1 - metallic) base colour: the diffuse part's albedo
    glm::vec3 f0;    // specular reflectance at normal incidence: mix(f0d, base, metallic)
    float f90;       // and at grazing: mix(f90d, 1, metallic) (grey)
    float f0d, f90d; // the dielectric part's (what its diffuse gives up)
    float alpha;     // GGX roughness
    bool mirror() const { return alpha < kMirrorAlpha; }
};

/// The surface of a metallic-roughness material at a hit with colours col (texturedColors: col.diffuse
/// is (1 - metallic) base, col.reflect mix(f0d, base, metallic), and the hit's metallic and roughness).
inline PbrSurface pbrSurface(const Material& m, const SurfaceColors& col) {
    PbrSurface s;
    s.kd = col.diffuse;
    s.f0 = col.reflect;
    s.f90 = (1.0f - col.metallic) * m.dielectricGrazing + col.metallic;
    // What the diffuse gives up to the dielectric's Fresnel: nothing under an additive specular layer.
    float gives = m.additiveSpecular ? 0.0f : 1.0f;
    s.f0d = gives * m.dielectricReflect;
    s.f90d = gives * m.dielectricGrazing;
    s.alpha = col.roughness * col.roughness;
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
    return s.f0 + (glm::vec3(s.f90) - s.f0) * schlickWeight(voh);
}

/// What the diffuse part keeps at voh: 1 - the dielectric's Fresnel.
inline float pbrDiffuseShare(const PbrSurface& s, float voh) {
    return 1.0f - (s.f0d + (s.f90d - s.f0d) * schlickWeight(voh));
}

/// The BRDF for unit view direction wo and light direction wi (both away from the surface) about the
/// shading normal n, its diffuse and specular parts apart (not times the cosine), and the density of
/// samplePbrReflection choosing wi (for MIS against light samples). Branch-free: packet loops
/// vectorise it, the naive twin calls it once per ray.
struct PbrEval {
    glm::vec3 diffuse{0.0f}, specular{0.0f};
    float specularPdf = 0.0f;
};

__attribute__((always_inline)) inline PbrEval evalPbr(const PbrSurface& s, glm::vec3 n, glm::vec3 wo,
                                                      glm::vec3 wi) {
    float cosO = glm::dot(n, wo), cosI = glm::dot(n, wi);
    glm::vec3 h = wo + wi;
    float hl2 = glm::dot(h, h);
    h *= 1.0f / std::sqrt(hl2 > 0.0f ? hl2 : 1.0f);
    float voh = glm::dot(wo, h), cosH = glm::dot(n, h);
    bool valid = (cosO > 0.0f) & (cosI > 0.0f) & (hl2 > 0.0f);
    bool rough = valid & !s.mirror();
    // (the mirror's lanes and invalid ones compute with harmless values, then are selected away)
    float a = s.mirror() ? 1.0f : s.alpha;
    float co = cosO > 1e-7f ? cosO : 1e-7f, ci = cosI > 1e-7f ? cosI : 1e-7f;
    float d = ggxD(cosH, a);
    PbrEval e;
    e.diffuse = valid ? s.kd * (kInvPi * pbrDiffuseShare(s, voh)) : glm::vec3(0.0f);
    e.specular = rough ? pbrFresnel(s, voh) * (d * ggxVisibility(co, ci, a)) : glm::vec3(0.0f);
    e.specularPdf = rough ? ggxReflectionPdf(co, cosH, a) : 0.0f;
    return e;
}

/// The specular part's continuation ray: a visible microfacet normal (Heitz 2018) and the view's
/// mirror image in it, with its throughput f cos / pdf = F G2 / G1 and pdf (a mirror: the mirror
/// direction, weight F(cosO), pdf 0: no MIS). Directions below the shading or the geometric surface
/// are dropped (ok = false). Branch-free.
struct PbrReflection {
    glm::vec3 dir{0.0f}, weight{0.0f};
    float pdf = 0.0f;
    bool ok = false;
};

__attribute__((always_inline)) inline PbrReflection
samplePbrReflection(const PbrSurface& s, glm::vec3 n, glm::vec3 g, glm::vec3 wo, glm::vec2 u) {
    float cosO = glm::dot(n, wo);
    bool mirror = s.mirror();
    float a = mirror ? 1.0f : s.alpha;
    Frame f = Frame::aroundDirection(n);
    glm::vec3 o = f.toLocal(wo);
    o.z = o.z > 1e-7f ? o.z : 1e-7f;
    glm::vec3 h = sampleGgxVisibleNormal(o, a, u);
    float voh = glm::dot(o, h);
    glm::vec3 i = h * (2.0f * voh) - o;
    float iz = i.z > 1e-7f ? i.z : 1e-7f;
    PbrReflection r;
    r.dir = mirror ? n * (2.0f * cosO) - wo : f.toWorld(i);
    r.weight = mirror ? pbrFresnel(s, cosO) : pbrFresnel(s, voh) * (ggxG2(o.z, iz, a) / ggxG1(o.z, a));
    r.pdf = mirror ? 0.0f : ggxReflectionPdf(o.z, h.z, a);
    r.ok = (cosO > 0.0f) & (mirror | (i.z > 0.0f)) & (glm::dot(r.dir, g) > 0.0f);
    return r;
}

/// A lamp's light sample at a metallic-roughness hit (p, offset `off`, shading and geometric normals
/// n and g facing the ray dir, path throughput w): the BRDF's diffuse part and its specular part, the
/// latter weighted by the power heuristic against the reflection ray that could find the same point
/// (1 for lights rays cannot hit), times the light over its density, and the shadow ray toward it.
/// Rects: every light is a rectangle (lampPoint's). Branch-free: the packet loop vectorises it.
template <bool Rects = false>
__attribute__((always_inline)) inline LightLane
pbrLightLane(const PbrSurface& s, glm::vec3 p, float off, glm::vec3 n, glm::vec3 g, glm::vec3 dir,
             glm::vec3 w, const LightSelection::Entry& l, float su, float sv) {
    LampPoint y = lampPoint<Rects>(l, p.x, p.y, p.z, su, sv);
    glm::vec3 wi(y.wx, y.wy, y.wz);
    float cosX = glm::dot(n, wi), cosG = glm::dot(g, wi);
    PbrEval e = evalPbr(s, n, -dir, wi);
    float pLight = y.dist2 * l.pdf / (y.cosL * l.misArea); // solid angle (+inf: rays cannot hit it)
    float wLight = (l.misArea > 0.0f) & (e.specularPdf > 0.0f) ? powerHeuristic(pLight, e.specularPdf) : 1.0f;
    float k = y.far ? cosX * y.emit / l.pdf : cosX * y.emit / (y.dist2 * l.pdf);
    glm::vec3 c = w * (e.diffuse + e.specular * wLight) * glm::vec3(l.ir, l.ig, l.ib) * k;
    LightLane o;
    o.r = c.x, o.g = c.y, o.b = c.z;
    bool finite = (c.x - c.x == 0.0f) & (c.y - c.y == 0.0f) & (c.z - c.z == 0.0f);
    o.ok = int32_t((y.far | (y.dist2 > 0.0f)) & (cosX > 0.0f) & (y.emit > 0.0f) & (cosG > 0.0f) & finite &
                   ((c.x > 0.0f) | (c.y > 0.0f) | (c.z > 0.0f)));
    lampShadowRay(l, y, p.x, p.y, p.z, off, g.x, g.y, g.z, o);
    return o;
}

/// What the diffuse part keeps for light from (or a bounce toward) unit direction wi: 1 - the
/// dielectric's Fresnel at the half vector of wo and wi.
__attribute__((always_inline)) inline float pbrDiffuseShareToward(const PbrSurface& s, glm::vec3 wo,
                                                                  glm::vec3 wi) {
    glm::vec3 h = wo + wi;
    float hl2 = glm::dot(h, h);
    return pbrDiffuseShare(s, hl2 > 0.0f ? glm::dot(wo, h) / std::sqrt(hl2) : 1.0f);
}

/// The specular part's expected throughput for the view (its Fresnel at the normal's angle): what
/// a lane's choice between a diffuse bounce and the reflection weighs the reflection by.
inline glm::vec3 pbrReflectionEstimate(const PbrSurface& s, float cosO) {
    return pbrFresnel(s, cosO);
}

} // namespace drt
