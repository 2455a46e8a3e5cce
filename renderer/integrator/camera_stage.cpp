#include "renderer/integrator/camera_stage.h"

#include <cmath>
#include <type_traits>

namespace drt {

namespace {

/// The pixel-sample values (u, v) in x and y, in place, to film positions of pixels px, py (one
/// pixel for all, or one per lane): the pixel's corner plus (u, v) under the box, its centre plus
/// the filter's offsets otherwise; w gets their weights.
template <class Px>
void placeOnFilm(const Filter* filter, float* x, float* y, float* w, int count, const Px& px, const Px& py) {
    auto at = [](const Px& p, int i) {
        if constexpr (std::is_integral_v<Px>)
            return float(p);
        else
            return float(p[i]);
    };
    if (!filter) {
        for (int i = 0; i < count; ++i)
            x[i] = at(px, i) + x[i], y[i] = at(py, i) + y[i], w[i] = 1.0f;
        return;
    }
    for (int i = 0; i < count; ++i) {
        float wx, wy;
        x[i] = at(px, i) + 0.5f + filter->sample(x[i], wx);
        y[i] = at(py, i) + 0.5f + filter->sample(y[i], wy);
        w[i] = wx * wy;
    }
}

} // namespace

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
    placeOnFilm(opt.filter, fx, fy, out.weight + lane, count, pixel.x, pixel.y);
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
        out.filmX[i] = fu[i];
        out.filmY[i] = fv[i];
    }
    placeOnFilm(opt.filter, out.filmX, out.filmY, out.weight, count, lanes.x, lanes.y);
    for (int i = 0; i < count; ++i) {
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
