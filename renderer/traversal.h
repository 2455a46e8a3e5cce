#pragma once
#include <cstdint>

#include "renderer/integrator/settings.h"

namespace drt {

class Renderer;

/// Seconds to trace a render's primary rays (no shading) on one thread, as packets with the
/// renderer's trace width and as single rays: the traversal part of packet-vs-naive.
struct TraversalTimes {
    double packetSeconds = 0.0, singleSeconds = 0.0;
    uint64_t rays = 0;
};
TraversalTimes measurePrimaryTraversal(const Renderer& renderer, const RenderSettings& settings);

} // namespace drt
