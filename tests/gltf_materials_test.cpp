// glTF's materials beyond the base colour: metallic-roughness and normal maps, vertex colours, a second
// texture coordinate set.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <glm/gtc/quaternion.hpp>

#include "gltf_test_scene.h"
#include "renderer/film/image.h"
#include "renderer/kernels/surface.h"
#include "renderer/renderer.h"
#include "renderer/scene/scene.h"
#include "renderer/trace/tracer.h"
#include "sampling/warps.h"

using namespace drt;
using drt::test::srgbToLinear;
using drt::test::TestGltf;
using json = nlohmann::json;

TEST(GltfTextures, MetallicRoughnessTextureScalesItsFactors) {
    // A 2 x 1 metallicRoughnessTexture (linear: green = roughness, blue = metalness): its left texel
    // (0, 1, 1) a rough metal, its right (0, 1, 0) a rough non-metal, times the factors 0.8 and 0.6.
    Image tex(2, 1);
    tex.at(0, 0) = glm::vec3(0.0f, 1.0f, 1.0f);
    tex.at(1, 0) = glm::vec3(0.0f, 1.0f, 0.0f);
    writeImage(tex, ::testing::TempDir() + "mr.png", Display{0.0f, ToneMap::Clamp});
    TestGltf g(1.0f, true, {0, 0, 10}, 10.0f);
    g.doc["images"] = {{{"uri", "mr.png"}}};
    g.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
    g.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    auto& pbr = g.doc["materials"][0]["pbrMetallicRoughness"];
    pbr["baseColorFactor"] = {0.5, 0.4, 0.3, 1.0};
    pbr["metallicFactor"] = 0.8;
    pbr["roughnessFactor"] = 0.6;
    pbr["metallicRoughnessTexture"] = {{"index", 0}};
    Scene s = loadScene(g.save("mr"));
    const Mesh& mesh = s.meshes[0];
    const Material& m = s.materials[mesh.material];
    ASSERT_TRUE(m.metallicRoughnessTexture.used());
    ASSERT_TRUE(m.textured());
    int left = 0, right = 0;
    for (uint32_t prim = 0; prim < mesh.triangles.size(); ++prim)
        for (float a : {0.1f, 0.45f, 0.8f})
            for (float b : {0.1f, 0.45f}) {
                if (a + b > 0.95f) continue;
                glm::uvec3 tri = mesh.triangles[prim];
                glm::vec2 uv = mesh.uvs[tri.x] * (1 - a - b) + mesh.uvs[tri.y] * a + mesh.uvs[tri.z] * b;
                if (uv.x > 0.25f && uv.x < 0.75f) continue; // (between the texels' centres: blended)
                SurfaceColors c = texturedColors(s, 0.0f, mesh, m, prim, a, b, 10.0f);
                bool metal = uv.x < 0.25f;
                (metal ? left : right) += 1;
                EXPECT_NEAR(c.roughness, 0.6f, 1e-3f);
                EXPECT_NEAR(c.metallic, metal ? 0.8f : 0.0f, 1e-3f) << uv.x;
                // diffuse (1 - metallic) base, reflect mix(0.04, base, metallic)
                EXPECT_NEAR(c.diffuse.x, 0.5f * (metal ? 0.2f : 1.0f), 1e-3f);
                EXPECT_NEAR(c.reflect.y, metal ? 0.2f * 0.04f + 0.8f * 0.4f : 0.04f, 1e-3f);
            }
    EXPECT_GT(left, 0);
    EXPECT_GT(right, 0);
}

TEST(GltfTextures, NormalMapTiltsTheShadingLikeATiltedSurface) {
    // A plane (no vertex normals, no tangents: both made) whose 2 x 1 normal map tilts its left half
    // 30 degrees toward +u (the tangent) and its right half 30 degrees up the image (the bitangent),
    // lit by a sun 30 degrees up the image from the plane's normal: each half shades as a plane of
    // its map's normal, E cos / pi (the left 0.75 E / pi, the right E / pi; without the map
    // 0.866, with the bitangent's sign wrong 0.5).
    const float s30 = 0.5f, c30 = std::sqrt(0.75f);
    glm::vec3 tilts[2] = {{s30, 0.0f, c30}, {0.0f, s30, c30}};
    Image tex(2, 1);
    glm::vec3 stored[2];
    for (int k = 0; k < 2; ++k)
        for (int c = 0; c < 3; ++c) {
            float byte = std::round((tilts[k][c] * 0.5f + 0.5f) * 255.0f);
            stored[k][c] = byte / 255.0f;
            tex.at(k, 0)[c] = srgbToLinear(byte / 255.0f); // (written sRGB-encoded: these bytes)
        }
    writeImage(tex, ::testing::TempDir() + "normal.png", Display{0.0f, ToneMap::Clamp});
    float d = 10.0f;
    TestGltf g(1.0f, true, {0, 0, d}, 2.0f * glm::degrees(std::atan(1.0f / d)));
    g.doc["images"] = {{{"uri", "normal.png"}}};
    g.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
    g.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    g.doc["materials"][0]["normalTexture"] = {{"index", 0}};
    g.doc["materials"][0]["extensions"]["KHR_materials_specular"]["specularFactor"] = 0.0; // (Lambertian)
    glm::quat q = glm::angleAxis(glm::radians(-30.0f), glm::vec3(1, 0, 0)); // shining along (0, -s30, -c30)
    g.addLight({{"type", "directional"}, {"intensity", 683.0 * M_PI}}, {0, 0, 5}, {q.x, q.y, q.z, q.w});
    Scene s = loadScene(g.save("normalmap"));
    s.environment.color = glm::vec3(0.0f);
    ASSERT_EQ(s.meshes[0].tangents.size(), s.meshes[0].positions.size());
    RenderSettings rs;
    rs.width = rs.height = 16;
    rs.spp = 16;
    const glm::vec3 toSun(0.0f, s30, c30);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        Image img = Renderer(s).render(rs);
        for (int k = 0; k < 2; ++k) {
            glm::vec3 n = glm::normalize(stored[k] * 2.0f - 1.0f);
            double expected = glm::dot(n, toSun); // E = pi W/m^2, albedo 1: radiance = cos
            for (int y = 2; y < 14; y += 5)
                for (int x : {1, 14}) {
                    if ((x < 8) != (k == 0)) continue;
                    EXPECT_NEAR(img.at(x, y).x, expected, 0.01 * expected) << x << "," << y << " half " << k;
                }
        }
    }
}

TEST(GltfTextures, VertexColoursScaleTheBaseColour) {
    // COLOR_0 as normalised unsigned bytes (255, 128, 64) on every corner of a Lambertian square lit
    // head-on by E = pi W/m^2: each pixel shows the colour (was: ignored, white).
    float d = 10.0f;
    TestGltf g(1.0f, true, {0, 0, d}, 2.0f * glm::degrees(std::atan(1.0f / d)));
    uint8_t rgba[16];
    for (int k = 0; k < 4; ++k)
        rgba[4 * k] = 255, rgba[4 * k + 1] = 128, rgba[4 * k + 2] = 64, rgba[4 * k + 3] = 255;
    int c = g.addAccessor(rgba, sizeof rgba, 4, "VEC4", 5121);
    g.doc["accessors"][size_t(c)]["normalized"] = true;
    g.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = c;
    g.doc["materials"][0]["extensions"]["KHR_materials_specular"]["specularFactor"] = 0.0; // (Lambertian)
    g.addLight({{"type", "directional"}, {"intensity", 683.0 * M_PI}}, {0, 0, 5});
    Scene s = loadScene(g.save("colors"));
    s.environment.color = glm::vec3(0.0f);
    ASSERT_EQ(s.meshes[0].colors.size(), 4u);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 4;
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        Image img = Renderer(s).render(rs);
        for (int y = 1; y < 8; y += 3)
            for (int x = 1; x < 8; x += 3) {
                EXPECT_NEAR(img.at(x, y).x, 1.0f, 0.01f);
                EXPECT_NEAR(img.at(x, y).y, 128.0f / 255.0f, 0.01f);
                EXPECT_NEAR(img.at(x, y).z, 64.0f / 255.0f, 0.01f);
            }
    }
}

TEST(GltfMaterials, BlenderExportsLayerTheirSpecularAdditively) {
    // A white non-metal of roughness 1 lit and seen head-on by E = pi W/m^2: glTF's fresnel_mix gives
    // the diffuse 1 - F = 0.96 and GGX's specular F D V pi = 0.04 x 1/pi x 1/4 x pi = 0.01, so 0.97; a
    // file Blender exported is layered as Blender's Principled BSDF, diffuse 1 plus the same specular,
    // 1.01. Both twins.
    float d = 10.0f;
    TestGltf g(1.0f, true, {0, 0, d}, 2.0f * glm::degrees(std::atan(1.0f / d)));
    g.doc["materials"][0]["pbrMetallicRoughness"]["roughnessFactor"] = 1.0;
    g.addLight({{"type", "directional"}, {"intensity", 683.0 * M_PI}}, {0, 0, 5});
    Scene spec = loadScene(g.save("layering_spec"));
    g.doc["asset"]["generator"] = "Khronos glTF Blender I/O v3.4.50";
    Scene blender = loadScene(g.save("layering_blender"));
    EXPECT_FALSE(spec.materials[spec.meshes[0].material].additiveSpecular);
    EXPECT_TRUE(blender.materials[blender.meshes[0].material].additiveSpecular);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 4;
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive})
        for (Scene* s : {&spec, &blender}) {
            s->environment.color = glm::vec3(0.0f);
            rs.mode = mode;
            Image img = Renderer(*s).render(rs);
            float want = s == &spec ? 0.97f : 1.01f;
            for (int y = 1; y < 8; y += 3)
                for (int x = 1; x < 8; x += 3)
                    EXPECT_NEAR(img.at(x, y).y, want, 0.004f) << x << " " << y << " " << int(mode);
        }
}

TEST(GltfTextures, TextureNamingTexcoord1ReadsTheSecondSet) {
    // A 2 x 1 base colour texture (red left, blue right) read through TEXCOORD_1, which runs opposite
    // to TEXCOORD_0 (u' = 1 - u): where TEXCOORD_0 is near 0 the hit shows the right texel, blue.
    Image tex(2, 1);
    tex.at(0, 0) = glm::vec3(1.0f, 0.0f, 0.0f);
    tex.at(1, 0) = glm::vec3(0.0f, 0.0f, 1.0f);
    writeImage(tex, ::testing::TempDir() + "two.png", Display{0.0f, ToneMap::Clamp});
    TestGltf g(1.0f, true, {0, 0, 10}, 10.0f);
    float uv1[8] = {1, 0, 0, 0, 0, 1, 1, 1}; // (TEXCOORD_0: 0 0, 1 0, 1 1, 0 1)
    int a = g.addAccessor(uv1, sizeof uv1, 4, "VEC2", 5126);
    g.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_1"] = a;
    g.doc["images"] = {{{"uri", "two.png"}}};
    g.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
    g.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}, {"texCoord", 1}};
    Scene s = loadScene(g.save("texcoord1"));
    const Mesh& mesh = s.meshes[0];
    const Material& m = s.materials[mesh.material];
    ASSERT_EQ(mesh.uvs1.size(), 4u);
    ASSERT_EQ(m.baseColorTexture.set, 1);
    int checked = 0;
    for (uint32_t prim = 0; prim < mesh.triangles.size(); ++prim)
        for (float a0 : {0.05f, 0.45f, 0.9f})
            for (float b0 : {0.05f, 0.45f, 0.9f}) {
                if (a0 + b0 > 0.95f) continue;
                glm::uvec3 tri = mesh.triangles[prim];
                float u0 = (mesh.uvs[tri.x] * (1 - a0 - b0) + mesh.uvs[tri.y] * a0 + mesh.uvs[tri.z] * b0).x;
                if (u0 > 0.2f && u0 < 0.8f) continue;
                SurfaceColors c = texturedColors(s, 0.0f, mesh, m, prim, a0, b0, 10.0f);
                bool blue = u0 < 0.2f;
                EXPECT_NEAR(c.diffuse.z, blue ? 1.0f : 0.0f, 1e-3f) << u0;
                EXPECT_NEAR(c.diffuse.x, blue ? 0.0f : 1.0f, 1e-3f) << u0;
                ++checked;
            }
    EXPECT_GT(checked, 4);
}

TEST(GltfTextures, AlphaMaskCutsHolesThatRaysAndShadowsPass) {
    // alphaMode MASK on a square whose 2 x 1 base colour texture is transparent on its left half: rays
    // (one at a time and in packets of 16) and shadow rays pass through the left half and stop on the
    // right, in the normal and the instrumented tracer; a render from the front sees the black world
    // through the hole.
    // (tests/textures/cutout-2x1.png: white, alpha 0 then 255)
    std::filesystem::copy_file(std::string(DRT_SOURCE_DIR) + "/tests/textures/cutout-2x1.png",
                               ::testing::TempDir() + "cutout.png",
                               std::filesystem::copy_options::overwrite_existing);
    float d = 10.0f;
    TestGltf g(1.0f, true, {0, 0, d}, 2.0f * glm::degrees(std::atan(1.0f / d)));
    g.doc["images"] = {{{"uri", "cutout.png"}}};
    g.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
    g.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    g.doc["materials"][0]["alphaMode"] = "MASK";
    g.addLight({{"type", "directional"}, {"intensity", 683.0 * M_PI}}, {0, 0, 5});
    Scene s = loadScene(g.save("cutout"));
    s.environment.color = glm::vec3(0.0f);
    ASSERT_FLOAT_EQ(s.materials[s.meshes[0].material].alphaCutoff, 0.5f);
    for (bool instrumented : {false, true}) { // (drt-stats' tracer too)
        Tracer tracer(s, TraceWidth::W16, true, instrumented);
        auto ray = [](float x, float y) {
            RayHit1 r{};
            r.orgX = x, r.orgY = y, r.orgZ = 5.0f, r.dirZ = -1.0f, r.tfar = 100.0f, r.mask = ~0u;
            r.geomID = r.primID = kInvalidId;
            return r;
        };
        RayHit16 rh{};
        for (int i = 0; i < kPacketSize; ++i) {
            float x = (i % 2 ? 0.7f : -0.7f), y = -0.8f + 0.1f * float(i);
            RayHit1 one = ray(x, y);
            tracer.intersect1(one);
            EXPECT_EQ(one.geomID == kInvalidId, x < 0.0f) << x << "," << y;
            RayHit1 shadow = ray(x, y);
            EXPECT_EQ(tracer.occluded1(shadow), x > 0.0f) << x << "," << y;
            rh.ray.orgX[i] = x, rh.ray.orgY[i] = y, rh.ray.orgZ[i] = 5.0f, rh.ray.dirZ[i] = -1.0f;
            rh.ray.tfar[i] = 100.0f, rh.ray.mask[i] = ~0u, rh.hit.geomID[i] = kInvalidId;
        }
        Ray16 shadows = rh.ray;
        tracer.intersect(rh, kPacketSize, true);
        tracer.occluded(shadows, kPacketSize, false);
        for (int i = 0; i < kPacketSize; ++i) {
            bool left = i % 2 == 0;
            EXPECT_EQ(rh.hit.geomID[i] == kInvalidId, left) << "lane " << i;
            EXPECT_EQ(shadows.tfar[i] == -INFINITY, !left) << "lane " << i;
        }
    }
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 4;
    Image img = Renderer(s).render(rs);
    EXPECT_EQ(img.at(1, 4).x, 0.0f); // (the hole: the black world)
    EXPECT_GT(img.at(6, 4).x, 0.1f); // (the lit right half)
}

TEST(GltfTextures, AlphaBlendPassesRaysAndShadowsInProportion) {
    // alphaMode BLEND (stochastic transparency): a black square of alpha 1/4 in front of a white
    // Lambertian one under E = pi W/m^2 and a black world. A camera ray passes the front square 3/4 of
    // the time and the back one's shadow ray too, so the back square shows 3/4 x 3/4 = 0.5625 (0.75 if
    // shadows ignored the blend, 0 if it were opaque); the same in both twins, ray for ray, and in
    // drt-stats' tracer.
    float d = 10.0f;
    TestGltf g(1.0f, true, {0, 0, d}, 2.0f * glm::degrees(std::atan(0.5f / d)));
    g.doc["materials"][0]["extensions"]["KHR_materials_specular"]["specularFactor"] = 0.0;
    json front = g.doc["materials"][0];
    front["pbrMetallicRoughness"]["baseColorFactor"] = {0.0, 0.0, 0.0, 0.25};
    front["alphaMode"] = "BLEND";
    g.doc["materials"].push_back(front);
    json mesh = g.doc["meshes"][0];
    mesh["primitives"][0]["material"] = 1;
    g.doc["meshes"].push_back(mesh);
    g.doc["nodes"].push_back({{"mesh", 1}, {"translation", {0.0, 0.0, 1.0}}});
    g.doc["scenes"][0]["nodes"].push_back(g.doc["nodes"].size() - 1);
    g.addLight({{"type", "directional"}, {"intensity", 683.0 * M_PI}}, {0, 0, 5});
    Scene s = loadScene(g.save("blend"));
    s.environment.color = glm::vec3(0.0f);
    ASSERT_TRUE(s.materials[1].alphaBlend);
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 256;
    Image packet = Renderer(s).render(rs);
    rs.mode = RenderMode::Naive;
    Image naive = Renderer(s).render(rs);
    EXPECT_NEAR(meanValue(packet), 0.5625, 0.015);
    EXPECT_LT(maxAbsDiff(packet, naive), 1e-6);
    for (const glm::vec3& p : packet.pixels)
        EXPECT_NEAR(p.y, 0.5625f, 0.12f);
    s.materials[1].baseAlpha = 1.0f; // (opaque: the front square's black)
    EXPECT_EQ(meanValue(Renderer(s).render(rs)), 0.0);
}
