#pragma once
#include "renderer/integrator/shading.h"
#include "renderer/kernels/surface.h"

namespace drt {

/// Shades one hit on a metallic-roughness surface (glTF's model, renderer/kernels/pbr.h) into
/// `out` (emission already added): one light sample (a lamp: diffuse and GGX specular, the
/// specular part weighted by MIS against the reflection ray; the environment: its diffuse part,
/// the reflection rays see it themselves), AO rays, and one continuation (the specular reflection by
/// its visible normals, or a diffuse bounce chosen by their throughputs). Scalar: the naive twin
/// calls it per ray, the packet stage per lane of such a surface, with the same sample values.
void shadeMetallicRoughness(const ShadingContext& ctx, const LaneHit& h, glm::vec3 dir, const PathState& st,
                            const SurfaceColors& col, ShadeResult& out);

} // namespace drt
