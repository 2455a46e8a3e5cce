#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace drt {

/// World transform of a moving instance at one frame (evaluateAnimation interpolates between keys).
struct MatrixKey {
    float frame;
    glm::mat4 world;
};

/// A triangle mesh. Moving meshes (a JSON object's `motion`, a flattened moving instance) also carry
/// their positions at shutter close, and any at evenly spaced times in between; Embree interpolates
/// linearly between neighbouring time steps with each ray's time. (Rigid motion by keys is an
/// Instance's.)
struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;      // at shutter open (or always, when static)
    std::vector<glm::vec3> positionsClose; // at shutter close; empty for static meshes
    std::vector<glm::vec3> normals;        // per-vertex shading normals (optional)
    std::vector<glm::vec3> normalsClose;   // per-vertex normals at shutter close (moving meshes)
    std::vector<std::vector<glm::vec3>> positionsInner, normalsInner; // time steps strictly between
    std::vector<glm::vec2> uvs;  // per-vertex texture coordinates (optional)
    std::vector<glm::vec2> uvs1; // a second set (glTF TEXCOORD_1, for textures that name it; optional)
    /// Per-vertex tangents (xyz, along increasing u) and the bitangent's sign (w): only meshes whose
    /// material has a normal map (from the file's TANGENT, else generateTangents).
    std::vector<glm::vec4> tangents;
    std::vector<glm::vec3> colors; // per-vertex colours (glTF COLOR_0; optional)
    std::vector<glm::uvec3> triangles;
    /// Per triangle, its three corners' vertex normals (3 per triangle, in triangle order): a hit
    /// reads one place instead of an index and three vertices. Only static meshes with normals
    /// have them (cacheCornerNormals); shading falls back to `normals` without.
    std::vector<glm::vec3> cornerNormals;
    uint32_t material = 0;
    int32_t light = -1;     // the scene light this emitting quad shows (-1: none)
    bool instanced = false; // a prototype's part: vertices in its object space, placed by instances only

    bool moving() const { return !positionsClose.empty(); }
    /// Embree time steps: 1 for a static mesh, 2 + inner steps for a moving one.
    unsigned timeSteps() const { return moving() ? unsigned(2 + positionsInner.size()) : 1u; }
    /// Positions and normals at time step k (0: open, timeSteps() - 1: close).
    const std::vector<glm::vec3>& stepPositions(unsigned k) const {
        return k == 0 ? positions : (k + 1 == timeSteps() ? positionsClose : positionsInner[k - 1]);
    }
    const std::vector<glm::vec3>& stepNormals(unsigned k) const {
        return k == 0 ? normals : (k + 1 == timeSteps() ? normalsClose : normalsInner[k - 1]);
    }
    /// Fills cornerNormals from normals and triangles (static meshes with normals; others get none).
    void cacheCornerNormals() {
        cornerNormals.clear();
        if (normals.empty() || moving()) return;
        cornerNormals.reserve(3 * triangles.size());
        for (const glm::uvec3& t : triangles) {
            cornerNormals.push_back(normals[t.x]);
            cornerNormals.push_back(normals[t.y]);
            cornerNormals.push_back(normals[t.z]);
        }
    }
};

/// Meshes placed together by instances (a glTF mesh that several nodes use, a JSON object with
/// "instances"): its meshes have `instanced` set and are in the prototype's object space.
struct Prototype {
    std::string name;
    std::vector<uint32_t> meshes; // indices into Scene::meshes
};

/// An object-to-world transform with what shading needs of it.
struct Placement {
    glm::mat4 world{1.0f};         // object to world (affine)
    glm::mat3 normalToWorld{1.0f}; // the inverse transpose of world's linear part
    /// World length per object length (the cube root of the linear part's determinant): scales the
    /// hit distance into the prototype's space for texture footprints.
    float lengthScale = 1.0f;
    bool mirrors = false; // the linear part's determinant is negative (the triangles' winding turns)

    static Placement of(const glm::mat4& world);
};

/// m n as explicit fused multiply-adds in one order (an instance's normal into world space: the same
/// bits in the packet loop, per ray and in the tracer, whatever the compiler contracts).
inline glm::vec3 turnNormal(const glm::mat3& m, glm::vec3 n) {
    return {std::fma(m[2].x, n.z, std::fma(m[1].x, n.y, m[0].x * n.x)),
            std::fma(m[2].y, n.z, std::fma(m[1].y, n.y, m[0].y * n.x)),
            std::fma(m[2].z, n.z, std::fma(m[1].z, n.y, m[0].z * n.x))};
}

/// A rigid pose as motion interpolates it (Embree's quaternion decomposition): world = T R U with
/// the translation T and the upper-triangular scale and shear U linear in time and the rotation R
/// along the shortest arc.
struct RigidPose {
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::mat3 scaleShear{1.0f}; // upper triangular (column-major: [j][i] is row i, column j)

    static RigidPose of(const glm::mat4& world);
    glm::mat4 matrix() const;
    /// The pose a fraction t from a to b.
    static RigidPose mix(const RigidPose& a, const RigidPose& b, float t);
};

/// One placement of a prototype: Embree traces it as an instance of the prototype's own BVH, and
/// shading turns the prototype's normals into world space with its placement at the ray's time.
struct Instance {
    uint32_t prototype = 0;
    Placement place;                           // at rest, or at shutter open for a moving instance
    glm::vec3 boundsLo{0.0f}, boundsHi{-1.0f}; // world box of its placed vertices (over the shutter)
    std::vector<MatrixKey> animation;          // rigid motion by frame (empty: still)
    /// The current frame's poses at evenly spaced shutter times (at least 2 when moving; Embree
    /// interpolates between them with each ray's time).
    std::vector<RigidPose> motion;

    bool moving() const { return motion.size() >= 2; }
    /// The transform at ray time t in [0, 1] (the shutter), interpolated as Embree does.
    glm::mat4 worldAt(float t) const;
    /// The placement at ray time t.
    Placement at(float t) const { return moving() ? Placement::of(worldAt(t)) : place; }
};

} // namespace drt
