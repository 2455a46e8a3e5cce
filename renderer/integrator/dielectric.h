#pragma once
#include "renderer/integrator/shading.h"
#include "renderer/kernels/dielectric.h"
#include "renderer/kernels/offset.h"

namespace drt {

/// A dielectric hit of a path (its throughput and bounces in `st`; `split` its Dim::Split value; `off`
/// its origin offset):
/// the reflected or refracted child into `out`, or the environment past the depth limits. Scalar:
/// both twins call it per lane (few lanes hit glass).
/// A rough one (roughDielectric) draws its microfacet normal from `u`, its Dim::Gloss values.
inline void shadeDielectric(const ShadingContext& ctx, const Material& mat, glm::vec3 dir, float t,
                            glm::vec3 p, float off, glm::vec3 nf, glm::vec3 ngf, bool front,
                            const PathState& st, float split, glm::vec2 u, ShadeResult& out) {
    const ShadingSettings& rs = ctx.settings;
    float alpha = mat.glassRoughness * mat.glassRoughness;
    DielectricSplit d =
        mat.roughDielectric()
            ? roughDielectricSplit(st.weight, dir, t, nf, front, mat.ior, mat.absorption, alpha, split, u)
            : dielectricSplit(st.weight, dir, t, nf, front, mat.ior, mat.absorption, split);
    if (maxComponent(d.weight) < kMinWeight) return;
    int refractions = st.refractions + (d.reflect ? 0 : 1);
    // Past either depth limit the path ends in the environment along its new direction.
    if (st.depth + 1 > rs.maxDepth || refractions > rs.maxRefractionDepth) {
        glm::vec3 suns = mat.roughDielectric() ? glm::vec3(0.0f) : ctx.lightSelection.sunsAlong(d.dir);
        out.radiance += d.weight * (environmentRadiance(ctx.scene.environment, d.dir) + suns);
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
    out.childState.lobePdf = mat.roughDielectric() ? kRoughSpecular : 0.0f;
}

} // namespace drt
