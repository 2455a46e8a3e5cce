// Prototypes and their instances: meshes stored once, placed many times.
#include <algorithm>
#include <cmath>
#include <limits>

#include "renderer/scene/scene.h"

namespace drt {

Placement Placement::of(const glm::mat4& world) {
    Placement p;
    p.world = world;
    glm::mat3 linear(world);
    p.normalToWorld = glm::transpose(glm::inverse(linear));
    float det = glm::determinant(linear);
    p.mirrors = det < 0.0f;
    det = std::abs(det);
    p.lengthScale = det > 0.0f && std::isfinite(det) ? std::cbrt(det) : 1.0f;
    return p;
}

RigidPose RigidPose::of(const glm::mat4& world) {
    // The linear part L = Q U by Gram-Schmidt on its columns (Q a rotation, U upper triangular;
    // a mirroring L keeps a rotation in Q and the negative scale in U's last entry).
    glm::mat3 L(world);
    RigidPose p;
    p.translation = glm::vec3(world[3]);
    glm::vec3 c0 = L[0], c1 = L[1], c2 = L[2];
    float u00 = glm::length(c0);
    glm::vec3 q0 = c0 / u00;
    float u01 = glm::dot(q0, c1);
    glm::vec3 v1 = c1 - u01 * q0;
    float u11 = glm::length(v1);
    glm::vec3 q1 = v1 / u11;
    float u02 = glm::dot(q0, c2), u12 = glm::dot(q1, c2);
    glm::vec3 v2 = c2 - u02 * q0 - u12 * q1;
    float u22 = glm::length(v2);
    glm::vec3 q2 = v2 / u22;
    if (glm::dot(glm::cross(q0, q1), q2) < 0.0f) q2 = -q2, u22 = -u22;
    p.rotation = glm::normalize(glm::quat_cast(glm::mat3(q0, q1, q2)));
    p.scaleShear = glm::mat3(0.0f);
    p.scaleShear[0][0] = u00, p.scaleShear[1][0] = u01, p.scaleShear[2][0] = u02;
    p.scaleShear[1][1] = u11, p.scaleShear[2][1] = u12, p.scaleShear[2][2] = u22;
    return p;
}

glm::mat4 RigidPose::matrix() const {
    glm::mat4 m(glm::mat3_cast(rotation) * scaleShear);
    m[3] = glm::vec4(translation, 1.0f);
    return m;
}

RigidPose RigidPose::mix(const RigidPose& a, const RigidPose& b, float t) {
    RigidPose p;
    p.translation = glm::mix(a.translation, b.translation, t);
    p.rotation = glm::slerp(a.rotation, b.rotation, t); // (the shorter arc: poses keep dot >= 0)
    p.scaleShear = a.scaleShear * (1.0f - t) + b.scaleShear * t;
    return p;
}

glm::mat4 Instance::worldAt(float t) const {
    if (!moving()) return place.world;
    float f = std::clamp(t, 0.0f, 1.0f) * float(motion.size() - 1);
    size_t k = std::min(size_t(f), motion.size() - 2);
    return RigidPose::mix(motion[k], motion[k + 1], f - float(k)).matrix();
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

/// The world box of prototype p's vertices placed by each of `worlds`.
void placedVertexBounds(const Scene& s, uint32_t p, const std::vector<glm::mat4>& worlds, glm::vec3& lo,
                        glm::vec3& hi) {
    lo = glm::vec3(std::numeric_limits<float>::max());
    hi = -lo;
    for (const glm::mat4& world : worlds)
        for (uint32_t mi : s.prototypes[p].meshes)
            for (const glm::vec3& q : s.meshes[mi].positions) {
                glm::vec3 w(world * glm::vec4(q, 1.0f));
                lo = glm::min(lo, w), hi = glm::max(hi, w);
            }
}

uint32_t Scene::addInstance(uint32_t prototype, const glm::mat4& world) {
    Instance in;
    in.prototype = prototype;
    in.place = Placement::of(world);
    placedVertexBounds(*this, prototype, {world}, in.boundsLo, in.boundsHi);
    instances.push_back(std::move(in));
    return uint32_t(instances.size() - 1);
}

void Scene::poseInstances(float open, float close) {
    for (Instance& in : instances) {
        if (in.animation.empty()) continue;
        // Poses at evenly spaced shutter times, at most kMaxStepTurn apart (between the animation's
        // keys the interpolated poses are exact; the steps follow a turn across keys).
        float turn = animationTurn(in.animation, open, close);
        size_t inner =
            std::min<size_t>(kMaxInnerSteps, size_t(std::ceil(turn / kMaxStepTurn)) - (turn > 0.0f ? 1 : 0));
        in.motion.clear();
        std::vector<glm::mat4> worlds;
        for (size_t k = 0; k < inner + 2; ++k) {
            glm::mat4 w =
                evaluateAnimation(in.animation, open + (close - open) * float(k) / float(inner + 1));
            RigidPose p = RigidPose::of(w);
            if (!in.motion.empty() && glm::dot(in.motion.back().rotation, p.rotation) < 0.0f)
                p.rotation = -p.rotation; // (the same rotation, on the shorter arc from the last)
            in.motion.push_back(p);
            worlds.push_back(w);
        }
        in.place = Placement::of(worlds.front());
        placedVertexBounds(*this, in.prototype, worlds, in.boundsLo, in.boundsHi);
    }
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
                         bytes(x.colors) + bytes(x.triangles);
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
            m.cornerNormals.clear();
            // A moving instance's copy moves through the same poses, one time step per pose.
            size_t steps = in.moving() ? in.motion.size() : 1;
            std::vector<std::vector<glm::vec3>> pos(steps), nrm(steps);
            for (size_t k = 0; k < steps; ++k) {
                Placement pl = in.at(steps > 1 ? float(k) / float(steps - 1) : 0.0f);
                for (const glm::vec3& p : m.positions)
                    pos[k].push_back(glm::vec3(pl.world * glm::vec4(p, 1.0f)));
                for (const glm::vec3& n : m.normals)
                    nrm[k].push_back(glm::normalize(pl.normalToWorld * n));
            }
            glm::mat3 turn(in.place.world);
            for (glm::vec4& t : m.tangents)
                t = glm::vec4(glm::normalize(turn * glm::vec3(t)), t.w);
            m.positions = pos.front(), m.normals = nrm.front();
            if (steps > 1) {
                m.positionsClose = pos.back(), m.normalsClose = nrm.back();
                m.positionsInner.assign(pos.begin() + 1, pos.end() - 1);
                m.normalsInner.assign(nrm.begin() + 1, nrm.end() - 1);
            }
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
