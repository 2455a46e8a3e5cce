#pragma once
#include <optional>
#include <string>
#include <vector>

#include "renderer/film/filter.h"
#include "renderer/integrator/path.h"

namespace drt {

enum class RenderMode { Packet, Naive };

/// How the packet scheduler orders a child queue (reflection, refraction, diffuse rays) before its
/// rays leave in packets of 16 (issue 32: scheduling beyond ray type). `Type` is the paper's
/// scheduler: rays leave in the order they were queued. The others sort the rays queued since the
/// last sort by a 16-bit key, so that a packet holds rays that are close in origin and direction:
/// - `Octant`: the direction's octant, then the origin's cell on a 16^3 grid over the scene (Morton);
/// - `Morton`: a Morton code of origin (3 bits per axis) and direction (octahedral, 3 bits per axis);
/// - `Hash`: a hash of the origin's 4^3 cell and the direction octant (groups, no order between them).
enum class RayOrder : uint8_t { Type, Octant, Morton, Hash };

/// The names --ray-order takes, in RayOrder's order.
const std::vector<std::string>& rayOrderNames();
/// The RayOrder of a name (throws drt::Error naming `what` for another).
RayOrder parseRayOrder(const std::string& name, const std::string& what);

/// What one render does; scene-level overrides (aperture, light size, ...) are applied to the
/// Scene before the Renderer is made.
struct RenderSettings : ShadingSettings {
    int width = 512, height = 512;
    int spp = 16;                         // samples per pixel the sampler is made for
    int firstSample = 0, sampleCount = 0; // render samples [first, first + count) of those (0: all);
                                          // the image is their mean (progressive accumulation)
    RenderMode mode = RenderMode::Packet;
    int threads = 0;           // 0 = all hardware threads
    bool pinhole = false;      // ignore the lens (testing: must equal aperture 0)
    bool timeRayTypes = false; // time the Embree queries per ray type (RenderStats::traceSeconds)
    int timingStride = 16;     // time a random 1 in this many packets (a power of two; 1: every one)
    std::string sampler = "coop-sudoku";
    uint32_t samplerSeed = 0; // the sample values' stream (a reference render takes another: see makeSampler)
    std::string tiling = "sudoku16";    // for pattern samplers: regular4 or sudoku16
    int tileStride = 1, tileOffset = 0; // render only the 16x16 tiles t with t % stride == offset (others
                                        // stay black): one frame split across processes (MPI)
    bool volumes = true;                // march the scene's volumes (false: render as if it had none)
    float volumeStepScale = 1.0f;       // march step relative to the volumes' own (< 1: a finer reference)
    std::optional<FilterKind> filter;   // the reconstruction filter (unset: the scene's, box by default)
    RayOrder rayOrder = RayOrder::Type; // packet mode: how child queues are ordered before packets leave
};

} // namespace drt
