#pragma once
// Small glTF files for tests, built as text (buffers as base64 data URIs) or as GLB bytes.
#include <cstdint>
#include <string>

namespace drt::test {

inline std::string base64(const std::string& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
        out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
    }
    if (i + 1 == in.size()) {
        uint32_t v = uint8_t(in[i]) << 16;
        out += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
    } else if (i + 2 == in.size()) {
        uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
        out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
    }
    return out;
}

/// Bytes of one triangle: 3 float positions then 3 uint16 indices (+2 bytes padding).
inline std::string triangleBuffer(float nanAt = 0.0f) {
    float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    if (nanAt != 0.0f) pos[4] = nanAt;
    uint16_t idx[4] = {0, 1, 2, 0};
    std::string b(reinterpret_cast<const char*>(pos), sizeof pos);
    b.append(reinterpret_cast<const char*>(idx), sizeof idx);
    return b;
}

/// A small glTF with one triangle; `patch` edits pieces of its JSON text.
inline std::string gltf(const std::string& buffer, const std::string& accessorCount = "3",
                        const std::string& indexAccessor = "1", const std::string& nodes = R"([{"mesh":0}])",
                        const std::string& extra = "", const std::string& bufferUri = "") {
    std::string uri =
        bufferUri.empty() ? "data:application/octet-stream;base64," + base64(buffer) : bufferUri;
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":)" + nodes +
           R"(,"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":)" + indexAccessor +
           R"(}]}],)" + R"("accessors":[{"bufferView":0,"componentType":5126,"count":)" + accessorCount +
           R"(,"type":"VEC3","max":[1,1,0],"min":[0,0,0]},{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],)" +
           R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],)" +
           R"("buffers":[{"byteLength":)" + std::to_string(buffer.size()) + R"(,"uri":")" + uri + "\"}]" +
           extra + "}";
}

inline std::string glb(const std::string& json, const std::string& bin) {
    std::string j = json;
    while (j.size() % 4)
        j += ' ';
    std::string b = bin;
    while (b.size() % 4)
        b += '\0';
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    std::string out = "glTF" + u32(2) + u32(uint32_t(12 + 8 + j.size() + 8 + b.size()));
    out += u32(uint32_t(j.size())) + "JSON" + j + u32(uint32_t(b.size())) + std::string("BIN\0", 4) + b;
    return out;
}

} // namespace drt::test
