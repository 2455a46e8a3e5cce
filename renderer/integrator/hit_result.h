#pragma once
#include "renderer/integrator/shading.h"
#include "renderer/kernels/bsdf.h"
#include "renderer/kernels/fate.h"
#include "renderer/kernels/surface.h"

/// One hit's rays into a ShadeResult, as the naive twin and the per-lane surfaces of the packet
/// stage (metallic-roughness) write them: the shadow ray, the reflection child and its fate, the
/// diffuse bounce.
namespace drt {

/// True when a lane's reflection ray goes through Russian roulette (its throughput is weak).
inline bool rouletted(const ShadingSettings& rs, const GlossLane& gl) {
    return gl.ok && throughput(gl.r, gl.g, gl.b) < rs.rouletteWeight;
}

enum class ReflectionFate { None, Environment, Traced };

/// fateLane for one lane's GlossLane, as a fate and its weight.
inline ReflectionFate reflectionFate(const ShadingSettings& rs, const PathState& st, const GlossLane& gl,
                                     float roulette, glm::vec3& weight) {
    FateLane f = fateLane(gl.ok, st.depth, rs.maxDepth, rs.rouletteWeight, gl.r, gl.g, gl.b, roulette);
    weight = glm::vec3(f.r, f.g, f.b);
    return f.environment ? ReflectionFate::Environment
                         : (f.traced ? ReflectionFate::Traced : ReflectionFate::None);
}

/// Writes a lane's shadow ray and its reflection child (or the environment past the depth limit).
inline void finishLane(const ShadingContext& ctx, const LaneHit& h, const PathState& st, uint32_t light,
                       const LightLane& ll, const GlossLane& gl, float roulette, ShadeResult& o) {
    if (ll.ok) {
        o.shadow = true;
        o.shadowLight = light;
        o.shadowOrg = {ll.ox, ll.oy, ll.oz};
        o.shadowDir = {ll.dx, ll.dy, ll.dz};
        o.shadowTfar = ll.tfar;
        o.shadowContribution = {ll.r, ll.g, ll.b};
    }
    glm::vec3 weight;
    ReflectionFate fate = reflectionFate(ctx.settings, st, gl, roulette, weight);
    if (fate == ReflectionFate::Environment)
        o.radiance += weight * skyRadiance(ctx, {gl.x, gl.y, gl.z}, gl.pdf == 0.0f);
    if (fate != ReflectionFate::Traced) return;
    o.child = true;
    o.childType = RayType::Reflection;
    o.childOrg = h.p + h.ngf * h.off;
    o.childDir = {gl.x, gl.y, gl.z};
    setChildState(o.childState, st, weight, gl.pdf);
}

/// The diffuse bounce's ray, its throughput divided by the probability of choosing it (Russian
/// roulette on a weak one, as for reflections).
inline void bounceDiffuse(const ShadingContext& ctx, const LaneHit& h, const PathState& st,
                          const DiffuseLane& dl, float k, ShadeResult& o) {
    glm::vec3 w = glm::vec3(dl.r, dl.g, dl.b) * k;
    const ShadingSettings& rs = ctx.settings;
    float roulette =
        throughput(w.x, w.y, w.z) < rs.rouletteWeight ? ctx.sampler.get1D(st.key, Dim::Roulette) : 0.0f;
    FateLane f = fateLane(1, st.depth, kMaxPathDepth, rs.rouletteWeight, w.x, w.y, w.z, roulette);
    if (!f.traced) return;
    o.child = true;
    o.childType = RayType::Diffuse;
    o.childOrg = h.p + h.ngf * h.off;
    o.childDir = {dl.x, dl.y, dl.z};
    setDiffuseChildState(o.childState, st, {f.r, f.g, f.b});
}

/// The end of a hit's shading: the reflection's roulette value where it is weak, its shadow ray and
/// reflection child (finishLane), and the diffuse bounce when the hit chose it (with probability p).
inline void finishHit(const ShadingContext& ctx, const LaneHit& h, const PathState& st, uint32_t light,
                      const LightLane& ll, const GlossLane& gl, bool diffuse, const DiffuseLane& dl, float p,
                      ShadeResult& out) {
    float roulette = rouletted(ctx.settings, gl) && st.depth + 1 <= ctx.settings.maxDepth
                         ? ctx.sampler.get1D(st.key, Dim::Roulette)
                         : 0.0f;
    finishLane(ctx, h, st, light, ll, gl, roulette, out);
    if (diffuse) bounceDiffuse(ctx, h, st, dl, 1.0f / p, out);
}

} // namespace drt
