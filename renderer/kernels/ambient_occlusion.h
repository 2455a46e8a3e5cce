#pragma once
#include <cstdint>

#include <glm/glm.hpp>

#include "renderer/kernels/bsdf.h"
#include "renderer/kernels/environment_light.h"
#include "sampling/warps.h"

namespace drt {

/// Point k of a hit's K-point ambient-occlusion pattern, toroidally shifted by the hit's own (u, v):
/// stratified in x ((k + 1/2) / K), the van der Corput sequence in y, so that the K directions
/// spread over the hemisphere and different hits take different ones.
inline glm::vec2 aoPatternPoint(uint32_t k, uint32_t count, float u, float v) {
    uint32_t bits = k;
    bits = (bits << 16) | (bits >> 16);
    bits = ((bits & 0x00ff00ffu) << 8) | ((bits & 0xff00ff00u) >> 8);
    bits = ((bits & 0x0f0f0f0fu) << 4) | ((bits & 0xf0f0f0f0u) >> 4);
    bits = ((bits & 0x33333333u) << 2) | ((bits & 0xccccccccu) >> 2);
    bits = ((bits & 0x55555555u) << 1) | ((bits & 0xaaaaaaaau) >> 1);
    float x = (float(k) + 0.5f) / float(count) + u, y = float(bits) * 0x1p-32f + v;
    x -= x >= 1.0f ? 1.0f : 0.0f;
    y -= y >= 1.0f ? 1.0f : 0.0f;
    return {x < 0x1.fffffep-1f ? x : 0x1.fffffep-1f, y < 0x1.fffffep-1f ? y : 0x1.fffffep-1f};
}

/// One ambient-occlusion ray of a diffuse hit: a cosine-weighted direction about the shading normal
/// (pattern point `p`) and what it adds when nothing blocks it within the AO distance: the diffuse
/// albedo (less what reflection takes) times the environment's radiance from that direction, over
/// the hit's ray count (f cos / pdf = kd: the cosine is in the directions' density).
struct AoLane {
    float x, y, z, r, g, b;
    int32_t ok;
};

inline AoLane aoLane(const EnvironmentLight& env, glm::vec3 n, glm::vec3 gn, glm::vec3 d, glm::vec3 weight,
                     glm::vec3 kd, glm::vec3 rf, glm::vec2 p, int count) {
    DiffuseLane l = diffuseLane(n.x, n.y, n.z, gn.x, gn.y, gn.z, d.x, d.y, d.z, weight.x, weight.y, weight.z,
                                kd.x, kd.y, kd.z, rf.x, rf.y, rf.z, p.x, p.y);
    glm::vec3 c = glm::vec3(l.r, l.g, l.b) * env.radiance({l.x, l.y, l.z}) * (1.0f / float(count));
    AoLane o{l.x, l.y, l.z, c.x, c.y, c.z, 0};
    o.ok = l.ok & int32_t((c.x > 0.0f) | (c.y > 0.0f) | (c.z > 0.0f));
    return o;
}

} // namespace drt
