// The JSON scene format's objects (docs/scene-format.md): shapes, checkerboards, merged glTF files.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "renderer/scene/json_node.h"
#include "renderer/scene/shapes.h"
#include "sampling/warps.h"

namespace drt::jsonscene {

namespace {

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

/// The most placements one object's "instances" may list.
constexpr size_t kMaxInstances = size_t(1) << 24;

/// The object's "instances": one transform (translate, rotate, scale) per placement, applied after
/// the object's own transform.
std::vector<glm::mat4> readInstances(Node& o, const std::string& file) {
    const json& ij = o.raw("instances");
    if (!ij.is_array() || ij.empty() || ij.size() > kMaxInstances)
        o.failKey("instances", "expected a non-empty array of transforms (translate, rotate, scale)");
    if (o.has("keyframes") || o.has("motion"))
        o.failKey("instances", "an object with instances cannot move (no keyframes or motion)");
    std::vector<glm::mat4> out;
    out.reserve(ij.size());
    for (size_t i = 0; i < ij.size(); ++i) {
        Node t(file, ij[i], o.sub("instances") + "[" + std::to_string(i) + "]");
        out.push_back(readTransform(t));
        t.done();
    }
    return out;
}

/// The object's meshes (`parts`, placed by its own transform) stored once as a prototype and placed
/// by each of `placements`.
void addInstances(const std::string& name, std::vector<Mesh> parts, const std::vector<glm::mat4>& placements,
                  Scene& scene) {
    uint32_t p = scene.addPrototype(name, std::move(parts));
    for (const glm::mat4& w : placements)
        scene.addInstance(p, w);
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

/// A "checker" object: a checkerboard on the plane y = corner.y, two meshes, one per material.
void addChecker(Node& o, size_t i, Scene& scene, const MaterialIndex& materialIndex) {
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
            o.failKey("materials", "unknown material \"" + mj[size_t(k)].get<std::string>() + "\"");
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
            m.positions.insert(m.positions.end(), {a, a + glm::vec3(0, 0, cell), a + glm::vec3(cell, 0, cell),
                                                   a + glm::vec3(cell, 0, 0)});
            m.triangles.push_back({base, base + 1, base + 2});
            m.triangles.push_back({base, base + 2, base + 3});
        }
    if (o.has("instances")) {
        std::vector<glm::mat4> placements = readInstances(o, o.file());
        o.done();
        return addInstances(baseName, {std::move(halves[0]), std::move(halves[1])}, placements, scene);
    }
    o.done();
    for (Mesh& m : halves)
        scene.meshes.push_back(std::move(m));
}

/// A "gltf" object: the file's meshes and materials merged under the object's transform.
void mergeGltf(Node& o, size_t i, const std::string& path, Scene& scene) {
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
    // Merge the glTF meshes (with their materials) under this object's transform, and the file's
    // instances, after it; with "instances", the file's placed meshes become one prototype and every
    // placement of the object places the file's instances too.
    glm::mat4 xf = readTransform(o);
    bool instanced = o.has("instances");
    std::vector<glm::mat4> placements =
        instanced ? readInstances(o, path) : std::vector<glm::mat4>{glm::mat4(1.0f)};
    o.done();
    uint32_t base = uint32_t(scene.materials.size());
    scene.materials.insert(scene.materials.end(), g.materials.begin(), g.materials.end());
    std::vector<uint32_t> newIndex(g.meshes.size());
    std::vector<Mesh> parts;
    for (size_t k = 0; k < g.meshes.size(); ++k) {
        Mesh& m = g.meshes[k];
        m.material += base;
        m.name = baseName + "/" + m.name;
        if (!m.instanced) applyTransform(m, xf); // (a prototype's meshes stay in its object space)
        newIndex[k] = uint32_t(scene.meshes.size());
        if (instanced && !m.instanced)
            parts.push_back(std::move(m));
        else
            scene.meshes.push_back(std::move(m));
    }
    uint32_t protoBase = uint32_t(scene.prototypes.size());
    for (Prototype p : g.prototypes) {
        for (uint32_t& mi : p.meshes)
            mi = newIndex[mi];
        scene.prototypes.push_back(std::move(p));
    }
    for (const glm::mat4& w : placements)
        for (const Instance& in : g.instances) {
            uint32_t k = scene.addInstance(protoBase + in.prototype, w * xf * in.place.world);
            for (MatrixKey key : in.animation) { // (a moving one moves under the object's transform)
                key.world = w * xf * key.world;
                scene.instances[k].animation.push_back(key);
            }
        }
    if (!parts.empty()) addInstances(baseName, std::move(parts), placements, scene);
}

/// Object i of the scene file, `o`, into the scene.
void readObject(Node& o, size_t i, const std::string& path, Scene& scene,
                const MaterialIndex& materialIndex) {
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
        if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z)) o.failKey("max", "must exceed min on every axis");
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
        glm::vec3 c = o.vec3("center", glm::vec3(0.0f)), nrm = o.vec3("normal", glm::vec3(0.0f, 1.0f, 0.0f));
        float size = o.number("size", 1.0f, 1e-9f, 1e9f);
        if (glm::length(nrm) <= 0.0f) o.failKey("normal", "must not be zero");
        Frame f = Frame::aroundDirection(glm::normalize(nrm));
        glm::vec3 u = f.u * (0.5f * size), v = f.v * (0.5f * size);
        mesh = makeQuad(c - u - v, c + u - v, c + u + v, c - u + v);
    } else if (shape == "checker") {
        return addChecker(o, i, scene, materialIndex);
    } else if (shape == "gltf") {
        return mergeGltf(o, i, path, scene);
    } else {
        o.failKey("shape",
                  "expected \"sphere\", \"box\", \"quad\", \"plane\", \"lathe\", \"checker\" or \"gltf\"");
    }
    std::string mat = o.string("material", "");
    auto it = materialIndex.find(mat);
    if (it == materialIndex.end()) o.failKey("material", "unknown material \"" + mat + "\"");
    mesh.material = it->second;
    mesh.name = o.string("name", shape + std::to_string(i));
    applyTransform(mesh, readTransform(o));
    if (o.has("instances")) {
        std::vector<glm::mat4> placements = readInstances(o, path);
        o.done();
        std::string name = mesh.name;
        std::vector<Mesh> parts;
        parts.push_back(std::move(mesh));
        return addInstances(name, std::move(parts), placements, scene);
    }
    if (o.has("keyframes")) {
        // Rigid motion: the object stored once, placed by an instance whose transform follows the keys.
        if (o.has("motion")) o.failKey("motion", "an object has either motion or keyframes");
        std::vector<MatrixKey> keys = readKeyframes(o, path);
        o.done();
        std::string name = mesh.name;
        std::vector<Mesh> parts;
        parts.push_back(std::move(mesh));
        uint32_t k =
            scene.addInstance(scene.addPrototype(name, std::move(parts)), evaluateAnimation(keys, 0.0f));
        scene.instances[k].animation = std::move(keys);
        return;
    }
    if (o.has("motion")) {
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

} // namespace

/// The scene file's "objects" entry.
void readObjects(Node& root, const std::string& path, Scene& scene, MaterialIndex& materialIndex) {
    const json& oj = root.raw("objects");
    if (!oj.is_array()) root.failKey("objects", "expected an array");
    for (size_t i = 0; i < oj.size(); ++i) {
        Node o(path, oj[i], "objects[" + std::to_string(i) + "]");
        readObject(o, i, path, scene, materialIndex);
    }
    if (!oj.empty() &&
        scene.triangleCount(false) + scene.triangleCount(true) + scene.instancedTriangleCount() == 0)
        throw Error(path, "no triangles: its " + std::to_string(oj.size()) + " objects yield none");
}

} // namespace drt::jsonscene
