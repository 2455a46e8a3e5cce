#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/kernels/bsdf.h"
#include "renderer/kernels/common.h"
#include "renderer/kernels/offset.h"
#include "renderer/scene/scene.h"

namespace drt {

/// Lights chosen by power: the cumulative distribution over the scene's lights, and each light's
/// parameters laid out for the packet loops. Every kind is sampled as a rectangle (size 0: a point):
/// a distant light is a square at distance `far` beyond the shading point (its centre follows the
/// point) that subtends the sun's solid angle, with intensity irradiance * far^2.
struct LightSelection {
    struct Entry {
        float cx, cy, cz, ux, uy, uz, vx, vy, vz, nx, ny, nz; // centre, edges, unit normal
        float ir, ig, ib, pdf;                                // intensity, probability of choice
        float misArea;                                        // area reflection rays can hit (0: none)
        float follow;                                         // 1: centre is relative to the shading point
        float lambert;                                        // 1: cosine emitter (Rect); 0: spot ramp
        float spotScale, spotOffset; // emission = clamp(cos * scale + offset, 0, 1)^2
    };
    static constexpr int kEntryWords = 21;
    static_assert(sizeof(Entry) == kEntryWords * sizeof(float), "an Entry is its floats");
    static constexpr int kTabled = 16; // lanes of a packet, and the columns' granularity
    std::vector<float> cdf;            // cdf[i] = P(light <= i); last entry 1
    std::vector<Entry> lights;
    /// 16 lanes' entries as columns, one 16-lane array per field (lane i's value of a field at its
    /// column's [i]): what the permutes and gathers of `columns` make.
    struct Columns {
        alignas(64) float cx[kTabled], cy[kTabled], cz[kTabled], ux[kTabled], uy[kTabled], uz[kTabled];
        alignas(64) float vx[kTabled], vy[kTabled], vz[kTabled], nx[kTabled], ny[kTabled], nz[kTabled];
        alignas(64) float ir[kTabled], ig[kTabled], ib[kTabled], pdf[kTabled], misArea[kTabled];
        alignas(64) float follow[kTabled], lambert[kTabled], spotScale[kTabled], spotOffset[kTabled];
        /// The entry in lane i (the fields in Entry's order).
        Entry at(int i) const {
            return {cx[i], cy[i],  cz[i],      ux[i],     uy[i],      uz[i],        vx[i],
                    vy[i], vz[i],  nx[i],      ny[i],     nz[i],      ir[i],        ig[i],
                    ib[i], pdf[i], misArea[i], follow[i], lambert[i], spotScale[i], spotOffset[i]};
        }
        float (&field(int w))[kTabled] { return reinterpret_cast<float(*)[kTabled]>(this)[w]; }
        const float (&field(int w) const)[kTabled] {
            return reinterpret_cast<const float(*)[kTabled]>(this)[w];
        }
    };
    static_assert(sizeof(Columns) == kEntryWords * kTabled * sizeof(float), "a column per Entry field");
    /// Every light's entry as columns, one per field (light l's value of field w at column(w)[l]): a
    /// packet's lanes take their lights' parameters by one permute (up to 32 lights) or one gather
    /// per field (simd::lookUp16).
    std::vector<float> columns;
    size_t stride = 0; // floats per column (the light count rounded up to kTabled)
    const float* column(int w) const { return columns.data() + size_t(w) * stride; }
    bool rectsOnly = true; // every light a rectangle (shading skips the distant and spot terms)
    /// The scene's lights, with the diameter of the scene's bounds over the whole shutter (it sizes
    /// distant lights; shutterDiameter when not given).
    explicit LightSelection(const Scene& scene);
    LightSelection(const Scene& scene, float diameter);
    /// The light that u in [0,1) picks (inverting the cdf).
    uint32_t pick(float u) const {
        uint32_t i = 0;
        while (i + 1 < cdf.size() && u >= cdf[i])
            ++i;
        return i;
    }
};

/// Diameter of the bounds of every mesh at every motion time step.
float shutterDiameter(const Scene& scene);

/// A lane's direct-lighting sample (paper 3.2): the estimate and the shadow ray from the light
/// sample toward the hit. Inline, plain float arithmetic: the packet loop vectorises it, the naive
/// twin calls it once per ray.
struct LightLane {
    float ox, oy, oz, dx, dy, dz; // shadow ray origin (on the light) and direction (to the hit)
    float r, g, b;                // added when unblocked
    int32_t ok;
};

/// Spec = false: no lane has a highlight (ks = 0); Gloss = false: no lane has a glossy lobe; Rects =
/// true: every light is a rectangle (centre not following the hit, cosine emission). Each only skips
/// terms that are exactly zero or selects that go one way, so every variant gives the full one's values.
template <bool Spec = true, bool Gloss = true, bool Rects = false>
__attribute__((always_inline)) inline LightLane
lightLane(float px, float py, float pz, float nx, float ny, float nz, float gx, float gy, float gz, float dx,
          float dy, float dz, float wR, float wG, float wB, float kdR, float kdG, float kdB, float ksR,
          float ksG, float ksB, float phongN, float rfR, float rfG, float rfB, float glossN,
          const LightSelection::Entry& l, float su, float sv) {
    float sx = su - 0.5f, sy = sv - 0.5f; // sampleCenteredSquare
    float yx, yy, yz;
    if constexpr (Rects) {
        yx = l.cx + l.ux * sx + l.vx * sy, yy = l.cy + l.uy * sx + l.vy * sy;
        yz = l.cz + l.uz * sx + l.vz * sy;
    } else {
        yx = l.cx + l.follow * px + l.ux * sx + l.vx * sy, yy = l.cy + l.follow * py + l.uy * sx + l.vy * sy,
        yz = l.cz + l.follow * pz + l.uz * sx + l.vz * sy;
    }
    float tx = yx - px, ty = yy - py, tz = yz - pz;
    float dist2 = tx * tx + ty * ty + tz * tz;
    float inv = 1.0f / std::sqrt(dist2);
    float wx = tx * inv, wy = ty * inv, wz = tz * inv;
    float cosX = nx * wx + ny * wy + nz * wz;
    float cosL = -(l.nx * wx + l.ny * wy + l.nz * wz);
    float cosG = gx * wx + gy * wy + gz * wz;
    float ndotd = nx * dx + ny * dy + nz * dz;
    Rgb f = surfaceBrdf<Spec>(cosX, ndotd, wx * dx + wy * dy + wz * dz, kdR, kdG, kdB, ksR, ksG, ksB, phongN,
                              rfR, rfG, rfB);
    // L = f Le cosX cosL / r^2 * area / pdf-of-light-choice, with Le * area = intensity; a point
    // light's emission follows its spot ramp instead of cosL (1 for an isotropic one).
    float emit = cosL;
    if constexpr (!Rects) {
        float ramp = cosL * l.spotScale + l.spotOffset;
        ramp = ramp < 0.0f ? 0.0f : (ramp > 1.0f ? 1.0f : ramp);
        emit = l.lambert > 0.0f ? cosL : ramp * ramp;
    }
    float k = cosX * emit / (dist2 * l.pdf);
    // The glossy lobe seen through the light sample, F p_lobe / cosX, weighted against the reflection
    // ray that could have found the same point (power heuristic; 1 where rays cannot hit the light).
    float cosO = -ndotd;
    float g = 0.0f;
    if constexpr (Gloss) {
        bool glossy = (glossN > 0.0f) & ((rfR > 0.0f) | (rfG > 0.0f) | (rfB > 0.0f));
        float mx = dx - 2.0f * ndotd * nx, my = dy - 2.0f * ndotd * ny, mz = dz - 2.0f * ndotd * nz;
        float pLobe = glossy ? foldedLobePdf(wx, wy, wz, mx, my, mz, gx, gy, gz, glossN) : 0.0f;
        float pLight = dist2 * l.pdf / (cosL * l.misArea); // solid angle; +inf for a light rays cannot hit
        float wLight = l.misArea > 0.0f ? powerHeuristic(pLight, pLobe) : 1.0f;
        g = (glossy & (cosX > 0.0f)) ? pLobe / cosX * wLight : 0.0f;
    }
    LightLane o;
    o.r = wR * (f.r + schlick(cosO, rfR) * g) * l.ir * k;
    o.g = wG * (f.g + schlick(cosO, rfG) * g) * l.ig * k;
    o.b = wB * (f.b + schlick(cosO, rfB) * g) * l.ib * k;
    o.ok = (dist2 > 0.0f) & (cosX > 0.0f) & (emit > 0.0f) & (cosG > 0.0f) &
           ((o.r > 0.0f) | (o.g > 0.0f) | (o.b > 0.0f));
    glm::vec3 so = offsetRayOrigin({yx, yy, yz}, {l.nx, l.ny, l.nz});
    glm::vec3 se = offsetRayOrigin({px, py, pz}, {gx, gy, gz});
    o.ox = so.x;
    o.oy = so.y;
    o.oz = so.z;
    o.dx = se.x - so.x;
    o.dy = se.y - so.y;
    o.dz = se.z - so.z;
    return o;
}

/// The light a choice sample u picks (inverting the cdf).
inline uint32_t pickLight(const LightSelection& L, float u) {
    uint32_t li = 0;
    for (size_t j = 0; j + 1 < L.cdf.size(); ++j)
        li += u >= L.cdf[j] ? 1u : 0u;
    return li;
}

/// pickLight over a packet's lanes into `light` (zeroed by the caller), the cdf's entries in the
/// outer loop so that the lane loop vectorises.
inline void pickLights(const LightSelection& L, const float* u, int n, uint32_t* light) {
    for (size_t j = 0; j + 1 < L.cdf.size(); ++j) {
        float c = L.cdf[j];
        for (int i = 0; i < n; ++i)
            light[i] += u[i] >= c ? 1u : 0u;
    }
}

/// MIS weight of emission that a glossy reflection ray found on light `light`'s quad, `t` along
/// direction dir from a path whose lobe had density lobePdf: the power heuristic of the lobe's density
/// against the light sample's for the same point (1 for any other ray).
inline float emitterWeight(const LightSelection& lights, int light, float lobePdf, glm::vec3 dir, float t) {
    if (light < 0 || !(lobePdf > 0.0f)) return 1.0f;
    const LightSelection::Entry& l = lights.lights[size_t(light)];
    float cosL = -(l.nx * dir.x + l.ny * dir.y + l.nz * dir.z);
    if (!(cosL > 0.0f) || !(l.misArea > 0.0f)) return 1.0f;
    return powerHeuristic(lobePdf, t * t * l.pdf / (cosL * l.misArea));
}

} // namespace drt
