#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "renderer/scene/scene.h"
#include "renderer/scene/shapes.h"
#include "renderer/scene/tangents.h"

using namespace drt;

namespace {

/// Per vertex of every normal-mapped mesh: the angle (degrees) between the file's tangent and the
/// generated one, and whether their bitangent signs agree.
struct TangentAgreement {
    std::vector<float> degrees;
    size_t signsDiffer = 0, mirrored = 0;
    float quantile(double q) const { return degrees[size_t(q * double(degrees.size() - 1))]; }
};

TangentAgreement compareGenerated(const Scene& scene) {
    TangentAgreement a;
    for (const Mesh& m : scene.meshes) {
        if (m.tangents.empty()) continue;
        Mesh made = m;
        made.tangents.clear();
        generateTangents(made);
        for (size_t i = 0; i < m.tangents.size(); ++i) {
            float c = glm::dot(glm::vec3(m.tangents[i]), glm::vec3(made.tangents[i]));
            a.degrees.push_back(std::acos(std::clamp(c, -1.0f, 1.0f)) * 57.29578f);
            a.signsDiffer += m.tangents[i].w != made.tangents[i].w;
            a.mirrored += m.tangents[i].w < 0.0f;
        }
    }
    std::sort(a.degrees.begin(), a.degrees.end());
    return a;
}

} // namespace

TEST(Tangents, GeneratedMatchBlendersMikkTSpace) {
    // tests/models/tangents-blender.glb (scripts/blender_tangents.py): Blender 3.4's MikkTSpace
    // tangents on a subdivided Suzanne (smart UV islands), a UV sphere (its poles) and a cube with three
    // mirrored faces, all triangulated in Blender. Generated again from the file's positions, normals
    // and texture coordinates they must agree to float rounding. (Area-weighted sums without
    // MikkTSpace's projection per corner and its fans were 3.1 degrees off at the 99th percentile and
    // 8.2 at most; without the fans, two vertices of one position, normal and uv were 11 off.)
    Scene s = loadScene(std::string(DRT_SOURCE_DIR) + "/tests/models/tangents-blender.glb");
    TangentAgreement a = compareGenerated(s);
    ASSERT_GT(a.degrees.size(), 3000u);
    std::printf("%zu vertices, median %.4f, 99%% %.4f, max %.4f degrees\n", a.degrees.size(), a.quantile(0.5),
                a.quantile(0.99), a.degrees.back());
    EXPECT_GT(a.mirrored, 10u); // (the cube's mirrored faces: w = -1)
    EXPECT_EQ(a.signsDiffer, 0u);
    EXPECT_LT(a.quantile(0.99), 0.1f);
    EXPECT_LT(a.degrees.back(), 0.5f);
}

TEST(Tangents, DegenerateTrianglesGiveUnitTangents) {
    // Zero texture area, a zero-area triangle, a vertex without a normal and a lone vertex: every
    // tangent is finite, unit length and perpendicular to its normal where there is one.
    Mesh m = makeQuad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    m.uvs = {{0, 0}, {0, 0}, {0, 0}, {0, 0}}; // (no texture area at all)
    m.positions.push_back({2, 0, 0});
    m.positions.push_back({2, 0, 0});
    m.positions.push_back({5, 5, 5}); // (in no triangle)
    m.normals.push_back({0, 0, 1});
    m.normals.push_back({0, 0, 0});
    m.normals.push_back({0, 1, 0});
    m.uvs.push_back({0.5f, 0.5f});
    m.uvs.push_back({0.7f, 0.1f});
    m.uvs.push_back({0.0f, 0.0f});
    m.triangles.push_back({1, 4, 5}); // (zero area: 4 and 5 coincide)
    generateTangents(m);
    ASSERT_EQ(m.tangents.size(), m.positions.size());
    for (size_t i = 0; i < m.tangents.size(); ++i) {
        glm::vec3 t(m.tangents[i]);
        EXPECT_NEAR(glm::length(t), 1.0f, 1e-5f) << i;
        EXPECT_TRUE(m.tangents[i].w == 1.0f || m.tangents[i].w == -1.0f) << i;
        EXPECT_NEAR(glm::dot(t, m.normals[i]), 0.0f, 1e-5f) << i;
    }
}

TEST(Tangents, ALargeFanGetsTheTangentsOfItsMapping) {
    // A flat disc of 100,000 triangles around one centre vertex (a fan), its texture mapped straight
    // (u along +x, v down the image as y goes up): every tangent is +x with w = +1, the centre's too
    // (it gathers all 100,000 corners; its fans are found by sorting its edges, in k log k).
    Mesh m;
    const int k = 100000;
    m.positions.push_back({0, 0, 0});
    m.uvs.push_back({0.5f, 0.5f});
    for (int i = 0; i < k; ++i) {
        float a = 2.0f * float(M_PI) * float(i) / float(k);
        m.positions.push_back({std::cos(a), std::sin(a), 0});
        m.uvs.push_back({0.5f + 0.5f * std::cos(a), 0.5f - 0.5f * std::sin(a)});
    }
    m.normals.assign(m.positions.size(), glm::vec3(0, 0, 1));
    for (int i = 0; i < k; ++i)
        m.triangles.push_back({0u, uint32_t(1 + i), uint32_t(1 + (i + 1) % k)});
    generateTangents(m);
    for (size_t i = 0; i < m.tangents.size(); ++i) {
        ASSERT_GT(m.tangents[i].x, 0.9999f) << i;
        ASSERT_EQ(m.tangents[i].w, 1.0f) << i;
    }
}
