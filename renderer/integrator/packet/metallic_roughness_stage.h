#pragma once
#include "renderer/integrator/packet/bounce_stage.h"

namespace drt {

/// The packet shade stage's metallic-roughness lanes (glTF's model, renderer/kernels/pbr.h) in SoA:
/// their light samples (the lamps' by the lights' columns, as the plain surfaces', and the
/// environment's diffuse part), AO rays, diffuse bounces and GGX reflections, each a pass over the
/// packet's lanes (vectorised) whose results are kept for these lanes only. Runs after the plain
/// surfaces' passes (which write every lane); the same formulas and sample values as the naive
/// twin's shadeMetallicRoughness.
void shadeMetallicRoughnessLanes(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, int n,
                                 const SampleLanes& keys, const ShadeLanes& L, PacketShade& out);

/// The packet's AO rays from index `from` on dimmed by the media they cross (sixteen at a time).
void dimAoRays(const ShadingContext& ctx, int from, PacketShade& out);

} // namespace drt
