#pragma once
#include <cstdint>
#include <cstring>

#include "sampling/hash.h"
// The tracer's Embree side, private to renderer/trace/: the device, the top-level scene (meshes
// placed directly and instances of the prototypes' own scenes), the instrumented mode's user
// geometry and the cut-out filter. tracer.cpp runs the queries on it.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "renderer/trace/tracer.h"

namespace drt {

/// Embree reports errors through this callback; the message is kept and thrown after the call.
struct DeviceErrors {
    std::mutex mutex;
    std::string first;
};

/// A cut-out mesh's alpha mask (glTF alphaMode MASK): its base colour's alpha, by its texture at the
/// finest level, against the cutoff.
struct AlphaMask {
    const Mesh* mesh;
    const Material* material;
    const TextureSet* textures;
    /// True when the surface is cut away at barycentrics (u, v) of triangle prim for the ray of key
    /// `ray` (rayKey): a cut-out where alpha is below the material's cutoff; a blended surface
    /// (stochastic transparency) where alpha is below a value uniform in (0, 1] hashed from the ray
    /// and the triangle, so the same ray always decides alike, in packets and one by one.
    bool cut(unsigned prim, float u, float v, uint32_t ray) const;
};

/// A ray's key for AlphaMask::cut: a hash of its origin's and direction's bits.
inline uint32_t rayKey(float ox, float oy, float oz, float dx, float dy, float dz) {
    auto bits = [](float f) {
        uint32_t b;
        std::memcpy(&b, &f, 4);
        return b;
    };
    return hashWords(hashWords(bits(ox), bits(oy), bits(oz)), bits(dx), bits(dy), bits(dz));
}

/// A mesh as the instrumented mode's user geometry: its vertices per time step and its triangles
/// (and its cut-out mask).
struct UserMesh {
    const Mesh* mesh;
    unsigned id, steps;
    const AlphaMask* mask = nullptr;
};

/// The instrumented mode's callbacks (user_geometry.cpp) and the cut-out filter.
void userBounds(const RTCBoundsFunctionArguments* args);
void userIntersect(const RTCIntersectFunctionNArguments* args);
void userOccluded(const RTCOccludedFunctionNArguments* args);
void alphaFilter(const RTCFilterFunctionNArguments* args);

struct Tracer::Impl {
    DeviceErrors errors;
    std::atomic<int64_t> embreeBytes{0}; // the device's memory monitor's running total
    size_t bufferBytes = 0;              // vertex and index buffers made for the meshes
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;              // the top level
    std::vector<RTCScene> prototypeScenes; // one per prototype, instanced from the top level
    /// The top level's geometry ID of instance 0 (instances follow; meshes keep their indices below).
    unsigned instanceBase = 0;
    bool hasInstances = false;
    /// Per instance: its hits' geometric normals into world space (the normals' inverse transpose,
    /// negated where the transform mirrors: Ng is the edges' cross product, and mirrored edges turn it).
    std::vector<glm::mat3> ngToWorld;
    struct Moving {
        unsigned id, steps; // geometry id (= mesh index) and its time steps
    };
    std::vector<Moving> moving;
    std::vector<Moving> instanceSteps; // the moving instances (index) and their time steps
    std::vector<bool> movingInstances; // per instance
    const Scene* source = nullptr;     // the scene last built or posed (moving instances' normals)
    /// With moving meshes, the still meshes and the moving ones each have a scene of their own,
    /// placed in the top level by identity instances (IDs passThrough and passThrough + 1): a new
    /// frame refits the moving meshes' BVH and rebuilds the top level's few instances, not the still
    /// meshes' BVH (Embree rebuilds a scene's whole BVH on commit). Without moving meshes the still
    /// ones are in the top level itself (null scenes).
    RTCScene stillScene = nullptr, movingScene = nullptr;
    unsigned passThrough = RTC_INVALID_GEOMETRY_ID;
    bool instrumented = false;
    /// Embree answers rtcIntersect16 / rtcOccluded16 natively (AVX-512). Without it it emulates them,
    /// tracing every lane whose tnear <= tfar whatever the valid mask says.
    bool native16 = false;
    std::vector<std::unique_ptr<UserMesh>> userMeshes; // instrumented mode's geometry user data
    std::vector<std::unique_ptr<AlphaMask>> masks;     // cut-out meshes' filter user data

    /// Mesh id's cut-out mask (kept in `masks`), or null when its material has none.
    const AlphaMask* maskOf(const Scene& sc, const Mesh& m, unsigned id);
    /// Makes the mesh's Embree geometry and attaches it to `target` under `id` (its mesh index).
    /// Static meshes get one time step; moving meshes shutter open, close and any steps between, and
    /// Embree interpolates each ray's triangle at the ray's own time.
    void attach(const Scene& sc, const Mesh& m, unsigned id, RTCScene target);
    /// The prototypes' scenes and the instances placing them in the top level.
    void attachInstances(const Scene& sc, bool robust);
    /// An Embree instance of `in`'s prototype scene, placed, attached to the top level under `id`.
    void attachInstance(const Instance& in, unsigned id);
    /// Sets an instance geometry's transform (a still one's matrix, a moving one's poses) and commits it.
    void placeInstance(RTCGeometry g, const Instance& in);
    /// The still and moving meshes' scenes committed and placed in the top level from ID `first`.
    void attachPassThrough(unsigned first);
    void check(const char* what);

    /// Hits on instances (lanes [0, n)): the instance's index in instID (Embree gives its geometry
    /// ID) and the geometric normal in world space (Embree gives the prototype's).
    void placeHits(Hit16& h, const float* time, int n) const {
        for (int i = 0; i < n; ++i) {
            if (h.instID[i] == RTC_INVALID_GEOMETRY_ID) continue;
            if (h.instID[i] >= passThrough) { // (the still or moving meshes' scene: placed as they are)
                h.instID[i] = RTC_INVALID_GEOMETRY_ID;
                continue;
            }
            unsigned k = h.instID[i] - instanceBase;
            glm::vec3 ng = turnNormal(ngAt(k, time[i]), glm::vec3(h.ngX[i], h.ngY[i], h.ngZ[i]));
            h.instID[i] = k, h.ngX[i] = ng.x, h.ngY[i] = ng.y, h.ngZ[i] = ng.z;
        }
    }
    /// Instance k's geometric-normal transform at ray time t.
    glm::mat3 ngAt(unsigned k, float t) const {
        if (!movingInstances[k]) return ngToWorld[k];
        Placement p = source->instances[k].at(t);
        return p.mirrors ? -p.normalToWorld : p.normalToWorld;
    }
    void placeHit(RayHit1& r) const {
        if (r.instID == RTC_INVALID_GEOMETRY_ID) return;
        if (r.instID >= passThrough) {
            r.instID = RTC_INVALID_GEOMETRY_ID;
            return;
        }
        unsigned k = r.instID - instanceBase;
        glm::vec3 ng = turnNormal(ngAt(k, r.time), glm::vec3(r.ngX, r.ngY, r.ngZ));
        r.instID = k, r.ngX = ng.x, r.ngY = ng.y, r.ngZ = ng.z;
    }
};

} // namespace drt
