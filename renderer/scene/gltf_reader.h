#pragma once
// The glTF reader's class, shared by its files (gltf_reader.cpp: accessors, nodes, lights,
// animations and meshes; gltf_materials.cpp: materials and textures); scene_gltf.cpp loads the file.
#include <map>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <tiny_gltf.h>

#include "common/error.h"
#include "renderer/scene/scene.h"

namespace drt::gltf {

constexpr int kMaxNodeDepth = 256;

/// Turns a loaded tinygltf model into the scene: every check names the file and what is wrong.
class GltfReader {
  public:
    GltfReader(const std::string& path, const tinygltf::Model& model, Scene& scene,
               const std::map<int, std::vector<unsigned char>>& imageBytes)
        : path_(path), model_(model), scene_(scene), imageBytes_(imageBytes) {}

    [[noreturn]] void fail(const std::string& msg) const { throw Error(path_, msg); }

    /// Checked view of an accessor's elements: bounds against its buffer view and buffer.
    struct View {
        const unsigned char* data;
        size_t stride, count;
        int componentType, components;
    };
    View accessorView(int index, const std::string& what) const;

    std::vector<glm::vec3> readVec3(int index, const std::string& what) const;

    /// TEXCOORD_n: float VEC2, or normalised unsigned byte or short VEC2.
    std::vector<glm::vec2> readTexcoords(int index, const std::string& what) const;
    std::vector<glm::vec4> readVec4(int index, const std::string& what) const;
    std::vector<glm::vec3> readColors(int index, const std::string& what) const;
    void readVolume(const tinygltf::Material& gm, const std::string& where, Material& m);

    /// The TextureSet index of glTF image `index` (decoded once per colour encoding).
    int textureImage(int texture, bool srgb, const std::string& where);

    /// A material's texture reference with its KHR_texture_transform.
    TextureRef textureRef(const tinygltf::TextureInfo& info, bool srgb, const std::string& where);

    std::vector<uint32_t> readIndices(int index, size_t vertexCount) const;
    /// A triangle list's indices read straight into triangles (no index copy beside them);
    /// repeated-index triangles dropped, as assembleTriangles does.
    std::vector<glm::uvec3> readTriangleList(int index, size_t vertexCount) const;

    glm::mat4 localMatrix(const tinygltf::Node& n, int index) const;

    void visit(int index, const glm::mat4& parent, std::vector<int>& chain, std::vector<bool>& onPath,
               int depth);

    void addPunctualLight(const tinygltf::Node& n, const glm::mat4& world, int index);

    /// Records one line per kind of thing the file has that drt does not model.
    void note(const std::string& what);

    /// World matrix of the node chain at time t (seconds), with animated TRS channels applied.
    glm::mat4 chainMatrix(const std::vector<int>& chain, float t) const;

    /// One animation channel: key times and values (vec3 or quaternion xyzw), linear or step.
    struct Channel {
        std::string path;
        std::vector<float> times;
        std::vector<glm::vec4> values;
        bool step = false;
        glm::vec4 sample(float t) const {
            if (t <= times.front()) return values.front();
            if (t >= times.back()) return values.back();
            size_t k = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin());
            float a = (t - times[k - 1]) / std::max(times[k] - times[k - 1], 1e-9f);
            if (step) return values[k - 1];
            if (path == "rotation") {
                glm::quat q0(values[k - 1].w, values[k - 1].x, values[k - 1].y, values[k - 1].z);
                glm::quat q1(values[k].w, values[k].x, values[k].y, values[k].z);
                glm::quat q = glm::slerp(q0, q1, a);
                return {q.x, q.y, q.z, q.w};
            }
            return glm::mix(values[k - 1], values[k], a);
        }
    };

    void readAnimations();

    /// The mesh's triangle primitives placed by `world`, into the scene's meshes.
    void addMesh(int meshIndex, const glm::mat4& world);
    /// The mesh's triangle primitives (with `world` applied) as drt meshes.
    std::vector<Mesh> readPrimitives(int meshIndex, const glm::mat4& world);
    /// An instance of the mesh's prototype (made on its first use) placed by `world`: for meshes that
    /// several nodes use, stored once, and for animated nodes. Returns its index (-1: none placed).
    int addInstance(int meshIndex, const glm::mat4& world, bool animated);

    void readMaterials();

    void run();

    bool haveCamera() const { return haveCamera_; }

  private:
    const std::string& path_;
    const tinygltf::Model& model_;
    Scene& scene_;
    std::map<int, std::vector<Channel>> channels_;
    std::set<int> animatedNodes_;
    int frames_ = 0;
    float fps_ = 24.0f;
    bool haveCamera_ = false;
    std::set<std::string> noted_;
    const std::map<int, std::vector<unsigned char>>& imageBytes_;
    std::map<std::pair<int, bool>, int> textureImages_; // (glTF image, sRGB) -> TextureSet index
    std::vector<int> meshUses_;                         // per glTF mesh: the nodes that use it
    std::map<int, uint32_t> prototypeOf_;               // glTF mesh -> the scene's prototype
};

} // namespace drt::gltf
