#include <type_traits>

#include "renderer/integrator/dielectric.h"
#include "renderer/integrator/hit_result.h"
#include "renderer/integrator/metallic_roughness.h"
#include "renderer/integrator/shading.h"
#include "renderer/kernels/ambient_occlusion.h"
#include "renderer/kernels/bsdf.h"
#include "renderer/kernels/environment_light.h"
#include "renderer/kernels/fate.h"
#include "renderer/kernels/light.h"
#include "renderer/kernels/offset.h"
#include "renderer/kernels/surface.h"

namespace drt {

namespace {

/// f(spec, gloss, rects) with each flag as a std::bool_constant: lightLane's variants picked per ray.
template <class F> LightLane lightLaneVariant(bool spec, bool gloss, bool rects, F&& f) {
    using Y = std::true_type;
    using N = std::false_type;
    if (rects) {
        if (spec) return gloss ? f(Y{}, Y{}, Y{}) : f(Y{}, N{}, Y{});
        return gloss ? f(N{}, Y{}, Y{}) : f(N{}, N{}, Y{});
    }
    if (spec) return gloss ? f(Y{}, Y{}, N{}) : f(Y{}, N{}, N{});
    return gloss ? f(N{}, Y{}, N{}) : f(N{}, N{}, N{});
}

/// The lamp li's sample for one ray: the packet stage's variant for it (no highlight term without ks,
/// no lobe without a glossy reflection, the rectangles' path when every light is one: the same
/// values).
LightLane lampLane(const LightSelection& L, uint32_t li, const LaneHit& h, glm::vec3 dir, const PathState& st,
                   const Material& mat, const SurfaceColors& col, glm::vec2 su) {
    bool spec = maxComponent(mat.specular) > 0.0f,
         gloss = mat.glossExponent > 0.0f && maxComponent(col.reflect) > 0.0f;
    return lightLaneVariant(spec, gloss, L.rectsOnly, [&](auto withSpec, auto withGloss, auto rects) {
        return lightLane<decltype(withSpec)::value, decltype(withGloss)::value, decltype(rects)::value>(
            h.p.x, h.p.y, h.p.z, h.off, h.nf.x, h.nf.y, h.nf.z, h.ngf.x, h.ngf.y, h.ngf.z, dir.x, dir.y,
            dir.z, st.weight.x, st.weight.y, st.weight.z, col.diffuse.x, col.diffuse.y, col.diffuse.z,
            mat.specular.x, mat.specular.y, mat.specular.z, mat.phongExponent, col.reflect.x, col.reflect.y,
            col.reflect.z, mat.glossExponent, L.lights[li], su.x, su.y);
    });
}

/// The probability that this hit follows a diffuse bounce (dl: the bounce) rather than its reflection
/// (the packet stage's chooseDiffuseBounces for one ray).
float diffuseProbability(const ShadingContext& ctx, const LaneHit& h, glm::vec3 dir, const PathState& st,
                         const SurfaceColors& col, glm::vec2 sg, DiffuseLane& dl) {
    dl = diffuseLane(h.nf.x, h.nf.y, h.nf.z, h.ngf.x, h.ngf.y, h.ngf.z, dir.x, dir.y, dir.z, st.weight.x,
                     st.weight.y, st.weight.z, col.diffuse.x, col.diffuse.y, col.diffuse.z, col.reflect.x,
                     col.reflect.y, col.reflect.z, sg.x, sg.y);
    if (!dl.ok || int(st.diffuse) >= ctx.settings.diffuseBounces) return 0.0f;
    float cosO = -glm::dot(h.nf, dir);
    bool reflects = maxComponent(col.reflect) > 0.0f;
    glm::vec3 g = reflects ? st.weight * glm::vec3(schlick(cosO, col.reflect.x), schlick(cosO, col.reflect.y),
                                                   schlick(cosO, col.reflect.z))
                           : glm::vec3(0.0f);
    return diffuseChoice({dl.r, dl.g, dl.b}, g);
}

} // namespace

void shade(const ShadingContext& ctx, const RayHit1& r, const PathState& st, ShadeResult& out) {
    glm::vec3 dir(r.dirX, r.dirY, r.dirZ);
    float t = r.tfar;
    out.radiance = glm::vec3(0.0f);
    out.shadow = false;
    out.child = false;
    out.aoCount = 0;
    const Scene& scene = ctx.scene;
    if (r.geomID == kInvalidId) {
        out.radiance = missRadiance(ctx, st, dir);
        return;
    }
    LaneHit h = gatherHit(scene, {r.orgX, r.orgY, r.orgZ}, dir, t, r.time, r.geomID, r.instID, r.primID, r.u,
                          r.v, {r.ngX, r.ngY, r.ngZ}, ctx.pixelSpread);
    const Material& mat = *h.mat;
    const Mesh& mesh = scene.meshes[r.geomID];
    Placement own;
    SurfaceColors col = mat.textured()
                            ? texturedColors(scene, ctx.pixelSpread, mesh, mat, r.primID, r.u, r.v,
                                             meshDistance(hitPlacement(scene, r.instID, r.time, own), t))
                            : untexturedColors(mat);
    if (h.front && maxComponent(col.emission) > 0.0f && !(st.viaDiffuse && mesh.light >= 0))
        out.radiance +=
            st.weight * col.emission * emitterWeight(ctx.lightSelection, mesh.light, st.lobePdf, dir, t);
    if (mat.dielectric) {
        bool rough = mat.roughDielectric();
        return shadeDielectric(ctx, mat, dir, t, h.p, h.off, h.nf, h.ngf, h.front, st,
                               ctx.sampler.get1D(st.key, Dim::Split),
                               rough ? ctx.sampler.get2D(st.key, Dim::Gloss) : glm::vec2(0.0f),
                               rough ? ctx.sampler.get1D(st.key, Dim::LightChoice) : 0.0f,
                               rough ? ctx.sampler.get2D(st.key, Dim::Light) : glm::vec2(0.0f), out);
    }
    if (mat.metallicRoughness) return shadeMetallicRoughness(ctx, h, dir, st, col, out);
    // The packet path's lane formulas, once; sample values only for what the material uses.
    LightLane ll{};
    uint32_t li = 0;
    const LightSelection& L = ctx.lightSelection;
    if (L.choices() > 0 && lightSampled(mat)) {
        if (L.choices() > 1) li = L.pick(ctx.sampler.get1D(st.key, Dim::LightChoice));
        glm::vec2 su = ctx.sampler.get2D(st.key, Dim::Light);
        if (li == L.environmentChoice && L.environment->constant()) {
            glm::vec3 c = L.environment->color();
            ll = constantEnvironmentLane(
                c.x, c.y, c.z, h.p.x, h.p.y, h.p.z, h.off, h.nf.x, h.nf.y, h.nf.z, h.ngf.x, h.ngf.y, h.ngf.z,
                dir.x, dir.y, dir.z, st.weight.x, st.weight.y, st.weight.z, col.diffuse.x, col.diffuse.y,
                col.diffuse.z, mat.specular.x, mat.specular.y, mat.specular.z, mat.phongExponent,
                col.reflect.x, col.reflect.y, col.reflect.z, L.environmentPdf, su.x, su.y);
        } else if (li == L.environmentChoice) {
            ll = environmentLane(*L.environment, h.p.x, h.p.y, h.p.z, h.off, h.nf.x, h.nf.y, h.nf.z, h.ngf.x,
                                 h.ngf.y, h.ngf.z, dir.x, dir.y, dir.z, st.weight, col.diffuse, mat.specular,
                                 mat.phongExponent, col.reflect, L.environmentPdf, su.x, su.y,
                                 L.environment->lobeFraction());
        } else {
            ll = lampLane(L, li, h, dir, st, mat, col, su);
        }
        if (ctx.media && ll.ok) { // the media between the hit and its light sample
            float tr = mediaTransmittance(*ctx.media, {ll.ox, ll.oy, ll.oz}, {ll.dx, ll.dy, ll.dz}, ll.tfar);
            ll.r *= tr, ll.g *= tr, ll.b *= tr;
        }
    }
    // Ambient occlusion: aoSamples short rays (the packet stage's occlusionSurfaceLanes for one ray).
    out.aoCount = 0;
    if (L.ambient && ctx.settings.aoDistance > 0.0f && lightSampled(mat)) {
        glm::vec2 ua = ctx.sampler.get2D(st.key, Dim::Ao);
        out.aoOrg = h.p + h.ngf * h.off;
        for (int k = 0; k < ctx.settings.aoSamples; ++k) {
            AoLane a = aoLane(*L.ambient, h.nf, h.ngf, dir, st.weight, col.diffuse, col.reflect,
                              aoPatternPoint(uint32_t(k), uint32_t(ctx.settings.aoSamples), ua.x, ua.y),
                              ctx.settings.aoSamples);
            if (!a.ok) continue;
            glm::vec3 c(a.r, a.g, a.b);
            if (ctx.media) // dimmed by the media along it
                c *= mediaTransmittance(*ctx.media, out.aoOrg, {a.x, a.y, a.z}, ctx.settings.aoDistance);
            out.aoDir[out.aoCount] = {a.x, a.y, a.z};
            out.aoContribution[out.aoCount++] = c;
        }
    }
    // A diffuse bounce where the path may take one more (the Gloss dimension's values: a lane
    // follows either it or its reflection).
    const bool bounces = ctx.settings.diffuseBounces > 0 && lightSampled(mat);
    glm::vec2 sg = (mat.reflects() && mat.glossExponent > 0.0f) || bounces
                       ? ctx.sampler.get2D(st.key, Dim::Gloss)
                       : glm::vec2(0.0f);
    DiffuseLane dl{};
    float p = bounces ? diffuseProbability(ctx, h, dir, st, col, sg, dl) : 0.0f;
    bool diffuse = p > 0.0f && (p >= 1.0f || ctx.sampler.get1D(st.key, Dim::Split) < p);
    float scale = diffuse ? 0.0f : (p > 0.0f ? 1.0f / (1.0f - p) : 1.0f);
    GlossLane gl{};
    if (mat.reflects()) {
        gl = glossLane(h.nf.x, h.nf.y, h.nf.z, h.ngf.x, h.ngf.y, h.ngf.z, dir.x, dir.y, dir.z, st.weight.x,
                       st.weight.y, st.weight.z, col.reflect.x, col.reflect.y, col.reflect.z,
                       mat.glossExponent, sg.x, sg.y);
        if (bounces) gl.r *= scale, gl.g *= scale, gl.b *= scale, gl.ok &= int32_t(scale > 0.0f);
    }
    finishHit(ctx, h, st, li, ll, gl, diffuse, dl, p, out);
}

} // namespace drt
