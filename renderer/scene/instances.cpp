// Prototypes and their instances: meshes stored once, placed many times.
#include <cmath>
#include <limits>

#include "renderer/scene/scene.h"

namespace drt {

Instance Instance::of(uint32_t prototype, const glm::mat4& world) {
    Instance in;
    in.prototype = prototype;
    in.world = world;
    glm::mat3 linear(world);
    in.normalToWorld = glm::transpose(glm::inverse(linear));
    float det = std::abs(glm::determinant(linear));
    in.lengthScale = det > 0.0f && std::isfinite(det) ? std::cbrt(det) : 1.0f;
    return in;
}

uint32_t Scene::addPrototype(const std::string& name, std::vector<Mesh> parts) {
    Prototype p;
    p.name = name;
    for (Mesh& m : parts) {
        m.instanced = true;
        p.meshes.push_back(uint32_t(meshes.size()));
        meshes.push_back(std::move(m));
    }
    prototypes.push_back(std::move(p));
    return uint32_t(prototypes.size() - 1);
}

uint32_t Scene::addInstance(uint32_t prototype, const glm::mat4& world) {
    Instance in = Instance::of(prototype, world);
    in.boundsLo = glm::vec3(std::numeric_limits<float>::max());
    in.boundsHi = -in.boundsLo;
    for (uint32_t mi : prototypes[prototype].meshes)
        for (const glm::vec3& q : meshes[mi].positions) {
            glm::vec3 w(world * glm::vec4(q, 1.0f));
            in.boundsLo = glm::min(in.boundsLo, w), in.boundsHi = glm::max(in.boundsHi, w);
        }
    instances.push_back(in);
    return uint32_t(instances.size() - 1);
}

void Scene::prototypeBounds(uint32_t p, glm::vec3& lo, glm::vec3& hi) const {
    lo = glm::vec3(std::numeric_limits<float>::max());
    hi = -lo;
    for (uint32_t mi : prototypes[p].meshes)
        for (const glm::vec3& q : meshes[mi].positions)
            lo = glm::min(lo, q), hi = glm::max(hi, q);
}

Scene::Memory Scene::memory() const {
    Memory m;
    auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
    for (const Mesh& x : meshes) {
        m.vertexBytes += bytes(x.positions) + bytes(x.positionsClose) + bytes(x.normals) +
                         bytes(x.normalsClose) + bytes(x.uvs) + bytes(x.uvs1) + bytes(x.tangents) +
                         bytes(x.colors) + bytes(x.triangles) + bytes(x.basePositions) + bytes(x.baseNormals);
        for (size_t k = 0; k < x.positionsInner.size(); ++k)
            m.vertexBytes += bytes(x.positionsInner[k]) + bytes(x.normalsInner[k]);
        m.cornerNormalBytes += bytes(x.cornerNormals);
    }
    m.instanceBytes = bytes(instances);
    return m;
}

size_t Scene::prototypeTriangleCount() const {
    size_t n = 0;
    for (const Mesh& m : meshes)
        if (m.instanced) n += m.triangles.size();
    return n;
}

size_t Scene::instancedTriangleCount() const {
    std::vector<size_t> per(prototypes.size(), 0);
    for (size_t p = 0; p < prototypes.size(); ++p)
        for (uint32_t mi : prototypes[p].meshes)
            per[p] += meshes[mi].triangles.size();
    size_t n = 0;
    for (const Instance& in : instances)
        n += per[in.prototype];
    return n;
}

void Scene::flattenInstances() {
    for (const Instance& in : instances)
        for (uint32_t mi : prototypes[in.prototype].meshes) {
            Mesh m = meshes[mi];
            m.instanced = false;
            glm::mat3 turn(in.world);
            for (glm::vec3& p : m.positions)
                p = glm::vec3(in.world * glm::vec4(p, 1.0f));
            for (glm::vec3& n : m.normals)
                n = glm::normalize(in.normalToWorld * n);
            for (glm::vec4& t : m.tangents)
                t = glm::vec4(glm::normalize(turn * glm::vec3(t)), t.w);
            m.cornerNormals.clear();
            meshes.push_back(std::move(m));
        }
    instances.clear();
    prototypes.clear();
}

/// The world box of an instance: its prototype's object box's eight corners placed.
void placedBounds(const glm::vec3& lo, const glm::vec3& hi, const glm::mat4& world, glm::vec3& outLo,
                  glm::vec3& outHi) {
    for (int c = 0; c < 8; ++c) {
        glm::vec3 q((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        glm::vec3 w(world * glm::vec4(q, 1.0f));
        outLo = glm::min(outLo, w), outHi = glm::max(outHi, w);
    }
}

void instanceBounds(const Scene& s, glm::vec3& lo, glm::vec3& hi) {
    for (const Instance& in : s.instances)
        if (in.boundsLo.x <= in.boundsHi.x) lo = glm::min(lo, in.boundsLo), hi = glm::max(hi, in.boundsHi);
}

} // namespace drt
