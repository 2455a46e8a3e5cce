#pragma once
#include <glm/glm.hpp>

#include "renderer/film/filter.h"
#include "renderer/scene/camera.h"
#include "renderer/trace/packet.h"
#include "sampling/sampler.h"

namespace drt {

/// Camera sample values of up to 16 primary rays (SoA): film position in pixels, lens and time
/// samples in [0,1), and the reconstruction filter's weight of the sample (1 but for filters with
/// negative lobes). The one place primary rays come from: the packet path, the naive twin and the
/// traversal-only measurement all draw and turn these into rays the same way.
struct alignas(64) CameraSamples {
    float filmX[kPacketSize], filmY[kPacketSize];
    float weight[kPacketSize];
    float lensX[kPacketSize], lensY[kPacketSize];
    float time[kPacketSize];
    int count = 0;
};

/// What the camera uses of the sampler: the lens only with an aperture, time only with a shutter;
/// the film positions drawn from `filter` (null: the box, positions uniform over the pixel).
struct PrimaryOptions {
    bool useLens = false, useTime = false, pinhole = false;
    const Filter* filter = nullptr;
};

/// Draws the camera samples of samples [first, first + count) of one pixel into lanes
/// [lane, lane + count) of `out` (one batch call per dimension).
void drawCameraSamples(const Sampler& sampler, const PrimaryOptions& opt, glm::ivec2 pixel, uint32_t first,
                       int count, int lane, CameraSamples& out);

/// Draws the camera samples of a packet's camera-ray keys (bounce 0) into lanes [0, lanes.count) of
/// `out`: as the per-pixel call when they are one pixel's samples in order, else one lanes call per
/// dimension.
void drawCameraSamples(const Sampler& sampler, const PrimaryOptions& opt, const SampleLanes& lanes,
                       CameraSamples& out);

/// Turns the first cs.count lanes of `cs` into a primary packet (lanes past it are left alone).
void makePrimaryRays(const Camera& camera, const PrimaryOptions& opt, const CameraSamples& cs, Ray16& rays);

/// Writes lane i of a packet: origin, direction, time, [0, tfar], all mask bits.
inline void storeRay(Ray16& r, int i, glm::vec3 org, glm::vec3 dir, float time, float tfar) {
    r.orgX[i] = org.x;
    r.orgY[i] = org.y;
    r.orgZ[i] = org.z;
    r.dirX[i] = dir.x;
    r.dirY[i] = dir.y;
    r.dirZ[i] = dir.z;
    r.tnear[i] = 0.0f;
    r.tfar[i] = tfar;
    r.time[i] = time;
    r.mask[i] = 0xffffffffu;
    r.id[i] = uint32_t(i);
    r.flags[i] = 0;
}

} // namespace drt
