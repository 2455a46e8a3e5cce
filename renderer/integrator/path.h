#pragma once
#include <cstdint>

#include <glm/glm.hpp>

#include "renderer/trace/packet.h"
#include "sampling/sampler.h"

namespace drt {

/// The settings shading reads (RenderSettings extends them).
struct ShadingSettings {
    int maxDepth = 5;           // reflection/refraction bounces before the environment lookup
    int maxRefractionDepth = 3; // refractions before the environment lookup (paper 3.5)
    /// Russian roulette on reflection rays: a ray whose throughput (largest channel) is w < this is
    /// traced with probability w / this and then carries this throughput (unbiased ray-tree pruning,
    /// after Hall and Greenberg's adaptive tree depth). 0: every reflection ray is traced.
    float rouletteWeight = 0.1f;
    /// Diffuse interreflection: bounces of cosine-weighted diffuse rays a path may take (0: the
    /// paper's DRT, light only from the lamps and the environment). -1: the scene's
    /// ("render": {"diffuse_bounces"}); the renderer resolves it before shading.
    int diffuseBounces = -1;
    /// Ambient occlusion (the paper's conclusion): > 0 replaces the environment light by
    /// aoSamples short rays of this length from each diffuse hit, each unblocked one adding the
    /// environment's light from its direction (so occluders farther than it cast no shadow).
    float aoDistance = 0.0f;
    int aoSamples = 4;
};

/// The most ambient-occlusion rays a hit may take.
constexpr int kMaxAoSamples = 16;

/// The deepest a path goes (bounces of every kind: the sample key's bounce and PathState's depth).
constexpr int kMaxPathDepth = 250;

/// PathState::lobePdf of a rough dielectric's ray: no light sample took the lamps it finds (they count
/// whole), and it does not look for the distant lights' suns, whose small cones light samples find
/// and rough lobes only as fireflies (glass takes no light samples: its sun highlight is not built).
constexpr float kRoughSpecular = -1.0f;

/// What a path carries from hit to hit: its throughput, its sample key and bounce counts.
/// Trivially constructible (packets hold arrays of them); start() makes a camera ray's state.
struct PathState {
    glm::vec3 weight;
    SampleKey key;
    uint8_t depth;       // bounces so far (also the sample key's bounce)
    uint8_t refractions; // refractions so far
    uint8_t diffuse;     // diffuse bounces so far
    uint8_t viaDiffuse;  // 1: a diffuse bounce's ray (the lamps and environment it finds were light-sampled)
    float lobePdf;       // solid-angle pdf of the glossy lobe that chose this ray (for MIS; 0: none,
                         // a specular bounce or the camera; kRoughSpecular: a rough dielectric's)

    static PathState start(const SampleKey& key) {
        PathState s;
        s.restart(key);
        return s;
    }
    /// This state as start(key) makes it, field by field (into a packet's array: no temporary).
    void restart(const SampleKey& k) {
        weight = glm::vec3(1.0f);
        key = k;
        depth = refractions = diffuse = viaDiffuse = 0;
        lobePdf = 0.0f;
    }
};

/// The outcome of shading one hit: radiance added now, at most one shadow ray (from the hit
/// toward a light sample) and at most one child ray (reflection or refraction). shade() sets
/// radiance, shadow and child; the other fields only where their flag is set.
struct ShadeResult {
    glm::vec3 radiance;
    bool shadow;
    uint32_t shadowLight;           // index of the light the shadow ray goes to
    glm::vec3 shadowOrg, shadowDir; // from the hit toward the light
    float shadowTfar;               // where the ray ends (kShadowTfar, or +inf to a distant light)
    glm::vec3 shadowContribution;   // added when the shadow ray is unblocked
    int aoCount = 0;                // ambient-occlusion rays from the hit (ending at the AO distance)
    glm::vec3 aoOrg, aoDir[kMaxAoSamples], aoContribution[kMaxAoSamples];
    bool child;
    RayType childType;
    glm::vec3 childOrg, childDir;
    PathState childState;
};

/// Writes the state of a child ray into c: the parent's, one bounce deeper, with the child's
/// throughput (in place: a temporary built field by field and copied in wide moves stalls on
/// store forwarding).
inline void setChildState(PathState& c, const PathState& st, glm::vec3 weight, float lobePdf) {
    c = st;
    c.weight = weight;
    c.depth = uint8_t(st.depth + 1);
    c.key.bounce = st.depth + 1u;
    c.lobePdf = lobePdf;
    c.viaDiffuse = 0;
}

/// setChildState for a diffuse bounce's ray: one diffuse bounce more, no lobe for MIS.
inline void setDiffuseChildState(PathState& c, const PathState& st, glm::vec3 weight) {
    setChildState(c, st, weight, 0.0f);
    c.diffuse = uint8_t(st.diffuse + 1);
    c.viaDiffuse = 1;
}

} // namespace drt
