#pragma once
#include "renderer/scene/mesh.h"

namespace drt {

/// Per-vertex tangents for a normal-mapped mesh with texture coordinates, as MikkTSpace makes them
/// (the glTF specification's rule for files without TANGENT): each triangle's direction of increasing
/// u, made perpendicular to each corner's vertex normal and summed around the vertex weighted by the
/// corner's angle; the bitangent's sign w is -1 where the triangle's mapping is mirrored. Corners
/// that share a position, normal and texture coordinate are one vertex, as MikkTSpace welds them;
/// where mirrored and unmirrored triangles meet at a vertex it keeps the side with the larger angle
/// (MikkTSpace splits the vertex; glTF exporters have split it already). glTF's v grows down the
/// image and the bitangent cross(normal, tangent) w points up it.
void generateTangents(Mesh& mesh);

} // namespace drt
