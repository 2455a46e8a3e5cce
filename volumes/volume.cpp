#include "volumes/volume.h"

#include <algorithm>
#include <cmath>

#include "sampling/hash.h"

namespace drt {

namespace {

constexpr float kInv4Pi = 0.0795774715f;
constexpr int kMaxSteps = 4096;
// The march stops below this transmittance: what it lets through an opaque medium (1e-3 let a
// visible 0.1% of a bright backdrop through fog meant to hide it).
constexpr float kMinTransmittance = 1e-6f;

float smoothstep(float e0, float e1, float x) {
    float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

} // namespace

Volume::Volume(const VolumeDesc& desc) : desc_(desc) {
    glm::vec3 size = desc.boxMax - desc.boxMin;
    step_ = glm::length(size) / std::max(desc.steps, 1.0f);
    // The noise field: a random unit-cube vector per texel, a pure function of (seed, texel).
    noise_.resize(size_t(kNoiseSize) * kNoiseSize * kNoiseSize);
    for (int z = 0; z < kNoiseSize; ++z)
        for (int y = 0; y < kNoiseSize; ++y)
            for (int x = 0; x < kNoiseSize; ++x) {
                glm::vec3 v;
                for (int c = 0; c < 3; ++c)
                    v[c] = bitsToUnitFloat(
                               hashWords(desc.seed, uint32_t(x), uint32_t(y), uint32_t(z), uint32_t(c))) *
                               2.0f -
                           1.0f;
                noise_[size_t((z * kNoiseSize + y) * kNoiseSize + x)] = v;
            }
}

glm::vec3 Volume::noiseAt(glm::vec3 q) const {
    // Periodic, trilinear between texels with smoothstep weights.
    glm::vec3 f = glm::floor(q);
    glm::vec3 w = q - f;
    w = w * w * (3.0f - 2.0f * w);
    int ix = int(f.x), iy = int(f.y), iz = int(f.z);
    auto at = [&](int x, int y, int z) {
        x &= kNoiseSize - 1;
        y &= kNoiseSize - 1;
        z &= kNoiseSize - 1;
        return noise_[size_t((z * kNoiseSize + y) * kNoiseSize + x)];
    };
    glm::vec3 x00 = glm::mix(at(ix, iy, iz), at(ix + 1, iy, iz), w.x);
    glm::vec3 x10 = glm::mix(at(ix, iy + 1, iz), at(ix + 1, iy + 1, iz), w.x);
    glm::vec3 x01 = glm::mix(at(ix, iy, iz + 1), at(ix + 1, iy, iz + 1), w.x);
    glm::vec3 x11 = glm::mix(at(ix, iy + 1, iz + 1), at(ix + 1, iy + 1, iz + 1), w.x);
    return glm::mix(glm::mix(x00, x10, w.y), glm::mix(x01, x11, w.y), w.z);
}

float Volume::baseDensity(glm::vec3 p) const {
    const VolumeDesc& d = desc_;
    if (p.x < d.boxMin.x || p.y < d.boxMin.y || p.z < d.boxMin.z || p.x > d.boxMax.x || p.y > d.boxMax.y ||
        p.z > d.boxMax.z)
        return 0.0f;
    switch (d.type) {
    case VolumeType::Homogeneous:
        return 1.0f;
    case VolumeType::Smoke: {
        glm::vec3 c = 0.5f * (d.boxMin + d.boxMax), r = 0.5f * (d.boxMax - d.boxMin);
        float dist = glm::length((p - c) / r);
        return 1.0f - smoothstep(1.0f - std::clamp(d.falloff, 1e-3f, 1.0f), 1.0f, dist);
    }
    case VolumeType::Mist: {
        float h = (p.y - d.boxMin.y) / std::max(d.boxMax.y - d.boxMin.y, 1e-9f);
        return std::exp(-h / std::max(d.falloff, 1e-3f));
    }
    }
    return 0.0f;
}

float Volume::density(glm::vec3 p, float seconds) const {
    const VolumeDesc& d = desc_;
    if (p.x < d.boxMin.x || p.y < d.boxMin.y || p.z < d.boxMin.z || p.x > d.boxMax.x || p.y > d.boxMax.y ||
        p.z > d.boxMax.z)
        return 0.0f;
    if (d.type == VolumeType::Homogeneous || d.noise == 0.0f) return baseDensity(p);
    // The base density read at a point displaced by two octaves of the drifting noise field.
    glm::vec3 size = d.boxMax - d.boxMin;
    float largest = std::max(size.x, std::max(size.y, size.z)),
          smallest = std::min(size.x, std::min(size.y, size.z));
    glm::vec3 q = (p - d.boxMin) / largest * d.noiseScale + d.drift * seconds;
    glm::vec3 n = noiseAt(q) + 0.5f * noiseAt(2.03f * q + glm::vec3(11.5f, 7.25f, 3.125f));
    glm::vec3 displaced = p + d.noise * smallest * n;
    // Clamp into the box so displacement does not cut the medium at its walls.
    displaced = glm::clamp(displaced, d.boxMin, d.boxMax);
    return baseDensity(displaced);
}

float Volume::baseOpticalDepth(glm::vec3 p, glm::vec3 w, float a, float b) const {
    const VolumeDesc& d = desc_;
    float len = b - a;
    if (!(len > 0.0f)) return 0.0f;
    if (d.type == VolumeType::Homogeneous) return d.sigmaT * len;
    if (d.type == VolumeType::Mist) {
        // exp(-h / f) with the height h linear along the ray: integral in closed form.
        float H = std::max(d.boxMax.y - d.boxMin.y, 1e-9f) * std::max(d.falloff, 1e-3f);
        float ha = (p.y + w.y * a - d.boxMin.y) / H, hb = (p.y + w.y * b - d.boxMin.y) / H;
        float slope = hb - ha; // change of h / H over the segment
        if (std::abs(slope) < 1e-4f) return d.sigmaT * len * std::exp(-0.5f * (ha + hb));
        return d.sigmaT * len * (std::exp(-ha) - std::exp(-hb)) / slope;
    }
    float h = len * 0.25f, sum = 0.0f;
    for (int q = 0; q < 4; ++q)
        sum += baseDensity(p + w * (a + (float(q) + 0.5f) * h));
    return d.sigmaT * sum * h;
}

bool Volume::clip(glm::vec3 org, glm::vec3 dir, float& t0, float& t1) const {
    t0 = 0.0f;
    t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        float inv = 1.0f / dir[a];
        float ta = (desc_.boxMin[a] - org[a]) * inv, tb = (desc_.boxMax[a] - org[a]) * inv;
        if (std::isnan(ta) || std::isnan(tb)) { // parallel and on a slab plane: inside when between
            if (org[a] < desc_.boxMin[a] || org[a] > desc_.boxMax[a]) return false;
            continue;
        }
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    return t0 < t1;
}

float mediaTransmittance(const std::vector<Volume>& volumes, glm::vec3 org, glm::vec3 dir, float tMax) {
    float len = glm::length(dir);
    if (!(len > 0.0f) || !std::isfinite(len)) return 1.0f;
    glm::vec3 w = dir / len;
    float end = tMax * len, depth = 0.0f;
    for (const Volume& v : volumes) {
        float a, b;
        if (!v.clip(org, w, a, b)) continue;
        b = std::min(b, end);
        if (b > a) depth += v.baseOpticalDepth(org, w, a, b);
    }
    return std::exp(-depth);
}

bool marchInterval(const std::vector<Volume>& volumes, glm::vec3 org, glm::vec3 dir, float tMax, float& t0,
                   float& t1) {
    t0 = INFINITY;
    t1 = 0.0f;
    for (const Volume& v : volumes) {
        float a, b;
        if (!v.clip(org, dir, a, b)) continue;
        t0 = std::min(t0, a);
        t1 = std::max(t1, b);
    }
    t1 = std::min(t1, tMax);
    return t0 < t1;
}

bool pyramidMayMeetVolumes(const std::vector<Volume>& volumes, glm::vec3 apex, const glm::vec3 (&edges)[4]) {
    // The side planes through the apex, their normals facing the pyramid's inside.
    glm::vec3 mid = edges[0] + edges[1] + edges[2] + edges[3];
    glm::vec3 normal[4];
    for (int i = 0; i < 4; ++i) {
        glm::vec3 n = glm::cross(edges[i], edges[(i + 1) & 3]);
        float len = glm::length(n);
        if (!(len > 0.0f)) return true; // a degenerate side: no test
        normal[i] = glm::dot(n, mid) < 0.0f ? -n / len : n / len;
    }
    for (const Volume& v : volumes) {
        glm::vec3 lo = v.desc().boxMin, hi = v.desc().boxMax;
        // Grown by a thousandth of its diagonal and of its distance from the apex.
        float margin = 1e-3f * (glm::length(hi - lo) + glm::length(0.5f * (lo + hi) - apex));
        lo -= margin, hi += margin;
        bool outside = false;
        for (int i = 0; i < 4 && !outside; ++i) {
            // The box corner farthest along the normal: the box is outside when even it is.
            glm::vec3 far(normal[i].x > 0.0f ? hi.x : lo.x, normal[i].y > 0.0f ? hi.y : lo.y,
                          normal[i].z > 0.0f ? hi.z : lo.z);
            outside = glm::dot(normal[i], far - apex) < 0.0f;
        }
        if (!outside) return true;
    }
    return false;
}

void visibilityPoints(float t0, float t1, float* t) {
    for (int j = 0; j < kVisibilityPoints; ++j)
        t[j] = t0 + (float(j) + 0.5f) * (t1 - t0) / float(kVisibilityPoints);
}

void March::at(float t, float& T, glm::vec3& S) const {
    if (empty() || !(t > t0)) {
        T = 1.0f;
        S = glm::vec3(0.0f);
        return;
    }
    float x = (t - t0) / dt;
    size_t last = transmittance.size() - 1;
    if (!(x < float(last))) {
        T = transmittance[last];
        S = scattered[last];
        return;
    }
    size_t k = size_t(x);
    float f = x - float(k);
    T = transmittance[k] + (transmittance[k + 1] - transmittance[k]) * f;
    S = scattered[k] + (scattered[k + 1] - scattered[k]) * f;
}

March marchVolumes(const std::vector<Volume>& volumes, glm::vec3 org, glm::vec3 dir, float t0, float t1,
                   float seconds, float jitter, const std::vector<MarchLight>& lights,
                   const float* visibility, float stepScale) {
    March m;
    if (volumes.empty() || !(t1 > t0)) return m;
    float dt = INFINITY;
    for (const Volume& v : volumes)
        dt = std::min(dt, v.step());
    dt *= stepScale;
    int steps = int(std::min(float(kMaxSteps), std::ceil((t1 - t0) / dt)));
    steps = std::max(steps, 1);
    m.t0 = t0;
    m.dt = (t1 - t0) / float(steps);
    m.transmittance.assign(size_t(steps) + 1, 1.0f);
    m.scattered.assign(size_t(steps) + 1, glm::vec3(0.0f));
    float T = 1.0f;
    glm::vec3 S(0.0f);
    float vt[kVisibilityPoints];
    visibilityPoints(t0, t1, vt);
    float visStep = (t1 - t0) / float(kVisibilityPoints);
    int k = 0;
    for (; k < steps && T >= kMinTransmittance; ++k) {
        // One sample per step, at a jittered place strictly inside it (never on the box's faces).
        float t = t0 + (float(k) + 1e-3f + 0.998f * jitter) * m.dt;
        glm::vec3 p = org + dir * t;
        float sigma = 0.0f;
        glm::vec3 scatter(0.0f);
        for (const Volume& v : volumes) {
            float s = v.desc().sigmaT * v.density(p, seconds);
            sigma += s;
            scatter += s * v.desc().albedo;
        }
        m.stepsTaken += 1;
        if (sigma > 0.0f) {
            // Light arriving at p: each light's emission, its attenuation by the base density toward
            // it, and geometry's shadow interpolated from the visibility points.
            glm::vec3 inscatter(0.0f);
            for (size_t l = 0; l < lights.size(); ++l) {
                const MarchLight& L = lights[l];
                glm::vec3 w;
                float dist;
                glm::vec3 E;
                if (L.distant) {
                    w = L.position;
                    dist = INFINITY;
                    E = L.intensity;
                } else {
                    glm::vec3 d = L.position - p;
                    float d2 = glm::dot(d, d);
                    if (!(d2 > 0.0f)) continue;
                    dist = std::sqrt(d2);
                    w = d / dist;
                    float c = -glm::dot(L.normal, w);
                    float ramp = std::clamp(c * L.spotScale + L.spotOffset, 0.0f, 1.0f);
                    float emit = L.lambert ? std::max(c, 0.0f) : ramp * ramp;
                    E = L.intensity * (emit / d2);
                }
                if (E.x <= 0.0f && E.y <= 0.0f && E.z <= 0.0f) continue;
                float tau = 0.0f;
                for (const Volume& v : volumes) {
                    float a, b;
                    if (!v.clip(p, w, a, b)) continue;
                    tau += v.baseOpticalDepth(p, w, a, std::min(b, dist));
                }
                float vis = 1.0f;
                if (visibility) {
                    float x = std::clamp((t - vt[0]) / visStep, 0.0f, float(kVisibilityPoints - 1));
                    int j = std::min(int(x), kVisibilityPoints - 2);
                    float f = x - float(j);
                    const float* V = visibility + l * kVisibilityPoints;
                    vis = V[j] + (V[j + 1] - V[j]) * f;
                }
                inscatter += E * (vis * std::exp(-tau));
            }
            // The step as a homogeneous slab: exact for constant density.
            float Tstep = std::exp(-sigma * m.dt);
            S += T * (scatter / sigma) * inscatter * (kInv4Pi * (1.0f - Tstep));
            T *= Tstep;
        }
        m.transmittance[size_t(k) + 1] = T;
        m.scattered[size_t(k) + 1] = S;
    }
    // Past early termination nothing more is added.
    for (; k < steps; ++k) {
        m.transmittance[size_t(k) + 1] = T;
        m.scattered[size_t(k) + 1] = S;
    }
    return m;
}

} // namespace drt
