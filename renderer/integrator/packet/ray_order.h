#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/integrator/packet/ray_queue.h"
#include "renderer/integrator/settings.h"

namespace drt {

/// What the sort keys need: the order and the bounds whose cells origins map to (sortQueueTail
/// takes the bounds of the rays it sorts).
struct RayOrdering {
    RayOrder order = RayOrder::Type;
    glm::vec3 lo{0.0f}, scale{0.0f}; // cell coordinate of origin o: (o - lo) * scale, in [0, 1)
    size_t minRun = 64;              // sort once this many rays arrived since the last sort

    RayOrdering() = default;
    explicit RayOrdering(RayOrder o, glm::vec3 boundsLo = glm::vec3(0.0f),
                         glm::vec3 boundsHi = glm::vec3(0.0f));
    /// The 16-bit sort key of a ray.
    uint32_t key(glm::vec3 origin, glm::vec3 dir) const;
};

/// The sort's scratch buffers (a render thread's, kept across waves).
struct RaySortScratch {
    std::vector<uint32_t> keys, index, tmpIndex;
    std::vector<float> floats;
    std::vector<uint16_t> slots;
    std::vector<PathState> states;
};

/// Reorders rays [from, q.size()) of q by ord's key over their origins' bounds (a stable two-pass
/// radix sort; every field, slot and path state moves with its ray).
void sortQueueTail(ChildQueue& q, size_t from, const RayOrdering& ord, RaySortScratch& s);

} // namespace drt
