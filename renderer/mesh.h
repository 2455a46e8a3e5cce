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

/// A triangle mesh. Moving meshes also carry their positions at shutter close; Embree
/// interpolates between the two with each ray's time.
struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;       // at shutter open (or always, when static)
    std::vector<glm::vec3> positionsClose;  // at shutter close; empty for static meshes
    std::vector<glm::vec3> normals;         // per-vertex shading normals (optional)
    std::vector<glm::vec3> normalsClose;    // per-vertex normals at shutter close (moving meshes)
    std::vector<glm::uvec3> triangles;
    uint32_t material = 0;
    // Animated meshes: object-space vertices and world transforms by frame (empty when static).
    std::vector<glm::vec3> basePositions, baseNormals;
    std::vector<MatrixKey> animation;

    bool moving() const { return !positionsClose.empty(); }
    bool animated() const { return !animation.empty(); }
};

} // namespace drt
