// glTF 2.0 import: metallic-roughness materials and their textures (KHR_texture_transform).
#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "renderer/scene/gltf_reader.h"
#include "sampling/warps.h"

namespace drt::gltf {

namespace {

float maxComponent(glm::vec3 v) {
    return std::max(v.x, std::max(v.y, v.z));
}

} // namespace

/// The TextureSet index of glTF image `index` (decoded once per colour encoding).
int GltfReader::textureImage(int texture, bool srgb, const std::string& where) {
    if (texture < 0 || size_t(texture) >= model_.textures.size())
        fail(where + ": texture " + std::to_string(texture) + " out of range");
    const tinygltf::Texture& tex = model_.textures[size_t(texture)];
    int image = tex.source;
    if (image < 0 || size_t(image) >= model_.images.size())
        fail(where + ": texture " + std::to_string(texture) + " has no image");
    auto key = std::make_pair(image, srgb);
    auto found = textureImages_.find(key);
    if (found != textureImages_.end()) return found->second;
    const tinygltf::Image& img = model_.images[size_t(image)];
    std::string name = "image " + std::to_string(image) +
                       (img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? "" : " (" + img.uri + ")");
    std::vector<unsigned char> bytes;
    if (img.bufferView >= 0) {
        // Bytes of a buffer view, checked against its buffer.
        if (size_t(img.bufferView) >= model_.bufferViews.size()) fail(name + ": buffer view out of range");
        const tinygltf::BufferView& bv = model_.bufferViews[size_t(img.bufferView)];
        if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size()) fail(name + ": buffer out of range");
        const std::vector<unsigned char>& buf = model_.buffers[size_t(bv.buffer)].data;
        if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset)
            fail(name + ": buffer view exceeds its buffer");
        bytes.assign(buf.begin() + std::ptrdiff_t(bv.byteOffset),
                     buf.begin() + std::ptrdiff_t(bv.byteOffset + bv.byteLength));
    } else {
        auto kept = imageBytes_.find(image);
        if (kept == imageBytes_.end()) fail(name + ": cannot read the image");
        bytes = kept->second;
    }
    // The sampler's wrap modes (default repeat).
    TextureWrap wrap[2] = {TextureWrap::Repeat, TextureWrap::Repeat};
    if (tex.sampler >= 0 && size_t(tex.sampler) < model_.samplers.size()) {
        const tinygltf::Sampler& sm = model_.samplers[size_t(tex.sampler)];
        int modes[2] = {sm.wrapS, sm.wrapT};
        for (int k = 0; k < 2; ++k)
            wrap[k] = modes[k] == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? TextureWrap::Clamp
                      : modes[k] == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? TextureWrap::Mirror
                                                                          : TextureWrap::Repeat;
    }
    if (!scene_.textures) scene_.textures = std::make_shared<TextureSet>();
    int index = scene_.textures->add(path_, name, bytes, srgb, wrap[0], wrap[1]);
    textureImages_[key] = index;
    return index;
}

/// A material's texture reference with its KHR_texture_transform.
TextureRef GltfReader::textureRef(const tinygltf::TextureInfo& info, bool srgb, const std::string& where) {
    TextureRef ref;
    if (info.index < 0) return ref;
    ref.image = textureImage(info.index, srgb, where);
    int texCoord = info.texCoord;
    auto tt = info.extensions.find("KHR_texture_transform");
    if (tt != info.extensions.end()) {
        const tinygltf::Value& v = tt->second;
        glm::vec2 offset(0.0f), scale(1.0f);
        float rotation = 0.0f;
        auto vec2 = [&](const char* key, glm::vec2& out) {
            if (v.Has(key) && v.Get(key).ArrayLen() == 2)
                out = {float(v.Get(key).Get(0).GetNumberAsDouble()),
                       float(v.Get(key).Get(1).GetNumberAsDouble())};
        };
        vec2("offset", offset);
        vec2("scale", scale);
        if (v.Has("rotation")) rotation = float(v.Get("rotation").GetNumberAsDouble());
        if (v.Has("texCoord")) texCoord = v.Get("texCoord").GetNumberAsInt();
        if (!std::isfinite(offset.x + offset.y + scale.x + scale.y + rotation))
            fail(where + ": NaN or Inf in KHR_texture_transform");
        // uv' = T * R * S * uv, R = [cos sin; -sin cos] (the extension's matrix).
        float c = std::cos(rotation), sn = std::sin(rotation);
        ref.row0 = {c * scale.x, sn * scale.y, offset.x};
        ref.row1 = {-sn * scale.x, c * scale.y, offset.y};
    }
    if (texCoord != 0 && texCoord != 1)
        note("texture coordinate sets past TEXCOORD_1 (" + where + " and any others use TEXCOORD_0)");
    ref.set = texCoord == 1 ? 1 : 0;
    return ref;
}

/// KHR_materials_volume's attenuation as the dielectric's Beer's-law absorption along the path
/// inside: -ln(attenuationColor) / attenuationDistance per unit length (thickness, a rasteriser's
/// stand-in for that path, is not needed).
void GltfReader::readVolume(const tinygltf::Material& gm, const std::string& where, Material& m) {
    auto vol = gm.extensions.find("KHR_materials_volume");
    if (vol == gm.extensions.end()) return;
    const tinygltf::Value& v = vol->second;
    double distance =
        v.Has("attenuationDistance") ? v.Get("attenuationDistance").GetNumberAsDouble() : INFINITY;
    if (!(distance > 0.0)) fail(where + ": KHR_materials_volume attenuationDistance must be > 0");
    if (!v.Has("attenuationColor") || v.Get("attenuationColor").ArrayLen() != 3 || std::isinf(distance))
        return;
    for (int c = 0; c < 3; ++c) {
        double a = v.Get("attenuationColor").Get(c).GetNumberAsDouble();
        if (!(a > 0.0) || a > 1.0) fail(where + ": KHR_materials_volume attenuationColor must be in (0, 1]");
        m.absorption[c] = float(-std::log(a) / distance);
    }
}

void GltfReader::readMaterials() {
    // Blender's exporter writes its Principled BSDF's parameters; Blender (before 4.0) layers them
    // additively, and its users expect its look.
    bool blender = model_.asset.generator.rfind("Khronos glTF Blender I/O", 0) == 0;
    for (size_t mi = 0; mi < model_.materials.size(); ++mi) {
        const tinygltf::Material& gm = model_.materials[mi];
        std::string where =
            "material " + std::to_string(mi) + (gm.name.empty() ? "" : " \"" + gm.name + "\"");
        Material m;
        m.name = gm.name;
        const auto& pbr = gm.pbrMetallicRoughness;
        glm::vec3 base(1.0f);
        if (pbr.baseColorFactor.size() >= 3)
            base = {float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                    float(pbr.baseColorFactor[2])};
        base = glm::clamp(base, 0.0f, 1.0f);
        float metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
        float roughness = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
        // glTF's metallic-roughness model itself (renderer/kernels/pbr.h); KHR_materials_specular's
        // specularFactor scales the non-metal part's reflectance (0: none).
        float specular = 1.0f;
        auto sp = gm.extensions.find("KHR_materials_specular");
        if (sp != gm.extensions.end() && sp->second.Has("specularFactor"))
            specular = std::clamp(float(sp->second.Get("specularFactor").GetNumberAsDouble()), 0.0f, 1.0f);
        m.baseColor = base;
        m.metallic = metallic;
        m.roughness = roughness;
        setMetallicRoughness(m, specular);
        m.additiveSpecular = blender;
        m.baseColorTexture = textureRef(pbr.baseColorTexture, true, where + " baseColorTexture");
        // alphaMode MASK: a cut-out (Embree filters its hits); BLEND: hits kept with probability alpha.
        if (pbr.baseColorFactor.size() == 4)
            m.baseAlpha = std::clamp(float(pbr.baseColorFactor[3]), 0.0f, 1.0f);
        if (gm.alphaMode == "MASK") {
            m.alphaCutoff = float(gm.alphaCutoff);
            if (!std::isfinite(m.alphaCutoff) || m.alphaCutoff < 0.0f)
                fail(where + ": alphaCutoff must be >= 0");
            if (!m.baseColorTexture.used() && m.baseAlpha < m.alphaCutoff)
                note("fully cut-away materials (" + where + " and any others render opaque)");
        } else if (gm.alphaMode == "BLEND") {
            m.alphaBlend = true; // (stochastic transparency: AlphaMask::cut)
        }
        // Emission: emissiveFactor (times KHR_materials_emissive_strength) as radiance, scaled
        // by the emissive texture.
        glm::vec3 emissive(0.0f);
        if (gm.emissiveFactor.size() == 3)
            emissive = {float(gm.emissiveFactor[0]), float(gm.emissiveFactor[1]),
                        float(gm.emissiveFactor[2])};
        auto es = gm.extensions.find("KHR_materials_emissive_strength");
        if (es != gm.extensions.end() && es->second.Has("emissiveStrength"))
            emissive *= float(es->second.Get("emissiveStrength").GetNumberAsDouble());
        if (!std::isfinite(emissive.x + emissive.y + emissive.z))
            fail(where + ": NaN or Inf in its emission");
        m.emission = glm::max(emissive, glm::vec3(0.0f));
        if (maxComponent(m.emission) > 0.0f)
            m.emissiveTexture = textureRef(gm.emissiveTexture, true, where + " emissiveTexture");
        if (gm.normalTexture.index >= 0) {
            tinygltf::TextureInfo info;
            info.index = gm.normalTexture.index;
            info.texCoord = gm.normalTexture.texCoord;
            info.extensions = gm.normalTexture.extensions;
            m.normalTexture = textureRef(info, false, where + " normalTexture");
            m.normalScale = float(gm.normalTexture.scale);
            if (!std::isfinite(m.normalScale)) fail(where + ": NaN or Inf normalTexture scale");
        }
        if (m.metallicRoughness)
            m.metallicRoughnessTexture =
                textureRef(pbr.metallicRoughnessTexture, false, where + " metallicRoughnessTexture");
        if (gm.occlusionTexture.index >= 0) note("occlusion textures");
        auto tr = gm.extensions.find("KHR_materials_transmission");
        if (tr != gm.extensions.end() && tr->second.Has("transmissionFactor") &&
            tr->second.Get("transmissionFactor").GetNumberAsDouble() > 0.5) {
            m.dielectric = true;
            m.metallicRoughness = false;
            m.baseColorTexture = TextureRef{};
            m.diffuse = glm::vec3(0.0f);
            m.reflect = glm::vec3(0.0f);
            m.metallicRoughnessTexture = m.normalTexture = TextureRef{};
            auto ior = gm.extensions.find("KHR_materials_ior");
            if (ior != gm.extensions.end() && ior->second.Has("ior"))
                m.ior = std::clamp(float(ior->second.Get("ior").GetNumberAsDouble()), 1.0f, 4.0f);
            m.glassRoughness = roughness; // (rough transmission: GGX reflection and refraction)
            readVolume(gm, where, m);
        }
        scene_.materials.push_back(m);
    }
    // Primitives without a material: what Blender gives them (its default surface, a Principled grey 0.8 of
    // roughness 0.5), which is how its users see such files.
    Material fallback;
    fallback.name = "default";
    fallback.baseColor = glm::vec3(0.8f);
    fallback.roughness = 0.5f;
    setMetallicRoughness(fallback, 1.0f);
    fallback.additiveSpecular = blender;
    scene_.materials.push_back(fallback);
}

} // namespace drt::gltf
