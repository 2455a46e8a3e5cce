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
#include "renderer/scene/scene.h"
#include "renderer/scene/shapes.h"
#include "sampling/fastmath.h"
#include "sampling/warps.h"

namespace drt {

namespace {

/// True when `up` gives no right vector for a camera looking along `view` (zero, or within about
/// 0.06 degrees of the view axis).
bool parallelUp(glm::vec3 view, glm::vec3 up) {
    float vl = glm::length(view), ul = glm::length(up);
    if (!(vl > 0.0f) || !(ul > 0.0f)) return true;
    return glm::length(glm::cross(view / vl, up / ul)) < 1e-3f;
}

using nlohmann::json;

/// A JSON object being read: remembers its place in the file and which keys were used, so an
/// unknown key or a wrong type is reported with its full path.
class Node {
  public:
    Node(const std::string& file, const json& j, std::string path)
        : file_(file), j_(j), path_(std::move(path)) {
        if (!j_.is_object()) fail("expected an object");
    }
    [[noreturn]] void fail(const std::string& msg) const { throw Error(file_, path_ + ": " + msg); }
    [[noreturn]] void failKey(const std::string& key, const std::string& msg) const {
        throw Error(file_, sub(key) + ": " + msg);
    }
    std::string sub(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    bool has(const std::string& key) const { return j_.contains(key); }
    const json& raw(const std::string& key) {
        used_.insert(key);
        return j_.at(key);
    }
    float number(const std::string& key, float def, float lo = -INFINITY, float hi = INFINITY) {
        if (!has(key)) return def;
        const json& v = raw(key);
        if (!v.is_number()) failKey(key, "expected a number");
        double d = v.get<double>();
        if (!std::isfinite(d) || d < lo || d > hi) failKey(key, "value out of range");
        return float(d);
    }
    int integer(const std::string& key, int def, int lo, int hi) {
        if (!has(key)) return def;
        const json& v = raw(key);
        if (!v.is_number_integer()) failKey(key, "expected an integer");
        long long d = v.get<long long>();
        if (d < lo || d > hi)
            failKey(key, "value out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return int(d);
    }
    bool boolean(const std::string& key, bool def) {
        if (!has(key)) return def;
        const json& v = raw(key);
        if (!v.is_boolean()) failKey(key, "expected true or false");
        return v.get<bool>();
    }
    std::string string(const std::string& key, const std::string& def) {
        if (!has(key)) return def;
        const json& v = raw(key);
        if (!v.is_string()) failKey(key, "expected a string");
        return v.get<std::string>();
    }
    glm::vec3 vec3(const std::string& key, glm::vec3 def) {
        if (!has(key)) return def;
        return toVec3(raw(key), sub(key));
    }
    glm::vec3 toVec3(const json& v, const std::string& where) const {
        if (v.is_number()) { // a single number means a grey triple
            double d = v.get<double>();
            if (!std::isfinite(d)) throw Error(file_, where + ": value out of range");
            return glm::vec3(float(d));
        }
        if (!v.is_array() || v.size() != 3) throw Error(file_, where + ": expected an array of 3 numbers");
        glm::vec3 r;
        for (int i = 0; i < 3; ++i) {
            if (!v[size_t(i)].is_number()) throw Error(file_, where + ": expected an array of 3 numbers");
            double d = v[size_t(i)].get<double>();
            if (!std::isfinite(d) || std::abs(d) > 1e30) throw Error(file_, where + ": value out of range");
            r[i] = float(d);
        }
        return r;
    }
    Node object(const std::string& key) { return Node(file_, raw(key), sub(key)); }
    /// Call after reading: any key not read is unknown.
    void done() const {
        for (auto it = j_.begin(); it != j_.end(); ++it)
            if (!used_.count(it.key())) failKey(it.key(), "unknown key");
    }
    const std::string& file() const { return file_; }
    const std::string& path() const { return path_; }

  private:
    const std::string& file_;
    const json& j_;
    std::string path_;
    std::set<std::string> used_;
};

Material readMaterial(Node n, const std::string& name, Scene& scene, const std::string& scenePath) {
    Material m;
    m.name = name;
    std::string type = n.string("type", "phong");
    if (type != "phong" && type != "dielectric") n.failKey("type", "expected \"phong\" or \"dielectric\"");
    m.dielectric = type == "dielectric";
    m.diffuse = n.vec3("diffuse", m.dielectric ? glm::vec3(0.0f) : glm::vec3(0.7f));
    m.specular = n.vec3("specular", m.specular);
    m.phongExponent = n.number("phong_exponent", m.phongExponent, 0.0f, 1e6f);
    m.reflect = n.vec3("reflect", m.reflect);
    m.glossExponent = n.number("gloss_exponent", m.glossExponent, 0.0f, 1e7f);
    m.ior = n.number("ior", m.ior, 1.0f, 4.0f);
    m.absorption = n.vec3("absorption", m.absorption);
    m.emission = n.vec3("emission", m.emission);
    // A colour texture (sRGB image, path relative to the scene file) scales the diffuse colour.
    std::string texture = n.string("texture", "");
    if (!texture.empty()) {
        if (m.dielectric) n.failKey("texture", "a dielectric has no diffuse colour to texture");
        std::filesystem::path tp(texture);
        if (tp.is_relative()) tp = std::filesystem::path(scenePath).parent_path() / tp;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(tp, ec)) n.failKey("texture", "cannot open " + tp.string());
        std::ifstream in(tp, std::ios::binary);
        std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
        if (!in && !in.eof()) n.failKey("texture", "cannot read " + tp.string());
        if (!scene.textures) scene.textures = std::make_shared<TextureSet>();
        m.baseColorTexture.image = scene.textures->add(scenePath, n.sub("texture") + " (" + tp.string() + ")",
                                                       bytes, true, TextureWrap::Repeat, TextureWrap::Repeat);
        m.baseColor = m.diffuse;
        m.metallic = 0.0f;
    }
    n.done();
    return m;
}

void applyTransform(Mesh& mesh, const glm::mat4& m) {
    glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(m)));
    for (auto& p : mesh.positions)
        p = glm::vec3(m * glm::vec4(p, 1.0f));
    for (auto& n : mesh.normals)
        n = glm::normalize(nm * n);
}

/// "rotate": [axis x, y, z, angle in degrees].
glm::quat readRotation(Node& n, const std::string& key) {
    if (!n.has(key)) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    const json& r = n.raw(key);
    if (!r.is_array() || r.size() != 4) n.failKey(key, "expected [axis x, axis y, axis z, degrees]");
    float v[4];
    for (size_t i = 0; i < 4; ++i) {
        if (!r[i].is_number() || !std::isfinite(r[i].get<double>()))
            n.failKey(key, "expected [axis x, axis y, axis z, degrees]");
        v[i] = r[i].get<float>();
    }
    glm::vec3 axis(v[0], v[1], v[2]);
    if (glm::length(axis) <= 0.0f) n.failKey(key, "rotation axis must not be zero");
    return glm::angleAxis(glm::radians(v[3]), glm::normalize(axis));
}

/// The object's static transform: scale, then rotate, then translate.
glm::mat4 readTransform(Node& o) {
    glm::vec3 scale = o.vec3("scale", glm::vec3(1.0f)), translate = o.vec3("translate", glm::vec3(0.0f));
    if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f) o.failKey("scale", "must not be zero");
    return composeTransform(translate, readRotation(o, "rotate"), scale);
}

/// Keyframes (frame, translate, rotate, scale), baked to one world matrix per integer frame with
/// linear translation and scale and spherical rotation between keys.
std::vector<MatrixKey> readKeyframes(Node& o, const std::string& file) {
    const json& kj = o.raw("keyframes");
    if (!kj.is_array() || kj.empty()) o.failKey("keyframes", "expected a non-empty array");
    struct Key {
        float frame;
        glm::vec3 t, s;
        glm::quat r;
    };
    std::vector<Key> keys;
    for (size_t i = 0; i < kj.size(); ++i) {
        Node k(file, kj[i], o.sub("keyframes") + "[" + std::to_string(i) + "]");
        Key key{k.number("frame", 0.0f, 0.0f, 1e6f), k.vec3("translate", glm::vec3(0.0f)),
                k.vec3("scale", glm::vec3(1.0f)), readRotation(k, "rotate")};
        k.done();
        if (!keys.empty() && key.frame <= keys.back().frame)
            k.failKey("frame", "keyframes must have increasing frames");
        keys.push_back(key);
    }
    std::vector<MatrixKey> out;
    for (size_t i = 0; i < keys.size(); ++i) {
        out.push_back({keys[i].frame, composeTransform(keys[i].t, keys[i].r, keys[i].s)});
        if (i + 1 == keys.size()) break;
        for (float f = std::floor(keys[i].frame) + 1.0f; f < keys[i + 1].frame; f += 1.0f) {
            float t = (f - keys[i].frame) / (keys[i + 1].frame - keys[i].frame);
            out.push_back({f, composeTransform(glm::mix(keys[i].t, keys[i + 1].t, t),
                                               glm::slerp(keys[i].r, keys[i + 1].r, t),
                                               glm::mix(keys[i].s, keys[i + 1].s, t))});
        }
    }
    return out;
}

/// A surface of revolution about the y axis through `center`: profile points (radius, height).
Mesh makeLathe(Node& o) {
    if (!o.has("profile")) o.failKey("profile", "missing");
    const json& pj = o.raw("profile");
    if (!pj.is_array() || pj.size() < 2)
        o.failKey("profile", "expected an array of at least 2 [radius, height] points");
    std::vector<glm::vec2> prof;
    for (size_t i = 0; i < pj.size(); ++i) {
        if (!pj[i].is_array() || pj[i].size() != 2 || !pj[i][0].is_number() || !pj[i][1].is_number())
            o.failKey("profile", "expected [radius, height] at point " + std::to_string(i));
        glm::vec2 p(pj[i][0].get<float>(), pj[i][1].get<float>());
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || p.x < 0.0f)
            o.failKey("profile", "bad point " + std::to_string(i));
        prof.push_back(p);
    }
    int segments = o.integer("segments", 64, 3, 8192);
    glm::vec3 center = o.vec3("center", glm::vec3(0.0f));
    Mesh m;
    size_t n = prof.size();
    for (size_t i = 0; i < n; ++i) {
        // Profile normal from the neighbouring points' tangent, pointing away from the axis.
        glm::vec2 t = prof[std::min(i + 1, n - 1)] - prof[i > 0 ? i - 1 : 0];
        glm::vec2 pn = glm::length(t) > 0.0f ? glm::normalize(glm::vec2(t.y, -t.x)) : glm::vec2(1.0f, 0.0f);
        for (int s = 0; s < segments; ++s) {
            float sn, cs;
            sinCos2Pi(float(s) / float(segments), sn, cs);
            m.positions.push_back(center + glm::vec3(prof[i].x * cs, prof[i].y, prof[i].x * sn));
            m.normals.push_back(glm::vec3(pn.x * cs, pn.y, pn.x * sn));
        }
    }
    auto at = [&](size_t i, int s) { return uint32_t(i * size_t(segments) + size_t(s % segments)); };
    for (size_t i = 0; i + 1 < n; ++i)
        for (int s = 0; s < segments; ++s) {
            m.triangles.push_back({at(i, s), at(i + 1, s), at(i, s + 1)});
            m.triangles.push_back({at(i, s + 1), at(i + 1, s), at(i + 1, s + 1)});
        }
    return m;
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

    if (root.has("camera")) {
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

    std::map<std::string, uint32_t> materialIndex;
    if (root.has("materials")) {
        Node mats = root.object("materials");
        const json& mj = root.raw("materials");
        for (auto it = mj.begin(); it != mj.end(); ++it) {
            materialIndex[it.key()] = uint32_t(scene.materials.size());
            scene.materials.push_back(readMaterial(mats.object(it.key()), it.key(), scene, path));
        }
        mats.done();
    }

    if (root.has("animation")) {
        Node a = root.object("animation");
        scene.animation.frames = a.integer("frames", 1, 1, 1000000);
        scene.animation.fps = a.number("fps", 24.0f, 1e-3f, 1e4f);
        scene.animation.shutter = a.number("shutter", 0.5f, 0.0f, 1.0f);
        a.done();
    }

    if (root.has("environment")) {
        Node e = root.object("environment");
        scene.environment.color = e.vec3("color", scene.environment.color);
        scene.environment.mapPath = e.string("map", "");
        scene.environment.intensity = e.number("intensity", 1.0f, 0.0f, 1e6f);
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

    if (root.has("volumes")) {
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
            d.albedo = glm::clamp(v.vec3("albedo", d.albedo), 0.0f, 1.0f);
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

    if (root.has("lights")) {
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
                l.failKey("type",
                          "expected \"rect\", \"point\", \"spot\" or \"distant\", got \"" + type + "\"");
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
            light.normal = glm::normalize(nrm);
            light.size = glm::vec2(size.x, size.y);
            light.intensity = l.vec3("intensity", light.intensity);
            if (light.type == LightType::Spot) {
                light.spotOuter = glm::radians(l.number("outer_angle", 45.0f, 0.01f, 90.0f));
                light.spotInner = glm::radians(l.number("inner_angle", 0.0f, 0.0f, 90.0f));
                if (light.spotInner > light.spotOuter)
                    l.failKey("inner_angle", "must not exceed outer_angle");
            }
            if (light.type == LightType::Distant)
                light.angularDiameter = glm::radians(l.number("angular_diameter", 0.53f, 0.0f, 30.0f));
            light.visible = l.boolean("visible", true);
            scene.lights.push_back(light);
        }
    }

    if (root.has("objects")) {
        const json& oj = root.raw("objects");
        if (!oj.is_array()) root.failKey("objects", "expected an array");
        for (size_t i = 0; i < oj.size(); ++i) {
            Node o(path, oj[i], "objects[" + std::to_string(i) + "]");
            std::string shape = o.string("shape", "");
            Mesh mesh;
            if (shape == "sphere") {
                // Texture coordinates when the sphere's material has a texture.
                auto mat = materialIndex.find(o.string("material", ""));
                bool textured = mat != materialIndex.end() && scene.materials[mat->second].textured();
                mesh = makeSphere(o.vec3("center", glm::vec3(0.0f)), o.number("radius", 1.0f, 1e-9f, 1e9f),
                                  o.integer("segments", 48, 3, 4096), textured);
            } else if (shape == "box") {
                glm::vec3 lo = o.vec3("min", glm::vec3(-0.5f)), hi = o.vec3("max", glm::vec3(0.5f));
                if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
                    o.failKey("max", "must exceed min on every axis");
                mesh = makeBox(lo, hi);
            } else if (shape == "quad") {
                if (!o.has("vertices")) o.failKey("vertices", "missing");
                const json& vj = o.raw("vertices");
                if (!vj.is_array() || vj.size() != 4) o.failKey("vertices", "expected an array of 4 points");
                glm::vec3 v[4];
                for (size_t k = 0; k < 4; ++k)
                    v[k] = o.toVec3(vj[k], o.sub("vertices") + "[" + std::to_string(k) + "]");
                mesh = makeQuad(v[0], v[1], v[2], v[3]);
            } else if (shape == "lathe") {
                mesh = makeLathe(o);
            } else if (shape == "plane") {
                glm::vec3 c = o.vec3("center", glm::vec3(0.0f)),
                          nrm = o.vec3("normal", glm::vec3(0.0f, 1.0f, 0.0f));
                float size = o.number("size", 1.0f, 1e-9f, 1e9f);
                if (glm::length(nrm) <= 0.0f) o.failKey("normal", "must not be zero");
                Frame f = Frame::aroundDirection(glm::normalize(nrm));
                glm::vec3 u = f.u * (0.5f * size), v = f.v * (0.5f * size);
                mesh = makeQuad(c - u - v, c + u - v, c + u + v, c - u + v);
            } else if (shape == "checker") {
                // A checkerboard on the plane y = corner.y: two meshes, one per material.
                glm::vec3 corner = o.vec3("corner", glm::vec3(-1.0f, 0.0f, -1.0f));
                float size = o.number("size", 2.0f, 1e-6f, 1e9f);
                int count = o.integer("count", 8, 1, 1024);
                if (!o.has("materials")) o.failKey("materials", "missing");
                const json& mj = o.raw("materials");
                if (!mj.is_array() || mj.size() != 2 || !mj[0].is_string() || !mj[1].is_string())
                    o.failKey("materials", "expected an array of 2 material names");
                Mesh halves[2];
                for (int k = 0; k < 2; ++k) {
                    auto it = materialIndex.find(mj[size_t(k)].get<std::string>());
                    if (it == materialIndex.end())
                        o.failKey("materials",
                                  "unknown material \"" + mj[size_t(k)].get<std::string>() + "\"");
                    halves[k].material = it->second;
                }
                std::string baseName = o.string("name", "checker" + std::to_string(i));
                halves[0].name = baseName + "_a";
                halves[1].name = baseName + "_b";
                float cell = size / float(count);
                for (int z = 0; z < count; ++z)
                    for (int x = 0; x < count; ++x) {
                        Mesh& m = halves[(x + z) & 1];
                        glm::vec3 a = corner + glm::vec3(float(x) * cell, 0.0f, float(z) * cell);
                        uint32_t base = uint32_t(m.positions.size());
                        m.positions.insert(m.positions.end(),
                                           {a, a + glm::vec3(0, 0, cell), a + glm::vec3(cell, 0, cell),
                                            a + glm::vec3(cell, 0, 0)});
                        m.triangles.push_back({base, base + 1, base + 2});
                        m.triangles.push_back({base, base + 2, base + 3});
                    }
                o.done();
                for (Mesh& m : halves)
                    scene.meshes.push_back(std::move(m));
                continue;
            } else if (shape == "gltf") {
                std::string file = o.string("file", "");
                if (file.empty()) o.failKey("file", "missing");
                std::filesystem::path fp(file);
                if (fp.is_relative()) fp = std::filesystem::path(path).parent_path() / fp;
                Scene g;
                // Its images join this scene's texture set, so merged materials keep valid indices.
                if (!scene.textures) scene.textures = std::make_shared<TextureSet>();
                try {
                    g = loadGltfScene(fp.string(), scene.textures);
                } catch (const Error& e) {
                    o.failKey("file", e.what());
                }
                scene.warnings.insert(scene.warnings.end(), g.warnings.begin(), g.warnings.end());
                std::string baseName = o.string("name", "gltf" + std::to_string(i));
                // Merge the glTF meshes (with their materials) under this object's transform.
                glm::mat4 xf = readTransform(o);
                uint32_t base = uint32_t(scene.materials.size());
                scene.materials.insert(scene.materials.end(), g.materials.begin(), g.materials.end());
                for (Mesh& m : g.meshes) {
                    applyTransform(m, xf);
                    m.material += base;
                    m.name = baseName + "/" + m.name;
                    scene.meshes.push_back(std::move(m));
                }
                o.done();
                continue;
            } else {
                o.failKey(
                    "shape",
                    "expected \"sphere\", \"box\", \"quad\", \"plane\", \"lathe\", \"checker\" or \"gltf\"");
            }
            std::string mat = o.string("material", "");
            auto it = materialIndex.find(mat);
            if (it == materialIndex.end()) o.failKey("material", "unknown material \"" + mat + "\"");
            mesh.material = it->second;
            mesh.name = o.string("name", shape + std::to_string(i));
            applyTransform(mesh, readTransform(o));
            if (o.has("keyframes")) {
                mesh.animation = readKeyframes(o, path);
                mesh.basePositions = mesh.positions;
                mesh.baseNormals = mesh.normals;
            }
            if (o.has("motion")) {
                if (mesh.animated()) o.failKey("motion", "an object has either motion or keyframes");
                Node mo = o.object("motion");
                glm::vec3 d = mo.vec3("translate", glm::vec3(0.0f));
                mo.done();
                mesh.positionsClose = mesh.positions;
                for (auto& p : mesh.positionsClose)
                    p += d;
                mesh.normalsClose = mesh.normals;
            }
            o.done();
            scene.meshes.push_back(std::move(mesh));
        }
        if (!oj.empty() && scene.triangleCount(false) + scene.triangleCount(true) == 0)
            throw Error(path, "no triangles: its " + std::to_string(oj.size()) + " objects yield none");
    }
    root.done();
    if (scene.materials.empty()) scene.materials.push_back(Material{"default", glm::vec3(0.7f)});
    bool animated =
        std::any_of(scene.meshes.begin(), scene.meshes.end(), [](const Mesh& m) { return m.animated(); });
    if (animated || !scene.camera.path.empty()) {
        if (scene.animation.frames == 0) scene.animation.frames = 1;
        scene.setFrame(0.0f);
    }
    return scene;
}

} // namespace drt
