#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace drt {

/// World transform of an animated mesh at one frame; frames between keys interpolate linearly.
struct MatrixKey {
    float frame;
    glm::mat4 world;
};

/// A triangle mesh. Moving meshes also carry their positions at shutter close, and for motion that
/// turns, at evenly spaced times in between (as many as the rotation needs); Embree interpolates
/// linearly between neighbouring time steps with each ray's time.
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
    // Animated meshes: object-space vertices and world transforms by frame (empty when static).
    std::vector<glm::vec3> basePositions, baseNormals;
    std::vector<MatrixKey> animation;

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
    bool animated() const { return !animation.empty(); }
    /// Fills cornerNormals from normals and triangles (static meshes with normals; others get none).
    void cacheCornerNormals() {
        cornerNormals.clear();
        if (normals.empty() || moving() || animated()) return;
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

/// One placement of a prototype: Embree traces it as an instance of the prototype's own BVH, and
/// shading turns the prototype's normals into world space with `normalToWorld`.
struct Instance {
    uint32_t prototype = 0;
    glm::mat4 world{1.0f};         // object to world (affine)
    glm::mat3 normalToWorld{1.0f}; // the inverse transpose of world's linear part
    /// World length per object length (the cube root of the linear part's determinant): scales the
    /// hit distance into the prototype's space for texture footprints.
    float lengthScale = 1.0f;
    glm::vec3 boundsLo{0.0f}, boundsHi{-1.0f}; // world box of its placed vertices (Scene::addInstance)

    static Instance of(uint32_t prototype, const glm::mat4& world);
};

} // namespace drt
