#pragma once
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "renderer/kernels/common.h"
#include "renderer/kernels/offset.h"
#include "renderer/scene/scene.h"
#include "renderer/trace/packet.h"

namespace drt {

/// A ray's hit as shading sees it: the point, the normals facing the ray, the material.
struct LaneHit {
    glm::vec3 p, nf, ngf; // point, shading and geometric normal facing the incoming ray
    bool front;
    const Material* mat;
    float off; // how far rays leaving p move off the surface (originOffset)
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

/// Barycentric interpolation of corner values a, b, c at (u, v) as explicit fused multiply-adds in one
/// order: the same bits in a packet loop and in a per-ray function whatever the compiler contracts
/// (contracted sums differed between the twins in the last bit, and at a sphere's rim that moved a
/// reflection ray across a light's edge).
inline float interpolateCorners(float a, float b, float c, float u, float v) {
    return std::fma(c, v, std::fma(b, u, a * (1.0f - u - v)));
}
inline glm::vec3 interpolateCorners(glm::vec3 a, glm::vec3 b, glm::vec3 c, float u, float v) {
    return {interpolateCorners(a.x, b.x, c.x, u, v), interpolateCorners(a.y, b.y, c.y, u, v),
            interpolateCorners(a.z, b.z, c.z, u, v)};
}

/// The interpolated vertex normal of a hit (unnormalised; at the ray's time for moving meshes),
/// or zero for a mesh without normals: the per-lane loads of shading.
/// Kept out of line: its products and sums then fuse into FMAs the same way for every caller (inlined
/// into one caller, the vectoriser fused another product of the same sum and the last bit moved).
__attribute__((noinline)) inline glm::vec3 fetchVertexNormal(const Mesh& mesh, uint32_t primID, float u,
                                                             float v, float time) {
    if (mesh.normals.empty()) return glm::vec3(0.0f);
    if (mesh.normalsClose.empty() || !(time > 0.0f)) {
        glm::vec3 n0, n1, n2;
        cornerNormalsOf(mesh, primID, n0, n1, n2);
        return interpolateCorners(n0, n1, n2, u, v);
    }
    const glm::uvec3 tri = mesh.triangles[primID];
    auto at = [&](const std::vector<glm::vec3>& n) {
        return interpolateCorners(n[tri.x], n[tri.y], n[tri.z], u, v);
    };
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
    // Ng scaled to its largest coordinate before its length: Embree's Ng is the edges' cross product,
    // whose square overflows for triangles past 1e9 and underflows below 1e-10.
    float ngMax = std::abs(ngx), ay = std::abs(ngy), az = std::abs(ngz);
    ngMax = ngMax > ay ? ngMax : ay;
    ngMax = ngMax > az ? ngMax : az;
    float ngScale = 1.0f / ngMax;
    ngx *= ngScale, ngy *= ngScale, ngz *= ngScale;
    float ngLen = std::sqrt(ngx * ngx + ngy * ngy + ngz * ngz);
    bool degenerate = !(ngLen > 0.0f) | !(ngLen <= 3.4e38f); // zero, NaN or infinite (Ng or its scale)
    float inv = 1.0f / (degenerate ? 1.0f : ngLen);
    float gx = degenerate ? -dx : ngx * inv, gy = degenerate ? -dy : ngy * inv,
          gz = degenerate ? -dz : ngz * inv;
    float len = std::sqrt(snx * snx + sny * sny + snz * snz);
    bool hasNormal = (len > 0.0f) & (len <= 3.4e38f); // finite and non-zero
    float invLen = 1.0f / (hasNormal ? len : 1.0f);
    float nx = hasNormal ? snx * invLen : gx, ny = hasNormal ? sny * invLen : gy,
          nz = hasNormal ? snz * invLen : gz;
    // The geometric normal on the side the shading normal faces.
    bool flip = hasNormal & (nx * gx + ny * gy + nz * gz < 0.0f);
    gx = flip ? -gx : gx;
    gy = flip ? -gy : gy;
    gz = flip ? -gz : gz;
    bool front = dx * gx + dy * gy + dz * gz < 0.0f;
    float sgn = front ? 1.0f : -1.0f;
    LaneFrame f;
    f.nx = nx * sgn;
    f.ny = ny * sgn;
    f.nz = nz * sgn;
    f.gx = gx * sgn;
    f.gy = gy * sgn;
    f.gz = gz * sgn;
    // A shading normal on the far side of the surface falls back to the geometric one.
    bool below = f.nx * f.gx + f.ny * f.gy + f.nz * f.gz <= 0.0f;
    f.nx = below ? f.gx : f.nx;
    f.ny = below ? f.gy : f.ny;
    f.nz = below ? f.gz : f.nz;
    f.front = front;
    return f;
}

/// The placement of the instance a hit is on at the ray's time (instID: the tracer's instance index;
/// kInvalidId, a placed mesh: null, and `own` untouched).
inline const Placement* hitPlacement(const Scene& scene, uint32_t instID, float time, Placement& own) {
    if (instID == kInvalidId) return nullptr;
    const Instance& in = scene.instances[instID];
    if (!in.moving()) return &in.place;
    own = in.at(time);
    return &own;
}

/// The hit distance t in the hit mesh's own space, for texture footprints (an instance's prototype
/// is scaled by its transform).
inline float meshDistance(const Placement* pl, float t) {
    return pl ? t / pl->lengthScale : t;
}

/// A shading normal of the hit mesh in world space: an instance's prototype's turned by the
/// instance (the tracer gives the geometric normal in world space already).
inline glm::vec3 placedNormal(const Placement* pl, glm::vec3 sn) {
    return pl ? turnNormal(pl->normalToWorld, sn) : sn;
}

/// The texture coordinates of a hit (barycentrics u, v on triangle primID) and the texture filter's
/// footprint there: the sample spacing at the hit's distance t (pixelSpread: the angle between
/// neighbouring samples' camera rays; ray cones are not tracked through bounces), mapped to texture
/// space by the triangle's ratio of texture to world area.
inline glm::vec2 hitTexcoords(const Mesh& mesh, uint32_t primID, float u, float v, float t, float pixelSpread,
                              float& width, int set = 0) {
    const std::vector<glm::vec2>& uvs = set == 1 && !mesh.uvs1.empty() ? mesh.uvs1 : mesh.uvs;
    const glm::uvec3 tri = mesh.triangles[primID];
    glm::vec2 uv = uvs[tri.x] * (1.0f - u - v) + uvs[tri.y] * u + uvs[tri.z] * v;
    glm::vec3 e1 = mesh.positions[tri.y] - mesh.positions[tri.x],
              e2 = mesh.positions[tri.z] - mesh.positions[tri.x];
    glm::vec2 t1 = uvs[tri.y] - uvs[tri.x], t2 = uvs[tri.z] - uvs[tri.x];
    float worldArea = glm::length(glm::cross(e1, e2));
    float uvArea = std::abs(t1.x * t2.y - t1.y * t2.x);
    width = worldArea > 0.0f ? pixelSpread * t * std::sqrt(uvArea / worldArea) : 0.0f;
    return uv;
}

/// The shading normal sn at a hit bent by the material's normal map (glTF's normalTexture: a
/// tangent-space normal (2 rgb - 1) with x and y times normalScale, in the frame of the mesh's
/// interpolated tangent, made perpendicular to sn, the bitangent sn x tangent times its sign, and sn).
/// Meshes without tangents (or no texture set) keep sn. On an instance (inst), sn is in world space
/// and the tangent is turned by the instance, as the mesh's copy would be.
inline glm::vec3 normalMapped(const Scene& scene, const Mesh& mesh, const Material& m, uint32_t primID,
                              float u, float v, float t, float pixelSpread, glm::vec3 sn,
                              const Placement* inst = nullptr) {
    const TextureSet* textures = scene.textures.get();
    if (!textures || mesh.tangents.empty() || mesh.uvs.empty() || !m.normalTexture.used()) return sn;
    float width;
    const TextureRef& r = m.normalTexture;
    glm::vec2 uv = hitTexcoords(mesh, primID, u, v, t, pixelSpread, width, r.set);
    glm::vec3 c(textures->lookup(r.image, r.apply(uv), width * glm::length(r.row0)));
    glm::vec3 ts = c * 2.0f - 1.0f;
    ts.x *= m.normalScale, ts.y *= m.normalScale;
    const glm::uvec3 tri = mesh.triangles[primID];
    glm::vec4 t0 = mesh.tangents[tri.x], t1 = mesh.tangents[tri.y], t2 = mesh.tangents[tri.z];
    glm::vec3 tan = glm::vec3(t0) * (1.0f - u - v) + glm::vec3(t1) * u + glm::vec3(t2) * v;
    if (inst) tan = glm::mat3(inst->world) * tan;
    // (a mesh without vertex normals: its face's, counter-clockwise in front as glTF's)
    glm::vec3 n = sn;
    if (!(glm::length(n) > 0.0f)) {
        n = glm::cross(mesh.positions[tri.y] - mesh.positions[tri.x],
                       mesh.positions[tri.z] - mesh.positions[tri.x]);
        if (inst)
            n = inst->normalToWorld * n * (glm::determinant(glm::mat3(inst->world)) < 0.0f ? -1.0f : 1.0f);
    }
    float nl = glm::length(n);
    if (!(nl > 0.0f) || !std::isfinite(nl)) return sn;
    n /= nl;
    tan -= n * glm::dot(n, tan);
    float tl = glm::length(tan);
    if (!(tl > 0.0f)) return sn;
    tan /= tl;
    glm::vec3 bit = glm::cross(n, tan) * (t0.w < 0.0f ? -1.0f : 1.0f);
    glm::vec3 out = tan * ts.x + bit * ts.y + n * ts.z;
    float ol = glm::length(out);
    return ol > 0.0f && std::isfinite(ol) ? out / ol : sn;
}

/// The hit point (org + t dir: the vertex arrays stay cold, and the few-ulp origin offset covers
/// its rounding and t's near the origin or far from it), normals, material and origin offset of a
/// ray's hit (on instance instID, or kInvalidId).
inline LaneHit gatherHit(const Scene& scene, glm::vec3 org, glm::vec3 dir, float t, float time,
                         uint32_t geomID, uint32_t instID, uint32_t primID, float u, float v, glm::vec3 ngRaw,
                         float pixelSpread = 0.0f) {
    const Mesh& mesh = scene.meshes[geomID];
    Placement own;
    const Placement* pl = hitPlacement(scene, instID, time, own);
    glm::vec3 sn = placedNormal(pl, fetchVertexNormal(mesh, primID, u, v, time));
    if (!mesh.tangents.empty())
        sn = normalMapped(scene, mesh, scene.materials[mesh.material], primID, u, v, meshDistance(pl, t),
                          pixelSpread, sn, pl);
    LaneFrame f = laneFrame(dir.x, dir.y, dir.z, ngRaw.x, ngRaw.y, ngRaw.z, sn.x, sn.y, sn.z);
    glm::vec3 p = org + dir * t;
    return {p,
            {f.nx, f.ny, f.nz},
            {f.gx, f.gy, f.gz},
            f.front != 0,
            &scene.materials[mesh.material],
            originOffset(p, {f.gx, f.gy, f.gz}, hitReach(dir, t))};
}

/// A textured material's parameters at a hit: the base colour texture scales diffuse and (for
/// metals) the reflectance, the emissive texture the emission. The filter footprint is the sample
/// spacing at the hit's distance (ray cones are not tracked through bounces), mapped to texture
/// space by the triangle's ratio of texture to world area.
struct SurfaceColors {
    glm::vec3 diffuse, reflect, emission;
    float metallic = 0.0f, roughness = 0.0f; // (metallic-roughness materials: theirs at the hit)
};

/// A material's colours where no texture changes them.
inline SurfaceColors untexturedColors(const Material& m) {
    return {m.diffuse, m.reflect, m.emission, m.metallic, m.roughness};
}

/// `pixelSpread`: the angle between neighbouring samples' camera rays.
inline SurfaceColors texturedColors(const Scene& scene, float pixelSpread, const Mesh& mesh,
                                    const Material& m, uint32_t primID, float u, float v, float t) {
    SurfaceColors c = untexturedColors(m);
    glm::vec3 base = m.baseColor;
    bool baseChanged = false;
    if (m.vertexColors && !mesh.colors.empty()) { // glTF's COLOR_0 scales the base colour
        const glm::uvec3 tri = mesh.triangles[primID];
        base *= mesh.colors[tri.x] * (1.0f - u - v) + mesh.colors[tri.y] * u + mesh.colors[tri.z] * v;
        baseChanged = true;
    }
    const TextureSet* textures = scene.textures.get();
    bool mapped = textures && !mesh.uvs.empty();
    float width = 0.0f, width1 = 0.0f;
    glm::vec2 uv = mapped ? hitTexcoords(mesh, primID, u, v, t, pixelSpread, width) : glm::vec2(0.0f);
    glm::vec2 uv1 = mapped && !mesh.uvs1.empty() ? hitTexcoords(mesh, primID, u, v, t, pixelSpread, width1, 1)
                                                 : uv; // (TEXCOORD_1, for the textures that name it)
    width1 = mesh.uvs1.empty() ? width : width1;
    auto look = [&](const TextureRef& r) {
        bool second = r.set == 1;
        return textures->lookup(r.image, r.apply(second ? uv1 : uv),
                                (second ? width1 : width) * glm::length(r.row0));
    };
    if (mapped && m.baseColorTexture.used()) base *= glm::vec3(look(m.baseColorTexture)), baseChanged = true;
    if (mapped && m.metallicRoughnessTexture.used()) { // glTF: roughness in green, metalness in blue (linear)
        glm::vec4 mr = look(m.metallicRoughnessTexture);
        c.roughness = m.roughness * mr.y;
        c.metallic = m.metallic * mr.z;
        baseChanged = true;
    }
    if (baseChanged) {
        c.diffuse = base * (1.0f - c.metallic);
        if (m.metallicRoughness || (m.metallic > 0.0f && m.reflects()))
            c.reflect = glm::mix(glm::vec3(m.dielectricReflect), base, c.metallic);
    }
    if (mapped && m.emissiveTexture.used()) c.emission = m.emission * glm::vec3(look(m.emissiveTexture));
    return c;
}

} // namespace drt
