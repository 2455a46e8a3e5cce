// glTF 2.0 import: checked accessors, the node hierarchy, punctual lights, animations and meshes.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "renderer/scene/gltf_reader.h"
#include "renderer/scene/shapes.h"
#include "renderer/scene/tangents.h"
#include "sampling/warps.h"

namespace drt::gltf {

namespace {

const std::set<std::string> kSupportedRequired = {"KHR_materials_transmission",
                                                  "KHR_materials_ior",
                                                  "KHR_lights_punctual",
                                                  "KHR_texture_transform",
                                                  "KHR_materials_emissive_strength",
                                                  "KHR_materials_specular"};

} // namespace

GltfReader::View GltfReader::accessorView(int index, const std::string& what) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
        fail(what + ": accessor " + std::to_string(index) + " out of range");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    std::string where = what + " (accessor " + std::to_string(index) + ")";
    if (a.sparse.isSparse) fail(where + ": sparse accessors are not supported");
    if (a.bufferView < 0 || size_t(a.bufferView) >= model_.bufferViews.size())
        fail(where + ": buffer view " + std::to_string(a.bufferView) + " out of range");
    const tinygltf::BufferView& bv = model_.bufferViews[size_t(a.bufferView)];
    if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size()) fail(where + ": buffer out of range");
    const tinygltf::Buffer& buf = model_.buffers[size_t(bv.buffer)];
    int comps = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    if (comps <= 0 || csize <= 0) fail(where + ": unknown component type");
    size_t elem = size_t(comps) * size_t(csize);
    size_t stride = bv.byteStride ? bv.byteStride : elem;
    if (stride < elem) fail(where + ": byte stride smaller than an element");
    size_t viewEnd = bv.byteOffset + bv.byteLength;
    if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() || viewEnd > buf.data.size())
        fail(where + ": buffer view exceeds its buffer");
    if (a.count == 0) return {nullptr, stride, 0, a.componentType, comps};
    if (a.byteOffset > bv.byteLength) fail(where + ": offset beyond its buffer view");
    size_t last = a.byteOffset + stride * (a.count - 1) + elem;
    if ((a.count - 1) > (bv.byteLength / stride) + 1 || last > bv.byteLength)
        fail(where + ": " + std::to_string(a.count) + " elements exceed the buffer view");
    return {buf.data.data() + bv.byteOffset + a.byteOffset, stride, a.count, a.componentType, comps};
}

std::vector<glm::vec3> GltfReader::readVec3(int index, const std::string& what) const {
    View v = accessorView(index, what);
    if (v.components != 3 || v.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
        fail(what + ": expected float VEC3");
    std::vector<glm::vec3> out(v.count);
    for (size_t i = 0; i < v.count; ++i) {
        std::memcpy(&out[i], v.data + i * v.stride, sizeof(glm::vec3));
        if (!std::isfinite(out[i].x) || !std::isfinite(out[i].y) || !std::isfinite(out[i].z))
            fail(what + ": NaN or Inf at element " + std::to_string(i));
    }
    return out;
}

std::vector<glm::vec4> GltfReader::readVec4(int index, const std::string& what) const {
    View v = accessorView(index, what);
    if (v.components != 4 || v.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
        fail(what + ": expected float VEC4");
    std::vector<glm::vec4> out(v.count);
    for (size_t i = 0; i < v.count; ++i) {
        std::memcpy(&out[i], v.data + i * v.stride, sizeof(glm::vec4));
        if (!std::isfinite(out[i].x + out[i].y + out[i].z + out[i].w))
            fail(what + ": NaN or Inf at element " + std::to_string(i));
    }
    return out;
}

/// COLOR_n: float, or normalised unsigned byte or short, VEC3 or VEC4 (alpha dropped); linear.
std::vector<glm::vec3> GltfReader::readColors(int index, const std::string& what) const {
    View v = accessorView(index, what);
    if (v.components != 3 && v.components != 4) fail(what + ": expected VEC3 or VEC4");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    bool normalized = a.normalized || v.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    if (!normalized) fail(what + ": integer colours must be normalized");
    std::vector<glm::vec3> out(v.count);
    for (size_t i = 0; i < v.count; ++i) {
        const unsigned char* p = v.data + i * v.stride;
        for (int c = 0; c < 3; ++c) {
            if (v.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
                std::memcpy(&out[i][c], p + 4 * c, 4);
            } else if (v.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
                out[i][c] = float(p[c]) / 255.0f;
            } else if (v.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
                uint16_t q;
                std::memcpy(&q, p + 2 * c, 2);
                out[i][c] = float(q) / 65535.0f;
            } else {
                fail(what + ": expected float, unsigned byte or unsigned short components");
            }
        }
        if (!std::isfinite(out[i].x + out[i].y + out[i].z) ||
            glm::any(glm::lessThan(out[i], glm::vec3(0.0f))))
            fail(what + ": NaN, Inf or a negative value at element " + std::to_string(i));
        out[i] = glm::min(out[i], glm::vec3(1.0f));
    }
    return out;
}

/// TEXCOORD_n: float VEC2, or normalised unsigned byte or short VEC2.
std::vector<glm::vec2> GltfReader::readTexcoords(int index, const std::string& what) const {
    View v = accessorView(index, what);
    if (v.components != 2) fail(what + ": expected VEC2");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    std::vector<glm::vec2> out(v.count);
    for (size_t i = 0; i < v.count; ++i) {
        const unsigned char* p = v.data + i * v.stride;
        switch (v.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            std::memcpy(&out[i], p, 8);
            break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            if (!a.normalized) fail(what + ": unsigned byte coordinates must be normalized");
            out[i] = glm::vec2(p[0], p[1]) / 255.0f;
            break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            if (!a.normalized) fail(what + ": unsigned short coordinates must be normalized");
            uint16_t q[2];
            std::memcpy(q, p, 4);
            out[i] = glm::vec2(q[0], q[1]) / 65535.0f;
            break;
        }
        default:
            fail(what + ": expected float, unsigned byte or unsigned short components");
        }
        if (!std::isfinite(out[i].x) || !std::isfinite(out[i].y))
            fail(what + ": NaN or Inf at element " + std::to_string(i));
    }
    return out;
}

namespace {

/// Index i of an indices accessor's view; throws where it names no vertex.
uint32_t indexAt(const GltfReader::View& v, size_t i, size_t vertexCount) {
    const unsigned char* p = v.data + i * v.stride;
    uint32_t index = 0;
    switch (v.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        index = *p;
        break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, p, 2);
        index = s;
        break;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        std::memcpy(&index, p, 4);
        break;
    default:
        throw std::invalid_argument("indices: expected unsigned byte, short or int");
    }
    if (index >= vertexCount)
        throw std::invalid_argument("indices: index " + std::to_string(index) + " out of range of " +
                                    std::to_string(vertexCount) + " vertices");
    return index;
}

} // namespace

std::vector<uint32_t> GltfReader::readIndices(int index, size_t vertexCount) const {
    View v = accessorView(index, "indices");
    if (v.components != 1) fail("indices: expected SCALAR");
    std::vector<uint32_t> out(v.count);
    try {
        for (size_t i = 0; i < v.count; ++i)
            out[i] = indexAt(v, i, vertexCount);
    } catch (const std::invalid_argument& e) {
        fail(e.what());
    }
    return out;
}

std::vector<glm::uvec3> GltfReader::readTriangleList(int index, size_t vertexCount) const {
    View v = accessorView(index, "indices");
    if (v.components != 1) fail("indices: expected SCALAR");
    std::vector<glm::uvec3> tris(v.count / 3);
    size_t kept = 0;
    try {
        for (size_t t = 0; t < tris.size(); ++t) {
            glm::uvec3 tri(indexAt(v, 3 * t, vertexCount), indexAt(v, 3 * t + 1, vertexCount),
                           indexAt(v, 3 * t + 2, vertexCount));
            if (tri.x != tri.y && tri.y != tri.z && tri.x != tri.z) tris[kept++] = tri;
        }
    } catch (const std::invalid_argument& e) {
        fail(e.what());
    }
    tris.resize(kept);
    return tris;
}

glm::mat4 GltfReader::localMatrix(const tinygltf::Node& n, int index) const {
    glm::mat4 m(1.0f);
    if (n.matrix.size() == 16) {
        for (int i = 0; i < 16; ++i)
            glm::value_ptr(m)[i] = float(n.matrix[size_t(i)]);
    } else {
        glm::vec3 t(0.0f), s(1.0f);
        glm::quat r(1.0f, 0.0f, 0.0f, 0.0f);
        if (n.translation.size() == 3)
            t = {float(n.translation[0]), float(n.translation[1]), float(n.translation[2])};
        if (n.scale.size() == 3) s = {float(n.scale[0]), float(n.scale[1]), float(n.scale[2])};
        if (n.rotation.size() == 4)
            r = glm::quat(float(n.rotation[3]), float(n.rotation[0]), float(n.rotation[1]),
                          float(n.rotation[2]));
        m = glm::translate(glm::mat4(1.0f), t) * glm::mat4_cast(glm::normalize(r)) *
            glm::scale(glm::mat4(1.0f), s);
    }
    for (int i = 0; i < 16; ++i)
        if (!std::isfinite(glm::value_ptr(m)[i]))
            fail("node " + std::to_string(index) + ": NaN or Inf in its transform");
    float det = glm::determinant(glm::mat3(m));
    if (!(std::abs(det) > 1e-20f)) fail("node " + std::to_string(index) + ": singular transform");
    return m;
}

void GltfReader::visit(int index, const glm::mat4& parent, std::vector<int>& chain, std::vector<bool>& onPath,
                       int depth) {
    if (index < 0 || size_t(index) >= model_.nodes.size())
        fail("node " + std::to_string(index) + " out of range");
    if (onPath[size_t(index)]) fail("node " + std::to_string(index) + ": cycle in the node graph");
    if (depth > kMaxNodeDepth) fail("node graph deeper than " + std::to_string(kMaxNodeDepth));
    onPath[size_t(index)] = true;
    chain.push_back(index);
    const tinygltf::Node& n = model_.nodes[size_t(index)];
    glm::mat4 world = parent * localMatrix(n, index);
    if (n.skin >= 0)
        note("skins (node " + std::to_string(index) + " and any others render in their bind pose)");
    bool animatedChain =
        std::any_of(chain.begin(), chain.end(), [&](int c) { return animatedNodes_.count(c) > 0; });
    if (n.mesh >= int(model_.meshes.size()) || n.mesh < -1)
        fail("node " + std::to_string(index) + ": mesh out of range");
    // A mesh that several still nodes use, and any under an animated node (rigid motion), is stored
    // once and instanced; others are placed as copies. Animated ones get their chain's world matrix
    // at every frame of the animation.
    if (n.mesh >= 0 && animatedChain) {
        int k = addInstance(n.mesh, world, true);
        if (k >= 0)
            for (int f = 0; f <= frames_; ++f)
                scene_.instances[size_t(k)].animation.push_back(
                    {float(f), chainMatrix(chain, float(f) / fps_)});
    } else if (n.mesh >= 0 && n.skin < 0 && meshUses_[size_t(n.mesh)] >= 2) {
        addInstance(n.mesh, world, false);
    } else if (n.mesh >= 0) {
        addMesh(n.mesh, world);
    }
    if (n.camera >= 0 && !haveCamera_) {
        if (size_t(n.camera) >= model_.cameras.size())
            fail("node " + std::to_string(index) + ": camera out of range");
        const tinygltf::Camera& c = model_.cameras[size_t(n.camera)];
        if (c.type == "perspective") {
            haveCamera_ = true;
            CameraDesc& cam = scene_.camera;
            cam.position = glm::vec3(world * glm::vec4(0, 0, 0, 1));
            glm::vec3 fwd = glm::normalize(glm::vec3(world * glm::vec4(0, 0, -1, 0)));
            cam.up = glm::normalize(glm::vec3(world * glm::vec4(0, 1, 0, 0)));
            cam.target = cam.position + fwd;
            float yfov = float(c.perspective.yfov);
            if (std::isfinite(yfov) && yfov > 1e-3f && yfov < 3.1f) cam.fovY = glm::degrees(yfov);
        }
    }
    addPunctualLight(n, world, index);
    for (int c : n.children)
        visit(c, world, chain, onPath, depth + 1);
    chain.pop_back();
    onPath[size_t(index)] = false;
}

void GltfReader::addPunctualLight(const tinygltf::Node& n, const glm::mat4& world, int index) {
    auto ext = n.extensions.find("KHR_lights_punctual");
    if (ext == n.extensions.end() || !ext->second.Has("light")) return;
    int li = ext->second.Get("light").GetNumberAsInt();
    auto lights = model_.extensions.find("KHR_lights_punctual");
    if (lights == model_.extensions.end() || !lights->second.Has("lights"))
        fail("node " + std::to_string(index) + ": light without KHR_lights_punctual lights");
    const tinygltf::Value& arr = lights->second.Get("lights");
    if (li < 0 || size_t(li) >= arr.ArrayLen())
        fail("node " + std::to_string(index) + ": light " + std::to_string(li) + " out of range");
    const tinygltf::Value& l = arr.Get(li);
    std::string type = l.Has("type") ? l.Get("type").Get<std::string>() : "";
    glm::vec3 color(1.0f);
    if (l.Has("color") && l.Get("color").ArrayLen() == 3)
        for (int k = 0; k < 3; ++k)
            color[k] = float(l.Get("color").Get(k).GetNumberAsDouble());
    float intensity = l.Has("intensity") ? float(l.Get("intensity").GetNumberAsDouble()) : 1.0f;
    if (!std::isfinite(intensity) || intensity < 0.0f)
        fail("node " + std::to_string(index) + ": bad light intensity");
    Light light;
    light.center = glm::vec3(world * glm::vec4(0, 0, 0, 1));
    glm::vec3 axis = glm::vec3(world * glm::vec4(0, 0, -1, 0)); // lights shine down their node's -Z
    light.normal = glm::length(axis) > 0.0f ? glm::normalize(axis) : glm::vec3(0.0f, 0.0f, -1.0f);
    light.size = glm::vec2(0.0f);
    light.visible = false;
    // Photometric units to drt's (W, at 683 lm/W): candela to W/sr, lux to W/m^2.
    light.intensity = color * (intensity / kLumensPerWatt);
    std::string where = "node " + std::to_string(index) + " light " + std::to_string(li);
    if (type == "point") {
        light.type = LightType::Point;
    } else if (type == "spot") {
        light.type = LightType::Spot;
        float inner = 0.0f, outer = 0.25f * kPi;
        if (l.Has("spot")) {
            const tinygltf::Value& sp = l.Get("spot");
            if (sp.Has("innerConeAngle")) inner = float(sp.Get("innerConeAngle").GetNumberAsDouble());
            if (sp.Has("outerConeAngle")) outer = float(sp.Get("outerConeAngle").GetNumberAsDouble());
        }
        // The spec: 0 <= inner < outer <= pi/2.
        if (!(outer > 0.0f && outer <= 0.5f * kPi + 1e-6f) || !(inner >= 0.0f && inner <= outer))
            fail(where + ": spot cone angles must satisfy 0 <= innerConeAngle <= outerConeAngle <= pi/2");
        light.spotInner = inner;
        light.spotOuter = std::min(outer, 0.5f * kPi);
    } else if (type == "directional") {
        light.type = LightType::Distant;
        light.angularDiameter = kGltfSunAngularDiameter;
    } else {
        fail(where + ": unknown light type \"" + type + "\"");
    }
    if (l.Has("range")) note("light range (drt's lights fall off with distance squared, without a cut-off)");
    scene_.lights.push_back(light);
}

/// Records one line per kind of thing the file has that drt does not model.
void GltfReader::note(const std::string& what) {
    if (noted_.insert(what).second) scene_.warnings.push_back(path_ + ": ignored: " + what);
}

/// World matrix of the node chain at time t (seconds), with animated TRS channels applied.
glm::mat4 GltfReader::chainMatrix(const std::vector<int>& chain, float t) const {
    glm::mat4 m(1.0f);
    for (int idx : chain) {
        const tinygltf::Node& n = model_.nodes[size_t(idx)];
        glm::vec3 tr(0.0f), sc(1.0f);
        glm::quat rot(1.0f, 0.0f, 0.0f, 0.0f);
        if (n.matrix.size() == 16) {
            m = m * localMatrix(n, idx);
            continue;
        }
        if (n.translation.size() == 3)
            tr = {float(n.translation[0]), float(n.translation[1]), float(n.translation[2])};
        if (n.scale.size() == 3) sc = {float(n.scale[0]), float(n.scale[1]), float(n.scale[2])};
        if (n.rotation.size() == 4)
            rot = glm::quat(float(n.rotation[3]), float(n.rotation[0]), float(n.rotation[1]),
                            float(n.rotation[2]));
        auto it = channels_.find(idx);
        if (it != channels_.end())
            for (const Channel& c : it->second) {
                glm::vec4 v = c.sample(t);
                if (c.path == "translation")
                    tr = glm::vec3(v);
                else if (c.path == "scale")
                    sc = glm::vec3(v);
                else if (c.path == "rotation")
                    rot = glm::normalize(glm::quat(v.w, v.x, v.y, v.z));
            }
        m = m * composeTransform(tr, glm::normalize(rot), sc);
    }
    return m;
}

void GltfReader::readAnimations() {
    float duration = 0.0f;
    for (size_t ai = 0; ai < model_.animations.size(); ++ai) {
        const tinygltf::Animation& an = model_.animations[ai];
        for (size_t ci = 0; ci < an.channels.size(); ++ci) {
            const tinygltf::AnimationChannel& ch = an.channels[ci];
            std::string where = "animation " + std::to_string(ai) + " channel " + std::to_string(ci);
            if (ch.target_path != "translation" && ch.target_path != "rotation" && ch.target_path != "scale")
                continue;
            if (ch.target_node < 0 || size_t(ch.target_node) >= model_.nodes.size())
                fail(where + ": target node out of range");
            if (ch.sampler < 0 || size_t(ch.sampler) >= an.samplers.size())
                fail(where + ": sampler out of range");
            const tinygltf::AnimationSampler& sm = an.samplers[size_t(ch.sampler)];
            if (sm.interpolation == "CUBICSPLINE")
                fail(where + ": CUBICSPLINE interpolation is not supported");
            Channel c;
            c.path = ch.target_path;
            c.step = sm.interpolation == "STEP";
            View in = accessorView(sm.input, where + " input");
            if (in.components != 1 || in.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || in.count == 0)
                fail(where + ": input must be non-empty float SCALAR");
            View out = accessorView(sm.output, where + " output");
            int comps = c.path == "rotation" ? 4 : 3;
            if (out.components != comps || out.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
                fail(where + ": output must be float " + (comps == 4 ? "VEC4" : "VEC3"));
            if (out.count != in.count) fail(where + ": input and output counts differ");
            for (size_t k = 0; k < in.count; ++k) {
                float t;
                std::memcpy(&t, in.data + k * in.stride, 4);
                glm::vec4 v(0.0f);
                std::memcpy(&v, out.data + k * out.stride, size_t(comps) * 4);
                if (!std::isfinite(t) || !std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) ||
                    !std::isfinite(v.w))
                    fail(where + ": NaN or Inf at key " + std::to_string(k));
                if (!c.times.empty() && t < c.times.back()) fail(where + ": key times decrease");
                c.times.push_back(t);
                c.values.push_back(v);
            }
            duration = std::max(duration, c.times.back());
            channels_[ch.target_node].push_back(std::move(c));
            animatedNodes_.insert(ch.target_node);
        }
    }
    if (!animatedNodes_.empty()) {
        frames_ = std::max(1, int(std::ceil(duration * fps_)));
        scene_.animation.frames = frames_ + 1;
        scene_.animation.fps = fps_;
    }
}

void GltfReader::addMesh(int meshIndex, const glm::mat4& world) {
    for (Mesh& m : readPrimitives(meshIndex, world))
        scene_.meshes.push_back(std::move(m));
}

int GltfReader::addInstance(int meshIndex, const glm::mat4& world, bool animated) {
    // (a still transform that flattens the mesh, as a scale of 0 hiding a node: nothing to trace)
    float det = glm::determinant(glm::mat3(world));
    if (!animated && (!(std::abs(det) > 0.0f) || !std::isfinite(det))) return -1;
    auto it = prototypeOf_.find(meshIndex);
    if (it == prototypeOf_.end()) {
        std::vector<Mesh> parts = readPrimitives(meshIndex, glm::mat4(1.0f));
        if (parts.empty()) return -1;
        const std::string& name = model_.meshes[size_t(meshIndex)].name;
        it = prototypeOf_.emplace(meshIndex, scene_.addPrototype(name, std::move(parts))).first;
    }
    return int(scene_.addInstance(it->second, world));
}

std::vector<Mesh> GltfReader::readPrimitives(int meshIndex, const glm::mat4& world) {
    if (size_t(meshIndex) >= model_.meshes.size())
        fail("mesh " + std::to_string(meshIndex) + " out of range");
    std::vector<Mesh> out;
    const tinygltf::Mesh& gm = model_.meshes[size_t(meshIndex)];
    glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(world)));
    for (size_t pi = 0; pi < gm.primitives.size(); ++pi) {
        const tinygltf::Primitive& prim = gm.primitives[pi];
        std::string where = "mesh " + std::to_string(meshIndex) + " primitive " + std::to_string(pi);
        std::string meshName =
            gm.name.empty() ? "mesh " + std::to_string(meshIndex) : "mesh \"" + gm.name + "\"";
        int mode = prim.mode == -1 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
        if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_LOOP ||
            mode == TINYGLTF_MODE_LINE_STRIP) {
            note((mode == TINYGLTF_MODE_POINTS ? "points" : "lines") + std::string(" (") + meshName +
                 " and any others: they have no surface to ray trace)");
            continue;
        }
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            mode != TINYGLTF_MODE_TRIANGLE_FAN)
            fail(where + ": unknown primitive mode " + std::to_string(prim.mode));
        if (!prim.targets.empty())
            note("morph targets (" + meshName + " and any others render in their base shape)");
        auto pos = prim.attributes.find("POSITION");
        if (pos == prim.attributes.end()) fail(where + ": no POSITION attribute");
        Mesh mesh;
        mesh.name = gm.name;
        mesh.positions = readVec3(pos->second, where + " POSITION");
        auto nrm = prim.attributes.find("NORMAL");
        if (nrm != prim.attributes.end()) {
            mesh.normals = readVec3(nrm->second, where + " NORMAL");
            if (mesh.normals.size() != mesh.positions.size())
                fail(where + ": NORMAL count differs from POSITION");
        }
        auto uv = prim.attributes.find("TEXCOORD_0");
        if (uv != prim.attributes.end()) {
            mesh.uvs = readTexcoords(uv->second, where + " TEXCOORD_0");
            if (mesh.uvs.size() != mesh.positions.size())
                fail(where + ": TEXCOORD_0 count differs from POSITION");
        }
        auto uv1 = prim.attributes.find("TEXCOORD_1");
        if (uv1 != prim.attributes.end() && !mesh.uvs.empty()) {
            mesh.uvs1 = readTexcoords(uv1->second, where + " TEXCOORD_1");
            if (mesh.uvs1.size() != mesh.positions.size())
                fail(where + ": TEXCOORD_1 count differs from POSITION");
        }
        auto col = prim.attributes.find("COLOR_0");
        if (col != prim.attributes.end()) {
            mesh.colors = readColors(col->second, where + " COLOR_0");
            if (mesh.colors.size() != mesh.positions.size())
                fail(where + ": COLOR_0 count differs from POSITION");
        }
        if (prim.indices >= 0 && mode == TINYGLTF_MODE_TRIANGLES) {
            mesh.triangles = readTriangleList(prim.indices, mesh.positions.size());
        } else {
            std::vector<uint32_t> idx;
            if (prim.indices >= 0)
                idx = readIndices(prim.indices, mesh.positions.size());
            else
                for (uint32_t i = 0; i < mesh.positions.size(); ++i)
                    idx.push_back(i);
            mesh.triangles = assembleTriangles(mode, idx);
        }
        for (auto& p : mesh.positions)
            p = glm::vec3(world * glm::vec4(p, 1.0f));
        for (auto& n : mesh.normals) {
            n = normalMatrix * n;
            float len = glm::length(n);
            n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
        }
        if (prim.material >= int(model_.materials.size()) || prim.material < -1)
            fail(where + ": material " + std::to_string(prim.material) + " out of range");
        // A normal-mapped material's tangents: the file's (turned as the surface is), else made.
        bool normalMapped =
            prim.material >= 0 && model_.materials[size_t(prim.material)].normalTexture.index >= 0;
        if (normalMapped && mesh.uvs.empty())
            note("normal maps on meshes without TEXCOORD_0 (" + meshName + ")");
        if (normalMapped && !mesh.uvs.empty()) {
            auto tg = prim.attributes.find("TANGENT");
            if (tg != prim.attributes.end()) {
                mesh.tangents = readVec4(tg->second, where + " TANGENT");
                if (mesh.tangents.size() != mesh.positions.size())
                    fail(where + ": TANGENT count differs from POSITION");
                glm::mat3 turn(world);
                for (auto& t : mesh.tangents) {
                    glm::vec3 d = turn * glm::vec3(t);
                    float len = glm::length(d);
                    t = glm::vec4(len > 0.0f && std::isfinite(len) ? d / len : glm::vec3(1, 0, 0), t.w);
                }
            } else {
                generateTangents(mesh);
            }
        }
        mesh.material = prim.material >= 0 ? uint32_t(prim.material) : uint32_t(model_.materials.size());
        if (!mesh.colors.empty()) { // (a copy of its material that reads them)
            Material own = scene_.materials[mesh.material];
            own.vertexColors = true;
            scene_.materials.push_back(own);
            mesh.material = uint32_t(scene_.materials.size() - 1);
        }
        if (!mesh.triangles.empty()) out.push_back(std::move(mesh));
    }
    return out;
}

void GltfReader::run() {
    for (const std::string& ext : model_.extensionsRequired)
        if (!kSupportedRequired.count(ext)) fail("unsupported required extension " + ext);
    readMaterials();
    readAnimations();
    meshUses_.assign(model_.meshes.size(), 0);
    for (const tinygltf::Node& n : model_.nodes)
        if (n.mesh >= 0 && size_t(n.mesh) < model_.meshes.size()) ++meshUses_[size_t(n.mesh)];
    std::vector<bool> onPath(model_.nodes.size(), false);
    std::vector<int> chain;
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
        int si = model_.defaultScene >= 0 ? model_.defaultScene : 0;
        if (size_t(si) >= model_.scenes.size()) fail("default scene out of range");
        roots = model_.scenes[size_t(si)].nodes;
    } else {
        // No scene: every node that is nobody's child is a root.
        std::vector<bool> child(model_.nodes.size(), false);
        for (const auto& n : model_.nodes)
            for (int c : n.children)
                if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = true;
        for (size_t i = 0; i < child.size(); ++i)
            if (!child[i]) roots.push_back(int(i));
    }
    for (int r : roots)
        visit(r, glm::mat4(1.0f), chain, onPath, 0);
}

} // namespace drt::gltf
