#include "renderer/shading.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <immintrin.h>
#include <limits>
#include <type_traits>

#include "sampling/warps.h"

namespace drt {

namespace {

constexpr float kMinWeight = 1e-5f;

float maxComponent(glm::vec3 v) { return std::max(v.x, std::max(v.y, v.z)); }

glm::vec3 lerpPoint(glm::vec3 a, glm::vec3 b, float t) { return a * (1.0f - t) + b * t; }

/// Lays records of 4-byte words out word by word, word w of record r at table[w][r], for the
/// packet loops' permutes (ShadeMaterialLanes, LightSelection::table).
template <class Record, class Word, int Words, int Columns>
void layOutByWord(const std::vector<Record>& records, Word (&table)[Words][Columns]) {
    static_assert(sizeof(Record) == Words * sizeof(Word), "a record is its words");
    assert(records.size() <= size_t(Columns));
    for (size_t r = 0; r < records.size(); ++r) {
        Word w[Words];
        std::memcpy(w, &records[r], sizeof(w));
        for (int k = 0; k < Words; ++k) table[k][r] = w[k];
    }
}

} // namespace


float shutterDiameter(const Scene& scene) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const Mesh& m : scene.meshes)
        for (unsigned k = 0; k < m.timeSteps(); ++k)
            for (const glm::vec3& p : m.stepPositions(k)) lo = glm::min(lo, p), hi = glm::max(hi, p);
    return lo.x <= hi.x ? glm::length(hi - lo) : 0.0f;
}

LightSelection::LightSelection(const Scene& scene) : LightSelection(scene, shutterDiameter(scene)) {}

LightSelection::LightSelection(const Scene& scene, float diameter) {
    // A distant light's square lies beyond the bounds of everything the shutter sees.
    float far = std::max(2.0f * diameter, 1e-3f);
    double total = 0;
    std::vector<double> power;
    for (const Light& l : scene.lights) {
        power.push_back(std::max(0.0, double(l.power(0.5f * diameter))));
        total += power.back();
    }
    double acc = 0;
    for (size_t i = 0; i < power.size(); ++i) {
        // Equal chances when no light has power (the estimate is zero anyway).
        double p = total > 0 ? power[i] / total : 1.0 / double(power.size());
        acc += p;
        cdf.push_back(i + 1 == power.size() ? 1.0f : float(acc));
        const Light& l = scene.lights[i];
        Entry e{};
        glm::vec3 c = l.center, eu = l.edgeU(), ev = l.edgeV(), in = l.intensity;
        e.lambert = 1.0f;
        e.misArea = l.visible ? glm::length(glm::cross(eu, ev)) : 0.0f;
        if (l.type != LightType::Rect) {
            // Points: no area; isotropic (a spot with a ramp that is 1 everywhere) or a cone.
            eu = ev = glm::vec3(0.0f);
            e.misArea = 0.0f;
            e.lambert = 0.0f;
            SpotRamp ramp = l.type == LightType::Spot ? SpotRamp::of(l.spotInner, l.spotOuter) : SpotRamp{0.0f, 1.0f};
            e.spotScale = ramp.scale;
            e.spotOffset = ramp.offset;
        }
        if (l.type == LightType::Distant) {
            // The square of the sun's disc's solid angle at distance far; emission 1 across it.
            Frame f = Frame::aroundDirection(l.normal);
            float side = far * std::tan(0.5f * l.angularDiameter) * std::sqrt(kPi);
            c = -far * l.normal;
            eu = f.u * side;
            ev = f.v * side;
            in = l.intensity * (far * far);
            e.follow = 1.0f;
            e.spotScale = 0.0f;
            e.spotOffset = 1.0f;
        }
        e.cx = c.x; e.cy = c.y; e.cz = c.z;
        e.ux = eu.x; e.uy = eu.y; e.uz = eu.z;
        e.vx = ev.x; e.vy = ev.y; e.vz = ev.z;
        e.nx = l.normal.x; e.ny = l.normal.y; e.nz = l.normal.z;
        e.ir = in.x; e.ig = in.y; e.ib = in.z;
        e.pdf = float(p);
        rectsOnly = rectsOnly && e.follow == 0.0f && e.lambert > 0.0f;
        lights.push_back(e);
    }
    if (!lights.empty() && lights.size() <= size_t(kTabled)) {
        table.resize(1); // (zeroed)
        layOutByWord(lights, table[0].word);
    }
}


namespace {

/// The dielectric's probabilistic reflect/refract split (paper 3.5); scalar, few lanes take it.
void shadeDielectric(const ShadingContext& ctx, const Material& mat, glm::vec3 dir, float t, glm::vec3 p, glm::vec3 nf,
                     glm::vec3 ngf, bool front, const PathState& st, float split, ShadeResult& out) {
    const ShadingSettings& rs = ctx.settings;
    glm::vec3 weight = st.weight;
    // Beer's law over the distance travelled inside (the ray is leaving through a back face).
    if (!front) weight *= glm::exp(-mat.absorption * t);
    float eta = front ? 1.0f / mat.ior : mat.ior;
    float cosI = std::clamp(-glm::dot(dir, nf), 0.0f, 1.0f);
    glm::vec3 refr;
    bool canRefract = refractDirection(dir, nf, eta, refr);
    float r0 = fresnelR0(1.0f, mat.ior);
    // Schlick with the angle on the optically thinner side.
    float R = canRefract ? schlick(front ? cosI : std::clamp(-glm::dot(refr, nf), 0.0f, 1.0f), r0) : 1.0f;
    bool reflectRay;
    if (!canRefract) {
        reflectRay = true; // total internal reflection: reflect with probability 1
    } else {
        float P = rs.reflectProbability;
        reflectRay = split < P;
        weight *= reflectRay ? R / P : (1.0f - R) / (1.0f - P);
    }
    glm::vec3 newDir = reflectRay ? reflectDirection(dir, nf) : refr;
    if (maxComponent(weight) < kMinWeight) return;
    int refractions = st.refractions + (reflectRay ? 0 : 1);
    if (st.depth + 1 > rs.maxDepth || refractions > rs.maxRefractionDepth) {
        out.radiance += weight * environmentRadiance(ctx.scene.environment, newDir);
        return;
    }
    out.child = true;
    out.childType = reflectRay ? RayType::Reflection : RayType::Refraction;
    out.childOrg = offsetRayOrigin(p, reflectRay ? ngf : -ngf);
    out.childDir = newDir;
    out.childState = st;
    out.childState.weight = weight;
    out.childState.depth = uint8_t(st.depth + 1);
    out.childState.refractions = uint8_t(refractions);
    out.childState.key.bounce = st.depth + 1u;
    out.childState.lobePdf = 0.0f;
}

/// A ray's hit as shading sees it: the point, the normals facing the ray, the material.
struct LaneHit {
    glm::vec3 p, nf, ngf; // point, shading and geometric normal facing the incoming ray
    bool front;
    const Material* mat;
};

/// The vertex normals at triangle primID's corners (`normals`, the shutter-open ones of a moving
/// mesh): one read from the corner cache of a static mesh, an index and three vertices otherwise.
inline void cornerNormalsOf(const Mesh& mesh, uint32_t primID, glm::vec3& n0, glm::vec3& n1, glm::vec3& n2) {
    if (!mesh.cornerNormals.empty()) {
        const glm::vec3* c = &mesh.cornerNormals[3 * size_t(primID)];
        n0 = c[0], n1 = c[1], n2 = c[2];
        return;
    }
    const glm::uvec3 tri = mesh.triangles[primID];
    n0 = mesh.normals[tri.x], n1 = mesh.normals[tri.y], n2 = mesh.normals[tri.z];
}

/// The interpolated vertex normal of a hit (unnormalised; at the ray's time for moving meshes),
/// or zero for a mesh without normals: the per-lane loads of shading.
inline glm::vec3 fetchVertexNormal(const Mesh& mesh, uint32_t primID, float u, float v, float time) {
    if (mesh.normals.empty()) return glm::vec3(0.0f);
    if (mesh.normalsClose.empty() || !(time > 0.0f)) {
        glm::vec3 n0, n1, n2;
        cornerNormalsOf(mesh, primID, n0, n1, n2);
        return n0 * (1.0f - u - v) + n1 * u + n2 * v;
    }
    const glm::uvec3 tri = mesh.triangles[primID];
    auto at = [&](const std::vector<glm::vec3>& n) { return n[tri.x] * (1.0f - u - v) + n[tri.y] * u + n[tri.z] * v; };
    // Between the two time steps around the ray's time, as Embree interpolates the positions.
    unsigned last = mesh.timeSteps() - 1;
    float f = std::min(time, 1.0f) * float(last);
    unsigned k = std::min(unsigned(f), last - 1);
    return lerpPoint(at(mesh.stepNormals(k)), at(mesh.stepNormals(k + 1)), f - float(k));
}

/// Shading and geometric normals facing the incoming ray, from Embree's Ng (unnormalised) and the
/// interpolated vertex normal sn (zero: none). Plain float arithmetic and selects: the packet loop
/// vectorises it.
struct LaneFrame {
    float nx, ny, nz, gx, gy, gz; // shading and geometric normal facing the ray
    int32_t front;
};

__attribute__((always_inline)) inline LaneFrame laneFrame(float dx, float dy, float dz, float ngx, float ngy,
                                                           float ngz, float snx, float sny, float snz) {
    float ngLen = std::sqrt(ngx * ngx + ngy * ngy + ngz * ngz);
    bool degenerate = !(ngLen > 0.0f);
    float inv = 1.0f / (degenerate ? 1.0f : ngLen);
    float gx = degenerate ? -dx : ngx * inv, gy = degenerate ? -dy : ngy * inv, gz = degenerate ? -dz : ngz * inv;
    float len = std::sqrt(snx * snx + sny * sny + snz * snz);
    bool hasNormal = (len > 0.0f) & (len <= 3.4e38f); // finite and non-zero
    float invLen = 1.0f / (hasNormal ? len : 1.0f);
    float nx = hasNormal ? snx * invLen : gx, ny = hasNormal ? sny * invLen : gy, nz = hasNormal ? snz * invLen : gz;
    // The geometric normal on the side the shading normal faces.
    bool flip = hasNormal & (nx * gx + ny * gy + nz * gz < 0.0f);
    gx = flip ? -gx : gx; gy = flip ? -gy : gy; gz = flip ? -gz : gz;
    bool front = dx * gx + dy * gy + dz * gz < 0.0f;
    float sgn = front ? 1.0f : -1.0f;
    LaneFrame f;
    f.nx = nx * sgn; f.ny = ny * sgn; f.nz = nz * sgn;
    f.gx = gx * sgn; f.gy = gy * sgn; f.gz = gz * sgn;
    // A shading normal on the far side of the surface falls back to the geometric one.
    bool below = f.nx * f.gx + f.ny * f.gy + f.nz * f.gz <= 0.0f;
    f.nx = below ? f.gx : f.nx; f.ny = below ? f.gy : f.ny; f.nz = below ? f.gz : f.nz;
    f.front = front;
    return f;
}

/// The hit point (org + t dir: the vertex arrays stay cold, and the few-ulp origin offset covers
/// its rounding near the origin or far from it), normals and material of a ray's hit.
inline LaneHit gatherHit(const Scene& scene, glm::vec3 org, glm::vec3 dir, float t, float time, uint32_t geomID,
                         uint32_t primID, float u, float v, glm::vec3 ngRaw) {
    const Mesh& mesh = scene.meshes[geomID];
    glm::vec3 sn = fetchVertexNormal(mesh, primID, u, v, time);
    LaneFrame f = laneFrame(dir.x, dir.y, dir.z, ngRaw.x, ngRaw.y, ngRaw.z, sn.x, sn.y, sn.z);
    return {org + dir * t, {f.nx, f.ny, f.nz}, {f.gx, f.gy, f.gz}, f.front != 0, &scene.materials[mesh.material]};
}

/// A textured material's parameters at a hit: the base colour texture scales diffuse and (for
/// metals) the reflectance, the emissive texture the emission. The filter footprint is the sample
/// spacing at the hit's distance (ray cones are not tracked through bounces), mapped to texture
/// space by the triangle's ratio of texture to world area.
struct SurfaceColors {
    glm::vec3 diffuse, reflect, emission;
};

inline SurfaceColors texturedColors(const ShadingContext& ctx, const Mesh& mesh, const Material& m, uint32_t primID,
                                    float u, float v, float t) {
    SurfaceColors c{m.diffuse, m.reflect, m.emission};
    const TextureSet* textures = ctx.scene.textures.get();
    if (!textures || mesh.uvs.empty()) return c;
    const glm::uvec3 tri = mesh.triangles[primID];
    glm::vec2 uv = mesh.uvs[tri.x] * (1.0f - u - v) + mesh.uvs[tri.y] * u + mesh.uvs[tri.z] * v;
    glm::vec3 e1 = mesh.positions[tri.y] - mesh.positions[tri.x], e2 = mesh.positions[tri.z] - mesh.positions[tri.x];
    glm::vec2 t1 = mesh.uvs[tri.y] - mesh.uvs[tri.x], t2 = mesh.uvs[tri.z] - mesh.uvs[tri.x];
    float worldArea = glm::length(glm::cross(e1, e2));
    float uvArea = std::abs(t1.x * t2.y - t1.y * t2.x);
    float width = worldArea > 0.0f ? ctx.pixelSpread * t * std::sqrt(uvArea / worldArea) : 0.0f;
    if (m.baseColorTexture.used()) {
        const TextureRef& r = m.baseColorTexture;
        glm::vec3 base = m.baseColor * glm::vec3(textures->lookup(r.image, r.apply(uv), width * glm::length(r.row0)));
        c.diffuse = base * (1.0f - m.metallic);
        if (m.metallic > 0.0f && m.reflects()) c.reflect = glm::mix(glm::vec3(m.dielectricReflect), base, m.metallic);
    }
    if (m.emissiveTexture.used()) {
        const TextureRef& r = m.emissiveTexture;
        c.emission = m.emission * glm::vec3(textures->lookup(r.image, r.apply(uv), width * glm::length(r.row0)));
    }
    return c;
}

/// A lane's direct-lighting sample (paper 3.2): the estimate and the shadow ray from the light
/// sample toward the hit. Inline, plain float arithmetic: the packet loop vectorises it, the naive
/// twin calls it once per ray.
struct LightLane {
    float ox, oy, oz, dx, dy, dz; // shadow ray origin (on the light) and direction (to the hit)
    float r, g, b;                // added when unblocked
    int32_t ok;
};

/// Density (solid angle) of the folded glossy lobe at direction w above the surface: the Phong
/// lobe of exponent n around the unit mirror direction m, plus its part below the surface that
/// glossLane folds onto w (the lobe at w mirrored in the tangent plane of unit normal g).
__attribute__((always_inline)) inline float foldedLobePdf(float wx, float wy, float wz, float mx, float my, float mz,
                                                          float gx, float gy, float gz, float n) {
    float wg = wx * gx + wy * gy + wz * gz;
    float c1 = wx * mx + wy * my + wz * mz;
    float c2 = c1 - 2.0f * wg * (gx * mx + gy * my + gz * mz); // (w - 2 (w.g) g) . m
    float k = (n + 1.0f) * 0.5f * kInvPi;
    return k * ((c1 > 0.0f ? fastPow(c1, n) : 0.0f) + (c2 > 0.0f ? fastPow(c2, n) : 0.0f));
}

/// Power-heuristic weight of the strategy with density a against the one with density b.
__attribute__((always_inline)) inline float powerHeuristic(float a, float b) {
    float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

/// The direct-lighting BRDF, per channel: (1 - F) (kd / pi + ks (n + 2) / (2 pi) cos^n(alpha)),
/// alpha between the mirrored light direction (-wi + 2 cosX nf) and the view direction (-dir), and F
/// the Schlick weight the reflection ray takes (0 for a material without reflection), so diffuse and
/// highlight get only what reflection leaves. cosX = nf.wi, ndotd = nf.dir, wdotd = wi.dir.
struct Rgb {
    float r, g, b;
};

/// Spec = false: the caller knows ks = 0 (the highlight term is exactly zero then, so skipping it
/// gives the same bits).
template <bool Spec = true>
__attribute__((always_inline)) inline Rgb surfaceBrdf(float cosX, float ndotd, float wdotd, float kdR, float kdG,
                                                       float kdB, float ksR, float ksG, float ksB, float phongN,
                                                       float rfR, float rfG, float rfB) {
    float spec = 0.0f;
    if constexpr (Spec) {
        float ca = wdotd - 2.0f * cosX * ndotd;
        ca = ca > 0.0f ? ca : 0.0f;
        spec = (phongN + 2.0f) * 0.5f * kInvPi * fastPow(ca, phongN);
    }
    bool reflects = (rfR > 0.0f) | (rfG > 0.0f) | (rfB > 0.0f);
    float cosO = -ndotd;
    float fR = reflects ? schlick(cosO, rfR) : 0.0f, fG = reflects ? schlick(cosO, rfG) : 0.0f,
          fB = reflects ? schlick(cosO, rfB) : 0.0f;
    return {(1.0f - fR) * (kdR * kInvPi + ksR * spec), (1.0f - fG) * (kdG * kInvPi + ksG * spec),
            (1.0f - fB) * (kdB * kInvPi + ksB * spec)};
}

/// Spec = false: no lane has a highlight (ks = 0); Gloss = false: no lane has a glossy lobe; Rects =
/// true: every light is a rectangle (centre not following the hit, cosine emission). Each only skips
/// terms that are exactly zero or selects that go one way, so every variant gives the full one's values.
template <bool Spec = true, bool Gloss = true, bool Rects = false>
__attribute__((always_inline)) inline LightLane lightLane(float px, float py, float pz, float nx, float ny, float nz, float gx, float gy, float gz,
                           float dx, float dy, float dz, float wR, float wG, float wB, float kdR, float kdG, float kdB,
                           float ksR, float ksG, float ksB, float phongN, float rfR, float rfG, float rfB,
                           float glossN, const LightSelection::Entry& l, float su, float sv) {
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
    Rgb f = surfaceBrdf<Spec>(cosX, ndotd, wx * dx + wy * dy + wz * dz, kdR, kdG, kdB, ksR, ksG, ksB, phongN, rfR, rfG, rfB);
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
    o.ok = (dist2 > 0.0f) & (cosX > 0.0f) & (emit > 0.0f) & (cosG > 0.0f) & ((o.r > 0.0f) | (o.g > 0.0f) | (o.b > 0.0f));
    glm::vec3 so = offsetRayOrigin({yx, yy, yz}, {l.nx, l.ny, l.nz});
    glm::vec3 se = offsetRayOrigin({px, py, pz}, {gx, gy, gz});
    o.ox = so.x; o.oy = so.y; o.oz = so.z;
    o.dx = se.x - so.x; o.dy = se.y - so.y; o.dz = se.z - so.z;
    return o;
}

/// A lane's glossy reflection (paper 3.3): the mirror direction perturbed by a Phong lobe
/// (exponent 0: the mirror itself) and its Schlick-weighted throughput.
struct GlossLane {
    float x, y, z, r, g, b;
    float pdf; // folded-lobe density of the direction (0 for a mirror: no MIS)
    int32_t ok;
};

__attribute__((always_inline)) inline GlossLane glossLane(float nx, float ny, float nz, float gx, float gy, float gz, float dx, float dy, float dz,
                           float wR, float wG, float wB, float rfR, float rfG, float rfB, float glossN, float su,
                           float sv) {
    float ndotd = nx * dx + ny * dy + nz * dz;
    glm::vec3 m(dx - 2.0f * ndotd * nx, dy - 2.0f * ndotd * ny, dz - 2.0f * ndotd * nz);
    glm::vec3 w = m * (1.0f / std::sqrt(m.x * m.x + m.y * m.y + m.z * m.z));
    Frame frame = Frame::aroundDirection(w);
    bool glossy = glossN > 0.0f;
    glm::vec3 lobe = frame.toWorld(samplePhongLobe({su, sv}, glossy ? glossN : 1.0f));
    GlossLane o;
    o.x = glossy ? lobe.x : m.x;
    o.y = glossy ? lobe.y : m.y;
    o.z = glossy ? lobe.z : m.z;
    float cosI = -ndotd;
    o.r = wR * schlick(cosI, rfR);
    o.g = wG * schlick(cosI, rfG);
    o.b = wB * schlick(cosI, rfB);
    // A lobe sample below the surface is folded back above it (mirrored in the tangent plane), so
    // the lobe keeps all its energy at grazing angles and low exponents: the weight stays F.
    float below = o.x * gx + o.y * gy + o.z * gz;
    float fold = below < 0.0f ? -2.0f * below : 0.0f;
    o.x += fold * gx; o.y += fold * gy; o.z += fold * gz;
    o.pdf = glossy ? foldedLobePdf(o.x, o.y, o.z, w.x, w.y, w.z, gx, gy, gz, glossN) : 0.0f;
    int32_t reflects = (rfR > 0.0f) | (rfG > 0.0f) | (rfB > 0.0f);
    int32_t strong = (o.r >= kMinWeight) | (o.g >= kMinWeight) | (o.b >= kMinWeight);
    o.ok = reflects & strong;
    return o;
}

/// The light a choice sample u picks (inverting the cdf).
inline uint32_t pickLight(const LightSelection& L, float u) {
    uint32_t li = 0;
    for (size_t j = 0; j + 1 < L.cdf.size(); ++j) li += u >= L.cdf[j] ? 1u : 0u;
    return li;
}

/// pickLight over a packet's lanes into `light` (zeroed by the caller), the cdf's entries in the
/// outer loop so that the lane loop vectorises.
inline void pickLights(const LightSelection& L, const float* u, int n, uint32_t* light) {
    for (size_t j = 0; j + 1 < L.cdf.size(); ++j) {
        float c = L.cdf[j];
        for (int i = 0; i < n; ++i) light[i] += u[i] >= c ? 1u : 0u;
    }
}

/// A reflection's throughput for Russian roulette: its largest channel (std::max's expression,
/// written on values: on array elements GCC made std::max's references a gather).
inline float throughput(float r, float g, float b) {
    float m = g < b ? b : g;
    return r < m ? m : r;
}

/// True when a lane's reflection ray goes through Russian roulette (its throughput is weak).
inline bool rouletted(const ShadingSettings& rs, const GlossLane& gl) {
    return gl.ok && throughput(gl.r, gl.g, gl.b) < rs.rouletteWeight;
}

/// Writes the state of a child ray into c: the parent's, one bounce deeper, with the child's
/// throughput (in place: a temporary built field by field and copied in wide moves stalls on
/// store forwarding).
inline void setChildState(PathState& c, const PathState& st, glm::vec3 weight, float lobePdf) {
    c = st;
    c.weight = weight;
    c.depth = uint8_t(st.depth + 1);
    c.key.bounce = st.depth + 1u;
    c.lobePdf = lobePdf;
}

/// What becomes of a lane's reflection, as plain arithmetic (the packet loop vectorises it, the
/// naive twin calls it once per ray): the environment seen with weight (r, g, b) past the depth
/// limit, a traced ray with weight (r, g, b), or nothing (no reflection, or ended by roulette: traced
/// with probability w / rouletteWeight when its throughput w is below it, then carrying
/// rouletteWeight's share). `ok`: the lane has a reflection (r, g, b); `roulette` its Dim::Roulette
/// value (read only when the reflection is rouletted).
struct FateLane {
    float r, g, b;
    int32_t environment, traced;
};

__attribute__((always_inline)) inline FateLane fateLane(int32_t ok, int32_t depth, int maxDepth, float rouletteWeight,
                                                         float r, float g, float b, float roulette) {
    int32_t past = int32_t(depth + 1 > maxDepth);
    float w = throughput(r, g, b), q = w / rouletteWeight;
    int32_t weak = int32_t(w < rouletteWeight);
    int32_t survives = (weak ^ 1) | int32_t(roulette < q);
    bool divide = weak & (past ^ 1);
    return {divide ? r / q : r, divide ? g / q : g, divide ? b / q : b, ok & past, ok & (past ^ 1) & survives};
}

enum class ReflectionFate { None, Environment, Traced };

/// fateLane for one lane's GlossLane, as a fate and its weight.
inline ReflectionFate reflectionFate(const ShadingSettings& rs, const PathState& st, const GlossLane& gl, float roulette,
                                     glm::vec3& weight) {
    FateLane f = fateLane(gl.ok, st.depth, rs.maxDepth, rs.rouletteWeight, gl.r, gl.g, gl.b, roulette);
    weight = glm::vec3(f.r, f.g, f.b);
    return f.environment ? ReflectionFate::Environment : (f.traced ? ReflectionFate::Traced : ReflectionFate::None);
}

/// Writes a lane's shadow ray and its reflection child (or the environment past the depth limit).
inline void finishLane(const ShadingContext& ctx, glm::vec3 p, glm::vec3 ngf, const PathState& st, uint32_t light,
                       const LightLane& ll, const GlossLane& gl, float roulette, ShadeResult& o) {
    if (ll.ok) {
        o.shadow = true;
        o.shadowLight = light;
        o.shadowOrg = {ll.ox, ll.oy, ll.oz};
        o.shadowDir = {ll.dx, ll.dy, ll.dz};
        o.shadowContribution = {ll.r, ll.g, ll.b};
    }
    glm::vec3 weight;
    ReflectionFate fate = reflectionFate(ctx.settings, st, gl, roulette, weight);
    if (fate == ReflectionFate::Environment) o.radiance += weight * environmentRadiance(ctx.scene.environment, {gl.x, gl.y, gl.z});
    if (fate != ReflectionFate::Traced) return;
    o.child = true;
    o.childType = RayType::Reflection;
    o.childOrg = offsetRayOrigin(p, ngf);
    o.childDir = {gl.x, gl.y, gl.z};
    setChildState(o.childState, st, weight, gl.pdf);
}

/// The SoA inputs of lightLane for a packet (16 lanes each).
struct LanesIn {
    const float *px, *py, *pz, *nx, *ny, *nz, *gx, *gy, *gz, *dx, *dy, *dz, *wR, *wG, *wB, *kdR, *kdG, *kdB, *ksR,
        *ksG, *ksB, *phongN, *rfR, *rfG, *rfB, *glossN, *lu, *lv;
};

/// lightLane over lanes [0, n), lane i lit by entryOf(i), into the packet's shadow rays (SoA
/// stores: the loop vectorises, the output aliases none of the inputs).
template <bool Spec, bool Gloss, bool Rects, class EntryOf>
__attribute__((always_inline)) inline void lightPass(const LanesIn& in, int n, PacketShade& __restrict o, EntryOf entryOf) {
    for (int i = 0; i < n; ++i) {
        LightLane l = lightLane<Spec, Gloss, Rects>(
            in.px[i], in.py[i], in.pz[i], in.nx[i], in.ny[i], in.nz[i], in.gx[i], in.gy[i], in.gz[i], in.dx[i],
            in.dy[i], in.dz[i], in.wR[i], in.wG[i], in.wB[i], in.kdR[i], in.kdG[i], in.kdB[i], in.ksR[i], in.ksG[i],
            in.ksB[i], in.phongN[i], in.rfR[i], in.rfG[i], in.rfB[i], in.glossN[i], entryOf(i), in.lu[i], in.lv[i]);
        o.sox[i] = l.ox; o.soy[i] = l.oy; o.soz[i] = l.oz;
        o.sdx[i] = l.dx; o.sdy[i] = l.dy; o.sdz[i] = l.dz;
        o.scr[i] = l.r; o.scg[i] = l.g; o.scb[i] = l.b;
        o.shadow[i] = l.ok;
    }
}

/// lightLane over a packet's lanes, each with the light it chose: the light's parameters broadcast
/// when every lane chose the same one, gathered per lane otherwise.
template <bool Spec, bool Gloss, bool Rects>
void lightLanes(const LightSelection& L, const uint32_t* light, int n, const LanesIn& in, PacketShade& ll) {
    // The lanes' lowest and highest light (min/max reductions: vectorised loops, from lane 0 so that
    // 16 lanes make one vector, by selects on values: std::min's references did not vectorise); two
    // lights when every lane has one of those two.
    uint32_t lo = light[0], hi = light[0];
    for (int i = 0; i < n; ++i) {
        uint32_t l = light[i];
        lo = l < lo ? l : lo;
        hi = l > hi ? l : hi;
    }
    if (lo == hi) {
        const LightSelection::Entry e = L.lights[lo];
        auto same = [&](int) -> const LightSelection::Entry& { return e; };
        return lightPass<Spec, Gloss, Rects>(in, n, ll, same);
    }
#if defined(__AVX512F__)
    if (!L.table.empty()) {
        // Each lane's light parameters by one permute per entry word from the lights' word table
        // (the same values as reading the entries), in SoA for the pass.
        alignas(64) float words[LightSelection::kEntryWords][kPacketSize];
        const __m512i id = _mm512_loadu_si512(light);
        for (int w = 0; w < LightSelection::kEntryWords; ++w)
            _mm512_store_ps(words[w],
                            _mm512_maskz_permutexvar_ps(0xffff, id, _mm512_load_ps(L.table[0].word[w])));
        return lightPass<Spec, Gloss, Rects>(in, n, ll, [&](int i) {
            LightSelection::Entry e;
            e.cx = words[0][i]; e.cy = words[1][i]; e.cz = words[2][i];
            e.ux = words[3][i]; e.uy = words[4][i]; e.uz = words[5][i];
            e.vx = words[6][i]; e.vy = words[7][i]; e.vz = words[8][i];
            e.nx = words[9][i]; e.ny = words[10][i]; e.nz = words[11][i];
            e.ir = words[12][i]; e.ig = words[13][i]; e.ib = words[14][i]; e.pdf = words[15][i];
            e.misArea = words[16][i]; e.follow = words[17][i]; e.lambert = words[18][i];
            e.spotScale = words[19][i]; e.spotOffset = words[20][i];
            return e;
        });
    }
#endif
    // Two lights among the lanes (two-light scenes: most mixed packets): each parameter a select
    // between the two lights' (the same values as gathering them: the same bits).
    uint32_t other = light[0] == lo ? hi : lo; // the light other than lane 0's
    uint32_t third = 0;
    for (int i = 0; i < n; ++i) third |= uint32_t((light[i] != lo) & (light[i] != hi));
    bool two = third == 0;
    if (two) {
        const LightSelection::Entry a = L.lights[light[0]], b = L.lights[other];
        alignas(64) int32_t isB[kPacketSize];
        for (int i = 0; i < n; ++i) isB[i] = light[i] != light[0];
        return lightPass<Spec, Gloss, Rects>(in, n, ll, [&](int i) {
            bool s = isB[i] != 0;
            LightSelection::Entry e;
            e.cx = s ? b.cx : a.cx; e.cy = s ? b.cy : a.cy; e.cz = s ? b.cz : a.cz;
            e.ux = s ? b.ux : a.ux; e.uy = s ? b.uy : a.uy; e.uz = s ? b.uz : a.uz;
            e.vx = s ? b.vx : a.vx; e.vy = s ? b.vy : a.vy; e.vz = s ? b.vz : a.vz;
            e.nx = s ? b.nx : a.nx; e.ny = s ? b.ny : a.ny; e.nz = s ? b.nz : a.nz;
            e.ir = s ? b.ir : a.ir; e.ig = s ? b.ig : a.ig; e.ib = s ? b.ib : a.ib; e.pdf = s ? b.pdf : a.pdf;
            e.misArea = s ? b.misArea : a.misArea; e.follow = s ? b.follow : a.follow;
            e.lambert = s ? b.lambert : a.lambert;
            e.spotScale = s ? b.spotScale : a.spotScale; e.spotOffset = s ? b.spotOffset : a.spotOffset;
            return e;
        });
    }
    alignas(64) uint32_t lanes[kPacketSize];
    std::memcpy(lanes, light, sizeof(uint32_t) * size_t(n));
    const LightSelection::Entry* entries = L.lights.data();
    auto own = [&](int i) -> const LightSelection::Entry& { return entries[lanes[i]]; };
    lightPass<Spec, Gloss, Rects>(in, n, ll, own);
}

/// lightLanes in the variant that skips what no lane or light needs.
template <bool Rects>
void lightLanesOf(bool anySpec, bool anyGloss, const LightSelection& L, const uint32_t* light, int n,
                  const LanesIn& in, PacketShade& out) {
    if (anySpec && anyGloss) lightLanes<true, true, Rects>(L, light, n, in, out);
    else if (anySpec) lightLanes<true, false, Rects>(L, light, n, in, out);
    else if (anyGloss) lightLanes<false, true, Rects>(L, light, n, in, out);
    else lightLanes<false, false, Rects>(L, light, n, in, out);
}

} // namespace

/// MIS weight of emission that a glossy reflection ray found on a light's quad: the power heuristic
/// of the lobe's density against the light sample's for the same point (1 for any other ray).
inline float emitterWeight(const ShadingContext& ctx, const Mesh& mesh, const PathState& st, glm::vec3 dir, float t) {
    if (mesh.light < 0 || !(st.lobePdf > 0.0f)) return 1.0f;
    const LightSelection::Entry& l = ctx.lightSelection.lights[size_t(mesh.light)];
    float cosL = -(l.nx * dir.x + l.ny * dir.y + l.nz * dir.z);
    if (!(cosL > 0.0f) || !(l.misArea > 0.0f)) return 1.0f;
    return powerHeuristic(st.lobePdf, t * t * l.pdf / (cosL * l.misArea));
}

/// True when light sampling evaluates the material: diffuse, highlight or a glossy lobe.
inline bool lightSampled(const Material& m) {
    return maxComponent(m.diffuse) > 0.0f || maxComponent(m.specular) > 0.0f || m.glossy();
}

std::vector<ShadeMaterial> shadeMaterials(const std::vector<Material>& materials) {
    std::vector<ShadeMaterial> out;
    for (const Material& m : materials) {
        ShadeMaterial r{};
        r.phongN = 1.0f;
        r.special = m.textured() || maxComponent(m.emission) > 0.0f || m.dielectric;
        r.surface = m.dielectric ? 2 : 1;
        if (!m.dielectric) {
            for (int c = 0; c < 3; ++c) r.kd[c] = m.diffuse[c], r.ks[c] = m.specular[c], r.rf[c] = m.reflect[c];
            r.phongN = m.phongExponent;
            r.glossN = m.glossExponent;
            r.lit = lightSampled(m);
            r.reflects = m.reflects();
            r.glossy = m.reflects() && m.glossExponent > 0.0f;
        }
        out.push_back(r);
    }
    ShadeMaterial miss{};
    miss.phongN = 1.0f;
    out.push_back(miss);
    return out;
}

ShadeMaterialLanes::ShadeMaterialLanes(const std::vector<ShadeMaterial>& records) : word{} {
    if (records.size() > size_t(kMax)) return;
    count = int(records.size());
    layOutByWord(records, word);
}

void shade(const ShadingContext& ctx, const RayHit1& r, const PathState& st, ShadeResult& out) {
    glm::vec3 dir(r.dirX, r.dirY, r.dirZ);
    float t = r.tfar;
    out.radiance = glm::vec3(0.0f);
    out.shadow = false;
    out.child = false;
    const Scene& scene = ctx.scene;
    if (r.geomID == kInvalidId) {
        out.radiance = st.weight * environmentRadiance(scene.environment, dir);
        return;
    }
    LaneHit h = gatherHit(scene, {r.orgX, r.orgY, r.orgZ}, dir, t, r.time, r.geomID, r.primID, r.u, r.v,
                          {r.ngX, r.ngY, r.ngZ});
    const Material& mat = *h.mat;
    const Mesh& mesh = scene.meshes[r.geomID];
    SurfaceColors col = mat.textured() ? texturedColors(ctx, mesh, mat, r.primID, r.u, r.v, t)
                                       : SurfaceColors{mat.diffuse, mat.reflect, mat.emission};
    if (h.front && maxComponent(col.emission) > 0.0f)
        out.radiance += st.weight * col.emission * emitterWeight(ctx, mesh, st, dir, t);
    if (mat.dielectric)
        return shadeDielectric(ctx, mat, dir, t, h.p, h.nf, h.ngf, h.front, st, ctx.sampler.get1D(st.key, Dim::Split), out);
    // The packet path's lane formulas, once; sample values only for what the material uses.
    LightLane ll{};
    uint32_t li = 0;
    const LightSelection& L = ctx.lightSelection;
    if (!L.lights.empty() && lightSampled(mat)) {
        if (L.lights.size() > 1) li = pickLight(L, ctx.sampler.get1D(st.key, Dim::LightChoice));
        glm::vec2 su = ctx.sampler.get2D(st.key, Dim::Light);
        ll = lightLane(h.p.x, h.p.y, h.p.z, h.nf.x, h.nf.y, h.nf.z, h.ngf.x, h.ngf.y, h.ngf.z, dir.x, dir.y, dir.z,
                       st.weight.x, st.weight.y, st.weight.z, col.diffuse.x, col.diffuse.y, col.diffuse.z,
                       mat.specular.x, mat.specular.y, mat.specular.z, mat.phongExponent, col.reflect.x,
                       col.reflect.y, col.reflect.z, mat.glossExponent, L.lights[li], su.x, su.y);
    }
    GlossLane gl{};
    if (mat.reflects()) {
        glm::vec2 sg = mat.glossExponent > 0.0f ? ctx.sampler.get2D(st.key, Dim::Gloss) : glm::vec2(0.0f);
        gl = glossLane(h.nf.x, h.nf.y, h.nf.z, h.ngf.x, h.ngf.y, h.ngf.z, dir.x, dir.y, dir.z, st.weight.x, st.weight.y,
                       st.weight.z, col.reflect.x, col.reflect.y, col.reflect.z, mat.glossExponent, sg.x, sg.y);
    }
    float roulette = rouletted(ctx.settings, gl) && st.depth + 1 <= ctx.settings.maxDepth
                         ? ctx.sampler.get1D(st.key, Dim::Roulette)
                         : 0.0f;
    finishLane(ctx, h.p, h.ngf, st, li, ll, gl, roulette, out);
}

void shadePacket(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, int n, PacketShade& out,
                 const SampleLanes* cameraKeys) {
    const Scene& scene = ctx.scene;
    const Ray16& ray = rh.ray;
    // Every lane, not n: a fixed-size fill is a few vector stores (n lanes became memset calls).
    for (int i = 0; i < kPacketSize; ++i)
        out.r[i] = out.g[i] = out.b[i] = 0.0f, out.shadow[i] = out.child[i] = 0;
    // Gather (scalar: the loads are per lane): hit geometry, throughput and material parameters
    // into SoA arrays; misses, emission and dielectrics are handled here.
    LaneHit dielectricHits[kPacketSize]; // the dielectric lanes' hits (the others stay SoA)
    alignas(64) float px[kPacketSize], py[kPacketSize], pz[kPacketSize];
    alignas(64) float nx[kPacketSize], ny[kPacketSize], nz[kPacketSize];
    alignas(64) float gx[kPacketSize], gy[kPacketSize], gz[kPacketSize];
    alignas(64) float wR[kPacketSize], wG[kPacketSize], wB[kPacketSize];
    alignas(64) float kdR[kPacketSize], kdG[kPacketSize], kdB[kPacketSize];
    alignas(64) float ksR[kPacketSize], ksG[kPacketSize], ksB[kPacketSize];
    alignas(64) float rfR[kPacketSize], rfG[kPacketSize], rfB[kPacketSize];
    alignas(64) float phongN[kPacketSize], glossN[kPacketSize];
    alignas(64) int32_t depth[kPacketSize]; // bounces so far
    int32_t surface[kPacketSize];
    int lit = 0, reflective = 0, glossy = 0, dielectric = 0;
    bool anySpec = false, anyGloss = false; // some lane has a highlight / a glossy lobe (set with the materials)
    // Loads first (one short loop, so that the lanes' cache misses overlap): each hit's material
    // and interpolated vertex normal; misses take the environment.
    const Material* mats[kPacketSize];
    alignas(64) int32_t matId[kPacketSize]; // the lane's ShadeMaterial (a miss: the last)
    const int32_t missId = int32_t(scene.materials.size());
    alignas(64) float snx[kPacketSize], sny[kPacketSize], snz[kPacketSize];
    // A packet whose lanes all hit one triangle of a still mesh (most camera packets at 16 spp:
    // one pixel's samples) loads its vertex normals once.
    uint32_t otherTriangle = 0; // an OR reduction (vectorised)
    for (int i = 0; i < n; ++i) // (from 0, as the reductions below: 16 lanes make one vector)
        otherTriangle |= (rh.hit.geomID[i] ^ rh.hit.geomID[0]) | (rh.hit.primID[i] ^ rh.hit.primID[0]);
    bool oneTriangle = n > 0 && rh.hit.geomID[0] != kInvalidId && otherTriangle == 0;
    if (oneTriangle) {
        const Mesh& mesh = scene.meshes[rh.hit.geomID[0]];
        oneTriangle = !mesh.normals.empty() && mesh.normalsClose.empty();
    }
    if (oneTriangle) {
        const Mesh& mesh = scene.meshes[rh.hit.geomID[0]];
        const Material* m = &scene.materials[mesh.material];
        glm::vec3 n0, n1, n2;
        cornerNormalsOf(mesh, rh.hit.primID[0], n0, n1, n2);
        for (int i = 0; i < n; ++i) {
            mats[i] = m;
            matId[i] = int32_t(mesh.material);
            // fetchVertexNormal's expression, term for term (the same bits).
            float u = rh.hit.u[i], v = rh.hit.v[i], w = 1.0f - u - v;
            snx[i] = n0.x * w + n1.x * u + n2.x * v;
            sny[i] = n0.y * w + n1.y * u + n2.y * v;
            snz[i] = n0.z * w + n1.z * u + n2.z * v;
        }
    }
    for (int i = 0; i < n && !oneTriangle; ++i) {
        uint32_t g = rh.hit.geomID[i];
        if (g == kInvalidId) {
            mats[i] = nullptr;
            matId[i] = missId;
            snx[i] = sny[i] = snz[i] = 0.0f;
            glm::vec3 e = st[i].weight * environmentRadiance(scene.environment, {ray.dirX[i], ray.dirY[i], ray.dirZ[i]});
            out.r[i] = e.x; out.g[i] = e.y; out.b[i] = e.z;
            continue;
        }
        const Mesh& mesh = scene.meshes[g];
        mats[i] = &scene.materials[mesh.material];
        matId[i] = int32_t(mesh.material);
        glm::vec3 sn = fetchVertexNormal(mesh, rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], ray.time[i]);
        snx[i] = sn.x; sny[i] = sn.y; snz[i] = sn.z;
    }
    // The normals facing the ray and the hit points, over all lanes (vectorised).
    alignas(64) int32_t front[kPacketSize];
    for (int i = 0; i < n; ++i) {
        LaneFrame f = laneFrame(ray.dirX[i], ray.dirY[i], ray.dirZ[i], rh.hit.ngX[i], rh.hit.ngY[i], rh.hit.ngZ[i],
                                snx[i], sny[i], snz[i]);
        nx[i] = f.nx; ny[i] = f.ny; nz[i] = f.nz;
        gx[i] = f.gx; gy[i] = f.gy; gz[i] = f.gz;
        front[i] = f.front;
        px[i] = ray.orgX[i] + ray.dirX[i] * ray.tfar[i];
        py[i] = ray.orgY[i] + ray.dirY[i] * ray.tfar[i];
        pz[i] = ray.orgZ[i] + ray.dirZ[i] * ray.tfar[i];
    }
    // Materials: the lane's kind and its parameters in SoA. One plain (untextured, non-emitting,
    // not dielectric) material on every lane: its parameters broadcast.
    std::vector<ShadeMaterial> own; // (callers that did not make them: made here)
    if (!ctx.materials) own = shadeMaterials(scene.materials);
    const ShadeMaterial* records = ctx.materials ? ctx.materials : own.data();
    int32_t otherMaterial = 0; // an OR reduction (vectorised)
    for (int i = 0; i < n; ++i) otherMaterial |= matId[i] ^ matId[0];
    bool oneMaterial = n > 0 && otherMaterial == 0 && records[matId[0]].surface == 1 && !records[matId[0]].special;
    if (oneMaterial) {
        // A copy: the lanes' stores cannot change it, so the broadcast loop vectorises.
        const ShadeMaterial m = records[matId[0]];
        lit = m.lit ? n : 0;
        reflective = m.reflects ? n : 0;
        glossy = m.glossy ? n : 0;
        anySpec = (m.ks[0] > 0.0f) | (m.ks[1] > 0.0f) | (m.ks[2] > 0.0f);
        anyGloss = m.glossy != 0;
        // The broadcasts in a loop of their own (vectorised), the per-lane gathers in another.
        for (int i = 0; i < n; ++i) {
            surface[i] = 1;
            kdR[i] = m.kd[0]; kdG[i] = m.kd[1]; kdB[i] = m.kd[2];
            ksR[i] = m.ks[0]; ksG[i] = m.ks[1]; ksB[i] = m.ks[2];
            rfR[i] = m.rf[0]; rfG[i] = m.rf[1]; rfB[i] = m.rf[2];
            phongN[i] = m.phongN;
            glossN[i] = m.glossN;
        }
    } else {
        // Each lane's record, without branches (misses and glass get zeros: their results are
        // dropped), then the textured, emitting and glass lanes one by one.
        uint32_t special = 0;
#if defined(__AVX512F__)
        if (n == kPacketSize && ctx.materialLanes && ctx.materialLanes->count > 0) {
            // Each word of the lanes' records by one permute across the table's two vectors.
            const ShadeMaterialLanes& T = *ctx.materialLanes;
            const __m512i id = _mm512_load_si512(matId);
            auto lanesOf = [&](int w) {
                return _mm512_maskz_permutex2var_epi32(0xffff, _mm512_load_si512(T.word[w]), id,
                                                       _mm512_load_si512(T.word[w] + 16));
            };
            float* floats[11] = {kdR, kdG, kdB, ksR, ksG, ksB, rfR, rfG, rfB, phongN, glossN};
            for (int w = 0; w < 11; ++w) _mm512_store_si512(floats[w], lanesOf(w));
            _mm512_storeu_si512(surface, lanesOf(11));
            // The flags are 0 or 1: their sums are the counts of lanes with them set.
            auto setLanes = [&](int w) {
                const __m512i v = lanesOf(w);
                return uint32_t(_mm512_test_epi32_mask(v, v));
            };
            lit = __builtin_popcount(setLanes(12));
            reflective = __builtin_popcount(setLanes(13));
            glossy = __builtin_popcount(setLanes(14));
            special = setLanes(15);
        } else
#endif
        for (int i = 0; i < n; ++i) {
            const ShadeMaterial& r = records[matId[i]];
            surface[i] = r.surface;
            kdR[i] = r.kd[0]; kdG[i] = r.kd[1]; kdB[i] = r.kd[2];
            ksR[i] = r.ks[0]; ksG[i] = r.ks[1]; ksB[i] = r.ks[2];
            rfR[i] = r.rf[0]; rfG[i] = r.rf[1]; rfB[i] = r.rf[2];
            phongN[i] = r.phongN;
            glossN[i] = r.glossN;
            lit += r.lit;
            reflective += r.reflects;
            glossy += r.glossy;
            special |= uint32_t(r.special) << i;
        }
        for (uint32_t rest = special; rest; rest &= rest - 1) {
            int i = __builtin_ctz(rest);
            const Material* m = mats[i];
            SurfaceColors col = m->textured() ? texturedColors(ctx, scene.meshes[rh.hit.geomID[i]], *m, rh.hit.primID[i],
                                                               rh.hit.u[i], rh.hit.v[i], ray.tfar[i])
                                              : SurfaceColors{m->diffuse, m->reflect, m->emission};
            if (front[i] && maxComponent(col.emission) > 0.0f) {
                glm::vec3 e = st[i].weight * col.emission *
                              emitterWeight(ctx, scene.meshes[rh.hit.geomID[i]], st[i],
                                            {ray.dirX[i], ray.dirY[i], ray.dirZ[i]}, ray.tfar[i]);
                out.r[i] += e.x; out.g[i] += e.y; out.b[i] += e.z;
            }
            if (m->dielectric) {
                dielectric += 1;
                dielectricHits[i] = {{px[i], py[i], pz[i]}, {nx[i], ny[i], nz[i]}, {gx[i], gy[i], gz[i]}, front[i] != 0, m};
            } else {
                kdR[i] = col.diffuse.x; kdG[i] = col.diffuse.y; kdB[i] = col.diffuse.z;
                rfR[i] = col.reflect.x; rfG[i] = col.reflect.y; rfB[i] = col.reflect.z;
            }
        }
        // OR reductions in int32 (bools have no vector type: the loop ran lane by lane).
        int32_t spec = 0, gloss = 0;
        for (int i = 0; i < n; ++i) {
            spec |= int32_t(ksR[i] > 0.0f) | int32_t(ksG[i] > 0.0f) | int32_t(ksB[i] > 0.0f);
            int32_t reflects = int32_t(rfR[i] > 0.0f) | int32_t(rfG[i] > 0.0f) | int32_t(rfB[i] > 0.0f);
            gloss |= int32_t(glossN[i] > 0.0f) & reflects;
        }
        anySpec = spec != 0;
        anyGloss = gloss != 0;
    }
    // The states' throughput, depth and (unless the caller has them) sample keys in SoA: a full packet
    // with AVX-512 gathers (the same words), else lane by lane (scalar stores that the vector loops
    // then read back stalled on store forwarding).
    SampleLanes ownKeys;
    bool gathered = false;
#if defined(__AVX512F__)
    static_assert(sizeof(PathState) == 36 && offsetof(PathState, key) == 12 &&
                      offsetof(PathState, depth) == 28,
                  "the gathers read PathState as 9 words: weight 0-2, key 3-6, depth in the low byte of 7");
    if (n == kPacketSize) {
        const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
        const __m512i word = _mm512_mullo_epi32(lane, _mm512_set1_epi32(9));
        const float* base = reinterpret_cast<const float*>(st);
        auto gatherWord = [&](int w) { // (masked: GCC 12's unmasked gather warns of an undefined operand)
            const __m512i at = _mm512_add_epi32(word, _mm512_set1_epi32(w));
            return _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff, at, base, 4);
        };
        _mm512_store_si512(wR, gatherWord(0));
        _mm512_store_si512(wG, gatherWord(1));
        _mm512_store_si512(wB, gatherWord(2));
        _mm512_store_si512(depth, _mm512_and_si512(gatherWord(7), _mm512_set1_epi32(0xff)));
        if (!cameraKeys) {
            _mm512_store_si512(ownKeys.x, gatherWord(3));
            _mm512_store_si512(ownKeys.y, gatherWord(4));
            _mm512_store_si512(ownKeys.sample, gatherWord(5));
            _mm512_store_si512(ownKeys.bounce, gatherWord(6));
            ownKeys.summarize(n);
        }
        gathered = true;
    }
#endif
    if (!gathered) {
        for (int i = 0; i < n; ++i) {
            wR[i] = st[i].weight.x; wG[i] = st[i].weight.y; wB[i] = st[i].weight.z;
            depth[i] = st[i].depth;
        }
        if (!cameraKeys) ownKeys.fill(n, [&](int i) -> const SampleKey& { return st[i].key; });
    }
    // Sample values, one call per dimension for the packet, for the dimensions some lane uses.
    const SampleLanes& keys = cameraKeys ? *cameraKeys : ownKeys;
    assert(keys.count == n);
    if (dielectric > 0) {
        float split[kPacketSize];
        ctx.sampler.get1DLanes(keys, Dim::Split, split);
        for (int i = 0; i < n; ++i)
            if (surface[i] == 2) {
                // Scalar (few lanes take it), through a one-lane result.
                ShadeResult d;
                d.radiance = {out.r[i], out.g[i], out.b[i]};
                d.child = false;
                shadeDielectric(ctx, *dielectricHits[i].mat, {ray.dirX[i], ray.dirY[i], ray.dirZ[i]}, ray.tfar[i],
                                dielectricHits[i].p, dielectricHits[i].nf, dielectricHits[i].ngf, dielectricHits[i].front,
                                st[i], split[i], d);
                out.r[i] = d.radiance.x; out.g[i] = d.radiance.y; out.b[i] = d.radiance.z;
                if (d.child) {
                    out.child[i] = 1;
                    out.childType[i] = d.childType;
                    out.cox[i] = d.childOrg.x; out.coy[i] = d.childOrg.y; out.coz[i] = d.childOrg.z;
                    out.cdx[i] = d.childDir.x; out.cdy[i] = d.childDir.y; out.cdz[i] = d.childDir.z;
                    out.childState[i] = d.childState;
                }
            }
    }
    if (lit + reflective == 0) return;
    alignas(64) float lu[kPacketSize], lv[kPacketSize], gu[kPacketSize], gv[kPacketSize];
    const LightSelection& L = ctx.lightSelection;
    uint32_t light[kPacketSize] = {};
    if (lit > 0 && !L.lights.empty()) {
        ctx.sampler.get2DLanes(keys, Dim::Light, lu, lv);
        if (L.lights.size() > 1) {
            float choice[kPacketSize];
            ctx.sampler.get1DLanes(keys, Dim::LightChoice, choice);
            pickLights(L, choice, n, light);
        }
    }
    if (glossy > 0) {
        ctx.sampler.get2DLanes(keys, Dim::Gloss, gu, gv);
    } else {
        for (int i = 0; i < kPacketSize; ++i) gu[i] = gv[i] = 0.0f;
    }

    // Direct lighting over the lanes (vectorised): one light per lane, chosen by power; shadow rays
    // from the plain surface lanes.
    if (lit > 0 && !L.lights.empty()) {
        // One light on every lane: its parameters broadcast; two: a select per parameter; more: a
        // gather per lane (gathers cost the most; a broadcast pass per light measured 3.6% slower
        // on billiards' two lights than gathering).
        LanesIn in{px, py, pz, nx, ny, nz, gx, gy, gz, ray.dirX, ray.dirY, ray.dirZ, wR, wG, wB, kdR, kdG, kdB,
                   ksR, ksG, ksB, phongN, rfR, rfG, rfB, glossN, lu, lv};
        if (L.rectsOnly) lightLanesOf<true>(anySpec, anyGloss, L, light, n, in, out);
        else lightLanesOf<false>(anySpec, anyGloss, L, light, n, in, out);
        for (int i = 0; i < n; ++i) {
            out.shadow[i] &= int32_t(surface[i] == 1);
            out.shadowLight[i] = light[i];
        }
    }
    // Glossy reflection over the lanes (vectorised, SoA stores), and whether some plain surface
    // lane's reflection is weak enough for Russian roulette (a reduction in the same loop).
    alignas(64) float glX[kPacketSize], glY[kPacketSize], glZ[kPacketSize], glR[kPacketSize], glG[kPacketSize],
        glB[kPacketSize], glPdf[kPacketSize];
    alignas(64) int32_t glOk[kPacketSize];
    int32_t anyWeak = 0;
    if (reflective > 0) {
        const ShadingSettings& rs = ctx.settings;
        for (int i = 0; i < n; ++i) {
            GlossLane l = glossLane(nx[i], ny[i], nz[i], gx[i], gy[i], gz[i], ray.dirX[i], ray.dirY[i], ray.dirZ[i],
                                    wR[i], wG[i], wB[i], rfR[i], rfG[i], rfB[i], glossN[i], gu[i], gv[i]);
            glX[i] = l.x; glY[i] = l.y; glZ[i] = l.z;
            glR[i] = l.r; glG[i] = l.g; glB[i] = l.b;
            glPdf[i] = l.pdf;
            glOk[i] = l.ok;
            anyWeak |= int32_t(surface[i] == 1) & l.ok & int32_t(throughput(l.r, l.g, l.b) < rs.rouletteWeight) &
                       int32_t(depth[i] + 1 <= rs.maxDepth);
        }
    } else {
        for (int i = 0; i < kPacketSize; ++i) glOk[i] = 0;
    }
    // Roulette values for the packet when some lane's reflection is weak.
    alignas(64) float roulette[kPacketSize] = {};
    if (anyWeak) ctx.sampler.get1DLanes(keys, Dim::Roulette, roulette);
    // The reflection rays' origins over all lanes (vectorised; only traced lanes' are used).
    alignas(64) float rox[kPacketSize], roy[kPacketSize], roz[kPacketSize];
    if (reflective > 0)
        for (int i = 0; i < n; ++i) {
            glm::vec3 o = offsetRayOrigin({px[i], py[i], pz[i]}, {gx[i], gy[i], gz[i]});
            rox[i] = o.x; roy[i] = o.y; roz[i] = o.z;
        }
    // Each surface lane's reflection: a child ray, the environment past the depth limit, or nothing:
    // fateLane over all lanes (vectorised, no branch per lane), then the traced and environment lanes
    // from bit masks.
    const ShadingSettings& fs = ctx.settings;
    alignas(64) float fR[kPacketSize], fG[kPacketSize], fB[kPacketSize];
    alignas(64) int32_t traced[kPacketSize];
    uint32_t tracedMask = 0, environmentMask = 0;
    if (reflective > 0)
        for (int i = 0; i < n; ++i) {
            FateLane f = fateLane(int32_t(surface[i] == 1) & glOk[i], depth[i], fs.maxDepth, fs.rouletteWeight, glR[i],
                                  glG[i], glB[i], roulette[i]);
            fR[i] = f.r; fG[i] = f.g; fB[i] = f.b;
            traced[i] = f.traced;
            environmentMask |= uint32_t(f.environment) << i;
            tracedMask |= uint32_t(f.traced) << i;
        }
    for (uint32_t m = environmentMask; m; m &= m - 1) { // past the depth limit: rare
        int i = __builtin_ctz(m);
        glm::vec3 e = glm::vec3(fR[i], fG[i], fB[i]) * environmentRadiance(scene.environment, {glX[i], glY[i], glZ[i]});
        out.r[i] += e.x; out.g[i] += e.y; out.b[i] += e.z;
    }
    // The traced lanes' rays: without a glass lane's child to keep, written over every lane
    // (vectorised; only those with child set are read), else lane by lane; then their path states.
    if (tracedMask && dielectric == 0) {
        for (int i = 0; i < n; ++i) {
            out.child[i] = traced[i];
            out.childType[i] = RayType::Reflection;
            out.cox[i] = rox[i]; out.coy[i] = roy[i]; out.coz[i] = roz[i];
            out.cdx[i] = glX[i]; out.cdy[i] = glY[i]; out.cdz[i] = glZ[i];
        }
    } else {
        for (uint32_t m = tracedMask; m; m &= m - 1) {
            int i = __builtin_ctz(m);
            out.child[i] = 1;
            out.childType[i] = RayType::Reflection;
            out.cox[i] = rox[i]; out.coy[i] = roy[i]; out.coz[i] = roz[i];
            out.cdx[i] = glX[i]; out.cdy[i] = glY[i]; out.cdz[i] = glZ[i];
        }
    }
    for (uint32_t m = tracedMask; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        setChildState(out.childState[i], st[i], {fR[i], fG[i], fB[i]}, glPdf[i]);
    }
}

glm::vec3 materialAlbedo(const Material& m, float cosO, int n) {
    // The view ray arrives at angle acos(cosO) off the normal +z; incident directions stratified on
    // the hemisphere (uniform in cos theta and phi: pdf 1 / (2 pi)).
    float sinO = std::sqrt(std::max(0.0f, 1.0f - cosO * cosO));
    glm::vec3 d(sinO, 0.0f, -cosO);
    double sum[3] = {0, 0, 0};
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            float c = (float(a) + 0.5f) / float(n), phi = 2.0f * kPi * (float(b) + 0.5f) / float(n);
            float s = std::sqrt(1.0f - c * c);
            glm::vec3 wi(s * std::cos(phi), s * std::sin(phi), c);
            Rgb f = surfaceBrdf(c, d.z, glm::dot(wi, d), m.diffuse.x, m.diffuse.y, m.diffuse.z, m.specular.x,
                                m.specular.y, m.specular.z, m.phongExponent, m.reflect.x, m.reflect.y, m.reflect.z);
            double w = double(c) * 2.0 * double(kPi) / double(n * n);
            sum[0] += f.r * w;
            sum[1] += f.g * w;
            sum[2] += f.b * w;
        }
    // The reflection ray carries F, the whole lobe (samples below the surface are folded back).
    glm::vec3 refl(0.0f);
    if (m.reflects()) refl = {schlick(cosO, m.reflect.x), schlick(cosO, m.reflect.y), schlick(cosO, m.reflect.z)};
    return glm::vec3(float(sum[0]), float(sum[1]), float(sum[2])) + refl;
}

} // namespace drt
