// The tracer's instrumented mode: meshes as Embree user geometry whose callbacks run the project's
// own ray-triangle test and count it per ray type; and the cut-out meshes' filter.
#include <algorithm>
#include <cmath>

#include "renderer/trace/embree_scene.h"

namespace drt {

namespace {

thread_local uint64_t tlTests[kRayTypeCount] = {};
thread_local int tlType = 0;

/// The triangle's corners at time `time` (linear between the two time steps around it, as Embree
/// interpolates triangle meshes).
inline void cornersAt(const UserMesh& u, unsigned prim, float time, glm::vec3& a, glm::vec3& b,
                      glm::vec3& c) {
    const glm::uvec3 t = u.mesh->triangles[prim];
    if (u.steps == 1) {
        const auto& p = u.mesh->positions;
        a = p[t.x], b = p[t.y], c = p[t.z];
        return;
    }
    float f = std::clamp(time, 0.0f, 1.0f) * float(u.steps - 1);
    unsigned k = std::min(unsigned(f), u.steps - 2);
    float w = f - float(k);
    const auto& p0 = u.mesh->stepPositions(k);
    const auto& p1 = u.mesh->stepPositions(k + 1);
    a = p0[t.x] * (1.0f - w) + p1[t.x] * w;
    b = p0[t.y] * (1.0f - w) + p1[t.y] * w;
    c = p0[t.z] * (1.0f - w) + p1[t.z] * w;
}

/// Moller-Trumbore: the hit distance and barycentrics (u for b, v for c), false for a miss.
inline bool rayTriangle(glm::vec3 o, glm::vec3 d, glm::vec3 a, glm::vec3 b, glm::vec3 c, float tnear,
                        float tfar, float& t, float& u, float& v, glm::vec3& ng) {
    glm::vec3 e1 = b - a, e2 = c - a;
    glm::vec3 pv = glm::cross(d, e2);
    float det = glm::dot(e1, pv);
    if (det == 0.0f || !std::isfinite(det)) return false;
    float inv = 1.0f / det;
    glm::vec3 tv = o - a;
    u = glm::dot(tv, pv) * inv;
    if (u < 0.0f || u > 1.0f) return false;
    glm::vec3 qv = glm::cross(tv, e1);
    v = glm::dot(d, qv) * inv;
    if (v < 0.0f || u + v > 1.0f) return false;
    t = glm::dot(e2, qv) * inv;
    ng = glm::cross(e1, e2); // Embree's convention for Ng (unnormalised, (b - a) x (c - a))
    return t > tnear && t < tfar;
}

/// One lane's counted test against triangle `prim` at the lane's time.
inline bool testLane(const UserMesh& u, unsigned prim, RTCRayN* ray, unsigned N, unsigned i, float& t,
                     float& bu, float& bv, glm::vec3& ng) {
    tlTests[tlType] += 1;
    glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
    glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
    glm::vec3 a, b, c;
    cornersAt(u, prim, RTCRayN_time(ray, N, i), a, b, c);
    return rayTriangle(o, d, a, b, c, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), t, bu, bv, ng);
}

} // namespace

bool AlphaMask::cut(unsigned prim, float u, float v, uint32_t ray) const {
    float alpha = material->baseAlpha;
    const TextureRef& r = material->baseColorTexture;
    const std::vector<glm::vec2>& uvs = r.set == 1 && !mesh->uvs1.empty() ? mesh->uvs1 : mesh->uvs;
    if (r.used() && textures && !uvs.empty()) {
        const glm::uvec3 t = mesh->triangles[prim];
        glm::vec2 uv = uvs[t.x] * (1.0f - u - v) + uvs[t.y] * u + uvs[t.z] * v;
        alpha *= textures->lookup(r.image, r.apply(uv), 0.0f).w;
    }
    if (!material->alphaBlend) return alpha < material->alphaCutoff;
    // (0, 1]: alpha 0 is always cut, alpha 1 never.
    float threshold = float((hashWords(ray, prim) >> 8) + 1u) * 0x1p-24f;
    return alpha < threshold;
}

/// rayKey of lane i of an Embree ray block.
inline uint32_t laneKey(const RTCRayN* ray, unsigned N, unsigned i) {
    RTCRayN* r = const_cast<RTCRayN*>(ray);
    return rayKey(RTCRayN_org_x(r, N, i), RTCRayN_org_y(r, N, i), RTCRayN_org_z(r, N, i),
                  RTCRayN_dir_x(r, N, i), RTCRayN_dir_y(r, N, i), RTCRayN_dir_z(r, N, i));
}

void userBounds(const RTCBoundsFunctionArguments* args) {
    const auto& u = *static_cast<const UserMesh*>(args->geometryUserPtr);
    const glm::uvec3 t = u.mesh->triangles[args->primID];
    const auto& p = u.mesh->stepPositions(args->timeStep);
    glm::vec3 lo = glm::min(p[t.x], glm::min(p[t.y], p[t.z])),
              hi = glm::max(p[t.x], glm::max(p[t.y], p[t.z]));
    // A little padding: the test below must not reject hits at the box's faces.
    glm::vec3 pad = 1e-6f * (glm::abs(lo) + glm::abs(hi)) + 1e-12f;
    lo -= pad, hi += pad;
    *args->bounds_o = RTCBounds{lo.x, lo.y, lo.z, 0.0f, hi.x, hi.y, hi.z, 0.0f};
}

void userIntersect(const RTCIntersectFunctionNArguments* args) {
    const auto& u = *static_cast<const UserMesh*>(args->geometryUserPtr);
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        float t, bu, bv;
        glm::vec3 ng;
        if (!testLane(u, args->primID, ray, args->N, i, t, bu, bv, ng)) continue;
        if (u.mask && u.mask->cut(args->primID, bu, bv, laneKey(ray, args->N, i))) continue;
        RTCRayN_tfar(ray, args->N, i) = t;
        RTCHitN_Ng_x(hit, args->N, i) = ng.x;
        RTCHitN_Ng_y(hit, args->N, i) = ng.y;
        RTCHitN_Ng_z(hit, args->N, i) = ng.z;
        RTCHitN_u(hit, args->N, i) = bu;
        RTCHitN_v(hit, args->N, i) = bv;
        RTCHitN_primID(hit, args->N, i) = args->primID;
        RTCHitN_geomID(hit, args->N, i) = args->geomID;
        RTCHitN_instID(hit, args->N, i, 0) =
            args->context->instID[0]; // (the instance it was reached through)
    }
}

void userOccluded(const RTCOccludedFunctionNArguments* args) {
    const auto& u = *static_cast<const UserMesh*>(args->geometryUserPtr);
    RTCRayN* ray = args->ray;
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        float t, bu, bv;
        glm::vec3 ng;
        if (testLane(u, args->primID, ray, args->N, i, t, bu, bv, ng) &&
            !(u.mask && u.mask->cut(args->primID, bu, bv, laneKey(ray, args->N, i))))
            RTCRayN_tfar(ray, args->N, i) = -INFINITY;
    }
}

/// Embree's filter for hits on a cut-out mesh (closest hits and occlusion alike): hits where the
/// mask cuts the surface away are refused, so rays and shadows pass through the holes.
void alphaFilter(const RTCFilterFunctionNArguments* args) {
    const auto& mask = *static_cast<const AlphaMask*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        if (mask.cut(RTCHitN_primID(args->hit, args->N, i), RTCHitN_u(args->hit, args->N, i),
                     RTCHitN_v(args->hit, args->N, i), laneKey(args->ray, args->N, i)))
            args->valid[i] = 0;
    }
}

void Tracer::countAs(RayType type) {
    tlType = int(type);
}
uint64_t Tracer::triangleTests(RayType type) {
    return tlTests[size_t(type)];
}

} // namespace drt
