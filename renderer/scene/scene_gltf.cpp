// glTF 2.0 import with tinygltf: node hierarchy, triangle meshes, metallic-roughness materials.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <fcntl.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <sys/mman.h>
#include <sys/stat.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include "common/error.h"
#include "renderer/scene/gltf_reader.h"
#include "renderer/scene/scene.h"
#include "sampling/warps.h"

namespace drt {

namespace {

// Images are not decoded by tinygltf: the encoded bytes of images given by URI (files, data URIs)
// are kept for the textures that use them (TextureSet decodes those with OpenImageIO); images in
// buffer views are read after loading, with bounds checks.
bool keepImageBytes(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void* user) {
    auto& kept = *static_cast<std::map<int, std::vector<unsigned char>>*>(user);
    if (image->bufferView < 0 && bytes && size > 0) kept[index].assign(bytes, bytes + size);
    return true;
}

constexpr uintmax_t kMaxBufferBytes = uintmax_t(1) << 30;

// File access for tinygltf: regular files only, no shell expansion of paths, bounded size.
bool fileExists(const std::string& path, void*) {
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}
std::string expandPath(const std::string& path, void*) {
    return path;
}
bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        if (err) *err += "not a readable file: " + path;
        return false;
    }
    uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec || size > kMaxBufferBytes) {
        if (err) *err += "file too large or unreadable: " + path;
        return false;
    }
    std::ifstream in(path, std::ios::binary);
    out->resize(size_t(size));
    if (!in || !in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size))) {
        if (err) *err += "cannot read " + path;
        return false;
    }
    return true;
}
bool refuseWrite(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
    return false;
}

/// A file's bytes mapped read-only: a .glb is parsed from the page cache, not from a heap copy that
/// tinygltf would copy once more into the model's buffer.
class MappedFile {
  public:
    explicit MappedFile(const std::string& path) {
        int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) throw Error(path, "cannot open glTF file");
        struct stat st {};
        if (::fstat(fd, &st) != 0 || uintmax_t(st.st_size) > kMaxBufferBytes) {
            ::close(fd);
            throw Error(path, "glTF file too large or unreadable");
        }
        size_ = size_t(st.st_size);
        void* p = size_ ? ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0) : MAP_FAILED;
        ::close(fd);
        if (p == MAP_FAILED) throw Error(path, "cannot read glTF file");
        bytes_ = static_cast<const unsigned char*>(p);
    }
    ~MappedFile() { ::munmap(const_cast<unsigned char*>(bytes_), size_); }
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    const unsigned char* bytes() const { return bytes_; }
    unsigned int size() const { return unsigned(size_); }

  private:
    const unsigned char* bytes_ = nullptr;
    size_t size_ = 0;
};

} // namespace

std::vector<glm::uvec3> assembleTriangles(int mode, const std::vector<uint32_t>& idx) {
    std::vector<glm::uvec3> tris;
    size_t n = idx.size();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < n; i += 3)
            tris.push_back({idx[i], idx[i + 1], idx[i + 2]});
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // Every other triangle swaps its first two vertices, so all keep the strip's winding.
        for (size_t i = 0; i + 2 < n; ++i)
            tris.push_back(i % 2 == 0 ? glm::uvec3(idx[i], idx[i + 1], idx[i + 2])
                                      : glm::uvec3(idx[i + 1], idx[i], idx[i + 2]));
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        for (size_t i = 1; i + 1 < n; ++i)
            tris.push_back({idx[0], idx[i], idx[i + 1]});
    }
    // Degenerate triangles (repeated indices: strips use them to restart) are dropped.
    tris.erase(std::remove_if(tris.begin(), tris.end(),
                              [](const glm::uvec3& t) { return t.x == t.y || t.y == t.z || t.x == t.z; }),
               tris.end());
    return tris;
}

Scene loadGltfScene(const std::string& path, std::shared_ptr<TextureSet> textures) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(path, "cannot open glTF file");
    if (std::filesystem::file_size(path, ec) == 0) throw Error(path, "glTF file is empty");
    tinygltf::TinyGLTF loader;
    std::map<int, std::vector<unsigned char>> imageBytes;
    loader.SetImageLoader(keepImageBytes, &imageBytes);
    loader.SetFsCallbacks(tinygltf::FsCallbacks{fileExists, expandPath, readWholeFile, refuseWrite, nullptr});
    tinygltf::Model model;
    std::string err, warn;
    std::string ext = std::filesystem::path(path).extension().string();
    bool ok = false;
    if (ext == ".glb" || ext == ".GLB") {
        MappedFile file(path);
        std::string dir = std::filesystem::path(path).parent_path().string();
        ok = loader.LoadBinaryFromMemory(&model, &err, &warn, file.bytes(), file.size(), dir);
    } else {
        ok = loader.LoadASCIIFromFile(&model, &err, &warn, path);
    }
    if (!ok) {
        // tinygltf's messages can span lines; keep the first.
        std::string first = err.substr(0, err.find('\n'));
        while (!first.empty() && (first.back() == '\r' || first.back() == ' '))
            first.pop_back();
        throw Error(path, "invalid glTF: " + (first.empty() ? std::string("cannot parse") : first));
    }
    Scene scene;
    scene.source = path;
    scene.textures = std::move(textures);
    gltf::GltfReader reader(path, model, scene, imageBytes);
    reader.run();
    if (scene.meshes.empty()) throw Error(path, "no triangles: none of its meshes has a triangle primitive");

    // A camera framing the bounds (unless the file has one) and a default area light above and
    // in front of the model (unless it has lights).
    glm::vec3 lo, hi;
    scene.bounds(lo, hi);
    glm::vec3 center = 0.5f * (lo + hi);
    float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
    CameraDesc& cam = scene.camera;
    if (!reader.haveCamera()) {
        cam.fovY = 40.0f;
        glm::vec3 dir = glm::normalize(glm::vec3(0.6f, 0.45f, 1.0f));
        float dist = radius / std::sin(glm::radians(cam.fovY) * 0.5f);
        cam.target = center;
        cam.position = center + dir * dist;
    }
    cam.focusDistance = glm::length(center - cam.position);
    if (!(cam.focusDistance > 0.0f)) cam.focusDistance = 1.0f;
    if (scene.animation.frames > 0)
        scene.setFrame(0.0f);
    else
        cam.shutterClose = 0.0f;
    if (!scene.lights.empty()) {
        scene.environment.color = kGltfWorldColor;
        scene.diffuseBounces = kGltfDiffuseBounces;
        return scene;
    }
    Light light;
    glm::vec3 lightDir = glm::normalize(glm::vec3(-0.3f, 1.0f, 0.6f));
    light.center = center + lightDir * (2.0f * radius);
    light.normal = -lightDir;
    light.size = glm::vec2(0.5f * radius);
    float r2 = 4.0f * radius * radius;
    light.intensity = glm::vec3(3.0f * r2);
    light.visible = false;
    scene.lights.push_back(light);
    scene.environment.color = kGltfWorldColor;
    scene.diffuseBounces = kGltfDiffuseBounces;
    return scene;
}

} // namespace drt
