// The tracer's scene: the Embree device, its geometry (triangle meshes, or the instrumented mode's
// user geometry; cut-out filters; prototypes and their instances) and the per-frame refit.
#include <algorithm>
#include <cstring>

#include "common/error.h"
#include "renderer/trace/embree_scene.h"

namespace drt {

namespace {

void onEmbreeError(void* user, RTCError code, const char* str) {
    auto* errors = static_cast<DeviceErrors*>(user);
    std::lock_guard<std::mutex> lock(errors->mutex);
    if (errors->first.empty())
        errors->first =
            "error " + std::to_string(int(code)) + (str ? std::string(": ") + str : std::string());
}

/// Embree's memory monitor: every allocation and release of the device, summed.
bool countBytes(void* user, ssize_t bytes, bool) {
    static_cast<std::atomic<int64_t>*>(user)->fetch_add(int64_t(bytes), std::memory_order_relaxed);
    return true;
}

bool hostHasAvx512() {
    return __builtin_cpu_supports("avx512f");
}

/// A new scene of the renderer's flags: robust (watertight) traversal or not, high build quality.
RTCScene newScene(RTCDevice device, bool robust) {
    RTCScene s = rtcNewScene(device);
    rtcSetSceneFlags(s, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    return s;
}

} // namespace

const AlphaMask* Tracer::Impl::maskOf(const Scene& sc, const Mesh& m, unsigned id) {
    const Material& mat = sc.materials[m.material];
    bool textured = mat.baseColorTexture.used() && !m.uvs.empty() && sc.textures;
    bool cutOut = mat.alphaCutoff >= 0.0f && textured;
    bool blended = mat.alphaBlend && (textured || mat.baseAlpha < 1.0f);
    if (!cutOut && !blended) return nullptr;
    if (masks.size() <= id) masks.resize(id + 1);
    masks[id] = std::make_unique<AlphaMask>(AlphaMask{&m, &mat, sc.textures.get()});
    return masks[id].get();
}

void Tracer::Impl::attach(const Scene& sc, const Mesh& m, unsigned id, RTCScene target) {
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
        rtcAttachGeometryByID(target, geom, id);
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
        bufferBytes += src.size() * 3 * sizeof(float);
    }
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
    if (idx) std::memcpy(idx, m.triangles.data(), m.triangles.size() * 3 * sizeof(unsigned));
    bufferBytes += m.triangles.size() * 3 * sizeof(unsigned);
    if (mask) { // a cut-out: Embree asks the mask about every hit it finds on it
        rtcSetGeometryUserData(geom, const_cast<AlphaMask*>(mask));
        rtcSetGeometryIntersectFilterFunction(geom, alphaFilter);
        rtcSetGeometryOccludedFilterFunction(geom, alphaFilter);
    }
    if (m.moving()) rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_REFIT);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(target, geom, id);
    rtcReleaseGeometry(geom);
}

void Tracer::Impl::attachInstances(const Scene& sc, bool robust) {
    // Each prototype's meshes in a scene of their own, under their mesh indices (as in the top level).
    for (const Prototype& p : sc.prototypes) {
        RTCScene ps = newScene(device, robust);
        for (uint32_t mi : p.meshes)
            if (!sc.meshes[mi].triangles.empty()) attach(sc, sc.meshes[mi], mi, ps);
        rtcCommitScene(ps);
        prototypeScenes.push_back(ps);
        check("building a prototype");
    }
    // Each instance an Embree instance of its prototype's scene, after the meshes' IDs.
    instanceBase = unsigned(sc.meshes.size());
    hasInstances = true;
    ngToWorld.reserve(sc.instances.size());
    for (size_t k = 0; k < sc.instances.size(); ++k) {
        const Instance& in = sc.instances[k];
        attachInstance(in, instanceBase + unsigned(k));
        ngToWorld.push_back(in.place.mirrors ? -in.place.normalToWorld : in.place.normalToWorld);
        movingInstances.push_back(in.moving());
        if (in.moving()) instanceSteps.push_back({unsigned(k), unsigned(in.motion.size())});
    }
    check("placing instances");
}

void Tracer::Impl::attachInstance(const Instance& in, unsigned id) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, prototypeScenes[in.prototype]);
    placeInstance(g, in);
    rtcAttachGeometryByID(scene, g, id);
    rtcReleaseGeometry(g);
}

void Tracer::Impl::placeInstance(RTCGeometry g, const Instance& in) {
    if (!in.moving()) {
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &in.place.world[0][0]);
    } else {
        // Its poses as Embree's quaternion decompositions, one per time step over the shutter.
        rtcSetGeometryTimeStepCount(g, unsigned(in.motion.size()));
        for (size_t k = 0; k < in.motion.size(); ++k) {
            const RigidPose& p = in.motion[k];
            RTCQuaternionDecomposition d;
            rtcInitQuaternionDecomposition(&d);
            d.scale_x = p.scaleShear[0][0], d.scale_y = p.scaleShear[1][1], d.scale_z = p.scaleShear[2][2];
            d.skew_xy = p.scaleShear[1][0], d.skew_xz = p.scaleShear[2][0], d.skew_yz = p.scaleShear[2][1];
            d.quaternion_r = p.rotation.w, d.quaternion_i = p.rotation.x, d.quaternion_j = p.rotation.y,
            d.quaternion_k = p.rotation.z;
            d.translation_x = p.translation.x, d.translation_y = p.translation.y,
            d.translation_z = p.translation.z;
            rtcSetGeometryTransformQuaternion(g, unsigned(k), &d);
        }
    }
    rtcCommitGeometry(g);
}

void Tracer::Impl::attachPassThrough(unsigned first) {
    RTCScene parts[2] = {stillScene, movingScene};
    for (unsigned k = 0; k < 2 && parts[k]; ++k) {
        rtcCommitScene(parts[k]);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, parts[k]);
        glm::mat4 identity(1.0f);
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &identity[0][0]);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(scene, g, first + k);
        rtcReleaseGeometry(g);
    }
    passThrough = first;
    hasInstances = true;
    check("placing the still and moving meshes");
}

void Tracer::Impl::check(const char* what) {
    std::lock_guard<std::mutex> lock(errors.mutex);
    if (!errors.first.empty()) throw Error("embree", std::string(what) + ": " + errors.first);
}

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
    rtcSetDeviceMemoryMonitorFunction(s.device, countBytes, &s.embreeBytes);
    s.native16 = rtcGetDeviceProperty(s.device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;

    s.scene = newScene(s.device, robust);
    s.source = &scene;
    bool movingMeshes = std::any_of(scene.meshes.begin(), scene.meshes.end(), [](const Mesh& m) {
        return m.moving() && !m.triangles.empty() && !m.instanced;
    });
    bool movingInstances = std::any_of(scene.instances.begin(), scene.instances.end(),
                                       [](const Instance& in) { return !in.animation.empty(); });
    if (movingMeshes || movingInstances) s.stillScene = newScene(s.device, robust);
    if (movingMeshes) s.movingScene = newScene(s.device, robust);
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh& m = scene.meshes[i];
        if (m.triangles.empty() || m.instanced) continue;
        s.attach(scene, m, unsigned(i), m.moving() ? s.movingScene : s.stillScene ? s.stillScene : s.scene);
        if (m.moving()) s.moving.push_back({unsigned(i), m.timeSteps()});
        s.check("building geometry");
    }
    if (!scene.instances.empty()) s.attachInstances(scene, robust);
    if (s.stillScene) s.attachPassThrough(unsigned(scene.meshes.size() + scene.instances.size()));
    rtcCommitScene(s.scene);
    s.check("building the scene");
}

Tracer::~Tracer() {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
    if (impl_->stillScene) rtcReleaseScene(impl_->stillScene);
    if (impl_->movingScene) rtcReleaseScene(impl_->movingScene);
    for (RTCScene p : impl_->prototypeScenes)
        rtcReleaseScene(p);
    if (impl_->device) rtcReleaseDevice(impl_->device);
}

void Tracer::updateMovingGeometry(const Scene& scene) {
    Impl& s = *impl_;
    for (Impl::Moving& mv : s.moving) {
        const Mesh& m = scene.meshes[mv.id];
        if (m.timeSteps() != mv.steps) {
            // The turn in this frame's shutter needs another number of time steps: a new geometry.
            rtcDetachGeometry(s.movingScene, mv.id);
            s.attach(scene, m, mv.id, s.movingScene);
            mv.steps = m.timeSteps();
            continue;
        }
        if (mv.id < s.masks.size() && s.masks[mv.id]) s.masks[mv.id]->mesh = &m; // (the refreshed mesh)
        RTCGeometry geom = rtcGetGeometry(s.movingScene, mv.id);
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
    s.source = &scene;
    for (Impl::Moving& mv : s.instanceSteps) { // the moving instances' poses for this frame
        const Instance& in = scene.instances[mv.id];
        unsigned id = s.instanceBase + mv.id;
        if (unsigned(in.motion.size()) != mv.steps) { // (another number of time steps: a new instance)
            rtcDetachGeometry(s.scene, id);
            s.attachInstance(in, id);
            mv.steps = unsigned(in.motion.size());
        } else {
            s.placeInstance(rtcGetGeometry(s.scene, id), in);
        }
    }
    if (s.movingScene) { // their scene refitted, then the top level over its new bounds
        rtcCommitScene(s.movingScene);
        rtcCommitGeometry(rtcGetGeometry(s.scene, s.passThrough + 1));
    }
    rtcCommitScene(s.scene);
    s.check("updating moving geometry");
}

size_t Tracer::embreeBytes() const {
    return size_t(std::max<int64_t>(0, impl_->embreeBytes.load()));
}
size_t Tracer::geometryBufferBytes() const {
    return impl_->bufferBytes;
}

bool Tracer::instrumented() const {
    return impl_->instrumented;
}

} // namespace drt
