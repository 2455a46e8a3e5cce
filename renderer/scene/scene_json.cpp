// The project's JSON scene format; docs/scene-format.md describes it.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "renderer/scene/json_node.h"
#include "renderer/scene/scene.h"
#include "renderer/scene/shapes.h"
#include "sampling/fastmath.h"
#include "sampling/warps.h"

namespace drt {

using namespace jsonscene;

namespace {

/// True when `up` gives no right vector for a camera looking along `view` (zero, or within about
/// 0.06 degrees of the view axis).
bool parallelUp(glm::vec3 view, glm::vec3 up) {
    float vl = glm::length(view), ul = glm::length(up);
    if (!(vl > 0.0f) || !(ul > 0.0f)) return true;
    return glm::length(glm::cross(view / vl, up / ul)) < 1e-3f;
}

/// The material's "texture" key (an sRGB image, its path relative to the scene file), if given, as
/// its base colour texture.
void readColorTexture(Node& n, Material& m, Scene& scene, const std::string& scenePath) {
    std::string texture = n.string("texture", "");
    if (texture.empty()) return;
    std::filesystem::path tp(texture);
    if (tp.is_relative()) tp = std::filesystem::path(scenePath).parent_path() / tp;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(tp, ec)) n.failKey("texture", "cannot open " + tp.string());
    std::ifstream in(tp, std::ios::binary);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in && !in.eof()) n.failKey("texture", "cannot read " + tp.string());
    if (!scene.textures) scene.textures = std::make_shared<TextureSet>();
    m.baseColorTexture.image = scene.textures->add(scenePath, n.sub("texture") + " (" + tp.string() + ")",
                                                   bytes, true, TextureWrap::Repeat, TextureWrap::Repeat);
}

/// A "pbr" material: glTF's metallic-roughness model (base_color, metallic, roughness; specular
/// scales the non-metal part's reflectance as KHR_materials_specular does).
Material readPbrMaterial(Node& n, Material& m, Scene& scene, const std::string& scenePath) {
    m.metallicRoughness = true;
    m.baseColor = n.vec3("base_color", glm::vec3(0.8f), 0.0f, 1.0f);
    m.metallic = n.number("metallic", 0.0f, 0.0f, 1.0f);
    m.roughness = n.number("roughness", 0.5f, 0.0f, 1.0f);
    float specular = n.number("specular", 1.0f, 0.0f, 1.0f);
    m.emission = n.vec3("emission", m.emission, 0.0f);
    setMetallicRoughness(m, specular);
    readColorTexture(n, m, scene, scenePath);
    n.done();
    return m;
}

Material readMaterial(Node n, const std::string& name, Scene& scene, const std::string& scenePath) {
    Material m;
    m.name = name;
    std::string type = n.string("type", "phong");
    if (type != "phong" && type != "dielectric" && type != "pbr")
        n.failKey("type", "expected \"phong\", \"dielectric\" or \"pbr\"");
    if (type == "pbr") return readPbrMaterial(n, m, scene, scenePath);
    m.dielectric = type == "dielectric";
    // Reflectances are fractions of the light that arrives (at most 1); coefficients are >= 0.
    m.diffuse = n.vec3("diffuse", m.dielectric ? glm::vec3(0.0f) : glm::vec3(0.7f), 0.0f, 1.0f);
    m.specular = n.vec3("specular", m.specular, 0.0f, 1.0f);
    m.phongExponent = n.number("phong_exponent", m.phongExponent, 0.0f, 1e6f);
    m.reflect = n.vec3("reflect", m.reflect, 0.0f, 1.0f);
    m.glossExponent = n.number("gloss_exponent", m.glossExponent, 0.0f, 1e7f);
    m.ior = n.number("ior", m.ior, 1.0f, 4.0f);
    m.absorption = n.vec3("absorption", m.absorption, 0.0f);
    m.emission = n.vec3("emission", m.emission, 0.0f);
    if (n.has("roughness") && !m.dielectric)
        n.failKey("roughness", "only \"pbr\" and \"dielectric\" materials have a roughness");
    m.glassRoughness = n.number("roughness", 0.0f, 0.0f, 1.0f);
    // A colour texture (sRGB image, path relative to the scene file) scales the diffuse colour.
    if (n.has("texture") && m.dielectric)
        n.failKey("texture", "a dielectric has no diffuse colour to texture");
    readColorTexture(n, m, scene, scenePath);
    if (m.baseColorTexture.used()) m.baseColor = m.diffuse, m.metallic = 0.0f;
    n.done();
    return m;
}

/// The scene file's "camera" entry.
void readCamera(Node& root, const std::string& path, Scene& scene) {
    Node c = root.object("camera");
    CameraDesc& cam = scene.camera;
    cam.position = c.vec3("position", cam.position);
    cam.target = c.vec3("target", cam.target);
    cam.up = c.vec3("up", cam.up);
    cam.fovY = c.number("fov", cam.fovY, 0.1f, 179.0f);
    cam.aperture = c.number("aperture", cam.aperture, 0.0f, 1e6f);
    cam.focusDistance = c.number("focus_distance", glm::length(cam.target - cam.position), 1e-6f, 1e9f);
    cam.exposure = c.number("exposure", 0.0f, -30.0f, 30.0f);
    cam.shutterOpen = c.number("shutter_open", cam.shutterOpen, 0.0f, 1.0f);
    cam.shutterClose = c.number("shutter_close", cam.shutterClose, 0.0f, 1.0f);
    if (cam.shutterClose < cam.shutterOpen) c.failKey("shutter_close", "must not be before shutter_open");
    if (glm::length(cam.target - cam.position) <= 0.0f) c.failKey("target", "equals the camera position");
    if (parallelUp(cam.target - cam.position, cam.up))
        c.failKey("up", "is zero or parallel to the view direction");
    if (c.has("path")) {
        const json& pj = c.raw("path");
        if (!pj.is_array() || pj.empty()) c.failKey("path", "expected a non-empty array of keys");
        for (size_t i = 0; i < pj.size(); ++i) {
            Node k(path, pj[i], c.sub("path") + "[" + std::to_string(i) + "]");
            CameraKey key{k.number("frame", 0.0f, 0.0f, 1e6f),
                          k.vec3("position", cam.position),
                          k.vec3("target", cam.target),
                          k.vec3("up", cam.up),
                          k.number("fov", cam.fovY, 0.1f, 179.0f),
                          k.number("aperture", cam.aperture, 0.0f, 1e6f),
                          k.number("focus_distance", cam.focusDistance, 1e-6f, 1e9f)};
            if (parallelUp(key.target - key.position, key.up))
                k.failKey("up", "is zero or parallel to the view direction");
            k.done();
            if (!cam.path.empty() && key.frame <= cam.path.back().frame)
                k.failKey("frame", "keys must have increasing frames");
            if (glm::length(key.target - key.position) <= 0.0f)
                k.failKey("target", "equals the camera position");
            cam.path.push_back(key);
        }
    }
    c.done();
}

/// The scene file's "materials" entry.
void readMaterials(Node& root, const std::string& path, Scene& scene, MaterialIndex& materialIndex) {
    Node mats = root.object("materials");
    const json& mj = root.raw("materials");
    for (auto it = mj.begin(); it != mj.end(); ++it) {
        materialIndex[it.key()] = uint32_t(scene.materials.size());
        scene.materials.push_back(readMaterial(mats.object(it.key()), it.key(), scene, path));
    }
    mats.done();
}

/// The scene file's "render" entry: what a render of it uses unless told otherwise.
void readRender(Node& root, Scene& scene) {
    Node r = root.object("render");
    std::string filter = r.string("filter", filterName(scene.filter));
    bool known = false;
    for (FilterKind k :
         {FilterKind::Box, FilterKind::Gaussian, FilterKind::Mitchell, FilterKind::BlackmanHarris})
        if (filter == filterName(k)) scene.filter = k, known = true;
    if (!known)
        r.failKey("filter", "expected \"box\", \"gaussian\", \"mitchell\" or \"blackman-harris\", got \"" +
                                filter + "\"");
    scene.diffuseBounces = r.integer("diffuse_bounces", scene.diffuseBounces, 0, kMaxDiffuseBounces);
    r.done();
}

/// The scene file's "animation" entry.
void readAnimation(Node& root, Scene& scene) {
    Node a = root.object("animation");
    scene.animation.frames = a.integer("frames", 1, 1, 1000000);
    scene.animation.fps = a.number("fps", 24.0f, 1e-3f, 1e4f);
    scene.animation.shutter = a.number("shutter", 0.5f, 0.0f, 1.0f);
    a.done();
}

/// The scene file's "environment" entry.
void readEnvironment(Node& root, Scene& scene) {
    Node e = root.object("environment");
    scene.environment.color = e.vec3("color", scene.environment.color, 0.0f);
    scene.environment.mapPath = e.string("map", "");
    scene.environment.intensity = e.number("intensity", 1.0f, 0.0f, 1e6f);
    scene.environment.lights = e.boolean("lights", true);
    if (e.has("sky")) {
        Node k = e.object("sky");
        scene.hasSky = true;
        SkyDesc& sky = scene.sky;
        sky.sunDirection = k.vec3("sun_direction", sky.sunDirection);
        if (!(glm::length(sky.sunDirection) > 0.0f)) k.failKey("sun_direction", "must not be zero");
        sky.turbidity = k.number("turbidity", sky.turbidity, 1.7f, 10.0f);
        sky.pollution = k.number("pollution", sky.pollution, 0.0f, 1.0f);
        sky.metersPerUnit = k.number("meters_per_unit", sky.metersPerUnit, 0.0f, 1e6f);
        k.done();
        if (!scene.environment.mapPath.empty())
            e.failKey("sky", "an environment has a map or a sky, not both");
    }
    e.done();
}

/// The scene file's "volumes" entry.
void readVolumes(Node& root, const std::string& path, Scene& scene) {
    const json& vj = root.raw("volumes");
    if (!vj.is_array()) root.failKey("volumes", "expected an array");
    for (size_t i = 0; i < vj.size(); ++i) {
        Node v(path, vj[i], "volumes[" + std::to_string(i) + "]");
        VolumeDesc d;
        std::string type = v.string("type", "homogeneous");
        if (type == "homogeneous")
            d.type = VolumeType::Homogeneous;
        else if (type == "smoke")
            d.type = VolumeType::Smoke;
        else if (type == "mist")
            d.type = VolumeType::Mist;
        else
            v.failKey("type", "expected \"homogeneous\", \"smoke\" or \"mist\", got \"" + type + "\"");
        if (!v.has("box")) v.failKey("box", "missing");
        Node b = v.object("box");
        d.boxMin = b.vec3("min", d.boxMin);
        d.boxMax = b.vec3("max", d.boxMax);
        b.done();
        if (!(d.boxMin.x < d.boxMax.x && d.boxMin.y < d.boxMax.y && d.boxMin.z < d.boxMax.z))
            v.failKey("box", "max must exceed min on every axis");
        d.sigmaT = v.number("sigma_t", d.sigmaT, 0.0f, 1e6f);
        d.albedo = v.vec3("albedo", d.albedo, 0.0f, 1.0f);
        d.noise = v.number("noise", d.type == VolumeType::Homogeneous ? 0.0f : d.noise, 0.0f, 4.0f);
        d.noiseScale = v.number("noise_scale", d.noiseScale, 0.0f, 1e4f);
        d.drift = v.vec3("drift", d.drift);
        d.falloff = v.number("falloff", d.falloff, 1e-3f, 100.0f);
        d.steps = v.number("steps", d.steps, 1.0f, 4096.0f);
        d.seed = uint32_t(v.integer("seed", int(d.seed), 0, 1 << 30));
        v.done();
        scene.volumes.push_back(d);
    }
}

/// The scene file's "lights" entry.
void readLights(Node& root, const std::string& path, Scene& scene) {
    const json& lj = root.raw("lights");
    if (!lj.is_array()) root.failKey("lights", "expected an array");
    for (size_t i = 0; i < lj.size(); ++i) {
        Node l(path, lj[i], "lights[" + std::to_string(i) + "]");
        Light light;
        std::string type = l.string("type", "rect");
        if (type == "rect")
            light.type = LightType::Rect;
        else if (type == "point")
            light.type = LightType::Point;
        else if (type == "spot")
            light.type = LightType::Spot;
        else if (type == "distant")
            light.type = LightType::Distant;
        else
            l.failKey("type", "expected \"rect\", \"point\", \"spot\" or \"distant\", got \"" + type + "\"");
        light.center = l.vec3("center", light.center);
        // The direction the light shines: "normal" (the side a rectangle faces) or "direction".
        const char* dirKey = l.has("direction") ? "direction" : "normal";
        glm::vec3 nrm = l.vec3(dirKey, glm::vec3(0.0f, -1.0f, 0.0f));
        if (!(glm::length(nrm) > 0.0f)) l.failKey(dirKey, "must not be zero");
        glm::vec3 size(0.0f);
        if (l.has("size")) {
            if (light.type != LightType::Rect) l.failKey("size", "only a \"rect\" light has a size");
            const json& sj = l.raw("size");
            if (sj.is_number())
                size = glm::vec3(sj.get<float>());
            else if (sj.is_array() && sj.size() == 2 && sj[0].is_number() && sj[1].is_number())
                size = glm::vec3(sj[0].get<float>(), sj[1].get<float>(), 0.0f);
            else
                l.failKey("size", "expected a number or an array of 2 numbers");
            if (!(size.x >= 0.0f && size.y >= 0.0f && size.x < 1e9f && size.y < 1e9f))
                l.failKey("size", "value out of range");
        }
        light.normal =
            glm::normalize(nrm / glm::max(glm::max(std::abs(nrm.x), std::abs(nrm.y)), std::abs(nrm.z)));
        light.size = glm::vec2(size.x, size.y);
        light.intensity = l.vec3("intensity", light.intensity, 0.0f);
        if (light.type == LightType::Spot) {
            light.spotOuter = glm::radians(l.number("outer_angle", 45.0f, 0.01f, 90.0f));
            light.spotInner = glm::radians(l.number("inner_angle", 0.0f, 0.0f, 90.0f));
            if (light.spotInner > light.spotOuter) l.failKey("inner_angle", "must not exceed outer_angle");
        }
        if (light.type == LightType::Distant)
            light.angularDiameter = glm::radians(l.number("angular_diameter", 0.53f, 0.0f, 30.0f));
        light.visible = l.boolean("visible", true);
        scene.lights.push_back(light);
    }
}

} // namespace

Scene loadJsonScene(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(path, "cannot open scene file");
    if (std::filesystem::file_size(path, ec) > (uintmax_t(1) << 30))
        throw Error(path, "scene file larger than 1 GiB");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path, "cannot open scene file");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    if (text.empty()) throw Error(path, "scene file is empty");
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {
        throw Error(path, std::string("invalid JSON: ") + e.what());
    }
    Scene scene;
    scene.source = path;
    Node root(path, j, "");

    if (root.has("camera")) readCamera(root, path, scene);

    MaterialIndex materialIndex;
    if (root.has("materials")) readMaterials(root, path, scene, materialIndex);

    if (root.has("animation")) readAnimation(root, scene);
    if (root.has("render")) readRender(root, scene);

    if (root.has("environment")) readEnvironment(root, scene);

    if (root.has("volumes")) readVolumes(root, path, scene);

    if (root.has("lights")) readLights(root, path, scene);

    if (root.has("objects")) readObjects(root, path, scene, materialIndex);
    root.done();
    if (scene.materials.empty()) scene.materials.push_back(Material{"default", glm::vec3(0.7f)});
    bool animated = std::any_of(scene.instances.begin(), scene.instances.end(),
                                [](const Instance& inst) { return !inst.animation.empty(); });
    if (animated || !scene.camera.path.empty()) {
        if (scene.animation.frames == 0) scene.animation.frames = 1;
        scene.setFrame(0.0f);
    }
    return scene;
}

} // namespace drt
