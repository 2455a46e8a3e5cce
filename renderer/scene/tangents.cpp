#include "renderer/scene/tangents.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "sampling/warps.h"

namespace drt {

namespace {

/// A triangle's direction of increasing u (unit length, zero when its mapping is degenerate) and
/// whether its mapping keeps the orientation (with v up the image, as MikkTSpace sees it).
struct FaceTangent {
    glm::vec3 s{0.0f};
    bool preserving = true;
};

FaceTangent faceTangent(const Mesh& mesh, const glm::uvec3& t) {
    FaceTangent f;
    glm::vec3 d1 = mesh.positions[t.y] - mesh.positions[t.x], d2 = mesh.positions[t.z] - mesh.positions[t.x];
    // Texture coordinates with v up the image (glTF's v grows down it).
    glm::vec2 t1 = mesh.uvs[t.y] - mesh.uvs[t.x], t2 = mesh.uvs[t.z] - mesh.uvs[t.x];
    t1.y = -t1.y, t2.y = -t2.y;
    float area2 = t1.x * t2.y - t1.y * t2.x; // twice the signed texture-space area
    f.preserving = area2 > 0.0f;
    glm::vec3 s = (t2.y * d1 - t1.y * d2) * (f.preserving ? 1.0f : -1.0f); // along dP/du
    float len = glm::length(s);
    if (std::abs(area2) > 0.0f && len > 0.0f && std::isfinite(len)) f.s = s / len;
    return f;
}

/// v with its component along the unit normal n removed, at unit length (zero if nothing is left).
glm::vec3 inPlane(glm::vec3 v, glm::vec3 n) {
    glm::vec3 p = v - n * glm::dot(n, v);
    float len = glm::length(p);
    return len > 0.0f && std::isfinite(len) ? p / len : glm::vec3(0.0f);
}

/// One vertex's welded identity: position, normal and texture coordinate, bit for bit.
struct Corner {
    float word[8];
    bool operator==(const Corner& o) const { return std::memcmp(word, o.word, sizeof(word)) == 0; }
};
struct CornerHash {
    size_t operator()(const Corner& c) const {
        uint32_t w[8];
        std::memcpy(w, c.word, sizeof(w));
        size_t h = 1469598103934665603ull;
        for (uint32_t x : w)
            h = (h ^ x) * 1099511628211ull;
        return h;
    }
};

} // namespace

void generateTangents(Mesh& mesh) {
    const size_t n = mesh.positions.size();
    // Unit vertex normals (the faces' summed where the mesh has none).
    std::vector<glm::vec3> normal(n, glm::vec3(0.0f));
    if (mesh.normals.empty())
        for (const glm::uvec3& t : mesh.triangles) {
            glm::vec3 a = glm::cross(mesh.positions[t.y] - mesh.positions[t.x],
                                     mesh.positions[t.z] - mesh.positions[t.x]);
            for (uint32_t v : {t.x, t.y, t.z})
                normal[v] += a;
        }
    for (size_t i = 0; i < n; ++i) {
        glm::vec3 v = mesh.normals.empty() ? normal[i] : mesh.normals[i];
        float len = glm::length(v);
        normal[i] = len > 0.0f && std::isfinite(len) ? v / len : glm::vec3(0.0f);
    }
    // Welded vertices: the first index of each (position, normal, uv).
    std::vector<uint32_t> weld(n);
    std::unordered_map<Corner, uint32_t, CornerHash> seen;
    seen.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        const glm::vec3 &p = mesh.positions[i], &q = normal[i];
        Corner c{{p.x, p.y, p.z, q.x, q.y, q.z, mesh.uvs[i].x, mesh.uvs[i].y}};
        weld[i] = seen.emplace(c, uint32_t(i)).first->second;
    }
    // Each welded vertex's corners (CSR), then its fans: corners joined where their triangles share an
    // edge out of the vertex and agree in orientation, as MikkTSpace groups them. A fan's tangent is
    // the angle-weighted sum of its corners' in-plane face tangents.
    const size_t faces = mesh.triangles.size();
    std::vector<FaceTangent> face(faces);
    std::vector<uint32_t> start(n + 1, 0), corners(3 * faces);
    for (size_t f = 0; f < faces; ++f) {
        face[f] = faceTangent(mesh, mesh.triangles[f]);
        for (int k = 0; k < 3; ++k)
            ++start[weld[mesh.triangles[f][k]] + 1];
    }
    for (size_t i = 0; i < n; ++i)
        start[i + 1] += start[i];
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t f = 0; f < faces; ++f)
        for (int k = 0; k < 3; ++k)
            corners[fill[weld[mesh.triangles[f][k]]]++] = uint32_t(3 * f + size_t(k));
    auto vertexAt = [&](uint32_t corner) { return mesh.triangles[corner / 3][int(corner % 3)]; };
    auto weldAt = [&](uint32_t corner, int step) {
        return weld[mesh.triangles[corner / 3][int((corner % 3 + uint32_t(step)) % 3)]];
    };
    std::vector<glm::vec4> tangent(n, glm::vec4(0.0f)); // xyz: the chosen fan's sum; w: its angle
    std::vector<float> sign(n, 1.0f);
    std::vector<uint32_t> fan;
    std::vector<std::pair<uint32_t, uint32_t>> nexts; // (welded vertex after the corner, corner)
    std::vector<glm::vec3> fanSum;
    std::vector<float> fanAngle;
    for (size_t w = 0; w < n; ++w) {
        uint32_t b = start[w], e = start[w + 1], m = e - b;
        if (m == 0) continue;
        // Fans by union of corners whose triangles share an edge (next of one, previous of the other).
        fan.resize(m);
        for (uint32_t a = 0; a < m; ++a)
            fan[a] = a;
        auto root = [&](uint32_t a) {
            while (fan[a] != a)
                a = fan[a] = fan[fan[a]];
            return a;
        };
        // Corner a's triangle leaves the vertex toward next(a); corner c's arrives from previous(c): they
        // share that edge when the two are one welded vertex (sorted by next: a fan of k triangles costs
        // k log k, not k^2).
        nexts.clear();
        for (uint32_t a = 0; a < m; ++a)
            nexts.push_back({weldAt(corners[b + a], 1), a});
        std::sort(nexts.begin(), nexts.end());
        for (uint32_t c = 0; c < m; ++c) {
            uint32_t cc = corners[b + c];
            auto at = std::lower_bound(nexts.begin(), nexts.end(), std::make_pair(weldAt(cc, 2), 0u));
            for (; at != nexts.end() && at->first == weldAt(cc, 2); ++at) {
                uint32_t ca = corners[b + at->second];
                if (at->second != c && face[ca / 3].preserving == face[cc / 3].preserving)
                    fan[root(at->second)] = root(c);
            }
        }
        fanSum.assign(m, glm::vec3(0.0f));
        fanAngle.assign(m, 0.0f);
        for (uint32_t a = 0; a < m; ++a) {
            uint32_t corner = corners[b + a], v = vertexAt(corner);
            const glm::uvec3& t = mesh.triangles[corner / 3];
            int k = int(corner % 3);
            glm::vec3 nv = normal[v];
            // The corner's angle between its two edges, both in the vertex's tangent plane.
            glm::vec3 e1 = inPlane(mesh.positions[t[(k + 1) % 3]] - mesh.positions[v], nv),
                      e2 = inPlane(mesh.positions[t[(k + 2) % 3]] - mesh.positions[v], nv);
            float angle = std::acos(std::clamp(glm::dot(e1, e2), -1.0f, 1.0f));
            fanSum[root(a)] += angle * inPlane(face[corner / 3].s, nv);
            fanAngle[root(a)] += angle;
        }
        // Each of the welded vertex's own indices takes the largest fan among its corners'.
        for (uint32_t a = 0; a < m; ++a) {
            uint32_t corner = corners[b + a], v = vertexAt(corner), r = root(a);
            if (fanAngle[r] > tangent[v].w || (tangent[v].w == 0.0f && fanAngle[r] == 0.0f)) {
                tangent[v] = glm::vec4(fanSum[r], fanAngle[r]);
                sign[v] = face[corner / 3].preserving ? 1.0f : -1.0f;
            }
        }
    }
    mesh.tangents.assign(n, glm::vec4(1.0f, 0.0f, 0.0f, 1.0f));
    for (size_t i = 0; i < n; ++i) {
        glm::vec3 nv = normal[i], t = glm::vec3(tangent[i]);
        float len = glm::length(t);
        if (len > 0.0f && std::isfinite(len))
            t /= len;
        else if (glm::dot(nv, nv) > 0.0f)
            t = Frame::aroundDirection(nv).u;
        else
            t = glm::vec3(1.0f, 0.0f, 0.0f);
        mesh.tangents[i] = glm::vec4(t, sign[i]);
    }
}

} // namespace drt
