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

LightSelection::LightSelection(const Scene& scene) : LightSelection(scene, shutterDiameter(scene)) {}

LightSelection::LightSelection(const Scene& scene, float diameter) {
    // A distant light's square lies beyond the bounds of everything the shutter sees.
    float far = std::max(2.0f * diameter, 1e-3f);
    double total = 0;
    std::vector<double> power;
    for (const Light& l : scene.lights) {
        power.push_back(std::max(0.0, double(l.power(0.5f * diameter))));
        total += power.back();
    }
    double acc = 0;
    for (size_t i = 0; i < power.size(); ++i) {
        // Equal chances when no light has power (the estimate is zero anyway).
        double p = total > 0 ? power[i] / total : 1.0 / double(power.size());
        acc += p;
        cdf.push_back(i + 1 == power.size() ? 1.0f : float(acc));
        const Light& l = scene.lights[i];
        Entry e{};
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
            // The square of the sun's disc's solid angle at distance far; emission 1 across it.
            Frame f = Frame::aroundDirection(l.normal);
            float side = far * std::tan(0.5f * l.angularDiameter) * std::sqrt(kPi);
            c = -far * l.normal;
            eu = f.u * side;
            ev = f.v * side;
            in = l.intensity * (far * far);
            e.follow = 1.0f;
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
        e.pdf = float(p);
        rectsOnly = rectsOnly && e.follow == 0.0f && e.lambert > 0.0f;
        lights.push_back(e);
    }
    // The entries field by field, each column padded with zeros to a whole number of 16 lanes.
    stride = (lights.size() + kTabled - 1) / kTabled * kTabled;
    columns = layOutAsColumns<float>(lights, stride);
}

} // namespace drt
