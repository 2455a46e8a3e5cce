#include "renderer/scene.h"

#include <algorithm>
#include <filesystem>

#include "renderer/shapes.h"
#include "sampling/error.h"
#include "sampling/warps.h"

namespace drt {

glm::vec3 RectLight::edgeU() const { return Frame::aroundDirection(normal).u * size.x; }
glm::vec3 RectLight::edgeV() const { return Frame::aroundDirection(normal).v * size.y; }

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
    if (!s.environment.mapPath.empty())
        loadEnvironmentMap(s.environment, std::filesystem::path(path).parent_path().string());
    return s;
}

} // namespace drt
