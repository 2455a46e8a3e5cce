#pragma once
// The glTF render tests' scene: a textured square, its camera and lights, written as a .gltf file.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

namespace drt::test {

/// A glTF scene for the tests: a square of half-size `half` in the plane y = 0 (or z = 0, facing
/// +z, when `facingZ`) with texture coordinates ((0,0) at its -x, +y/-z corner), a Lambertian
/// material, a camera at (cx, height, cz) looking straight at it, and the lights given.
struct TestGltf {
    using json = nlohmann::json;
    json doc;
    std::string bin;

    int addView(const void* data, size_t bytes) {
        while (bin.size() % 4)
            bin += '\0';
        size_t offset = bin.size();
        bin.append(static_cast<const char*>(data), bytes);
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
        return int(doc["bufferViews"].size() - 1);
    }
    int addAccessor(const void* data, size_t bytes, int count, const char* type, int componentType) {
        int view = addView(data, bytes);
        doc["accessors"].push_back(
            {{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}});
        return int(doc["accessors"].size() - 1);
    }

    TestGltf(float half, bool facingZ, glm::vec3 camera, float yfovDegrees) {
        doc = {{"asset", {{"version", "2.0"}, {"generator", "drt gltf_test"}}}, {"scene", 0}};
        std::vector<float> pos, uv = {0, 0, 1, 0, 1, 1, 0, 1};
        glm::vec3 corners[4] = {{-half, half, 0}, {half, half, 0}, {half, -half, 0}, {-half, -half, 0}};
        for (glm::vec3 c : corners) {
            glm::vec3 p = facingZ ? c : glm::vec3(c.x, 0.0f, -c.y);
            pos.insert(pos.end(), {p.x, p.y, p.z});
        }
        // Counter-clockwise seen from the camera side.
        uint16_t idx[6] = {0, 3, 2, 0, 2, 1};
        int a = addAccessor(pos.data(), pos.size() * 4, 4, "VEC3", 5126);
        doc["accessors"][size_t(a)]["min"] = {-half, facingZ ? -half : 0.0f, facingZ ? 0.0f : -half};
        doc["accessors"][size_t(a)]["max"] = {half, facingZ ? half : 0.0f, facingZ ? 0.0f : half};
        int t = addAccessor(uv.data(), uv.size() * 4, 4, "VEC2", 5126);
        int i = addAccessor(idx, sizeof idx, 6, "SCALAR", 5123);
        doc["meshes"] = {
            {{"primitives",
              {{{"attributes", {{"POSITION", a}, {"TEXCOORD_0", t}}}, {"indices", i}, {"material", 0}}}}}};
        doc["materials"] = {
            {{"pbrMetallicRoughness",
              {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}}};
        // The camera looks down its -Z: straight down (-y, up -z) or along -z (up +y).
        json cam = {{"camera", 0}, {"translation", {camera.x, camera.y, camera.z}}};
        if (!facingZ) cam["rotation"] = {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};
        doc["cameras"] = {
            {{"type", "perspective"},
             {"perspective", {{"yfov", glm::radians(yfovDegrees)}, {"znear", 0.01}, {"aspectRatio", 1.0}}}}};
        doc["nodes"] = {{{"mesh", 0}}, cam};
        doc["scenes"] = {{{"nodes", {0, 1}}}};
    }

    /// Adds a KHR_lights_punctual light on a node with the given translation and rotation (xyzw).
    void addLight(const json& light, glm::vec3 at, glm::vec4 rotation = {0, 0, 0, 1}) {
        doc["extensionsUsed"] = {"KHR_lights_punctual"};
        doc["extensions"]["KHR_lights_punctual"]["lights"].push_back(light);
        int li = int(doc["extensions"]["KHR_lights_punctual"]["lights"].size() - 1);
        doc["nodes"].push_back({{"translation", {at.x, at.y, at.z}},
                                {"rotation", {rotation.x, rotation.y, rotation.z, rotation.w}},
                                {"extensions", {{"KHR_lights_punctual", {{"light", li}}}}}});
        doc["scenes"][0]["nodes"].push_back(doc["nodes"].size() - 1);
    }

    std::string save(const std::string& name) {
        std::string dir = ::testing::TempDir();
        std::ofstream(dir + name + ".bin", std::ios::binary) << bin;
        doc["buffers"] = {{{"byteLength", bin.size()}, {"uri", name + ".bin"}}};
        std::string path = dir + name + ".gltf";
        std::ofstream(path) << doc.dump();
        return path;
    }
    /// The same document as one binary .glb (JSON chunk, then the BIN chunk).
    std::string saveGlb(const std::string& name) {
        std::string body = bin;
        while (body.size() % 4)
            body += '\0';
        doc["buffers"] = {{{"byteLength", bin.size()}}};
        std::string text = doc.dump();
        while (text.size() % 4)
            text += ' ';
        auto word = [](std::string& out, uint32_t w) { out.append(reinterpret_cast<const char*>(&w), 4); };
        std::string file = "glTF";
        word(file, 2);
        word(file, uint32_t(12 + 8 + text.size() + 8 + body.size()));
        word(file, uint32_t(text.size()));
        word(file, 0x4E4F534Au); // JSON
        file += text;
        word(file, uint32_t(body.size()));
        word(file, 0x004E4942u); // BIN
        file += body;
        std::string path = ::testing::TempDir() + name + ".glb";
        std::ofstream(path, std::ios::binary) << file;
        return path;
    }
};

/// The sRGB decoding of an 8-bit value's fraction c.
inline float srgbToLinear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

} // namespace drt::test
