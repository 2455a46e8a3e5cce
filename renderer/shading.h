#pragma once
#include <cmath>
#include <cstring>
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
    /// Russian roulette on reflection rays: a ray whose throughput (largest channel) is w < this is
    /// traced with probability w / this and then carries this throughput (unbiased ray-tree pruning,
    /// after Hall and Greenberg's adaptive tree depth). 0: every reflection ray is traced.
    float rouletteWeight = 0.1f;
};

/// What a path carries from hit to hit: its throughput, its sample key and bounce counts.
/// Trivially constructible (packets hold arrays of them); start() makes a camera ray's state.
struct PathState {
    glm::vec3 weight;
    SampleKey key;
    uint8_t depth;       // bounces so far (also the sample key's bounce)
    uint8_t refractions; // refractions so far
    float lobePdf;       // solid-angle pdf of the glossy lobe that chose this ray (0: none; for MIS)

    static PathState start(const SampleKey& key) {
        PathState s;
        s.restart(key);
        return s;
    }
    /// This state as start(key) makes it, field by field (into a packet's array: no temporary).
    void restart(const SampleKey& k) {
        weight = glm::vec3(1.0f);
        key = k;
        depth = refractions = 0;
        lobePdf = 0.0f;
    }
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

/// What shadePacket produces for a packet, in SoA over its lanes: the radiance added now, at most
/// one shadow ray per lane (from its light sample toward the hit) and at most one child ray
/// (reflection or refraction); the fields of a ray only where its flag is set.
struct PacketShade {
    alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize];
    alignas(64) int32_t shadow[kPacketSize];
    alignas(64) uint32_t shadowLight[kPacketSize];                 // the light the shadow ray starts on
    alignas(64) float sox[kPacketSize], soy[kPacketSize], soz[kPacketSize]; // shadow ray origin
    alignas(64) float sdx[kPacketSize], sdy[kPacketSize], sdz[kPacketSize]; // and direction (ends at kShadowTfar)
    alignas(64) float scr[kPacketSize], scg[kPacketSize], scb[kPacketSize]; // added when unblocked
    alignas(64) int32_t child[kPacketSize];
    RayType childType[kPacketSize];
    alignas(64) float cox[kPacketSize], coy[kPacketSize], coz[kPacketSize];
    alignas(64) float cdx[kPacketSize], cdy[kPacketSize], cdz[kPacketSize];
    PathState childState[kPacketSize];
};

constexpr float kShadowTfar = 0.9999f;

/// Lights chosen by power: the cumulative distribution over the scene's lights, and each light's
/// parameters laid out for the packet loops. Every kind is sampled as a rectangle (size 0: a point):
/// a distant light is a square at distance `far` beyond the shading point (its centre follows the
/// point) that subtends the sun's solid angle, with intensity irradiance * far^2.
struct LightSelection {
    struct Entry {
        float cx, cy, cz, ux, uy, uz, vx, vy, vz, nx, ny, nz; // centre, edges, unit normal
        float ir, ig, ib, pdf;                               // intensity, probability of choice
        float misArea;                                       // area reflection rays can hit (0: none)
        float follow;                                        // 1: centre is relative to the shading point
        float lambert;                                       // 1: cosine emitter (Rect); 0: spot ramp
        float spotScale, spotOffset;                         // emission = clamp(cos * scale + offset, 0, 1)^2
    };
    static constexpr int kEntryWords = 21;
    static_assert(sizeof(Entry) == kEntryWords * sizeof(float), "an Entry is its floats");
    static constexpr int kTabled = 16; // lights the word table holds
    std::vector<float> cdf; // cdf[i] = P(light <= i); last entry 1
    std::vector<Entry> lights;
    /// The lights' entries word by word (word w of light l at word[w][l]) when there are at most 16:
    /// a packet's lanes take their lights' parameters by one permute per word.
    struct Words {
        alignas(64) float word[kEntryWords][kTabled];
    };
    std::vector<Words> table; // one element when tabled, else empty (a vector keeps it 64-byte aligned)
    bool rectsOnly = true; // every light a rectangle (shading skips the distant and spot terms)
    /// The scene's lights, with the diameter of the scene's bounds over the whole shutter (it sizes
    /// distant lights; shutterDiameter when not given).
    explicit LightSelection(const Scene& scene);
    LightSelection(const Scene& scene, float diameter);
    /// The light that u in [0,1) picks (inverting the cdf).
    uint32_t pick(float u) const {
        uint32_t i = 0;
        while (i + 1 < cdf.size() && u >= cdf[i]) ++i;
        return i;
    }
};

/// Diameter of the bounds of every mesh at every motion time step.
float shutterDiameter(const Scene& scene);

/// A material as the packet loops read it, lane by lane without branches: its untextured
/// parameters and what it is. Lanes of a `special` one (textured, emitting or glass) are finished
/// one at a time. shadeMaterials gives one per material and, last, the record of a miss.
struct ShadeMaterial {
    float kd[3], ks[3], rf[3], phongN, glossN; // zero (phongN 1) unless a plain surface
    int32_t surface;                           // 0: a miss, 1: a plain surface, 2: a dielectric
    int32_t lit, reflects, glossy;             // plain surfaces: light sampling evaluates it, it reflects, with a lobe
    int32_t special;                           // textured, emitting or dielectric
};
std::vector<ShadeMaterial> shadeMaterials(const std::vector<Material>& materials);

/// Up to 32 ShadeMaterial records word by word (each of the 16 words' 32 values: two 16-lane
/// vectors), so that a packet's lanes look up their records with one two-register permute per word
/// (AVX-512) instead of a scalar copy per lane and word.
struct ShadeMaterialLanes {
    static constexpr int kMax = 32;
    alignas(64) uint32_t word[16][kMax]; // word w of record r: word[w][r] (the bits of the float or int)
    int count = 0;                       // records held; 0 when there are more than kMax
    explicit ShadeMaterialLanes(const std::vector<ShadeMaterial>& records);
};

/// Everything shading reads, shared by the packet scheduler and the naive renderer.
struct ShadingContext {
    const Scene& scene;
    const Sampler& sampler; // shading draws the dimensions its lanes need (Light, LightChoice, Gloss, Split)
    const ShadingSettings& settings;
    const LightSelection& lightSelection;
    float pixelSpread = 0.0f; // angle between neighbouring samples' camera rays (texture footprints)
    const ShadeMaterial* materials = nullptr; // shadeMaterials(scene.materials), for shadePacket (null: made per call)
    const ShadeMaterialLanes* materialLanes = nullptr; // the same records word by word (null: not used)
};

/// Shades the first n lanes of a traced packet (SoA loops over the lanes): radiance added now,
/// a shadow ray and a child ray per lane where they apply. Sample values are drawn for the whole
/// packet, one call per dimension, and only for the dimensions some lane needs.
/// `keys`: the states' sample keys in SoA when the caller has them (camera packets), else null.
void shadePacket(const ShadingContext& ctx, const RayHit16& rh, const PathState* states, int n, PacketShade& out,
                 const SampleLanes* keys = nullptr);

/// Shades one ray's closest hit (geomID != kInvalidId) or its miss: shadePacket on one lane, so
/// the naive renderer computes with the same formulas as the packet renderer.
void shade(const ShadingContext& ctx, const RayHit1& ray, const PathState& state, ShadeResult& out);

/// What a Phong/gloss material reflects of light arriving uniformly from every direction, seen at
/// cos(theta) = cosO off its normal: the direct-lighting BRDF integrated over the hemisphere
/// (n x n strata) plus the reflection ray's weight. Energy conservation means <= 1 per channel.
glm::vec3 materialAlbedo(const Material& material, float cosO, int n = 256);

/// Moves a surface point off its surface along unit normal n by a few ulps of its largest
/// coordinate, so that rays leaving it do not hit the surface again, near the origin or far from it.
/// Inline, plain integer and float arithmetic: packet loops vectorise it.
inline glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n) {
    constexpr float kOffsetUlps = 8.0f, kOffsetAbsolute = 1e-6f;
    // One ulp of the largest coordinate: its exponent, less the 23 mantissa bits (read off the bits).
    float ax = std::abs(p.x), ay = std::abs(p.y), az = std::abs(p.z);
    float m = ax > ay ? ax : ay;
    m = m > az ? m : az;
    int32_t bits;
    std::memcpy(&bits, &m, 4);
    // The exponent field less 23, in place (0 when that is below 1: the ulp of 0 or a tiny m).
    int32_t ub = (bits & 0x7f800000) - (23 << 23);
    ub = ub > 0 ? ub : 0;
    float ulp;
    std::memcpy(&ulp, &ub, 4);
    return p + n * (kOffsetUlps * ulp + kOffsetAbsolute);
}

} // namespace drt
