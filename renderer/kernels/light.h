#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/kernels/bsdf.h"
#include "renderer/kernels/common.h"
#include "renderer/kernels/offset.h"
#include "renderer/scene/scene.h"

namespace drt {

class EnvironmentLight;

/// Lights chosen by power: the cumulative distribution over the scene's lights, and each light's
/// parameters laid out for the packet loops. Rectangles, points and spots are sampled as
/// rectangles (size 0: a point); a distant light is a cone of directions (its frame in u, v and
/// -n, half-angle acos(1 - versMax)) with its irradiance, never a far square: nothing about it
/// depends on the scene's size.
struct LightSelection {
    struct Entry {
        float cx, cy, cz, ux, uy, uz, vx, vy, vz, nx, ny, nz; // centre, edges, unit normal
        float ir, ig, ib, pdf;                                // intensity, probability of choice
        float misArea;                                        // area reflection rays can hit (0: none)
        float distant;                                        // 1: a cone of directions (a sun)
        float lambert;                                        // 1: cosine emitter (Rect); 0: spot ramp
        float spotScale, spotOffset; // emission = clamp(cos * scale + offset, 0, 1)^2
        float versMax;               // distant: 1 - cos of the cone's half-angle
    };
    static constexpr int kEntryWords = 22;
    static_assert(sizeof(Entry) == kEntryWords * sizeof(float), "an Entry is its floats");
    static constexpr int kTabled = 16; // lanes of a packet, and the columns' granularity
    std::vector<float> cdf;            // cdf[i] = P(light <= i); last entry 1
    /// guide[b]: how many entries of the cdf but the last are at most b / guide.size() (a power of
    /// two, at least 4 buckets per choice): where pick's search for a u of bucket b starts.
    std::vector<uint32_t> guide;
    /// The most steps pick's search takes from any bucket's start (bucket b's u end at or before
    /// guide[b + 1]): pickLights' fixed number of branch-free steps.
    uint32_t guideSteps = 0;
    std::vector<Entry> lights;
    /// 16 lanes' entries as columns, one 16-lane array per field (lane i's value of a field at its
    /// column's [i]): what the permutes and gathers of `columns` make.
    struct Columns {
        alignas(64) float cx[kTabled], cy[kTabled], cz[kTabled], ux[kTabled], uy[kTabled], uz[kTabled];
        alignas(64) float vx[kTabled], vy[kTabled], vz[kTabled], nx[kTabled], ny[kTabled], nz[kTabled];
        alignas(64) float ir[kTabled], ig[kTabled], ib[kTabled], pdf[kTabled], misArea[kTabled];
        alignas(64) float distant[kTabled], lambert[kTabled], spotScale[kTabled], spotOffset[kTabled];
        alignas(64) float versMax[kTabled];
        /// The entry in lane i (the fields in Entry's order).
        Entry at(int i) const {
            return {cx[i],      cy[i],      cz[i],      ux[i],        uy[i],         uz[i],     vx[i], vy[i],
                    vz[i],      nx[i],      ny[i],      nz[i],        ir[i],         ig[i],     ib[i], pdf[i],
                    misArea[i], distant[i], lambert[i], spotScale[i], spotOffset[i], versMax[i]};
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
    /// The environment when it lights the scene (null: it does not): the choice after the lamps,
    /// `environmentChoice` = lights.size(), with probability environmentPdf.
    const EnvironmentLight* environment = nullptr;
    uint32_t environmentChoice = ~0u;
    float environmentPdf = 0.0f;
    /// The environment that ambient-occlusion rays carry (AO replaces its light: then null above).
    const EnvironmentLight* ambient = nullptr;
    /// The distant lights as a ray that leaves the scene sees them: the cone's axis toward the light,
    /// the cosine of its half-angle and its radiance.
    struct Sun {
        glm::vec3 toward;
        float cosMax;
        glm::vec3 radiance;
    };
    std::vector<Sun> suns;
    /// Lights a choice can pick: the lamps and the environment.
    size_t choices() const { return cdf.size(); }
    /// The radiance of the distant lights along dir. Rays from a smooth specular bounce (a mirror,
    /// smooth glass: no light sample took these lights there) add it where they leave the scene; a
    /// glossy lobe's, a rough dielectric's, a diffuse bounce's and a camera ray do not (skyRadiance).
    glm::vec3 sunsAlong(glm::vec3 dir) const {
        glm::vec3 sum(0.0f);
        for (const Sun& s : suns)
            if (glm::dot(dir, s.toward) >= s.cosMax) sum += s.radiance;
        return sum;
    }
    /// The scene's lamps, and `environment` when given, with the diameter of the scene's bounds
    /// over the whole shutter (it sizes distant lights and the environment's power;
    /// shutterDiameter when not given).
    explicit LightSelection(const Scene& scene, const EnvironmentLight* environment = nullptr);
    LightSelection(const Scene& scene, float diameter, const EnvironmentLight* environment = nullptr);
    /// The light that u in [0,1) picks (inverting the cdf: the number of its entries but the last that
    /// are at most u), from the guide's bucket of u: a step or two whatever the number of lights.
    uint32_t pick(float u) const {
        if (cdf.size() < 2) return 0;
        const uint32_t last = uint32_t(cdf.size()) - 1u;
        uint32_t i = guide[bucketOf(u)];
        while (i < last && u >= cdf[i])
            ++i;
        return i;
    }
    /// The guide's bucket of u (0 for u <= 0 or NaN, the last for u >= 1).
    uint32_t bucketOf(float u) const {
        const float scaled = u * float(guide.size()); // (exact: a power of two)
        const float top = float(guide.size() - 1);
        return uint32_t(scaled > 0.0f ? std::min(scaled, top) : 0.0f);
    }
};

/// Diameter of the bounds of every mesh at every motion time step.
float shutterDiameter(const Scene& scene);

/// A shadow ray ends this fraction of its length short of its light sample's offset point: the gap
/// is at the light's end (the ray starts at the surface, offset by its own ulps), so occluders in
/// front of a surface cast shadows under lights at any distance.
constexpr float kShadowTfar = 0.9999f;

/// A lane's direct-lighting sample (paper 3.2): the estimate and the shadow ray from the hit toward
/// the light sample (toward a distant light: a direction with no end). Inline, plain float
/// arithmetic: the packet loop vectorises it, the naive twin calls it once per ray.
struct LightLane {
    float ox, oy, oz, dx, dy, dz; // shadow ray origin (off the hit) and direction (to the light)
    float tfar;                   // kShadowTfar, or +inf toward a distant light
    float r, g, b;                // added when unblocked
    int32_t ok;
};

/// A lane's point on its light: the sample's position y (on the rectangle; size 0: the point
/// itself), the unit direction w from the hit p toward it (toward a distant light: a direction in
/// its cone, far = true), the squared distance and the emission toward p relative to the light's
/// intensity (cosL, or the spot's ramp). Rects = true: the light is a rectangle (no cone, no ramp).
struct LampPoint {
    float yx, yy, yz, wx, wy, wz, dist2, cosL, emit;
    bool far;
};

template <bool Rects = false>
__attribute__((always_inline)) inline LampPoint lampPoint(const LightSelection::Entry& l, float px, float py,
                                                          float pz, float su, float sv) {
    LampPoint o;
    // A point on the rectangle (sampleCenteredSquare; size 0: the point itself).
    float sx = su - 0.5f, sy = sv - 0.5f;
    o.yx = l.cx + l.ux * sx + l.vx * sy, o.yy = l.cy + l.uy * sx + l.vy * sy,
    o.yz = l.cz + l.uz * sx + l.vz * sy;
    float tx = o.yx - px, ty = o.yy - py, tz = o.yz - pz;
    o.dist2 = tx * tx + ty * ty + tz * tz;
    float inv = 1.0f / std::sqrt(o.dist2);
    o.wx = tx * inv, o.wy = ty * inv, o.wz = tz * inv;
    o.far = false;
    if constexpr (!Rects) {
        // A distant light's direction: uniform in its cone (sampleUniformCone in the frame u, v, -n),
        // at unit "distance" (its intensity is the radiance times the cone's solid angle; the
        // rectangle's dist2 is not used for it).
        float sn, cs;
        sinCos2Pi(su, sn, cs);
        float vers = sv * l.versMax;
        float ct = 1.0f - vers, sin2 = vers * (2.0f - vers);
        float st = std::sqrt(sin2 > 0.0f ? sin2 : 0.0f);
        o.far = l.distant > 0.0f;
        o.wx = o.far ? l.ux * (cs * st) + l.vx * (sn * st) - l.nx * ct : o.wx;
        o.wy = o.far ? l.uy * (cs * st) + l.vy * (sn * st) - l.ny * ct : o.wy;
        o.wz = o.far ? l.uz * (cs * st) + l.vz * (sn * st) - l.nz * ct : o.wz;
    }
    o.cosL = -(l.nx * o.wx + l.ny * o.wy + l.nz * o.wz);
    // A point light's emission follows its spot ramp instead of cosL (1 for an isotropic one, and for
    // a distant light's cone).
    o.emit = o.cosL;
    if constexpr (!Rects) {
        float ramp = o.cosL * l.spotScale + l.spotOffset;
        ramp = ramp < 0.0f ? 0.0f : (ramp > 1.0f ? 1.0f : ramp);
        o.emit = l.lambert > 0.0f ? o.cosL : ramp * ramp;
    }
    return o;
}

/// The shadow ray of a light sample from hit p (offset `off` along the facing geometric normal g)
/// to the lamp point's own offset point (toward a distant light: along w, unbounded).
__attribute__((always_inline)) inline void lampShadowRay(const LightSelection::Entry& l, const LampPoint& y,
                                                         float px, float py, float pz, float off, float gx,
                                                         float gy, float gz, LightLane& o) {
    glm::vec3 so(px + gx * off, py + gy * off, pz + gz * off);
    glm::vec3 se = offsetRayOrigin({y.yx, y.yy, y.yz}, {l.nx, l.ny, l.nz});
    o.ox = so.x;
    o.oy = so.y;
    o.oz = so.z;
    o.dx = y.far ? y.wx : se.x - so.x;
    o.dy = y.far ? y.wy : se.y - so.y;
    o.dz = y.far ? y.wz : se.z - so.z;
    o.tfar = y.far ? INFINITY : kShadowTfar;
}

/// Highlights at least this sharp (Phong exponent) also draw light samples from their lobe
/// (highlightLobeSample): with only the light's area sampled, a highlight of exponent 1e5 under a
/// small rectangle gave samples thousands of times its mean.
constexpr float kLobeSampledExponent = 128.0f;

/// A light sample of a sharp highlight: with probability q (the highlight's share of the surface's
/// albedo, at most 3/4) the direction is drawn from the Phong lobe about the mirror direction m and
/// met with the rectangle's plane, giving the rectangle coordinates (lu, lv) of the point it hits
/// (lost: it misses the rectangle); otherwise (lu, lv) = the sample itself, su rescaled. One-sample
/// MIS: lightLane weights either by p_area / ((1 - q) p_area + q p_lobe), the balance heuristic.
/// A glossy reflection's share of the sample keeps its power-heuristic weight against reflection rays
/// computed with p_area, as emitterWeight computes the other side's: the two still sum to 1, so the
/// combination stays unbiased.
struct HighlightSample {
    float q, lu, lv, mx, my, mz;
    bool lost;
};
__attribute__((always_inline)) inline HighlightSample
highlightLobeSample(const LightSelection::Entry& l, float px, float py, float pz, float nx, float ny,
                    float nz, float dx, float dy, float dz, float kd, float ks, float phongN, float su,
                    float sv) {
    HighlightSample h;
    float ndotd = nx * dx + ny * dy + nz * dz;
    h.mx = dx - 2.0f * ndotd * nx, h.my = dy - 2.0f * ndotd * ny, h.mz = dz - 2.0f * ndotd * nz;
    // (a rectangle with an area: a size-0 one is a point, which only its own sample can find)
    float ax = l.uy * l.vz - l.uz * l.vy, ay = l.uz * l.vx - l.ux * l.vz, az = l.ux * l.vy - l.uy * l.vx;
    bool sharp = (phongN >= kLobeSampledExponent) & (l.lambert > 0.0f) & (ks > 0.0f) &
                 (ax * ax + ay * ay + az * az > 0.0f);
    float share = ks / (ks + kd);
    h.q = sharp ? (share < 0.75f ? share : 0.75f) : 0.0f;
    bool fromLobe = su < h.q;
    // The lobe's direction (samplePhongLobe about m, with su / q) met with the light's plane.
    Frame f = Frame::aroundDirection({h.mx, h.my, h.mz});
    glm::vec3 w = f.toWorld(samplePhongLobe({h.q > 0.0f ? su / h.q : 0.0f, sv}, phongN));
    float denom = l.nx * w.x + l.ny * w.y + l.nz * w.z;
    float t = (l.nx * (l.cx - px) + l.ny * (l.cy - py) + l.nz * (l.cz - pz)) / (denom < 0.0f ? denom : -1.0f);
    float ex = px + w.x * t - l.cx, ey = py + w.y * t - l.cy, ez = pz + w.z * t - l.cz;
    float uu = l.ux * l.ux + l.uy * l.uy + l.uz * l.uz, vv = l.vx * l.vx + l.vy * l.vy + l.vz * l.vz;
    float a = (ex * l.ux + ey * l.uy + ez * l.uz) / (uu > 0.0f ? uu : 1.0f);
    float b = (ex * l.vx + ey * l.vy + ez * l.vz) / (vv > 0.0f ? vv : 1.0f);
    bool inside = (denom < 0.0f) & (t > 0.0f) & (a >= -0.5f) & (a <= 0.5f) & (b >= -0.5f) & (b <= 0.5f);
    h.lost = fromLobe & !inside;
    float rest = h.q > 0.0f ? (su - h.q) / (1.0f - h.q) : su;
    h.lu = fromLobe ? a + 0.5f : rest;
    h.lv = fromLobe ? b + 0.5f : sv;
    return h;
}

/// Spec = false: no lane has a highlight (ks = 0); Gloss = false: no lane has a glossy lobe; Rects =
/// true: every light is a rectangle (cosine emission, no cone). Each only skips terms that are
/// exactly zero or selects that go one way, so every variant gives the full one's values.
template <bool Spec = true, bool Gloss = true, bool Rects = false>
__attribute__((always_inline)) inline LightLane
lightLane(float px, float py, float pz, float off, float nx, float ny, float nz, float gx, float gy, float gz,
          float dx, float dy, float dz, float wR, float wG, float wB, float kdR, float kdG, float kdB,
          float ksR, float ksG, float ksB, float phongN, float rfR, float rfG, float rfB, float glossN,
          const LightSelection::Entry& l, float su, float sv) {
    // A sharp highlight's samples from its lobe too (q of them; q = 0 keeps the light's own sample).
    HighlightSample hs{0.0f, su, sv, 0.0f, 0.0f, 0.0f, false};
    if constexpr (Spec)
        hs = highlightLobeSample(l, px, py, pz, nx, ny, nz, dx, dy, dz, kdR + kdG + kdB, ksR + ksG + ksB,
                                 phongN, su, sv);
    LampPoint y = lampPoint<Rects>(l, px, py, pz, hs.lu, hs.lv);
    float wx = y.wx, wy = y.wy, wz = y.wz, dist2 = y.dist2, cosL = y.cosL, emit = y.emit;
    bool far = y.far;
    float cosX = nx * wx + ny * wy + nz * wz;
    float cosG = gx * wx + gy * wy + gz * wz;
    float ndotd = nx * dx + ny * dy + nz * dz;
    Rgb f = surfaceBrdf<Spec>(cosX, ndotd, wx * dx + wy * dy + wz * dz, kdR, kdG, kdB, ksR, ksG, ksB, phongN,
                              rfR, rfG, rfB);
    // L = f Le cosX cosL / r^2 * area / pdf-of-light-choice, with Le * area = intensity.
    float k = far ? cosX * emit / l.pdf : cosX * emit / (dist2 * l.pdf);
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
    // The balance heuristic of the light's area against the highlight's lobe (1 where q = 0).
    if constexpr (Spec) {
        float ax = l.uy * l.vz - l.uz * l.vy, ay = l.uz * l.vx - l.ux * l.vz, az = l.ux * l.vy - l.uy * l.vx;
        float area = std::sqrt(ax * ax + ay * ay + az * az);
        float pArea = dist2 / ((cosL > 0.0f ? cosL : 1.0f) * (area > 0.0f ? area : 1.0f));
        float cm = wx * hs.mx + wy * hs.my + wz * hs.mz;
        float pLobe = cm > 0.0f ? (phongN + 1.0f) * 0.5f * kInvPi * fastPow(cm, phongN) : 0.0f;
        k *= hs.q > 0.0f ? pArea / ((1.0f - hs.q) * pArea + hs.q * pLobe) : 1.0f;
    }
    LightLane o;
    o.r = wR * (f.r + schlick(cosO, rfR) * g) * l.ir * k;
    o.g = wG * (f.g + schlick(cosO, rfG) * g) * l.ig * k;
    o.b = wB * (f.b + schlick(cosO, rfB) * g) * l.ib * k;
    o.ok = (far | (dist2 > 0.0f)) & (cosX > 0.0f) & (emit > 0.0f) & (cosG > 0.0f) & !hs.lost &
           ((o.r > 0.0f) | (o.g > 0.0f) | (o.b > 0.0f));
    // From the hit, `off` off its surface (originOffset), to the light sample offset off the light (or along
    // the distant light's direction, unbounded).
    lampShadowRay(l, y, px, py, pz, off, gx, gy, gz, o);
    return o;
}

/// LightSelection::pick over a packet's lanes into `light`: from each lane's bucket, guideSteps
/// branch-free steps (a step past the lane's light changes nothing: the cdf does not fall), the
/// lanes' searches side by side instead of a loop per lane that mispredicts its exit.
inline void pickLights(const LightSelection& L, const float* u, int n, uint32_t* light) {
    constexpr uint32_t kMostFixedSteps = 4; // (more: the search per lane costs less)
    if (L.cdf.size() < 2 || L.guideSteps > kMostFixedSteps) {
        for (int i = 0; i < n; ++i)
            light[i] = L.pick(u[i]);
        return;
    }
    const uint32_t* guide = L.guide.data();
    const float* cdf = L.cdf.data();
    const uint32_t last = uint32_t(L.cdf.size()) - 1u;
    for (int i = 0; i < n; ++i)
        light[i] = guide[L.bucketOf(u[i])];
    for (uint32_t step = 0; step < L.guideSteps; ++step)
        for (int i = 0; i < n; ++i)
            light[i] += uint32_t(light[i] < last) & uint32_t(u[i] >= cdf[light[i]]);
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
