#pragma once
#include <vector>

#include "volumes/volume.h"

#include "renderer/integrator/path.h"
#include "renderer/kernels/light.h"
#include "renderer/kernels/material.h"
#include "renderer/scene/scene.h"
#include "renderer/trace/packet.h"
#include "sampling/sampler.h"

namespace drt {

class Volume;

/// What shadePacket produces for a packet, in SoA over its lanes: the radiance added now, at most
/// one shadow ray per lane (from the hit toward its light sample) and at most one child ray
/// (reflection or refraction); the fields of a ray only where its flag is set.
struct PacketShade {
    alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize];
    alignas(64) int32_t shadow[kPacketSize];
    alignas(64) uint32_t shadowLight[kPacketSize]; // the light the shadow ray goes to
    alignas(64) float sox[kPacketSize], soy[kPacketSize], soz[kPacketSize]; // shadow ray origin (the hit)
    alignas(64) float sdx[kPacketSize], sdy[kPacketSize], sdz[kPacketSize]; // direction (to the light)
    alignas(64) float stf[kPacketSize]; // and end (kShadowTfar; +inf toward a distant light)
    alignas(64) float scr[kPacketSize], scg[kPacketSize], scb[kPacketSize]; // added when unblocked
    alignas(64) int32_t child[kPacketSize];
    RayType childType[kPacketSize];
    alignas(64) float cox[kPacketSize], coy[kPacketSize], coz[kPacketSize];
    alignas(64) float cdx[kPacketSize], cdy[kPacketSize], cdz[kPacketSize];
    PathState childState[kPacketSize];
    /// Ambient-occlusion rays (only with an AO distance): aoCount of them from the hit points
    /// (sox.. of their lane's shadow ray is not theirs: own origins), each ending at the distance.
    int aoCount = 0;
    alignas(64) float aox[kPacketSize * kMaxAoSamples], aoy[kPacketSize * kMaxAoSamples],
        aoz[kPacketSize * kMaxAoSamples];
    alignas(64) float aodx[kPacketSize * kMaxAoSamples], aody[kPacketSize * kMaxAoSamples],
        aodz[kPacketSize * kMaxAoSamples];
    alignas(64) float aor[kPacketSize * kMaxAoSamples], aog[kPacketSize * kMaxAoSamples],
        aob[kPacketSize * kMaxAoSamples];
    uint8_t aoLane[kPacketSize * kMaxAoSamples]; // the lane each came from
};

/// Everything shading reads, shared by the packet scheduler and the naive renderer.
struct ShadingContext {
    const Scene& scene;
    const Sampler& sampler; // shading draws the dimensions its lanes need (Light, LightChoice, Gloss, Split)
    const ShadingSettings& settings;
    const LightSelection& lightSelection;
    float pixelSpread = 0.0f; // angle between neighbouring samples' camera rays (texture footprints)
    const ShadeMaterial* materials =
        nullptr; // shadeMaterials(scene.materials), for shadePacket (null: made per call)
    const ShadeMaterialLanes* materialLanes = nullptr; // the same records word by word (null: not used)
    /// The media shadow rays cross (null: none, or volumes off): their light is attenuated by them.
    const std::vector<Volume>* media = nullptr;
};

/// The environment along dir, and the distant lights' suns (LightSelection::sunsAlong) for a ray that a
/// smooth specular bounce sent (`specular`: no light sample took the suns there).
inline glm::vec3 skyRadiance(const ShadingContext& ctx, glm::vec3 dir, bool specular) {
    glm::vec3 e = environmentRadiance(ctx.scene.environment, dir);
    if (specular && !ctx.lightSelection.suns.empty()) e += ctx.lightSelection.sunsAlong(dir);
    return e;
}

/// What a ray that left the scene along dir brings back: skyRadiance times its throughput, nothing for a
/// diffuse bounce's ray (the environment light sampled it there); the suns after a smooth specular
/// bounce, not after a glossy lobe (its light samples took them) or a rough dielectric (kRoughSpecular).
inline glm::vec3 missRadiance(const ShadingContext& ctx, const PathState& st, glm::vec3 dir) {
    if (st.viaDiffuse) return glm::vec3(0.0f);
    return st.weight * skyRadiance(ctx, dir, st.depth > 0 && st.lobePdf == 0.0f);
}

/// Shades the first n lanes of a traced packet (SoA loops over the lanes): radiance added now,
/// a shadow ray and a child ray per lane where they apply. Sample values are drawn for the whole
/// packet, one call per dimension, and only for the dimensions some lane needs.
/// `keys`: the states' sample keys in SoA when the caller has them (camera packets), else null.
void shadePacket(const ShadingContext& ctx, const RayHit16& rh, const PathState* states, int n,
                 PacketShade& out, const SampleLanes* keys = nullptr);

/// Shades one ray's closest hit (geomID != kInvalidId) or its miss: shadePacket on one lane, so
/// the naive renderer computes with the same formulas as the packet renderer.
void shade(const ShadingContext& ctx, const RayHit1& ray, const PathState& state, ShadeResult& out);

} // namespace drt
