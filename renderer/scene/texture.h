#pragma once
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace drt {

/// How texture coordinates outside [0,1] map into the image (glTF's sampler wrap modes).
enum class TextureWrap { Repeat, Clamp, Mirror };

/// A material's use of a texture: which image, and the transform of the mesh's texture coordinates
/// (KHR_texture_transform: uv' = offset + R(rotation) * (scale * uv)) as a 2x3 matrix.
struct TextureRef {
    int image = -1;                   // index into the scene's TextureSet; -1: none
    glm::vec3 row0{1.0f, 0.0f, 0.0f}; // s = row0 . (u, v, 1)
    glm::vec3 row1{0.0f, 1.0f, 0.0f}; // t = row1 . (u, v, 1)
    int set = 0;                      // the texture coordinates it reads: 0 (TEXCOORD_0) or 1 (TEXCOORD_1)
    bool used() const { return image >= 0; }
    glm::vec2 apply(glm::vec2 uv) const {
        return {row0.x * uv.x + row0.y * uv.y + row0.z, row1.x * uv.x + row1.y * uv.y + row1.z};
    }
};

/// The scene's texture images, filtered through OpenImageIO's TextureSystem (tiles cached). Images
/// are decoded once at load, converted to linear values where they are sRGB encoded (glTF colour
/// textures), given their MIP levels, and handed to the TextureSystem from memory. Thread-safe lookups.
class TextureSet {
  public:
    TextureSet();
    ~TextureSet();
    TextureSet(const TextureSet&) = delete;
    TextureSet& operator=(const TextureSet&) = delete;

    /// Adds an image from its encoded bytes (PNG, JPEG, EXR, ... as OpenImageIO reads them).
    /// Throws drt::Error naming `source` and the image (`name`) when it cannot be decoded or is
    /// larger than 16 Mpixels. Returns its index.
    int add(const std::string& source, const std::string& name, const std::vector<unsigned char>& bytes,
            bool srgb, TextureWrap wrapS, TextureWrap wrapT);
    /// RGBA at texture coordinates (s, t) ((0, 0): the image's top-left corner) filtered over a
    /// footprint `width` wide in texture coordinates; alpha 1 for images without it.
    glm::vec4 lookup(int image, glm::vec2 st, float width) const;
    size_t size() const;
    /// Pixel size of image i (for tests and reports).
    glm::ivec2 resolution(int image) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace drt
