#include "renderer/trace/tracer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <mutex>

#include <embree3/rtcore.h>

#include "common/error.h"

namespace drt {

// The project's packet types must match Embree's so they cross the boundary as they are.
static_assert(sizeof(Ray16) == sizeof(RTCRay16) && offsetof(Ray16, tfar) == offsetof(RTCRay16, tfar) &&
              offsetof(Ray16, time) == offsetof(RTCRay16, time) &&
              offsetof(Ray16, flags) == offsetof(RTCRay16, flags));
static_assert(sizeof(Hit16) == sizeof(RTCHit16) && offsetof(Hit16, geomID) == offsetof(RTCHit16, geomID));
static_assert(sizeof(RayHit16) == sizeof(RTCRayHit16) &&
              offsetof(RayHit16, hit) == offsetof(RTCRayHit16, hit));
static_assert(sizeof(RayHit1) == sizeof(RTCRayHit) &&
              offsetof(RayHit1, ngX) == offsetof(RTCRayHit, hit.Ng_x) &&
              offsetof(RayHit1, geomID) == offsetof(RTCRayHit, hit.geomID));

namespace {

/// Embree reports errors through this callback; the message is kept and thrown after the call.
struct DeviceErrors {
    std::mutex mutex;
    std::string first;
};

void onEmbreeError(void* user, RTCError code, const char* str) {
    auto* errors = static_cast<DeviceErrors*>(user);
    std::lock_guard<std::mutex> lock(errors->mutex);
    if (errors->first.empty())
        errors->first =
            "error " + std::to_string(int(code)) + (str ? std::string(": ") + str : std::string());
}

bool hostHasAvx512() {
    return __builtin_cpu_supports("avx512f");
}

// --- instrumented mode: triangles as user geometry --------------------------------------------

thread_local uint64_t tlTests[kRayTypeCount] = {};
thread_local int tlType = 0;

/// A cut-out mesh's alpha mask (glTF alphaMode MASK): its base colour's alpha, by its texture at the
/// finest level, against the cutoff.
struct AlphaMask {
    const Mesh* mesh;
    const Material* material;
    const TextureSet* textures;
    /// True when the surface is cut away at barycentrics (u, v) of triangle prim.
    bool cut(unsigned prim, float u, float v) const {
        const std::vector<glm::vec2>& uvs =
            material->baseColorTexture.set == 1 && !mesh->uvs1.empty() ? mesh->uvs1 : mesh->uvs;
        const glm::uvec3 t = mesh->triangles[prim];
        glm::vec2 uv = uvs[t.x] * (1.0f - u - v) + uvs[t.y] * u + uvs[t.z] * v;
        const TextureRef& r = material->baseColorTexture;
        float alpha = material->baseAlpha * textures->lookup(r.image, r.apply(uv), 0.0f).w;
        return alpha < material->alphaCutoff;
    }
};

/// A mesh as user geometry: its vertices per time step and its triangles (and its cut-out mask).
struct UserMesh {
    const Mesh* mesh;
    unsigned id, steps;
    const AlphaMask* mask = nullptr;
};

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

void userIntersect(const RTCIntersectFunctionNArguments* args) {
    const auto& u = *static_cast<const UserMesh*>(args->geometryUserPtr);
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        float t, bu, bv;
        glm::vec3 ng;
        if (!testLane(u, args->primID, ray, args->N, i, t, bu, bv, ng)) continue;
        if (u.mask && u.mask->cut(args->primID, bu, bv)) continue;
        RTCRayN_tfar(ray, args->N, i) = t;
        RTCHitN_Ng_x(hit, args->N, i) = ng.x;
        RTCHitN_Ng_y(hit, args->N, i) = ng.y;
        RTCHitN_Ng_z(hit, args->N, i) = ng.z;
        RTCHitN_u(hit, args->N, i) = bu;
        RTCHitN_v(hit, args->N, i) = bv;
        RTCHitN_primID(hit, args->N, i) = args->primID;
        RTCHitN_geomID(hit, args->N, i) = args->geomID;
        RTCHitN_instID(hit, args->N, i, 0) = RTC_INVALID_GEOMETRY_ID;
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
            !(u.mask && u.mask->cut(args->primID, bu, bv)))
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
                     RTCHitN_v(args->hit, args->N, i)))
            args->valid[i] = 0;
    }
}

} // namespace

struct Tracer::Impl {
    DeviceErrors errors;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    struct Moving {
        unsigned id, steps; // geometry id (= mesh index) and its time steps
    };
    std::vector<Moving> moving;
    bool instrumented = false;
    std::vector<std::unique_ptr<UserMesh>> userMeshes; // instrumented mode's geometry user data
    std::vector<std::unique_ptr<AlphaMask>> masks;     // cut-out meshes' filter user data

    /// Makes the mesh's Embree geometry and attaches it under `id`. Static meshes get one time step;
    /// moving meshes shutter open, close and any steps between, and Embree interpolates each ray's
    /// triangle at the ray's own time.
    /// Mesh id's cut-out mask (kept in `masks`), or null when its material has none.
    const AlphaMask* maskOf(const Scene& sc, const Mesh& m, unsigned id) {
        const Material& mat = sc.materials[m.material];
        if (!(mat.alphaCutoff >= 0.0f && mat.baseColorTexture.used() && !m.uvs.empty() && sc.textures))
            return nullptr;
        if (masks.size() <= id) masks.resize(id + 1);
        masks[id] = std::make_unique<AlphaMask>(AlphaMask{&m, &mat, sc.textures.get()});
        return masks[id].get();
    }

    void attach(const Scene& sc, const Mesh& m, unsigned id) {
        unsigned steps = m.timeSteps();
        const AlphaMask* mask = maskOf(sc, m, id);
        if (instrumented) {
            // User geometry with the project's own triangle test (counted per ray type).
            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
            if (userMeshes.size() <= id) userMeshes.resize(id + 1);
            userMeshes[id] = std::make_unique<UserMesh>(UserMesh{&m, id, steps, mask});
            rtcSetGeometryUserPrimitiveCount(geom, unsigned(m.triangles.size()));
            rtcSetGeometryTimeStepCount(geom, steps);
            rtcSetGeometryUserData(geom, userMeshes[id].get());
            rtcSetGeometryBoundsFunction(geom, userBounds, nullptr);
            rtcSetGeometryIntersectFunction(geom, userIntersect);
            rtcSetGeometryOccludedFunction(geom, userOccluded);
            if (m.moving()) rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_REFIT);
            rtcCommitGeometry(geom);
            rtcAttachGeometryByID(scene, geom, id);
            rtcReleaseGeometry(geom);
            return;
        }
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        rtcSetGeometryTimeStepCount(geom, steps);
        for (unsigned t = 0; t < steps; ++t) {
            const auto& src = m.stepPositions(t);
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
                geom, RTC_BUFFER_TYPE_VERTEX, t, RTC_FORMAT_FLOAT3, 3 * sizeof(float), src.size()));
            if (!v) break;
            std::memcpy(v, src.data(), src.size() * 3 * sizeof(float));
        }
        auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
        if (idx) std::memcpy(idx, m.triangles.data(), m.triangles.size() * 3 * sizeof(unsigned));
        if (mask) { // a cut-out: Embree asks the mask about every hit it finds on it
            rtcSetGeometryUserData(geom, const_cast<AlphaMask*>(mask));
            rtcSetGeometryIntersectFilterFunction(geom, alphaFilter);
            rtcSetGeometryOccludedFilterFunction(geom, alphaFilter);
        }
        if (m.moving()) rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_REFIT);
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(scene, geom, id);
        rtcReleaseGeometry(geom);
    }

    void check(const char* what) {
        std::lock_guard<std::mutex> lock(errors.mutex);
        if (!errors.first.empty()) throw Error("embree", std::string(what) + ": " + errors.first);
    }
};

Tracer::Tracer(const Scene& scene, TraceWidth width, bool robust, bool instrumented)
    : impl_(std::make_unique<Impl>()), width_(width) {
    if (width_ == TraceWidth::Auto) width_ = hostHasAvx512() ? TraceWidth::W16 : TraceWidth::W8x2;
    Impl& s = *impl_;
    s.instrumented = instrumented;
    s.device = rtcNewDevice("verbose=0");
    if (!s.device)
        throw Error("embree",
                    "cannot create device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(s.device, onEmbreeError, &s.errors);

    s.scene = rtcNewScene(s.device);
    rtcSetSceneFlags(s.scene, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_HIGH);
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh& m = scene.meshes[i];
        if (m.triangles.empty()) continue;
        s.attach(scene, m, unsigned(i));
        if (m.moving()) s.moving.push_back({unsigned(i), m.timeSteps()});
        s.check("building geometry");
    }
    rtcCommitScene(s.scene);
    s.check("building the scene");
}

Tracer::~Tracer() {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
    if (impl_->device) rtcReleaseDevice(impl_->device);
}

void Tracer::updateMovingGeometry(const Scene& scene) {
    Impl& s = *impl_;
    for (Impl::Moving& mv : s.moving) {
        const Mesh& m = scene.meshes[mv.id];
        if (m.timeSteps() != mv.steps) {
            // The turn in this frame's shutter needs another number of time steps: a new geometry.
            rtcDetachGeometry(s.scene, mv.id);
            s.attach(scene, m, mv.id);
            mv.steps = m.timeSteps();
            continue;
        }
        if (mv.id < s.masks.size() && s.masks[mv.id]) s.masks[mv.id]->mesh = &m; // (the refreshed mesh)
        RTCGeometry geom = rtcGetGeometry(s.scene, mv.id);
        if (s.instrumented) {
            // User geometry reads the mesh itself (the scene's, refreshed): new bounds only.
            s.userMeshes[mv.id]->mesh = &m;
            rtcCommitGeometry(geom);
            continue;
        }
        for (unsigned t = 0; t < mv.steps; ++t) {
            auto* v = static_cast<float*>(rtcGetGeometryBufferData(geom, RTC_BUFFER_TYPE_VERTEX, t));
            const auto& src = m.stepPositions(t);
            std::memcpy(v, src.data(), src.size() * 3 * sizeof(float));
            rtcUpdateGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, t);
        }
        rtcCommitGeometry(geom);
    }
    rtcCommitScene(s.scene);
    s.check("updating moving geometry");
}

bool Tracer::instrumented() const {
    return impl_->instrumented;
}
void Tracer::countAs(RayType type) {
    tlType = int(type);
}
uint64_t Tracer::triangleTests(RayType type) {
    return tlTests[size_t(type)];
}

const char* Tracer::widthName(TraceWidth w) {
    switch (w) {
    case TraceWidth::W16:
        return "16";
    case TraceWidth::W8x2:
        return "2x8";
    case TraceWidth::Adaptive:
        return "adaptive";
    default:
        return "auto";
    }
}

namespace {

/// Copies lanes [off, off+8) of a 16-wide packet into an 8-wide Embree packet.
void toRay8(const Ray16& r, int off, RTCRay8& o) {
    std::memcpy(o.org_x, r.orgX + off, 32);
    std::memcpy(o.org_y, r.orgY + off, 32);
    std::memcpy(o.org_z, r.orgZ + off, 32);
    std::memcpy(o.tnear, r.tnear + off, 32);
    std::memcpy(o.dir_x, r.dirX + off, 32);
    std::memcpy(o.dir_y, r.dirY + off, 32);
    std::memcpy(o.dir_z, r.dirZ + off, 32);
    std::memcpy(o.time, r.time + off, 32);
    std::memcpy(o.tfar, r.tfar + off, 32);
    std::memcpy(o.mask, r.mask + off, 32);
    std::memcpy(o.id, r.id + off, 32);
    std::memcpy(o.flags, r.flags + off, 32);
}

/// Copies lanes [0, 4) of a 16-wide packet into a 4-wide Embree packet.
void toRay4(const Ray16& r, RTCRay4& o) {
    std::memcpy(o.org_x, r.orgX, 16);
    std::memcpy(o.org_y, r.orgY, 16);
    std::memcpy(o.org_z, r.orgZ, 16);
    std::memcpy(o.tnear, r.tnear, 16);
    std::memcpy(o.dir_x, r.dirX, 16);
    std::memcpy(o.dir_y, r.dirY, 16);
    std::memcpy(o.dir_z, r.dirZ, 16);
    std::memcpy(o.time, r.time, 16);
    std::memcpy(o.tfar, r.tfar, 16);
    std::memcpy(o.mask, r.mask, 16);
    std::memcpy(o.id, r.id, 16);
    std::memcpy(o.flags, r.flags, 16);
}

void validMask(int active, int off, int width, int* valid) {
    for (int i = 0; i < width; ++i)
        valid[i] = (off + i) < active ? -1 : 0;
}

} // namespace

void Tracer::intersect(RayHit16& p, int active, bool coherent) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    for (int i = 0; i < kPacketSize; ++i) {
        p.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        p.hit.instID[i] = RTC_INVALID_GEOMETRY_ID;
    }
    if (width_ == TraceWidth::W16 || (width_ == TraceWidth::Adaptive && active > 8)) {
        alignas(64) int valid[16];
        validMask(active, 0, 16, valid);
        rtcIntersect16(valid, impl_->scene, &ctx, reinterpret_cast<RTCRayHit16*>(&p));
        return;
    }
    if (width_ == TraceWidth::Adaptive && active <= 4) {
        // One ray as a single-ray query, up to four as a 4-wide one.
        if (active == 1) {
            RayHit1 r;
            r.orgX = p.ray.orgX[0];
            r.orgY = p.ray.orgY[0];
            r.orgZ = p.ray.orgZ[0];
            r.tnear = p.ray.tnear[0];
            r.dirX = p.ray.dirX[0];
            r.dirY = p.ray.dirY[0];
            r.dirZ = p.ray.dirZ[0];
            r.time = p.ray.time[0];
            r.tfar = p.ray.tfar[0];
            r.mask = p.ray.mask[0];
            r.id = p.ray.id[0];
            r.flags = p.ray.flags[0];
            r.geomID = RTC_INVALID_GEOMETRY_ID;
            r.instID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(impl_->scene, &ctx, reinterpret_cast<RTCRayHit*>(&r));
            p.ray.tfar[0] = r.tfar;
            p.hit.ngX[0] = r.ngX;
            p.hit.ngY[0] = r.ngY;
            p.hit.ngZ[0] = r.ngZ;
            p.hit.u[0] = r.u;
            p.hit.v[0] = r.v;
            p.hit.primID[0] = r.primID;
            p.hit.geomID[0] = r.geomID;
            return;
        }
        alignas(16) int valid[4];
        validMask(active, 0, 4, valid);
        alignas(16) RTCRayHit4 h;
        toRay4(p.ray, h.ray);
        for (int i = 0; i < 4; ++i) {
            h.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            h.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect4(valid, impl_->scene, &ctx, &h);
        std::memcpy(p.ray.tfar, h.ray.tfar, 16);
        std::memcpy(p.hit.ngX, h.hit.Ng_x, 16);
        std::memcpy(p.hit.ngY, h.hit.Ng_y, 16);
        std::memcpy(p.hit.ngZ, h.hit.Ng_z, 16);
        std::memcpy(p.hit.u, h.hit.u, 16);
        std::memcpy(p.hit.v, h.hit.v, 16);
        std::memcpy(p.hit.primID, h.hit.primID, 16);
        std::memcpy(p.hit.geomID, h.hit.geomID, 16);
        return;
    }
    for (int off = 0; off < active; off += 8) {
        alignas(32) int valid[8];
        validMask(active, off, 8, valid);
        alignas(32) RTCRayHit8 h;
        toRay8(p.ray, off, h.ray);
        for (int i = 0; i < 8; ++i) {
            h.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            h.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect8(valid, impl_->scene, &ctx, &h);
        std::memcpy(p.ray.tfar + off, h.ray.tfar, 32);
        std::memcpy(p.hit.ngX + off, h.hit.Ng_x, 32);
        std::memcpy(p.hit.ngY + off, h.hit.Ng_y, 32);
        std::memcpy(p.hit.ngZ + off, h.hit.Ng_z, 32);
        std::memcpy(p.hit.u + off, h.hit.u, 32);
        std::memcpy(p.hit.v + off, h.hit.v, 32);
        std::memcpy(p.hit.primID + off, h.hit.primID, 32);
        std::memcpy(p.hit.geomID + off, h.hit.geomID, 32);
    }
}

void Tracer::occluded(Ray16& r, int active, bool coherent) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    if (width_ == TraceWidth::W16 || (width_ == TraceWidth::Adaptive && active > 8)) {
        alignas(64) int valid[16];
        validMask(active, 0, 16, valid);
        rtcOccluded16(valid, impl_->scene, &ctx, reinterpret_cast<RTCRay16*>(&r));
        return;
    }
    if (width_ == TraceWidth::Adaptive && active <= 4) {
        alignas(16) int valid[4];
        validMask(active, 0, 4, valid);
        alignas(16) RTCRay4 o;
        toRay4(r, o);
        rtcOccluded4(valid, impl_->scene, &ctx, &o);
        std::memcpy(r.tfar, o.tfar, 16);
        return;
    }
    for (int off = 0; off < active; off += 8) {
        alignas(32) int valid[8];
        validMask(active, off, 8, valid);
        alignas(32) RTCRay8 o;
        toRay8(r, off, o);
        rtcOccluded8(valid, impl_->scene, &ctx, &o);
        std::memcpy(r.tfar + off, o.tfar, 32);
    }
}

void Tracer::intersect1(RayHit1& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    r.geomID = RTC_INVALID_GEOMETRY_ID;
    r.instID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx, reinterpret_cast<RTCRayHit*>(&r));
}

bool Tracer::occluded1(RayHit1& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(impl_->scene, &ctx, reinterpret_cast<RTCRay*>(&r));
    return r.tfar == -INFINITY;
}

} // namespace drt
