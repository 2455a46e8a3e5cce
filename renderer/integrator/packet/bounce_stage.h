#pragma once
#include <cstdint>

#include "renderer/integrator/shading.h"
#include "renderer/kernels/material.h"
#include "renderer/kernels/surface.h"

/// The packet shade stage's lanes (shade_stage.cpp) and its passes for light from other surfaces
/// (bounce_stage.cpp): ambient occlusion and diffuse bounces.
namespace drt {

/// A packet's lanes as shading reads them: hit points, normals, throughput and material parameters
/// in SoA (16 lanes each), and what the lanes need (counts of lanes that are lit, reflect, ...).
struct ShadeLanes {
    LaneHit laneHits[kPacketSize]; // the hits of lanes shaded one by one (dielectric, metallic-roughness)
    SurfaceColors laneColors[kPacketSize]; // and the metallic-roughness lanes' colours
    alignas(64) float px[kPacketSize], py[kPacketSize], pz[kPacketSize];
    alignas(64) float off[kPacketSize]; // rays leaving the hit start this far off it (originOffset)
    alignas(64) float nx[kPacketSize], ny[kPacketSize], nz[kPacketSize];
    alignas(64) float gx[kPacketSize], gy[kPacketSize], gz[kPacketSize];
    alignas(64) float wR[kPacketSize], wG[kPacketSize], wB[kPacketSize];
    alignas(64) float kdR[kPacketSize], kdG[kPacketSize], kdB[kPacketSize];
    alignas(64) float ksR[kPacketSize], ksG[kPacketSize], ksB[kPacketSize];
    alignas(64) float rfR[kPacketSize], rfG[kPacketSize], rfB[kPacketSize];
    alignas(64) float phongN[kPacketSize], glossN[kPacketSize];
    alignas(64) int32_t depth[kPacketSize]; // bounces so far
    alignas(64) int32_t surface[kPacketSize];
    alignas(64) int32_t front[kPacketSize];
    const Material* mats[kPacketSize];
    alignas(64) int32_t matId[kPacketSize]; // the lane's ShadeMaterial (a miss: the last)
    int lit = 0, reflective = 0, glossy = 0, dielectric = 0, metallicRoughness = 0;
    bool anySpec = false, anyGloss = false; // some lane has a highlight / a glossy lobe
};

/// The plain surface lanes' ambient-occlusion rays (aoSamples each, by aoPatternPoint rotated by the
/// lane's Dim::Ao value), lane by lane, into out's AO rays.
void occlusionSurfaceLanes(const ShadingContext& ctx, const Ray16& ray, int n, const SampleLanes& keys,
                           const ShadeLanes& L, PacketShade& out);

/// The lanes' diffuse bounces (diffuse interreflection): which plain surface lanes bounce, their
/// rays' directions and throughputs, and the reflections' scale (a lane with both follows one of
/// them, by diffuseChoice on Dim::Split; the other is dropped, the chosen one divided by its
/// probability).
struct DiffuseBounces {
    alignas(64) float x[kPacketSize], y[kPacketSize], z[kPacketSize];
    alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize];
    alignas(64) float reflectScale[kPacketSize];
    uint32_t lanes = 0;
};

/// Chooses the lanes' diffuse bounces (gu, gv: their Dim::Gloss values).
void chooseDiffuseBounces(const ShadingContext& ctx, const Ray16& ray, const PathState* st, int n,
                          const SampleLanes& keys, const ShadeLanes& L, const float* gu, const float* gv,
                          DiffuseBounces& d);

/// The chosen diffuse bounces' rays (Russian roulette on weak ones, as for reflections), lane by lane.
void bounceDiffuseLanes(const ShadingContext& ctx, const PathState* st, const SampleLanes& keys,
                        const ShadeLanes& L, const DiffuseBounces& d, PacketShade& out);

/// A packet's reflection rays before their fates (SoA): direction, throughput, lobe density (for MIS)
/// and whether the lane reflects at all.
struct ReflectionLanes {
    alignas(64) float x[kPacketSize], y[kPacketSize], z[kPacketSize];
    alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize], pdf[kPacketSize];
    alignas(64) int32_t ok[kPacketSize];
};

/// The reflections' fates over all lanes (vectorised, no branch per lane; paper 3.3): a child ray, the
/// environment past the depth limit, or nothing (ended by Russian roulette), the traced and
/// environment lanes from bit masks. wholePacket: the children may be written over every lane (no
/// other lane's child to keep).
void reflectionFates(const ShadingContext& ctx, const PathState* st, int n, const SampleLanes& keys,
                     const ShadeLanes& L, const ReflectionLanes& lobe, bool wholePacket, PacketShade& out);

} // namespace drt
