#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/integrator/packet/ray_queue.h"
#include "renderer/integrator/settings.h"

namespace drt {

/// A queue is sorted once this many rays arrived in it since its last sort.
constexpr size_t kMinSortRun = 64;

/// The sort keys of one order over the bounds whose cells origins map to (sortQueueTail uses the
/// bounds of the rays it sorts).
struct RayOrdering {
    RayOrder order;
    glm::vec3 lo, scale; // cell coordinate of origin o: (o - lo) * scale, in [0, 1)

    RayOrdering(RayOrder o, glm::vec3 boundsLo, glm::vec3 boundsHi);
    /// The 16-bit sort key of a ray.
    uint32_t key(glm::vec3 origin, glm::vec3 dir) const;
};

/// Whether a packet's n ray directions are close enough for Embree's packet traversal to pay: the
/// length of their mean is at least kCoherentMeanLength (0.95: the mean of directions spread evenly
/// over a cone of half-angle 26 degrees; a mirror's or smooth glass's rays, not a rough lobe's).
constexpr float kCoherentMeanLength = 0.95f;
inline bool coherentDirections(const float* dx, const float* dy, const float* dz, int n) {
    float x = 0.0f, y = 0.0f, z = 0.0f;
    for (int i = 0; i < n; ++i)
        x += dx[i], y += dy[i], z += dz[i];
    return x * x + y * y + z * z >= kCoherentMeanLength * kCoherentMeanLength * float(n * n);
}

/// The sort's scratch buffers (a render thread's, kept across waves).
struct RaySortScratch {
    std::vector<uint32_t> keys, index, tmpIndex;
    std::vector<float> floats;
    std::vector<uint16_t> slots;
    std::vector<PathState> states;
};

/// Reorders rays [from, q.size()) of q by the order's key over their origins' bounds (a stable
/// two-pass radix sort; every field, slot and path state moves with its ray).
void sortQueueTail(ChildQueue& q, size_t from, RayOrder order, RaySortScratch& s);

} // namespace drt
