#include "renderer/scene/shapes.h"

#include <algorithm>
#include <cmath>

#include "sampling/warps.h"

namespace drt {

namespace {

/// The sphere with texture coordinates: a (rings + 1) x (segments + 1) grid of vertices whose
/// seam column and pole rows repeat the positions of the first column and the poles exactly.
Mesh makeTexturedSphere(glm::vec3 center, float radius, int segments, int rings) {
    Mesh m;
    int cols = segments + 1;
    for (int r = 0; r <= rings; ++r) {
        float theta = kPi * float(r) / float(rings);
        for (int s = 0; s <= segments; ++s) {
            float phi = 2.0f * kPi * float(s % segments) / float(segments);
            glm::vec3 n = r == 0       ? glm::vec3(0.0f, 1.0f, 0.0f)
                          : r == rings ? glm::vec3(0.0f, -1.0f, 0.0f)
                                       : glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                   std::sin(theta) * std::sin(phi));
            m.positions.push_back(center + radius * n);
            m.normals.push_back(n);
            // Pole vertices sit at the middle of their segment, so each polar triangle's texture is not
            // sheared.
            bool pole = (r == 0 || r == rings) && s < segments;
            float u = (float(s) + (pole ? 0.5f : 0.0f)) / float(segments);
            m.uvs.push_back({u, float(r) / float(rings)});
        }
    }
    auto at = [&](int r, int s) { return uint32_t(r * cols + s); };
    for (int s = 0; s < segments; ++s) {
        m.triangles.push_back({at(0, s), at(1, s + 1), at(1, s)});
        for (int r = 1; r < rings - 1; ++r) {
            m.triangles.push_back({at(r, s), at(r, s + 1), at(r + 1, s)});
            m.triangles.push_back({at(r, s + 1), at(r + 1, s + 1), at(r + 1, s)});
        }
        m.triangles.push_back({at(rings - 1, s), at(rings - 1, s + 1), at(rings, s)});
    }
    return m;
}

} // namespace

Mesh makeSphere(glm::vec3 center, float radius, int segments, bool texcoords) {
    // Unique pole vertices and rings that wrap around, so the mesh is closed (no seam or pole cracks).
    Mesh m;
    segments = std::max(3, segments);
    int rings = std::max(2, segments / 2);
    if (texcoords) return makeTexturedSphere(center, radius, segments, rings);
    auto add = [&](glm::vec3 n) {
        m.positions.push_back(center + radius * n);
        m.normals.push_back(n);
    };
    add({0.0f, 1.0f, 0.0f});
    for (int r = 1; r < rings; ++r) {
        float theta = kPi * float(r) / float(rings);
        for (int s = 0; s < segments; ++s) {
            float phi = 2.0f * kPi * float(s) / float(segments);
            add({std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)});
        }
    }
    add({0.0f, -1.0f, 0.0f});
    uint32_t south = uint32_t(m.positions.size() - 1);
    auto ring = [&](int r, int s) {
        return 1u + uint32_t(r - 1) * uint32_t(segments) + uint32_t(s % segments);
    };
    for (int s = 0; s < segments; ++s) {
        m.triangles.push_back({0u, ring(1, s + 1), ring(1, s)});
        for (int r = 1; r < rings - 1; ++r) {
            m.triangles.push_back({ring(r, s), ring(r, s + 1), ring(r + 1, s)});
            m.triangles.push_back({ring(r, s + 1), ring(r + 1, s + 1), ring(r + 1, s)});
        }
        m.triangles.push_back({ring(rings - 1, s), ring(rings - 1, s + 1), south});
    }
    return m;
}

Mesh makeBox(glm::vec3 lo, glm::vec3 hi) {
    Mesh m;
    auto face = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
        Mesh q = makeQuad(a, b, c, d);
        uint32_t base = uint32_t(m.positions.size());
        m.positions.insert(m.positions.end(), q.positions.begin(), q.positions.end());
        m.normals.insert(m.normals.end(), q.normals.begin(), q.normals.end());
        for (auto t : q.triangles)
            m.triangles.push_back(t + base);
    };
    glm::vec3 p[8];
    for (int i = 0; i < 8; ++i)
        p[i] = {i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z};
    face(p[0], p[4], p[6], p[2]); // -x
    face(p[1], p[3], p[7], p[5]); // +x
    face(p[0], p[1], p[5], p[4]); // -y
    face(p[2], p[6], p[7], p[3]); // +y
    face(p[0], p[2], p[3], p[1]); // -z
    face(p[4], p[5], p[7], p[6]); // +z
    return m;
}

Mesh makeQuad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
    Mesh m;
    m.positions = {a, b, c, d};
    // The edges scaled to their largest coordinate first: a 1e20 quad's cross product (1e40) and a
    // 1e10 one's squared length (1e41) are past float's range.
    glm::vec3 e1 = b - a, e2 = d - a;
    glm::vec3 a1 = glm::abs(e1), a2 = glm::abs(e2);
    float s = std::max({a1.x, a1.y, a1.z, a2.x, a2.y, a2.z});
    glm::vec3 n = glm::normalize(glm::cross(e1 / s, e2 / s));
    m.normals = {n, n, n, n};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
}

} // namespace drt
