#include "renderer/scene.h"

#include <algorithm>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/shapes.h"
#include "sampling/error.h"
#include "sampling/warps.h"

namespace drt {

glm::vec3 RectLight::edgeU() const { return Frame::aroundDirection(normal).u * size.x; }
glm::vec3 RectLight::edgeV() const { return Frame::aroundDirection(normal).v * size.y; }

glm::mat4 composeTransform(glm::vec3 translate, glm::quat rotate, glm::vec3 scale) {
    return glm::translate(glm::mat4(1.0f), translate) * glm::mat4_cast(rotate) * glm::scale(glm::mat4(1.0f), scale);
}

glm::mat4 evaluateAnimation(const std::vector<MatrixKey>& keys, float frame) {
    if (keys.empty()) return glm::mat4(1.0f);
    if (frame <= keys.front().frame) return keys.front().world;
    if (frame >= keys.back().frame) return keys.back().world;
    auto it = std::upper_bound(keys.begin(), keys.end(), frame, [](float f, const MatrixKey& k) { return f < k.frame; });
    const MatrixKey& b = *it;
    const MatrixKey& a = *(it - 1);
    float t = (frame - a.frame) / std::max(b.frame - a.frame, 1e-6f);
    return a.world * (1.0f - t) + b.world * t;
}

namespace {

void transformInto(const Mesh& m, const glm::mat4& world, std::vector<glm::vec3>& pos, std::vector<glm::vec3>& nrm) {
    pos.resize(m.basePositions.size());
    for (size_t i = 0; i < pos.size(); ++i) pos[i] = glm::vec3(world * glm::vec4(m.basePositions[i], 1.0f));
    glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(world)));
    nrm.resize(m.baseNormals.size());
    for (size_t i = 0; i < nrm.size(); ++i) {
        glm::vec3 n = nm * m.baseNormals[i];
        float len = glm::length(n);
        nrm[i] = len > 0.0f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
    }
}

} // namespace

void Scene::setFrame(float frame) {
    float close = frame + animation.shutter;
    for (Mesh& m : meshes) {
        if (!m.animated()) continue;
        transformInto(m, evaluateAnimation(m.animation, frame), m.positions, m.normals);
        transformInto(m, evaluateAnimation(m.animation, close), m.positionsClose, m.normalsClose);
    }
    const auto& path = camera.path;
    if (!path.empty()) {
        // Camera at the frame itself (its motion within the shutter is not blurred); keys
        // interpolate linearly and hold past the ends.
        size_t k = 0;
        while (k + 1 < path.size() && path[k + 1].frame <= frame) ++k;
        CameraKey a = path[k], b = k + 1 < path.size() ? path[k + 1] : path[k];
        float t = b.frame > a.frame ? std::clamp((frame - a.frame) / (b.frame - a.frame), 0.0f, 1.0f) : 0.0f;
        camera.position = glm::mix(a.position, b.position, t);
        camera.target = glm::mix(a.target, b.target, t);
        camera.up = glm::normalize(glm::mix(a.up, b.up, t));
        camera.fovY = glm::mix(a.fovY, b.fovY, t);
        camera.aperture = glm::mix(a.aperture, b.aperture, t);
        camera.focusDistance = glm::mix(a.focusDistance, b.focusDistance, t);
    }
    camera.shutterOpen = 0.0f;
    camera.shutterClose = animation.shutter > 0.0f ? 1.0f : 0.0f;
}

void Scene::bounds(glm::vec3& lo, glm::vec3& hi) const {
    lo = glm::vec3(std::numeric_limits<float>::max());
    hi = -lo;
    for (const Mesh& m : meshes)
        for (const glm::vec3& p : m.positions) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    if (lo.x > hi.x) lo = hi = glm::vec3(0.0f);
}

size_t Scene::triangleCount(bool moving) const {
    size_t n = 0;
    for (const Mesh& m : meshes)
        if (m.moving() == moving) n += m.triangles.size();
    return n;
}

void Scene::addLightGeometry() {
    for (const RectLight& l : lights) {
        if (!l.visible || l.area() <= 0.0f) continue;
        Material emitter;
        emitter.name = "light";
        emitter.emission = l.intensity / l.area();
        materials.push_back(emitter);
        glm::vec3 eu = l.edgeU(), ev = l.edgeV();
        glm::vec3 a = l.center - 0.5f * eu - 0.5f * ev;
        Mesh q = makeQuad(a, a + eu, a + eu + ev, a + ev);
        q.name = "light";
        q.material = uint32_t(materials.size() - 1);
        meshes.push_back(std::move(q));
    }
}

std::vector<std::string> Scene::features() const {
    std::vector<std::string> f;
    bool moving = std::any_of(meshes.begin(), meshes.end(), [](const Mesh& m) { return m.moving(); });
    if (moving && camera.shutterClose > camera.shutterOpen) f.push_back("motion_blur");
    if (moving) f.push_back("moving_geometry");
    if (camera.aperture > 0.0f) f.push_back("thin_lens");
    if (std::any_of(lights.begin(), lights.end(), [](const RectLight& l) { return l.area() > 0.0f; }))
        f.push_back("area_lights");
    if (std::any_of(lights.begin(), lights.end(), [](const RectLight& l) { return l.area() <= 0.0f; }))
        f.push_back("point_lights");
    if (std::any_of(materials.begin(), materials.end(), [](const Material& m) { return m.glossy(); }))
        f.push_back("gloss");
    if (std::any_of(materials.begin(), materials.end(),
                    [](const Material& m) { return m.reflects() && !m.glossy(); }))
        f.push_back("mirror");
    if (std::any_of(materials.begin(), materials.end(), [](const Material& m) { return m.dielectric; }))
        f.push_back("dielectric");
    if (!environment.mapPath.empty()) f.push_back("environment_map");
    return f;
}

Scene loadScene(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    Scene s = (ext == ".gltf" || ext == ".glb") ? loadGltfScene(path) : loadJsonScene(path);
    // A scene without triangles renders only its background: refused when it declared geometry
    // (the loaders name the file), said on stderr when it declared none.
    if (s.triangleCount(false) + s.triangleCount(true) == 0)
        s.warnings.push_back(path + ": the scene has no objects; the image shows only the background and lights");
    if (!s.environment.mapPath.empty())
        loadEnvironmentMap(s.environment, std::filesystem::path(path).parent_path().string());
    return s;
}

} // namespace drt
