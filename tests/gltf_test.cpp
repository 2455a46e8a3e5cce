// glTF files as real tools write them: photometric lights (candela, lux, spot cones), textures
// with their transform, triangle strips and fans, and the parts drt names and ignores.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "gltf_builder.h"
#include "gltf_test_scene.h"
#include "ground_view.h"
#include "renderer/film/image.h"
#include "renderer/renderer.h"
#include "renderer/scene/scene.h"
#include "renderer/scene/texture.h"
#include "sampling/warps.h"

using namespace drt;
using json = nlohmann::json;
using drt::test::groundPoint;
using drt::test::pixelMean;
using drt::test::srgbToLinear;
using drt::test::TestGltf;

namespace {

const std::string kGenerator = "/usr/share/assimp/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/";

/// Loads a test file and makes its surface purely Lambertian (albedo 0.5 unless textured) under a
/// black sky, so that its radiance is albedo / pi times the irradiance.
Scene loadLambertian(const std::string& path, float albedo = 0.5f) {
    Scene s = loadScene(path);
    s.environment.color = glm::vec3(0.0f);
    for (Material& m : s.materials) {
        m.metallicRoughness = false; // (a plain Lambertian: no Fresnel takes from it)
        m.reflect = glm::vec3(0.0f);
        m.diffuse = glm::vec3(albedo);
        m.baseColor = glm::vec3(albedo);
    }
    return s;
}

/// What a mesh covers: its triangle count, total area, the set of corners used and the facings
/// (sign of each normal's z), so that a list, a strip and a fan of one surface compare equal.
struct Surface {
    size_t triangles = 0;
    double area = 0;
    std::set<std::vector<float>> corners;
    std::set<int> facing;
};

Surface surfaceOf(const Scene& s) {
    Surface out;
    for (const Mesh& m : s.meshes)
        for (glm::uvec3 t : m.triangles) {
            glm::vec3 n =
                glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
            out.triangles += 1;
            out.area += 0.5 * glm::length(glm::dvec3(n));
            out.facing.insert(n.z > 0 ? 1 : -1);
            for (uint32_t k : {t.x, t.y, t.z})
                out.corners.insert({m.positions[k].x, m.positions[k].y, m.positions[k].z});
        }
    return out;
}

} // namespace

TEST(GltfPrimitives, StripAndFanIndicesMakeTheirTriangles) {
    std::vector<uint32_t> idx = {0, 1, 2, 3, 4};
    std::vector<glm::uvec3> strip = assembleTriangles(5, idx);
    ASSERT_EQ(strip.size(), 3u);
    // Odd triangles swap their first two vertices, keeping the strip's winding.
    EXPECT_EQ(strip[0], glm::uvec3(0, 1, 2));
    EXPECT_EQ(strip[1], glm::uvec3(2, 1, 3));
    EXPECT_EQ(strip[2], glm::uvec3(2, 3, 4));
    std::vector<glm::uvec3> fan = assembleTriangles(6, idx);
    ASSERT_EQ(fan.size(), 3u);
    EXPECT_EQ(fan[2], glm::uvec3(0, 3, 4));
    // A repeated index (a strip restart) makes no triangle; too few indices make none.
    EXPECT_EQ(assembleTriangles(5, {0, 1, 1, 2}).size(), 0u);
    EXPECT_EQ(assembleTriangles(6, {0, 1}).size(), 0u);
}

TEST(GltfPrimitives, StripsAndFansFromTheAssetGeneratorEqualTheTriangleList) {
    // Khronos' glTF-Asset-Generator files (assimp-testmodels): the same square as a triangle list
    // (06; 13 indexed), a strip (04; 11 indexed) and a fan (05; 12 indexed). A strip or fan may
    // cut the square along the other diagonal: the same corners, area and facing.
    Surface list = surfaceOf(loadScene(kGenerator + "Mesh_PrimitiveMode_06.gltf"));
    ASSERT_EQ(list.triangles, 2u);
    EXPECT_NEAR(list.area, 1.0, 1e-6);
    for (const char* f : {"13", "04", "05", "11", "12"}) {
        Surface s = surfaceOf(loadScene(kGenerator + "Mesh_PrimitiveMode_" + f + ".gltf"));
        EXPECT_EQ(s.triangles, list.triangles) << f;
        EXPECT_NEAR(s.area, list.area, 1e-6) << f;
        EXPECT_EQ(s.corners, list.corners) << f;
        EXPECT_EQ(s.facing, list.facing) << f;
    }
}

TEST(GltfPrimitives, TriangleListsReadAlikeFromGlbAndGltf) {
    // The test square as .gltf and as .glb (parsed from the mapped file): the same triangles. A third
    // triangle that repeats a vertex is dropped; an index past the vertices is one error naming the file.
    TestGltf g(1.0f, false, {0, 5, 0}, 40.0f);
    Scene text = loadScene(g.save("list_text"));
    Scene binary = loadScene(g.saveGlb("list_binary"));
    ASSERT_EQ(binary.triangleCount(false), 2u);
    EXPECT_EQ(binary.meshes[0].triangles, text.meshes[0].triangles);
    EXPECT_EQ(binary.meshes[0].positions, text.meshes[0].positions);
    uint16_t repeated[9] = {0, 3, 2, 0, 2, 1, 1, 1, 2};
    int r = g.addAccessor(repeated, sizeof repeated, 9, "SCALAR", 5123);
    g.doc["meshes"][0]["primitives"][0]["indices"] = r;
    Scene dropped = loadScene(g.saveGlb("list_repeated"));
    EXPECT_EQ(dropped.meshes[0].triangles, text.meshes[0].triangles);
    uint16_t beyond[6] = {0, 3, 2, 0, 2, 4};
    int b = g.addAccessor(beyond, sizeof beyond, 6, "SCALAR", 5123);
    g.doc["meshes"][0]["primitives"][0]["indices"] = b;
    std::string path = g.saveGlb("list_beyond");
    try {
        loadScene(path);
        FAIL() << "an index past the vertices loaded";
    } catch (const Error& e) {
        std::string msg = e.what();
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        EXPECT_NE(msg.find("index 4 out of range of 4 vertices"), std::string::npos) << msg;
    }
}

TEST(GltfPrimitives, PointsAndLinesAreNamedOnceAndSkipped) {
    // Two point primitives and a line primitive beside a triangle list: one line per kind.
    TestGltf g(1.0f, false, {0, 5, 0}, 40.0f);
    json prim = g.doc["meshes"][0]["primitives"][0];
    for (int mode : {0, 0, 1}) {
        json p = prim;
        p["mode"] = mode;
        g.doc["meshes"][0]["primitives"].push_back(p);
    }
    Scene s = loadScene(g.save("points_lines"));
    EXPECT_EQ(s.triangleCount(false), 2u);
    int points = 0, lines = 0;
    for (const std::string& w : s.warnings) {
        points += w.find("ignored: points") != std::string::npos;
        lines += w.find("ignored: lines") != std::string::npos;
    }
    EXPECT_EQ(points, 1);
    EXPECT_EQ(lines, 1);
    // Only points and lines: nothing to render, and the error says so.
    try {
        loadScene(kGenerator + "Mesh_PrimitiveMode_00.gltf");
        FAIL() << "a points-only file loaded";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no triangles"), std::string::npos) << e.what();
    }
}

TEST(GltfLights, PointLightInCandelaGivesInverseSquareIrradiance) {
    // I = 1366 cd = 2 W/sr at 683 lm/W; E = I cos(theta) / r^2 on the plane (isotropic: no
    // falloff at the light), radiance E * 0.5 / pi.
    TestGltf g(20.0f, false, {0.3f, 30.0f, 0.0f}, 2.0f);
    g.addLight({{"type", "point"}, {"intensity", 2.0 * 683.0}}, {0.6f, 1.0f, 0.2f});
    Scene s = loadLambertian(g.save("point_light"));
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Point);
    EXPECT_NEAR(s.lights[0].intensity.x, 2.0f, 1e-5f);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 256;
    Image img = Renderer(s).render(rs);
    glm::dvec3 lp(0.6, 1.0, 0.2);
    double worst = 0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            double expected = pixelMean(s, x, y, 8, 8, [&](glm::dvec3 p) {
                glm::dvec3 d = lp - p;
                double r2 = glm::dot(d, d);
                return 0.5 / M_PI * 2.0 * (d.y / std::sqrt(r2)) / r2;
            });
            worst = std::max(worst, std::abs(img.at(x, y).x - expected) / expected);
        }
    EXPECT_LT(worst, 0.01) << "worst relative error " << worst;
}

TEST(GltfLights, DirectionalLightInLuxGivesCosineIrradiance) {
    // 3 * 683 lux from 30 degrees off the vertical: E = 3 cos(30) W/m^2 everywhere on the plane.
    TestGltf g(20.0f, false, {0.3f, 30.0f, 0.0f}, 2.0f);
    float a = glm::radians(30.0f);
    // Rotating the node's -Z (its shining direction) from straight down by 30 degrees about x.
    glm::quat q = glm::angleAxis(-0.5f * kPi + a, glm::vec3(1, 0, 0));
    g.addLight({{"type", "directional"}, {"intensity", 3.0 * 683.0}}, {0, 5, 0}, {q.x, q.y, q.z, q.w});
    Scene s = loadLambertian(g.save("sun"));
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Distant);
    EXPECT_NEAR(glm::dot(s.lights[0].normal, glm::vec3(0, -1, 0)), std::cos(a), 1e-5f);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 64;
    Image img = Renderer(s).render(rs);
    double expected = 0.5 / M_PI * 3.0 * std::cos(double(a));
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            EXPECT_NEAR(img.at(x, y).x, expected, 0.01 * expected) << x << "," << y;
}

TEST(GltfLights, SpotConeEdgeFallsWhereItsAngleSays) {
    // A spot 1 above the plane shining down, cones 20 and 30 degrees: full inside r = tan(20),
    // the glTF ramp between, dark beyond r = tan(30) = 0.577. The view spans 1.6 x 1.6.
    TestGltf g(20.0f, false, {0.0f, 30.0f, 0.0f}, 2.0f * glm::degrees(std::atan(0.8f / 30.0f)));
    float inner = glm::radians(20.0f), outer = glm::radians(30.0f);
    glm::quat down = glm::angleAxis(-0.5f * kPi, glm::vec3(1, 0, 0));
    g.addLight({{"type", "spot"},
                {"intensity", 683.0},
                {"spot", {{"innerConeAngle", inner}, {"outerConeAngle", outer}}}},
               {0, 1, 0}, {down.x, down.y, down.z, down.w});
    Scene s = loadLambertian(g.save("spot"));
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Spot);
    const int n = 32;
    RenderSettings rs;
    rs.width = rs.height = n;
    rs.spp = 64;
    Image img = Renderer(s).render(rs);
    double scale = 1.0 / std::max(1e-3, std::cos(double(inner)) - std::cos(double(outer)));
    auto radiance = [&](glm::dvec3 p) {
        glm::dvec3 d = glm::dvec3(0, 1, 0) - p;
        double r2 = glm::dot(d, d), c = d.y / std::sqrt(r2);
        double ramp = std::clamp((c - std::cos(double(outer))) * scale, 0.0, 1.0);
        return 0.5 / M_PI * ramp * ramp * c / r2;
    };
    int dark = 0, lit = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            double expected = pixelMean(s, x, y, n, n, radiance);
            EXPECT_NEAR(img.at(x, y).x, expected, 0.01 * 0.5 / M_PI + 0.01 * expected) << x << "," << y;
            // Pixels wholly beyond the outer cone are black; wholly inside the inner one, lit.
            glm::dvec3 centre = groundPoint(s, x + 0.5, y + 0.5, n, n);
            double r0 = glm::length(glm::dvec2(centre.x, centre.z)), pixel = 1.6 / n;
            if (r0 > std::tan(double(outer)) + pixel) {
                dark += 1;
                EXPECT_EQ(img.at(x, y).x, 0.0f) << x << "," << y;
            }
            if (r0 < std::tan(double(inner)) - pixel) {
                lit += 1;
                EXPECT_GT(img.at(x, y).x, 0.0f) << x << "," << y;
            }
        }
    EXPECT_GT(dark, 100);
    EXPECT_GT(lit, 50);
}

TEST(GltfTextures, CheckerAtOnePixelPerTexelIsReproduced) {
    // A 64x64 checker of 16-texel squares (sRGB PNG) on a square that fills a 64x64 image, lit
    // head-on by E = pi W/m^2 (683 pi lux), so each pixel shows the texel's linear value.
    const int n = 64, square = 16;
    Image tex(n, n);
    const float hi = 0.8f, lo = 0.1f;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
            tex.at(x, y) = glm::vec3(((x / square + y / square) % 2) ? lo : hi);
    std::string png = ::testing::TempDir() + "checker.png";
    writeImage(tex, png, Display{0.0f, ToneMap::Clamp});
    float d = 10.0f;
    TestGltf g(1.0f, true, {0, 0, d}, 2.0f * glm::degrees(std::atan(1.0f / d)));
    g.doc["images"] = {{{"uri", "checker.png"}}};
    g.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
    g.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    // (no specular reflection: the metallic-roughness model is then the texture's Lambertian)
    g.doc["materials"][0]["extensions"]["KHR_materials_specular"]["specularFactor"] = 0.0;
    g.addLight({{"type", "directional"}, {"intensity", 683.0 * M_PI}}, {0, 0, 5});
    Scene s = loadScene(g.save("checker"));
    s.environment.color = glm::vec3(0.0f);
    ASSERT_TRUE(s.textures);
    ASSERT_EQ(s.textures->size(), 1u);
    EXPECT_EQ(s.textures->resolution(0), glm::ivec2(n, n));
    RenderSettings rs;
    rs.width = rs.height = n;
    rs.spp = 16;
    Image img = Renderer(s).render(rs);
    // The PNG's 8-bit sRGB values, decoded: what the texels hold.
    float hiTexel = srgbToLinear(std::round(linearToSrgb(hi) * 255.0f) / 255.0f);
    float loTexel = srgbToLinear(std::round(linearToSrgb(lo) * 255.0f) / 255.0f);
    double sumDiff = 0, worstInterior = 0, worstEdge = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float want = ((x / square + y / square) % 2) ? loTexel : hiTexel;
            double diff = std::abs(img.at(x, y).x - want);
            sumDiff += diff;
            // Next to a square's edge, bilinear filtering mixes in up to 1/8 of the neighbour.
            bool edge =
                x % square == 0 || x % square == square - 1 || y % square == 0 || y % square == square - 1;
            (edge ? worstEdge : worstInterior) = std::max(edge ? worstEdge : worstInterior, diff / want);
        }
    // Interior pixels within 1%; a pixel on an edge mixes in at most 1/8 of the contrast per
    // neighbouring square (1/4 at a corner), so the mean stays below 1/8 of it over the edge pixels.
    double contrast = hiTexel - loTexel, edgeFraction = 1.0 - std::pow(double(square - 2) / square, 2.0);
    EXPECT_LT(worstInterior, 0.01) << "interior pixels: worst relative error";
    EXPECT_LT(worstEdge, 0.25 * contrast / loTexel) << "edge pixels";
    EXPECT_LT(sumDiff / (n * n), edgeFraction * contrast / 8.0 + 2e-3) << "mean |difference|";
}

TEST(GltfTextures, MipLevelsAverageTheTexelsBelow) {
    // A one-texel checker (linear 0 and 1; a 64x48 image, and a 5x3 one for the rounded-down level
    // sizes): a footprint of one texel reads the texel itself, one as wide as the image reads a
    // coarse MIP level, which averages to 1/2 (within the 8-bit PNG and half-float storage).
    for (glm::ivec2 size : {glm::ivec2(64, 48), glm::ivec2(5, 3)}) {
        Image tex(size.x, size.y);
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                tex.at(x, y) = glm::vec3(float((x + y) % 2));
        std::string png = ::testing::TempDir() + "mip.png";
        writeImage(tex, png, Display{0.0f, ToneMap::Clamp});
        std::ifstream in(png, std::ios::binary);
        std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
        TextureSet set;
        int id = set.add(png, "mip.png", bytes, false, TextureWrap::Repeat, TextureWrap::Repeat);
        glm::vec2 texel(1.0f / float(size.x), 1.0f / float(size.y));
        for (glm::ivec2 t : {glm::ivec2(0, 0), glm::ivec2(1, 0), glm::ivec2(2, 1)}) {
            glm::vec2 st = (glm::vec2(t) + 0.5f) * texel;
            EXPECT_NEAR(set.lookup(id, st, 0.01f * texel.x).x, float((t.x + t.y) % 2), 1e-3f)
                << size.x << " texel " << t.x;
        }
        if (size.x % 2 == 0 && size.y % 2 == 0) {
            // Even sizes: every level is an exact average, 1/2 from the first level down.
            EXPECT_NEAR(set.lookup(id, {0.5f, 0.5f}, 1.0f).x, 0.5f, 2e-3f);
            EXPECT_NEAR(set.lookup(id, {0.3f, 0.7f}, 4.0f * texel.x).x, 0.5f, 2e-3f);
        } else {
            float v = set.lookup(id, {0.5f, 0.5f}, 1.0f).x;
            EXPECT_GT(v, 0.2f);
            EXPECT_LT(v, 0.8f);
        }
    }
}

TEST(GltfTextures, TransformAndWrapFollowKhrTextureTransform) {
    // The extension's matrix: offset + R(rotation) * (scale * uv), R = [cos sin; -sin cos].
    TestGltf g(1.0f, true, {0, 0, 10}, 10.0f);
    std::string png = ::testing::TempDir() + "one.png";
    writeImage(Image(2, 2), png, Display{0.0f, ToneMap::Clamp});
    g.doc["images"] = {{{"uri", "one.png"}}};
    g.doc["textures"] = {{{"source", 0}}};
    g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {
        {"index", 0},
        {"extensions",
         {{"KHR_texture_transform",
           {{"offset", {0.25, 0.5}}, {"rotation", 0.5 * M_PI}, {"scale", {2, 3}}}}}}};
    g.doc["extensionsUsed"] = {"KHR_texture_transform"};
    Scene s = loadScene(g.save("transform"));
    const TextureRef& r = s.materials[0].baseColorTexture;
    ASSERT_TRUE(r.used());
    glm::vec2 uv = r.apply({1.0f, 0.0f}); // scale: (2, 0); rotate 90: (0, -2); offset
    EXPECT_NEAR(uv.x, 0.25f, 1e-5f);
    EXPECT_NEAR(uv.y, -1.5f, 1e-5f);
    uv = r.apply({0.0f, 1.0f}); // (0, 3) -> (3, 0)
    EXPECT_NEAR(uv.x, 3.25f, 1e-5f);
    EXPECT_NEAR(uv.y, 0.5f, 1e-5f);
}

TEST(GltfTextures, EmbeddedImagesOfRealFilesDecode) {
    // BoxTextured (Khronos sample, written by COLLADA2GLTF) as .gltf + .png, .glb (image in a
    // buffer view) and embedded (data URI): the same 211x211 image, linear values in [0, 1].
    const std::string dir = "/usr/share/assimp/models/glTF2/";
    std::vector<glm::vec4> seen;
    for (const char* f : {"BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
                          "BoxTextured-glTF-Embedded/BoxTextured.gltf"}) {
        Scene s = loadScene(dir + f);
        ASSERT_TRUE(s.textures) << f;
        ASSERT_EQ(s.textures->size(), 1u) << f;
        EXPECT_EQ(s.textures->resolution(0), glm::ivec2(211, 211)) << f;
        glm::vec4 c = s.textures->lookup(0, {0.3f, 0.4f}, 0.0f);
        EXPECT_TRUE(c.x >= 0.0f && c.x <= 1.0f && c.y >= 0.0f && c.y <= 1.0f && c.z >= 0.0f && c.z <= 1.0f);
        seen.push_back(c);
    }
    for (const glm::vec4& c : seen)
        EXPECT_NEAR(glm::length(c - seen[0]), 0.0f, 1e-6f);
}

TEST(GltfTextures, BadImageIsOneErrorNamingTheFile) {
    TestGltf g(1.0f, true, {0, 0, 10}, 10.0f);
    std::ofstream(::testing::TempDir() + "notanimage.png") << "this is not a PNG";
    g.doc["images"] = {{{"uri", "notanimage.png"}}};
    g.doc["textures"] = {{{"source", 0}}};
    g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    std::string path = g.save("badimage");
    try {
        loadScene(path);
        FAIL() << "a broken image loaded";
    } catch (const Error& e) {
        std::string msg = e.what();
        EXPECT_EQ(msg.rfind(path, 0), 0u) << msg;
        EXPECT_NE(msg.find("notanimage.png"), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
}

TEST(GltfUnmodelled, SkinsAndMorphTargetsAreNamedOnce) {
    // Khronos samples from assimp-testmodels: a skinned mesh renders in its bind pose, a morphing
    // one in its base shape; each says so in one line.
    const std::string dir = "/usr/share/assimp/models/glTF2/";
    auto count = [](const Scene& s, const std::string& what) {
        return std::count_if(s.warnings.begin(), s.warnings.end(), [&](const std::string& w) {
            return w.find("ignored: " + what) != std::string::npos;
        });
    };
    Scene skin = loadScene(dir + "simple_skin/simple_skin.gltf");
    EXPECT_EQ(count(skin, "skins"), 1);
    EXPECT_GT(skin.triangleCount(false) + skin.triangleCount(true), 0u);
    Scene morph = loadScene(dir + "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
    EXPECT_EQ(count(morph, "morph targets"), 1);
}

TEST(GltfTextures, GltfObjectInAJsonSceneSharesItsTextureSet) {
    // A JSON scene with its own textured material and a glTF object with one: both images in one
    // set, each material pointing at its own.
    std::string text = R"({"materials": {"ball": {"texture": ")" + std::string(DRT_SOURCE_DIR) +
                       R"(/scenes/textures/ball3.png"}},
        "objects": [{"shape": "sphere", "material": "ball"},
                    {"shape": "gltf", "file": "/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"}]})";
    std::string path = ::testing::TempDir() + "json_with_gltf.json";
    std::ofstream(path) << text;
    Scene s = loadScene(path);
    ASSERT_TRUE(s.textures);
    ASSERT_EQ(s.textures->size(), 2u);
    std::set<glm::ivec2, bool (*)(const glm::ivec2&, const glm::ivec2&)> sizes(
        [](const glm::ivec2& a, const glm::ivec2& b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
    for (const Material& m : s.materials)
        if (m.baseColorTexture.used()) sizes.insert(s.textures->resolution(m.baseColorTexture.image));
    EXPECT_EQ(sizes.size(), 2u); // 256x128 (the ball) and 211x211 (the box)
}
