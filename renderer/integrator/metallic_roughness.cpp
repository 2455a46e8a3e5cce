#include "renderer/integrator/metallic_roughness.h"

#include "renderer/integrator/hit_result.h"
#include "renderer/kernels/ambient_occlusion.h"
#include "renderer/kernels/environment_light.h"
#include "renderer/kernels/light.h"
#include "renderer/kernels/pbr.h"

namespace drt {

namespace {

/// The environment's light sample: its diffuse part (the mixture of the environment's density and
/// the cosine lobe of environmentLane, no highlight lobe), the reflection rays see it themselves.
LightLane environmentSample(const LightSelection& L, const LaneHit& h, glm::vec3 dir, glm::vec3 weight,
                            const PbrSurface& s, glm::vec2 u) {
    const EnvironmentLight& env = *L.environment;
    const glm::vec3 none(0.0f);
    LightLane o;
    if (env.constant()) {
        glm::vec3 c = env.color();
        o = constantEnvironmentLane(c.x, c.y, c.z, h.p.x, h.p.y, h.p.z, h.off, h.nf.x, h.nf.y, h.nf.z,
                                    h.ngf.x, h.ngf.y, h.ngf.z, dir.x, dir.y, dir.z, weight.x, weight.y,
                                    weight.z, s.kd.x, s.kd.y, s.kd.z, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f,
                                    0.0f, L.environmentPdf, u.x, u.y);
    } else {
        o = environmentLane(env, h.p.x, h.p.y, h.p.z, h.off, h.nf.x, h.nf.y, h.nf.z, h.ngf.x, h.ngf.y,
                            h.ngf.z, dir.x, dir.y, dir.z, weight, s.kd, none, 1.0f, none, L.environmentPdf,
                            u.x, u.y, env.lobeFraction());
    }
    float k = pbrDiffuseShareToward(s, -dir, {o.dx, o.dy, o.dz});
    o.r *= k, o.g *= k, o.b *= k;
    return o;
}

/// The hit's AO rays (the packet stage's occlusionSurfaceLanes for one hit), the diffuse part's.
void occlusionRays(const ShadingContext& ctx, const LaneHit& h, glm::vec3 dir, const PathState& st,
                   const PbrSurface& s, ShadeResult& out) {
    const LightSelection& L = ctx.lightSelection;
    glm::vec2 ua = ctx.sampler.get2D(st.key, Dim::Ao);
    out.aoOrg = h.p + h.ngf * h.off;
    const int count = ctx.settings.aoSamples;
    for (int k = 0; k < count; ++k) {
        AoLane a = aoLane(*L.ambient, h.nf, h.ngf, dir, st.weight, s.kd, glm::vec3(0.0f),
                          aoPatternPoint(uint32_t(k), uint32_t(count), ua.x, ua.y), count);
        if (!a.ok) continue;
        glm::vec3 w(a.x, a.y, a.z);
        glm::vec3 c = glm::vec3(a.r, a.g, a.b) * pbrDiffuseShareToward(s, -dir, w);
        if (ctx.media) c *= mediaTransmittance(*ctx.media, out.aoOrg, w, ctx.settings.aoDistance);
        out.aoDir[out.aoCount] = w;
        out.aoContribution[out.aoCount++] = c;
    }
}

} // namespace

void shadeMetallicRoughness(const ShadingContext& ctx, const LaneHit& h, glm::vec3 dir, const PathState& st,
                            const SurfaceColors& col, ShadeResult& out) {
    const Material& mat = *h.mat;
    const PbrSurface s = pbrSurface(mat, col);
    const LightSelection& L = ctx.lightSelection;
    const bool lit = lightSampled(mat);
    // One light sample, chosen by power (the environment last).
    LightLane ll{};
    uint32_t li = 0;
    if (L.choices() > 0 && lit) {
        if (L.choices() > 1) li = L.pick(ctx.sampler.get1D(st.key, Dim::LightChoice));
        glm::vec2 u = ctx.sampler.get2D(st.key, Dim::Light);
        ll = li == L.environmentChoice
                 ? environmentSample(L, h, dir, st.weight, s, u)
                 : pbrLightLane(s, h.p, h.off, h.nf, h.ngf, dir, st.weight, L.lights[li], u.x, u.y);
        if (ctx.media && ll.ok) { // the media between the hit and its light sample
            float t = mediaTransmittance(*ctx.media, {ll.ox, ll.oy, ll.oz}, {ll.dx, ll.dy, ll.dz}, ll.tfar);
            ll.r *= t, ll.g *= t, ll.b *= t;
        }
    }
    if (L.ambient && ctx.settings.aoDistance > 0.0f && lit) occlusionRays(ctx, h, dir, st, s, out);
    // The continuation: a diffuse bounce where the path may take one more, or the specular reflection
    // (a lane with both follows one, by their throughputs on Dim::Split).
    const bool bounces = ctx.settings.diffuseBounces > 0 && maxComponent(s.kd) > 0.0f;
    glm::vec2 sg = mat.glossy() || bounces ? ctx.sampler.get2D(st.key, Dim::Gloss) : glm::vec2(0.0f);
    DiffuseLane dl{};
    float p = 0.0f;
    if (bounces && int(st.diffuse) < ctx.settings.diffuseBounces) {
        dl = diffuseLane(h.nf.x, h.nf.y, h.nf.z, h.ngf.x, h.ngf.y, h.ngf.z, dir.x, dir.y, dir.z, st.weight.x,
                         st.weight.y, st.weight.z, s.kd.x, s.kd.y, s.kd.z, 0.0f, 0.0f, 0.0f, sg.x, sg.y);
        float k = pbrDiffuseShareToward(s, -dir, {dl.x, dl.y, dl.z});
        dl.r *= k, dl.g *= k, dl.b *= k;
        glm::vec3 g =
            mat.reflects() ? st.weight * pbrReflectionEstimate(s, -glm::dot(h.nf, dir)) : glm::vec3(0.0f);
        p = dl.ok ? diffuseChoice({dl.r, dl.g, dl.b}, g) : 0.0f;
    }
    bool diffuse = p > 0.0f && (p >= 1.0f || ctx.sampler.get1D(st.key, Dim::Split) < p);
    float scale = diffuse ? 0.0f : (p > 0.0f ? 1.0f / (1.0f - p) : 1.0f);
    GlossLane gl{};
    if (mat.reflects() && scale > 0.0f) {
        PbrReflection r = samplePbrReflection(s, h.nf, h.ngf, -dir, sg);
        glm::vec3 w = st.weight * r.weight * scale;
        gl = {r.dir.x, r.dir.y, r.dir.z, w.x, w.y, w.z, r.pdf, 0};
        gl.ok = int32_t(r.ok && maxComponent(w) >= kMinWeight);
    }
    finishHit(ctx, h, st, li, ll, gl, diffuse, dl, p, out);
}

} // namespace drt
