#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/integrator/camera_stage.h"
#include "renderer/integrator/worker.h"
#include "renderer/scene/camera.h"
#include "sampling/sampler.h"

namespace drt {

/// What turns a tile's samples into camera rays: the sampler, the camera and what it uses of the
/// sampler, and whether primary packets march the scene's volumes.
struct CameraSetup {
    const Sampler& sampler;
    const PrimaryOptions& options;
    const Camera& camera;
    bool marching = false;
};

/// A wave of camera samples: the (pixel, sample) pairs [begin, end) of a tile, pixel-major and sample
/// ascending, each pixel taking samples [first, first + count); its radiance goes to the worker's
/// slots (slot = pair - begin). A primary packet never crosses a block of block x block pixels.
struct CameraWave {
    const std::vector<glm::ivec2>& pixels; // the tile's pixels in block order
    uint64_t begin, end;
    int count;
    uint32_t first;
    int block;
};

/// The packet twin: the wave's camera packets (16 samples of a pixel block each) traced, shaded and
/// drained through the ray queues.
void tracePacketWave(Worker& w, const CameraSetup& setup, const CameraWave& wave);

/// The naive twin: the wave's camera rays one at a time, each path to its end by recursion.
void traceNaiveWave(Worker& w, const CameraSetup& setup, const CameraWave& wave);

} // namespace drt
