#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "renderer/packet.h"
#include "renderer/renderer.h"

namespace drt {

/// What a path carries from hit to hit: its throughput, its sample key and bounce counts.
/// Trivially constructible (packets hold arrays of them); start() makes a camera ray's state.
struct PathState {
    glm::vec3 weight;
    SampleKey key;
    uint8_t depth;       // bounces so far (also the sample key's bounce)
    uint8_t refractions; // refractions so far

    static PathState start(const SampleKey& key) { return {glm::vec3(1.0f), key, 0, 0}; }
};

/// The outcome of shading one hit: radiance added now, at most one shadow ray (from the light
/// sample toward the hit) and at most one child ray (reflection or refraction). shade() sets
/// radiance, shadow and child; the other fields only where their flag is set.
struct ShadeResult {
    glm::vec3 radiance;
    bool shadow;
    glm::vec3 shadowOrg, shadowDir; // the ray ends at t = kShadowTfar
    glm::vec3 shadowContribution;   // added when the shadow ray is unblocked
    bool child;
    RayType childType;
    glm::vec3 childOrg, childDir;
    PathState childState;
};

constexpr float kShadowTfar = 0.9999f;

/// Everything shading reads, shared by the packet scheduler and the naive renderer.
struct ShadingContext {
    const Scene& scene;
    const Sampler& sampler;
    const RenderSettings& settings;
    const std::vector<glm::vec3>& lightEdges; // edgeU, edgeV of each light, computed once
};

/// Shades a ray's closest hit (geomID != kInvalidId) or its miss; scalar code used by both
/// renderers so they produce the same image.
void shade(const ShadingContext& ctx, glm::vec3 dir, float time, float t, uint32_t geomID,
           uint32_t primID, float u, float v, const PathState& state, ShadeResult& out);

/// Moves a surface point off its surface along unit normal n by a few ulps of its largest
/// coordinate, so that rays leaving it do not hit the surface again, near the origin or far from it.
glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n);

} // namespace drt
