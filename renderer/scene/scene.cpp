#include "renderer/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>

#include "common/error.h"
#include "renderer/scene/shapes.h"
#include "sampling/warps.h"

namespace drt {

glm::vec3 Light::edgeU() const {
    return Frame::aroundDirection(normal).u * size.x;
}
glm::vec3 Light::edgeV() const {
    return Frame::aroundDirection(normal).v * size.y;
}

double Light::power(double sceneRadius) const {
    double lum = std::max(0.0, 0.2126 * intensity.x + 0.7152 * intensity.y + 0.0722 * intensity.z);
    double pi = double(kPi);
    switch (type) {
    case LightType::Rect:
        return pi * lum; // one-sided Lambertian
    case LightType::Point:
        return 4.0 * pi * lum;
    case LightType::Spot: // the cone out to the middle of its ramp
        return 2.0 * pi * (1.0 - std::cos(0.5 * (double(spotInner) + double(spotOuter)))) * lum;
    case LightType::Distant:
        return pi * sceneRadius * sceneRadius * lum; // what falls on the scene
    }
    return lum;
}

SpotRamp SpotRamp::of(float inner, float outer) {
    float ci = std::cos(inner), co = std::cos(outer);
    float scale = 1.0f / std::max(1e-3f, ci - co);
    return {scale, -co * scale};
}

glm::mat4 composeTransform(glm::vec3 translate, glm::quat rotate, glm::vec3 scale) {
    return glm::translate(glm::mat4(1.0f), translate) * glm::mat4_cast(rotate) *
           glm::scale(glm::mat4(1.0f), scale);
}

namespace {

/// A key's world matrix as translation, rotation and scale (rigid motion plus scale; no shear).
struct Pose {
    glm::vec3 t, s;
    glm::quat r;
};

Pose decomposePose(const glm::mat4& m) {
    Pose p;
    p.t = glm::vec3(m[3]);
    glm::vec3 c0(m[0]), c1(m[1]), c2(m[2]);
    p.s = {glm::length(c0), glm::length(c1), glm::length(c2)};
    if (glm::dot(glm::cross(c0, c1), c2) < 0.0f) p.s.x = -p.s.x; // a mirroring key keeps its sign
    glm::mat3 rot(c0 / p.s.x, c1 / p.s.y, c2 / p.s.z);
    p.r = glm::normalize(glm::quat_cast(rot));
    return p;
}

/// The pose between keys a and b at t in [0, 1]: translation and scale linear, rotation along the
/// shortest great arc (slerp), so a turning object stays rigid.
Pose interpolatePose(const MatrixKey& a, const MatrixKey& b, float t) {
    Pose pa = decomposePose(a.world), pb = decomposePose(b.world);
    if (glm::dot(pa.r, pb.r) < 0.0f) pb.r = -pb.r;
    return {glm::mix(pa.t, pb.t, t), glm::mix(pa.s, pb.s, t), glm::slerp(pa.r, pb.r, t)};
}

/// Index of the key pair around `frame` (keys.size() >= 2) and the fraction between them.
size_t keyPair(const std::vector<MatrixKey>& keys, float frame, float& t) {
    auto it = std::upper_bound(keys.begin(), keys.end(), frame,
                               [](float f, const MatrixKey& k) { return f < k.frame; });
    size_t i = size_t(it - keys.begin()) - 1;
    t = (frame - keys[i].frame) / std::max(keys[i + 1].frame - keys[i].frame, 1e-6f);
    return i;
}

} // namespace

glm::mat4 evaluateAnimation(const std::vector<MatrixKey>& keys, float frame) {
    if (keys.empty()) return glm::mat4(1.0f);
    if (frame <= keys.front().frame) return keys.front().world;
    if (frame >= keys.back().frame) return keys.back().world;
    float t;
    size_t i = keyPair(keys, frame, t);
    Pose p = interpolatePose(keys[i], keys[i + 1], t);
    return composeTransform(p.t, p.r, p.s);
}

float animationTurn(const std::vector<MatrixKey>& keys, float from, float to) {
    // Sum of the rotation angles between the poses at the keys inside [from, to] and its ends.
    std::vector<float> frames = {from};
    for (const MatrixKey& k : keys)
        if (k.frame > from && k.frame < to) frames.push_back(k.frame);
    frames.push_back(to);
    float turn = 0.0f;
    for (size_t i = 0; i + 1 < frames.size(); ++i) {
        glm::quat a = decomposePose(evaluateAnimation(keys, frames[i])).r;
        glm::quat b = decomposePose(evaluateAnimation(keys, frames[i + 1])).r;
        float c = std::min(1.0f, std::abs(glm::dot(a, b)));
        turn += 2.0f * std::acos(c);
    }
    return turn;
}

void Scene::setFrame(float frameToPose) {
    frame = frameToPose;
    float close = frame + animation.shutter;
    // Rigid motion is the instances' (meshes with `motion` move the same in every frame).
    poseInstances(frame, close);
    // Camera at the frame itself (its motion within the shutter is not blurred).
    camera = cameraAt(camera, frame);
    camera.shutterOpen = 0.0f;
    camera.shutterClose = animation.shutter > 0.0f ? 1.0f : 0.0f;
}

CameraDesc cameraAt(const CameraDesc& camera, float frame) {
    CameraDesc c = camera;
    const auto& path = camera.path;
    if (path.empty()) return c;
    // Keys interpolate linearly and hold past the ends.
    size_t k = 0;
    while (k + 1 < path.size() && path[k + 1].frame <= frame)
        ++k;
    CameraKey a = path[k], b = k + 1 < path.size() ? path[k + 1] : path[k];
    float t = b.frame > a.frame ? std::clamp((frame - a.frame) / (b.frame - a.frame), 0.0f, 1.0f) : 0.0f;
    c.position = glm::mix(a.position, b.position, t);
    c.target = glm::mix(a.target, b.target, t);
    c.up = glm::normalize(glm::mix(a.up, b.up, t));
    c.fovY = glm::mix(a.fovY, b.fovY, t);
    c.aperture = glm::mix(a.aperture, b.aperture, t);
    c.focusDistance = glm::mix(a.focusDistance, b.focusDistance, t);
    return c;
}

void Scene::bounds(glm::vec3& lo, glm::vec3& hi) const {
    lo = glm::vec3(std::numeric_limits<float>::max());
    hi = -lo;
    for (const Mesh& m : meshes) {
        if (m.instanced) continue; // (a prototype's: placed by its instances below)
        for (const glm::vec3& p : m.positions) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    }
    instanceBounds(*this, lo, hi);
    if (lo.x > hi.x) lo = hi = glm::vec3(0.0f);
}

size_t Scene::triangleCount(bool moving) const {
    size_t n = 0;
    for (const Mesh& m : meshes)
        if (m.moving() == moving && !m.instanced) n += m.triangles.size();
    return n;
}

void Scene::addLightGeometry() {
    for (size_t li = 0; li < lights.size(); ++li) {
        const Light& l = lights[li];
        if (l.type != LightType::Rect || !l.visible || l.area() <= 0.0f) continue;
        Material emitter;
        emitter.name = "light";
        emitter.emission = l.intensity / l.area();
        materials.push_back(emitter);
        glm::vec3 eu = l.edgeU(), ev = l.edgeV();
        glm::vec3 a = l.center - 0.5f * eu - 0.5f * ev;
        Mesh q = makeQuad(a, a + eu, a + eu + ev, a + ev);
        q.name = "light";
        q.material = uint32_t(materials.size() - 1);
        q.light = int32_t(li);
        meshes.push_back(std::move(q));
    }
}

void setMetallicRoughness(Material& m, float specularFactor) {
    m.metallicRoughness = true;
    m.diffuse = m.baseColor * (1.0f - m.metallic);
    m.dielectricReflect = 0.04f * specularFactor;
    m.dielectricGrazing = specularFactor;
    m.reflect = glm::mix(glm::vec3(m.dielectricReflect), m.baseColor, m.metallic);
    m.specular = glm::vec3(0.0f);
    m.glossExponent = 0.0f;
    // A non-metal without specular reflection is the model's Lambertian base colour exactly (its
    // diffuse keeps 1 - 0 of the light): a plain diffuse surface, shaded as one.
    if (m.metallic == 0.0f && specularFactor == 0.0f) m.metallicRoughness = false;
}

std::vector<std::string> Scene::features() const {
    std::vector<std::string> f;
    bool moving =
        std::any_of(meshes.begin(), meshes.end(), [](const Mesh& m) { return m.moving(); }) ||
        std::any_of(instances.begin(), instances.end(), [](const Instance& in) { return in.moving(); });
    if (moving && camera.shutterClose > camera.shutterOpen) f.push_back("motion_blur");
    if (moving) f.push_back("moving_geometry");
    if (camera.aperture > 0.0f) f.push_back("thin_lens");
    if (std::any_of(lights.begin(), lights.end(), [](const Light& l) { return l.area() > 0.0f; }))
        f.push_back("area_lights");
    if (std::any_of(lights.begin(), lights.end(), [](const Light& l) {
            return l.area() <= 0.0f && (l.type == LightType::Rect || l.type == LightType::Point);
        }))
        f.push_back("point_lights");
    if (std::any_of(lights.begin(), lights.end(), [](const Light& l) { return l.type == LightType::Spot; }))
        f.push_back("spot_lights");
    if (std::any_of(lights.begin(), lights.end(),
                    [](const Light& l) { return l.type == LightType::Distant; }))
        f.push_back("distant_lights");
    if (std::any_of(materials.begin(), materials.end(), [](const Material& m) { return m.glossy(); }))
        f.push_back("gloss");
    if (std::any_of(materials.begin(), materials.end(),
                    [](const Material& m) { return m.reflects() && !m.glossy(); }))
        f.push_back("mirror");
    if (std::any_of(materials.begin(), materials.end(), [](const Material& m) { return m.dielectric; }))
        f.push_back("dielectric");
    if (std::any_of(materials.begin(), materials.end(),
                    [](const Material& m) { return m.metallicRoughness; }))
        f.push_back("metallic_roughness");
    if (!environment.mapPath.empty()) f.push_back("environment_map");
    bool lit = environment.color.x > 0.0f || environment.color.y > 0.0f || environment.color.z > 0.0f ||
               !environment.lightMap.empty();
    if (environment.lights && lit && environment.intensity > 0.0f) f.push_back("environment_light");
    if (diffuseBounces > 0) f.push_back("diffuse_bounces");
    if (textures && textures->size() > 0) f.push_back("textures");
    if (!volumes.empty()) f.push_back("volumes");
    if (hasSky) f.push_back("sky");
    return f;
}

namespace {

/// The largest coordinate a vertex may have: Embree's geometric normal (the cross product of two
/// edges) overflows float past about 1.8e19, and nothing can be placed finer than 1e11 units there.
constexpr float kMaxCoordinate = 1e18f;

/// Refuses a mesh whose vertices (at every motion step, after the transforms) are not finite or lie
/// past kMaxCoordinate: it would vanish from the render or lose its normals.
void checkVertices(const std::string& path, const Mesh& m) {
    for (unsigned k = 0; k < m.timeSteps(); ++k)
        for (const glm::vec3& p : m.stepPositions(k)) {
            float a = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
            if (!(a <= kMaxCoordinate)) {
                char b[64];
                std::snprintf(b, sizeof b, "%g", double(a));
                throw Error(path, "object \"" + m.name + "\": a vertex at " + b +
                                      (std::isfinite(a) ? " is past 1e18 (too far for float ray tracing)"
                                                        : " is not finite (check its transform)"));
            }
        }
}

/// Refuses an instance whose transform is not finite or places its prototype past kMaxCoordinate.
void checkInstances(const Scene& s) {
    for (size_t k = 0; k < s.instances.size(); ++k) {
        const Instance& in = s.instances[k];
        float a = std::max({std::abs(in.boundsLo.x), std::abs(in.boundsLo.y), std::abs(in.boundsLo.z),
                            std::abs(in.boundsHi.x), std::abs(in.boundsHi.y), std::abs(in.boundsHi.z)});
        if (!(a <= kMaxCoordinate))
            throw Error(s.source.empty() ? "scene" : s.source,
                        "instance " + std::to_string(k) + " of \"" + s.prototypes[in.prototype].name +
                            "\": its transform places vertices past 1e18 or at no finite place");
    }
}

} // namespace

Scene loadScene(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    Scene s = (ext == ".gltf" || ext == ".glb") ? loadGltfScene(path) : loadJsonScene(path);
    for (const Mesh& m : s.meshes)
        checkVertices(path, m);
    checkInstances(s);
    // No material reflects more than it receives: diffuse plus highlight at most 1 per channel
    // (reflection then takes its Schlick share of that, see surfaceBrdf in kernels/bsdf.h).
    for (Material& m : s.materials) {
        glm::vec3 sum = m.diffuse + m.specular;
        float peak = std::max(sum.x, std::max(sum.y, sum.z));
        if (peak > 1.0f) {
            m.diffuse /= peak;
            m.specular /= peak;
        }
    }
    // A scene without triangles renders only its background: refused when it declared geometry
    // (the loaders name the file), said on stderr when it declared none.
    if (s.triangleCount(false) + s.triangleCount(true) + s.instancedTriangleCount() == 0)
        s.warnings.push_back(path +
                             ": the scene has no objects; the image shows only the background and lights");
    if (!s.environment.mapPath.empty())
        loadEnvironmentMap(s.environment, std::filesystem::path(path).parent_path().string());
    if (s.hasSky) applySky(s);
    return s;
}

} // namespace drt
