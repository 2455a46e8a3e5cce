#include "renderer/kernels/light.h"

#include "renderer/kernels/environment_light.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "sampling/warps.h"

namespace drt {

float shutterDiameter(const Scene& scene) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const Mesh& m : scene.meshes)
        for (unsigned k = 0; k < m.timeSteps() && !m.instanced; ++k)
            for (const glm::vec3& p : m.stepPositions(k))
                lo = glm::min(lo, p), hi = glm::max(hi, p);
    instanceBounds(scene, lo, hi);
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

/// What a light gives a surface at `p` facing it, by luminance (no occlusion): a lamp's intensity
/// over the squared distance (at least its area away), a distant light's irradiance.
double irradianceAt(const Light& l, glm::dvec3 p) {
    double lum = std::max(0.0, 0.2126 * l.intensity.x + 0.7152 * l.intensity.y + 0.0722 * l.intensity.z);
    if (l.type == LightType::Distant) return lum;
    glm::dvec3 d = glm::dvec3(l.center) - p;
    return lum / std::max({glm::dot(d, d), double(l.area()), 1e-30});
}

} // namespace

LightSelection::LightSelection(const Scene& scene, const EnvironmentLight* env)
    : LightSelection(scene, shutterDiameter(scene), env) {}

LightSelection::LightSelection(const Scene& scene, float diameter, const EnvironmentLight* env) {
    double total = 0;
    std::vector<double> power;
    for (const Light& l : scene.lights) {
        power.push_back(std::max(0.0, l.power(0.5 * double(diameter))));
        total += power.back();
    }
    // The environment is the last choice, its share by irradiance at the scene's centre against the
    // lamps' (a scale-free comparison: by power, a wide ground's radius squared gave it most of the
    // choices); the lamps share the rest by power.
    if (env) {
        glm::vec3 lo, hi;
        scene.bounds(lo, hi);
        glm::dvec3 centre = 0.5 * (glm::dvec3(lo) + glm::dvec3(hi));
        double lamps = 0.0;
        for (const Light& l : scene.lights)
            lamps += irradianceAt(l, centre);
        double sky = env->irradiance();
        double share = sky + lamps > 0.0 && std::isfinite(sky + lamps) ? sky / (sky + lamps) : 1.0;
        for (double& p : power)
            p *= total > 0.0 ? (1.0 - share) / total : 0.0;
        total = 1.0;
        power.push_back(share);
    }
    double acc = 0;
    for (size_t i = 0; i < power.size(); ++i) {
        // Equal chances when no light has power (the estimate is zero anyway).
        double p = total > 0 && std::isfinite(total) ? power[i] / total : 1.0 / double(power.size());
        acc += p;
        cdf.push_back(i + 1 == power.size() ? 1.0f : float(acc));
        if (i == scene.lights.size()) {
            environment = env;
            environmentChoice = uint32_t(i);
            environmentPdf = float(p);
            break;
        }
        lights.push_back(entryOf(scene.lights[i], float(p)));
        rectsOnly = rectsOnly && lights.back().distant == 0.0f && lights.back().lambert > 0.0f;
        const Entry& e = lights.back();
        // Radiance: the entry's intensity over the cone's solid angle, 2 pi (1 - cos).
        if (e.distant > 0.0f && e.versMax > 0.0f)
            suns.push_back({-glm::vec3(e.nx, e.ny, e.nz), 1.0f - e.versMax,
                            glm::vec3(e.ir, e.ig, e.ib) / (2.0f * kPi * e.versMax)});
    }
    // The guide to the cdf: for each of at least 4 buckets per choice, the entries below the bucket.
    size_t buckets = 64;
    while (buckets < 4 * cdf.size())
        buckets *= 2;
    guide.resize(buckets);
    for (size_t b = 0, i = 0; b < buckets; ++b) {
        const float start = float(b) / float(buckets);
        while (i + 1 < cdf.size() && cdf[i] <= start)
            ++i;
        guide[b] = uint32_t(i);
    }
    for (size_t b = 0; b < buckets && cdf.size() >= 2; ++b) {
        const uint32_t end = b + 1 < buckets ? guide[b + 1] : uint32_t(cdf.size() - 1);
        guideSteps = std::max(guideSteps, end - guide[b]);
    }
    // The entries field by field, each column padded with zeros to a whole number of 16 lanes.
    stride = (lights.size() + kTabled - 1) / kTabled * kTabled;
    columns = layOutAsColumns<float>(lights, stride);
}

} // namespace drt
