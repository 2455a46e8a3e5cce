#include "renderer/kernels/light.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "sampling/warps.h"

namespace drt {

float shutterDiameter(const Scene& scene) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const Mesh& m : scene.meshes)
        for (unsigned k = 0; k < m.timeSteps(); ++k)
            for (const glm::vec3& p : m.stepPositions(k))
                lo = glm::min(lo, p), hi = glm::max(hi, p);
    return lo.x <= hi.x ? glm::length(hi - lo) : 0.0f;
}

namespace {

/// A light's entry: the rectangle (or point) it is sampled on, or a distant light's cone.
LightSelection::Entry entryOf(const Light& l, float pdf) {
    LightSelection::Entry e{};
    glm::vec3 c = l.center, eu = l.edgeU(), ev = l.edgeV(), in = l.intensity;
    e.lambert = 1.0f;
    e.misArea = l.visible ? glm::length(glm::cross(eu, ev)) : 0.0f;
    if (l.type != LightType::Rect) {
        // Points: no area; isotropic (a spot with a ramp that is 1 everywhere) or a cone.
        eu = ev = glm::vec3(0.0f);
        e.misArea = 0.0f;
        e.lambert = 0.0f;
        SpotRamp ramp =
            l.type == LightType::Spot ? SpotRamp::of(l.spotInner, l.spotOuter) : SpotRamp{0.0f, 1.0f};
        e.spotScale = ramp.scale;
        e.spotOffset = ramp.offset;
    }
    if (l.type == LightType::Distant) {
        // Radiance E / (pi sin^2) over a cone of solid angle 2 pi (1 - cos): sampled uniformly, a
        // direction carries E 2 / (1 + cos) (exactly E on a surface facing it, at any size).
        Frame f = Frame::aroundDirection(-l.normal);
        double half = 0.5 * double(l.angularDiameter);
        c = glm::vec3(0.0f);
        eu = f.u;
        ev = f.v;
        e.versMax = float(2.0 * std::sin(0.5 * half) * std::sin(0.5 * half)); // 1 - cos, no cancellation
        in = l.intensity * float(2.0 / (1.0 + std::cos(half)));
        e.distant = 1.0f;
        e.spotScale = 0.0f;
        e.spotOffset = 1.0f;
    }
    e.cx = c.x;
    e.cy = c.y;
    e.cz = c.z;
    e.ux = eu.x;
    e.uy = eu.y;
    e.uz = eu.z;
    e.vx = ev.x;
    e.vy = ev.y;
    e.vz = ev.z;
    e.nx = l.normal.x;
    e.ny = l.normal.y;
    e.nz = l.normal.z;
    e.ir = in.x;
    e.ig = in.y;
    e.ib = in.z;
    e.pdf = pdf;
    return e;
}

} // namespace

LightSelection::LightSelection(const Scene& scene) : LightSelection(scene, shutterDiameter(scene)) {}

LightSelection::LightSelection(const Scene& scene, float diameter) {
    double total = 0;
    std::vector<double> power;
    for (const Light& l : scene.lights) {
        power.push_back(std::max(0.0, l.power(0.5 * double(diameter))));
        total += power.back();
    }
    double acc = 0;
    for (size_t i = 0; i < power.size(); ++i) {
        // Equal chances when no light has power (the estimate is zero anyway).
        double p = total > 0 && std::isfinite(total) ? power[i] / total : 1.0 / double(power.size());
        acc += p;
        cdf.push_back(i + 1 == power.size() ? 1.0f : float(acc));
        lights.push_back(entryOf(scene.lights[i], float(p)));
        rectsOnly = rectsOnly && lights.back().distant == 0.0f && lights.back().lambert > 0.0f;
    }
    // The entries field by field, each column padded with zeros to a whole number of 16 lanes.
    stride = (lights.size() + kTabled - 1) / kTabled * kTabled;
    columns = layOutAsColumns<float>(lights, stride);
}

} // namespace drt
