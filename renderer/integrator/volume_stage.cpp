#include <cmath>

#include "renderer/integrator/camera_stage.h"
#include "renderer/integrator/worker.h"
#include "renderer/trace/tracer.h"

/// The volume stage (paper 3.6): primary packets march one volume ray each (the naive twin one per
/// ray), its lights' visibility traced as shadow packets; the sky's aerial perspective on primary hits.
namespace drt {

void Worker::applyAerial(glm::vec3 dir, float t, PathState& state, glm::vec3& acc) const {
    glm::vec3 T, S;
    aerial->aerialPerspective(dir, t, T, S);
    acc += state.weight * S;
    state.weight *= T;
}

void Worker::marchVisibility(glm::vec3 org, glm::vec3 dir, float t0, float t1, float time, bool packet,
                             float* vis) {
    float tv[kVisibilityPoints];
    visibilityPoints(t0, t1, tv);
    for (size_t l = 0; l < pass->lights.size() && l < size_t(kMaxVisibilityLights); ++l) {
        const MarchLight& L = pass->lights[l];
        alignas(64) Ray16 sh;
        // From the march point toward the light (a distant light's direction: no end).
        float tfar = L.distant ? INFINITY : kShadowTfar;
        for (int j = 0; j < kVisibilityPoints; ++j) {
            glm::vec3 p = org + dir * tv[j];
            storeRay(sh, j, p, L.distant ? L.position : L.position - p, time, tfar);
        }
        bool timed = pickTimed();
        uint64_t c0 = tsc(timed);
        Tracer::countAs(RayType::Shadow);
        if (packet) {
            tracer.occluded(sh, kVisibilityPoints, false);
            count(RayType::Shadow, kVisibilityPoints);
        } else {
            for (int j = 0; j < kVisibilityPoints; ++j) {
                RayHit1 s{};
                s.orgX = sh.orgX[j];
                s.orgY = sh.orgY[j];
                s.orgZ = sh.orgZ[j];
                s.dirX = sh.dirX[j];
                s.dirY = sh.dirY[j];
                s.dirZ = sh.dirZ[j];
                s.tfar = tfar;
                s.time = time;
                s.mask = ~0u;
                sh.tfar[j] = tracer.occluded1(s) ? -INFINITY : tfar;
            }
            stats.rays[size_t(RayType::Shadow)] += kVisibilityPoints;
        }
        if (packet || timedSingle) traceTime[size_t(RayType::Shadow)].add(timed, tsc(timed) - c0);
        for (int j = 0; j < kVisibilityPoints; ++j)
            vis[l * kVisibilityPoints + size_t(j)] = sh.tfar[j] == -INFINITY ? 0.0f : 1.0f;
    }
    for (size_t l = size_t(kMaxVisibilityLights); l < pass->lights.size(); ++l)
        for (int j = 0; j < kVisibilityPoints; ++j)
            vis[l * kVisibilityPoints + size_t(j)] = 1.0f;
}

March Worker::marchRay(glm::vec3 org, glm::vec3 dir, float tMax, float time, glm::ivec2 pixel, bool packet,
                       float coarser) {
    float t0, t1;
    if (!marchInterval(pass->volumes, org, dir, tMax, t0, t1)) return March{};
    return marchSpan(org, dir, t0, t1, time, pixel, packet, coarser);
}

March Worker::marchSpan(glm::vec3 org, glm::vec3 dir, float t0, float t1, float time, glm::ivec2 pixel,
                        bool packet, float coarser) {
    std::vector<float>& vis = buffers.visibility; // reused: no allocation per march
    vis.assign(pass->lights.size() * kVisibilityPoints, 1.0f);
    marchVisibility(org, dir, t0, t1, time, packet, vis.data());
    float jitter =
        bitsToUnitFloat(hashWords(uint32_t(pixel.x), uint32_t(pixel.y), pass->frameKey, 0x766f6cu));
    March m = marchVolumes(pass->volumes, org, dir, t0, t1, pass->seconds, jitter, pass->lights, vis.data(),
                           pass->stepScale * coarser);
    stats.volumeRays += 1;
    stats.volumeSteps += uint64_t(m.stepsTaken);
    return m;
}

void Worker::marchSecondary(glm::vec3 org, glm::vec3 dir, float tHit, float time, PathState& state,
                            glm::vec3& acc, bool packet) {
    March m = marchRay(org, dir, tHit, time, state.key.pixel, packet, kSecondaryMarchCoarser);
    if (m.empty()) return;
    float T;
    glm::vec3 S;
    m.at(tHit, T, S);
    acc += state.weight * S;
    state.weight *= T;
}

void Worker::marchPacket(const RayHit16& rh, PathState* states, const uint16_t* slots, int n) {
    glm::vec3 org, dir;
    float time;
    pass->camera.generateRay(marchFilm, {0.0f, 0.0f}, 0.5f, org, dir, time);
    // The volumes' span along the ray first (most packets miss them), then cut at the farthest hit.
    float t0, t1;
    if (!marchInterval(pass->volumes, org, dir, INFINITY, t0, t1)) return;
    float tMax = 0.0f;
    for (int i = 0; i < n; ++i)
        tMax = std::max(tMax, rh.hit.geomID[i] == kInvalidId ? INFINITY : rh.ray.tfar[i]);
    t1 = std::min(t1, tMax); // what marchInterval does with tMax
    if (!(t0 < t1)) return;
    March m = marchSpan(org, dir, t0, t1, time, marchPixel, true);
    if (m.empty()) return;
    for (int i = 0; i < n; ++i) {
        float T;
        glm::vec3 S;
        m.at(rh.hit.geomID[i] == kInvalidId ? INFINITY : rh.ray.tfar[i], T, S);
        radiance[slots[i]] += states[i].weight * S;
        states[i].weight *= T;
    }
}

} // namespace drt
