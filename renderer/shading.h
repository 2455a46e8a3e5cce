#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "renderer/packet.h"
#include "renderer/scene.h"
#include "sampling/sampler.h"

namespace drt {

/// The settings shading reads (RenderSettings extends them).
struct ShadingSettings {
    int maxDepth = 5;                 // reflection/refraction bounces before the environment lookup
    int maxRefractionDepth = 3;       // refractions before the environment lookup (paper 3.5)
    float reflectProbability = 0.25f; // P of the dielectric reflect/refract split (paper 3.5)
};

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
    uint32_t shadowLight;           // index of the light the shadow ray starts on
    glm::vec3 shadowOrg, shadowDir; // the ray ends at t = kShadowTfar
    glm::vec3 shadowContribution;   // added when the shadow ray is unblocked
    bool child;
    RayType childType;
    glm::vec3 childOrg, childDir;
    PathState childState;
};

constexpr float kShadowTfar = 0.9999f;

/// The sample values one shading step draws, drawn before the call (a packet draws each
/// dimension for all its lanes in one call).
struct LaneSamples {
    glm::vec2 light;   // Dim::Light: the point on the light
    glm::vec2 gloss;   // Dim::Gloss: the Phong-lobe direction
    float lightChoice; // Dim::LightChoice: which light
    float split;       // Dim::Split: reflect or refract at a dielectric
};

/// Lights chosen by power: the cumulative distribution over the scene's lights.
struct LightSelection {
    std::vector<float> cdf; // cdf[i] = P(light <= i); last entry 1
    std::vector<float> pdf;
    explicit LightSelection(const std::vector<RectLight>& lights);
    /// The light that u in [0,1) picks (inverting the cdf).
    uint32_t pick(float u) const {
        uint32_t i = 0;
        while (i + 1 < cdf.size() && u >= cdf[i]) ++i;
        return i;
    }
};

/// Everything shading reads, shared by the packet scheduler and the naive renderer.
struct ShadingContext {
    const Scene& scene;
    const ShadingSettings& settings;
    const std::vector<glm::vec3>& lightEdges; // edgeU, edgeV of each light, computed once
    const LightSelection& lightSelection;
};

/// Draws the sample values shade() uses for one ray (the naive renderer's path).
LaneSamples drawLaneSamples(const Sampler& sampler, const SampleKey& key);

/// Shades a ray's closest hit (geomID != kInvalidId) or its miss; scalar code used by both
/// renderers so they produce the same image.
void shade(const ShadingContext& ctx, glm::vec3 dir, float time, float t, uint32_t geomID,
           uint32_t primID, float u, float v, const PathState& state, const LaneSamples& samples,
           ShadeResult& out);

/// Moves a surface point off its surface along unit normal n by a few ulps of its largest
/// coordinate, so that rays leaving it do not hit the surface again, near the origin or far from it.
glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n);

} // namespace drt
