#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/kernels/common.h"
#include "renderer/scene/scene.h"

namespace drt {

/// A material as the packet loops read it, lane by lane without branches: its untextured
/// parameters and what it is. Lanes of a `special` one (textured, emitting, glass or
/// metallic-roughness) are finished one at a time. shadeMaterials gives one per material and, last, the
/// record of a miss.
struct ShadeMaterial {
    float kd[3], ks[3], rf[3], phongN, glossN; // zero (phongN 1) unless a plain surface
    int32_t surface; // 0: a miss, 1: a plain surface, 2: a dielectric, 3: metallic-roughness (per lane)
    int32_t lit, reflects, glossy; // plain surfaces: light sampling evaluates it, it reflects, with a lobe
    int32_t special;               // textured, emitting or dielectric
};
std::vector<ShadeMaterial> shadeMaterials(const std::vector<Material>& materials);

/// The ShadeMaterial records word by word (word w of record r at column(w)[r], the bits of the float or
/// int), so that a packet's lanes look up their records with one two-register permute per word
/// (AVX-512, up to 32 records) or one gather per word (more), instead of a scalar copy per lane and word.
struct ShadeMaterialLanes {
    static constexpr int kPermuted = 32; // records a two-register permute reaches
    static constexpr int kWords = int(sizeof(ShadeMaterial) / 4);
    /// The word of each field (its offset in 4-byte words) and, for the floats, how many there are.
    static constexpr int kKd = int(offsetof(ShadeMaterial, kd) / 4), kFloatWords = 11;
    static constexpr int kSurface = int(offsetof(ShadeMaterial, surface) / 4);
    static constexpr int kLit = int(offsetof(ShadeMaterial, lit) / 4);
    static constexpr int kReflects = int(offsetof(ShadeMaterial, reflects) / 4);
    static constexpr int kGlossy = int(offsetof(ShadeMaterial, glossy) / 4);
    static constexpr int kSpecial = int(offsetof(ShadeMaterial, special) / 4);
    static_assert(kKd == 0 && kSurface == kFloatWords && kWords == 16, "the floats, then the five flags");
    std::vector<uint32_t> words; // kWords columns of `stride` words (zero past the records)
    size_t stride = 0;           // at least kPermuted, a whole number of 16 lanes
    int count = 0;               // records held
    const uint32_t* column(int w) const { return words.data() + size_t(w) * stride; }
    explicit ShadeMaterialLanes(const std::vector<ShadeMaterial>& records);
};

/// True when light sampling evaluates the material: diffuse, highlight or a glossy lobe.
inline bool lightSampled(const Material& m) {
    return maxComponent(m.diffuse) > 0.0f || maxComponent(m.specular) > 0.0f || m.glossy();
}

/// What a Phong/gloss material reflects of light arriving uniformly from every direction, seen at
/// cos(theta) = cosO off its normal: the direct-lighting BRDF integrated over the hemisphere
/// (n x n strata) plus the reflection ray's weight. Energy conservation means <= 1 per channel.
glm::vec3 materialAlbedo(const Material& material, float cosO, int n = 256);

} // namespace drt
