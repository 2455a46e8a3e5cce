#include "renderer/traversal.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>
#include <x86intrin.h>

#include "renderer/integrator/camera_stage.h"
#include "renderer/renderer.h"
#include "sampling/registry.h"

namespace drt {

TraversalTimes measurePrimaryTraversal(const Renderer& renderer, const RenderSettings& rs) {
    std::unique_ptr<Sampler> sampler = makeSampler(rs.sampler, rs.spp, rs.tiling, rs.samplerSeed);
    const Scene& scene = renderer.scene();
    Camera camera(scene.camera, rs.width, rs.height);
    PrimaryOptions popt;
    popt.useLens = scene.camera.aperture > 0.0f && !rs.pinhole;
    popt.useTime = scene.camera.shutterClose > scene.camera.shutterOpen;
    popt.pinhole = rs.pinhole;
    // The render's own primary packets (pixel blocks below 16 spp), each traced once as a packet
    // and once ray by ray; only the queries are timed (TSC, calibrated over the whole run).
    int block = rs.spp == 1 ? 4 : (rs.spp <= 4 ? 2 : 1);
    uint64_t packetCycles = 0, singleCycles = 0;
    TraversalTimes t;
    auto w0 = std::chrono::steady_clock::now();
    uint64_t tsc0 = __rdtsc();
    for (int by = 0; by < rs.height; by += block)
        for (int bx = 0; bx < rs.width; bx += block) {
            std::vector<glm::ivec2> pix;
            for (int y = by; y < std::min(by + block, rs.height); ++y)
                for (int x = bx; x < std::min(bx + block, rs.width); ++x)
                    pix.push_back({x, y});
            int total = int(pix.size()) * rs.spp;
            for (int k = 0; k < total; k += kPacketSize) {
                CameraSamples cs;
                cs.count = std::min(kPacketSize, total - k);
                for (int i = 0; i < cs.count;) {
                    int pi = (k + i) / rs.spp, s0 = (k + i) % rs.spp;
                    int run = std::min(cs.count - i, rs.spp - s0);
                    drawCameraSamples(*sampler, popt, pix[size_t(pi)], uint32_t(s0), run, i, cs);
                    i += run;
                }
                alignas(64) RayHit16 p;
                makePrimaryRays(camera, popt, cs, p.ray);
                RayHit1 single[kPacketSize];
                for (int i = 0; i < cs.count; ++i) {
                    RayHit1& r = single[i];
                    r = RayHit1{};
                    r.orgX = p.ray.orgX[i];
                    r.orgY = p.ray.orgY[i];
                    r.orgZ = p.ray.orgZ[i];
                    r.dirX = p.ray.dirX[i];
                    r.dirY = p.ray.dirY[i];
                    r.dirZ = p.ray.dirZ[i];
                    r.tfar = INFINITY;
                    r.time = p.ray.time[i];
                    r.mask = ~0u;
                }
                uint64_t c0 = __rdtsc();
                renderer.tracer().intersect(p, cs.count, true);
                uint64_t c1 = __rdtsc();
                for (int i = 0; i < cs.count; ++i)
                    renderer.tracer().intersect1(single[i]);
                uint64_t c2 = __rdtsc();
                packetCycles += c1 - c0;
                singleCycles += c2 - c1;
                t.rays += uint64_t(cs.count);
            }
        }
    double secondsPerCycle = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count() /
                             double(std::max<uint64_t>(1, __rdtsc() - tsc0));
    t.packetSeconds = double(packetCycles) * secondsPerCycle;
    t.singleSeconds = double(singleCycles) * secondsPerCycle;
    return t;
}

} // namespace drt
