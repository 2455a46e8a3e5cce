#pragma once
#include "renderer/integrator/shading.h"
#include "renderer/kernels/dielectric.h"
#include "renderer/kernels/offset.h"

namespace drt {

/// Rough glass's light sample: seen from outside (`front`), for its reflection off the outside
/// (roughGlassReflection); seen from inside, for its refraction out of it (roughGlassTransmission, the
/// throughput after Beer's law over the t travelled inside). The lamp that `choice` picks (the
/// environment's choice takes none: its light comes by the rays), a point on it from `uv`, under the
/// power heuristic against the split's ray where rays can hit the lamp, dimmed by the media the
/// shadow ray crosses. Scalar, as shadeDielectric; both twins.
inline void lightRoughGlass(const ShadingContext& ctx, const Material& mat, glm::vec3 dir, float t,
                            glm::vec3 p, float off, glm::vec3 nf, glm::vec3 ngf, bool front,
                            const PathState& st, float choice, glm::vec2 uv, ShadeResult& out) {
    const LightSelection& S = ctx.lightSelection;
    if (S.lights.empty()) return;
    uint32_t li = S.pick(choice);
    if (li >= S.lights.size()) return;
    const LightSelection::Entry& l = S.lights[li];
    LampPoint y = lampPoint(l, p.x, p.y, p.z, uv.x, uv.y);
    glm::vec3 wi(y.wx, y.wy, y.wz);
    float alpha = mat.glassRoughness * mat.glassRoughness;
    RoughGlassLobe r = front ? roughGlassReflection(-dir, wi, nf, mat.ior, alpha)
                             : roughGlassTransmission(-dir, wi, nf, mat.ior, 1.0f, alpha);
    glm::vec3 side = front ? ngf : -ngf; // (the side the shadow ray leaves from)
    if (!(r.fCos > 0.0f) || !(y.emit > 0.0f) || !(glm::dot(side, wi) > 0.0f) || !(y.far || y.dist2 > 0.0f))
        return;
    float pLight = y.dist2 * l.pdf / (y.cosL * l.misArea); // (+inf: rays cannot hit it)
    float w = l.misArea > 0.0f ? powerHeuristic(pLight, r.pdf) : 1.0f;
    float k = y.far ? y.emit / l.pdf : y.emit / (y.dist2 * l.pdf);
    glm::vec3 weight = front ? st.weight : st.weight * glm::exp(-mat.absorption * t);
    glm::vec3 c = weight * glm::vec3(l.ir, l.ig, l.ib) * (r.fCos * w * k);
    LightLane ray;
    lampShadowRay(l, y, p.x, p.y, p.z, off, side.x, side.y, side.z, ray);
    if (ctx.media)
        c *= mediaTransmittance(*ctx.media, {ray.ox, ray.oy, ray.oz}, {ray.dx, ray.dy, ray.dz}, ray.tfar);
    if (!std::isfinite(c.x + c.y + c.z) || !(maxComponent(c) > 0.0f)) return;
    out.shadow = true;
    out.shadowLight = li;
    out.shadowOrg = {ray.ox, ray.oy, ray.oz};
    out.shadowDir = {ray.dx, ray.dy, ray.dz};
    out.shadowTfar = ray.tfar;
    out.shadowContribution = c;
}

/// A dielectric hit of a path (its throughput and bounces in `st`; `split` its Dim::Split value; `off`
/// its origin offset):
/// the reflected or refracted child into `out`, or the environment past the depth limits. Scalar:
/// both twins call it per lane (few lanes hit glass).
/// A rough one (roughDielectric) draws its microfacet normal from `u`, its Dim::Gloss values, and
/// takes a light sample (lightRoughGlass) from `choice` and `uv` (Dim::LightChoice, Dim::Light).
inline void shadeDielectric(const ShadingContext& ctx, const Material& mat, glm::vec3 dir, float t,
                            glm::vec3 p, float off, glm::vec3 nf, glm::vec3 ngf, bool front,
                            const PathState& st, float split, glm::vec2 u, float choice, glm::vec2 uv,
                            ShadeResult& out) {
    const ShadingSettings& rs = ctx.settings;
    float alpha = mat.glassRoughness * mat.glassRoughness;
    bool lit = mat.roughDielectric();
    if (lit) lightRoughGlass(ctx, mat, dir, t, p, off, nf, ngf, front, st, choice, uv, out);
    DielectricSplit d =
        mat.roughDielectric()
            ? roughDielectricSplit(st.weight, dir, t, nf, front, mat.ior, mat.absorption, alpha, split, u)
            : dielectricSplit(st.weight, dir, t, nf, front, mat.ior, mat.absorption, split);
    if (maxComponent(d.weight) < kMinWeight) return;
    int refractions = st.refractions + (d.reflect ? 0 : 1);
    // Past either depth limit the path ends in the environment along its new direction.
    if (st.depth + 1 > rs.maxDepth || refractions > rs.maxRefractionDepth) {
        out.radiance += d.weight * skyRadiance(ctx, d.dir, !mat.roughDielectric());
        return;
    }
    out.child = true;
    out.childType = d.reflect ? RayType::Reflection : RayType::Refraction;
    out.childOrg = p + (d.reflect ? ngf : -ngf) * off;
    out.childDir = d.dir;
    out.childState = st;
    out.childState.weight = d.weight;
    out.childState.depth = uint8_t(st.depth + 1);
    out.childState.refractions = uint8_t(refractions);
    out.childState.key.bounce = st.depth + 1u;
    // The reflection or refraction a light sample also took: its density, for the MIS weight of a lamp
    // it finds (a light sample takes the reflection off the outside and the refraction out).
    float pdf = 0.0f;
    if (lit && front && d.reflect) pdf = roughGlassReflection(-dir, d.dir, nf, mat.ior, alpha).pdf;
    if (lit && !front && !d.reflect) pdf = roughGlassTransmission(-dir, d.dir, nf, mat.ior, 1.0f, alpha).pdf;
    out.childState.lobePdf = !mat.roughDielectric() ? 0.0f : (pdf > 0.0f ? pdf : kRoughSpecular);
}

} // namespace drt
