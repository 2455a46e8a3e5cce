#pragma once
#include "renderer/scene/mesh.h"

namespace drt {

/// UV sphere with `segments` around and segments/2 from pole to pole, smooth normals. With
/// `texcoords`, vertices carry (u, v) = (longitude / 2 pi, colatitude / pi) ((0, 0) at the north
/// pole, +y): the seam column and the poles get copies of their vertices, at bit-identical positions
/// so the surface stays closed.
Mesh makeSphere(glm::vec3 center, float radius, int segments, bool texcoords = false);
/// Axis-aligned box between lo and hi, normals facing outward (flat).
Mesh makeBox(glm::vec3 lo, glm::vec3 hi);
/// Quad with vertices a, b, c, d in order (two triangles), flat normal from (b - a) x (d - a).
Mesh makeQuad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d);

} // namespace drt
