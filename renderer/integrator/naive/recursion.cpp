#include <cmath>

#include "renderer/integrator/wave.h"
#include "renderer/integrator/worker.h"

/// The naive twin: the same camera samples and shading kernels as the packet scheduler, one ray at a
/// time (single-ray Embree queries, recursion per path), the baseline every speed claim is against.
namespace drt {

void traceNaiveWave(Worker& w, const CameraSetup& setup, const CameraWave& wave) {
    const int count = wave.count;
    size_t pixelAt = size_t(wave.begin / uint64_t(count));
    int sampleAt = int(wave.begin % uint64_t(count));
    for (uint64_t k = wave.begin; k < wave.end; ++k) {
        size_t pi = pixelAt;
        uint32_t si = wave.first + uint32_t(sampleAt);
        if (++sampleAt == count) sampleAt = 0, ++pixelAt;
        CameraSamples cs;
        cs.count = 1;
        drawCameraSamples(setup.sampler, setup.options, wave.pixels[pi], si, 1, 0, cs);
        alignas(64) Ray16 ray;
        makePrimaryRays(setup.camera, setup.options, cs, ray);
        w.aovSlot = uint16_t(k - wave.begin);
        if (setup.options.filter && setup.options.filter->signedLobes())
            w.filterWeight[size_t(k - wave.begin)] = cs.weight[0]; // the film weighs it (negative lobes)
        w.traceRay(RayType::Primary, {ray.orgX[0], ray.orgY[0], ray.orgZ[0]},
                   {ray.dirX[0], ray.dirY[0], ray.dirZ[0]}, ray.time[0],
                   PathState::start(SampleKey{wave.pixels[pi], si, 0}), w.radiance[size_t(k - wave.begin)]);
    }
}

void Worker::traceRay(RayType type, glm::vec3 org, glm::vec3 dir, float time, const PathState& st,
                      glm::vec3& acc) {
    RayHit1 r;
    r.orgX = org.x;
    r.orgY = org.y;
    r.orgZ = org.z;
    r.tnear = 0.0f;
    r.dirX = dir.x;
    r.dirY = dir.y;
    r.dirZ = dir.z;
    r.time = time;
    r.tfar = INFINITY;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    Tracer::countAs(type);
    timeSingle(type, [&] { tracer.intersect1(r); });
    stats.rays[size_t(type)] += 1;
    PathState state = st;
    // Reflection and refraction rays march the media; the others are dimmed by them up to their hit.
    if (type != RayType::Primary && shading.media) {
        if (marchesMedia(type))
            marchSecondary(org, dir, r.geomID == kInvalidId ? INFINITY : r.tfar, time, state, acc, false);
        else
            state.weight *= mediaTransmittance(*shading.media, org, dir, r.tfar);
    }
    if (type == RayType::Primary && aov)
        recordAov(aovSlot, r.geomID != kInvalidId, r.tfar, dir, {r.ngX, r.ngY, r.ngZ});
    if (type == RayType::Primary && volume) {
        // The naive twin marches every ray itself, jittered by its own pixel.
        float tHit = r.geomID == kInvalidId ? INFINITY : r.tfar;
        March m = marchRay(org, dir, tHit, time, state.key.pixel, false);
        float T;
        glm::vec3 S;
        m.at(tHit, T, S);
        acc += state.weight * S;
        state.weight *= T;
    }
    if (type == RayType::Primary && aerial && r.geomID != kInvalidId) applyAerial(dir, r.tfar, state, acc);
    ShadeResult res;
    shade(shading, r, state, res);
    acc += res.radiance;
    if (res.shadow) {
        RayHit1 s;
        s.orgX = res.shadowOrg.x;
        s.orgY = res.shadowOrg.y;
        s.orgZ = res.shadowOrg.z;
        s.tnear = 0.0f;
        s.dirX = res.shadowDir.x;
        s.dirY = res.shadowDir.y;
        s.dirZ = res.shadowDir.z;
        s.time = time;
        s.tfar = res.shadowTfar;
        s.mask = 0xffffffffu;
        s.id = 0;
        s.flags = 0;
        stats.rays[size_t(RayType::Shadow)] += 1;
        bool blocked = false;
        Tracer::countAs(RayType::Shadow);
        timeSingle(RayType::Shadow, [&] { blocked = tracer.occluded1(s); });
        if (!blocked) acc += res.shadowContribution;
    }
    for (int k = 0; k < res.aoCount; ++k) {
        RayHit1 a{};
        a.orgX = res.aoOrg.x, a.orgY = res.aoOrg.y, a.orgZ = res.aoOrg.z;
        a.dirX = res.aoDir[k].x, a.dirY = res.aoDir[k].y, a.dirZ = res.aoDir[k].z;
        a.time = time;
        a.tfar = shading.settings.aoDistance;
        a.mask = 0xffffffffu;
        stats.rays[size_t(RayType::Ao)] += 1;
        bool blocked = false;
        Tracer::countAs(RayType::Ao);
        timeSingle(RayType::Ao, [&] { blocked = tracer.occluded1(a); });
        if (!blocked) acc += res.aoContribution[k];
    }
    if (res.child) traceRay(res.childType, res.childOrg, res.childDir, time, res.childState, acc);
}

} // namespace drt
