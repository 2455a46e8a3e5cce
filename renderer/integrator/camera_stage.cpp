#include "renderer/integrator/camera_stage.h"

#include <cmath>

namespace drt {

void drawCameraSamples(const Sampler& sampler, const PrimaryOptions& opt, glm::ivec2 pixel, uint32_t first,
                       int count, int lane, CameraSamples& out) {
    // The values straight into their lanes, then the pixel's corner added (no copies between).
    float* fx = out.filmX + lane;
    float* fy = out.filmY + lane;
    float* lx = out.lensX + lane;
    float* ly = out.lensY + lane;
    float* t = out.time + lane;
    bool lens = opt.useLens && !opt.pinhole;
    sampler.getCameraBatch(pixel, first, uint32_t(count), fx, fy, lens ? lx : nullptr, ly,
                           opt.useTime ? t : nullptr);
    for (int i = 0; i < count; ++i)
        fx[i] = float(pixel.x) + fx[i], fy[i] = float(pixel.y) + fy[i];
    if (!lens)
        for (int i = 0; i < count; ++i)
            lx[i] = ly[i] = 0.0f;
    if (!opt.useTime)
        for (int i = 0; i < count; ++i)
            t[i] = 0.0f;
}

void drawCameraSamples(const Sampler& sampler, const PrimaryOptions& opt, const SampleLanes& lanes,
                       CameraSamples& out) {
    int count = lanes.count;
    out.count = count;
    if (lanes.onePixelRun)
        return drawCameraSamples(sampler, opt, {lanes.x[0], lanes.y[0]}, lanes.sample[0], count, 0, out);
    float fu[kPacketSize], fv[kPacketSize], lu[kPacketSize], lv[kPacketSize], time[kPacketSize];
    bool useLens = opt.useLens && !opt.pinhole;
    sampler.get2DLanes(lanes, Dim::Pixel, fu, fv);
    if (useLens) sampler.get2DLanes(lanes, Dim::Lens, lu, lv);
    if (opt.useTime) sampler.get1DLanes(lanes, Dim::Time, time);
    for (int i = 0; i < count; ++i) {
        out.filmX[i] = float(lanes.x[i]) + fu[i];
        out.filmY[i] = float(lanes.y[i]) + fv[i];
        out.lensX[i] = useLens ? lu[i] : 0.0f;
        out.lensY[i] = useLens ? lv[i] : 0.0f;
        out.time[i] = opt.useTime ? time[i] : 0.0f;
    }
}

void makePrimaryRays(const Camera& camera, const PrimaryOptions& opt, const CameraSamples& cs, Ray16& rays) {
    // One loop per camera model, without branches, so that each vectorises.
    if (opt.pinhole) {
        for (int i = 0; i < cs.count; ++i) {
            glm::vec3 org, dir;
            float time;
            camera.generatePinholeRay({cs.filmX[i], cs.filmY[i]}, cs.time[i], org, dir, time);
            storeRay(rays, i, org, dir, time, INFINITY);
        }
        return;
    }
    for (int i = 0; i < cs.count; ++i) {
        glm::vec3 org, dir;
        float time;
        camera.generateRay({cs.filmX[i], cs.filmY[i]}, {cs.lensX[i], cs.lensY[i]}, cs.time[i], org, dir,
                           time);
        storeRay(rays, i, org, dir, time, INFINITY);
    }
}

} // namespace drt
