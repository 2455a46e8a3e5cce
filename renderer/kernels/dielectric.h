#pragma once
#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "sampling/warps.h"

namespace drt {

/// What a dielectric hit does to its path (paper 3.5): the ray's new direction, whether it reflects,
/// and its throughput after Beer's law inside and the probabilistic reflect/refract split.
struct DielectricSplit {
    glm::vec3 weight, dir;
    bool reflect;
};

/// The dielectric's split for a ray along unit `dir` that travelled t to the hit, with shading normal
/// nf facing it (`front`: it arrives from outside): total internal reflection reflects with
/// probability 1; otherwise it reflects when split < reflectProbability and the weight is Schlick's
/// R over that probability (1 - R over the rest when it refracts). Scalar: few lanes take it.
inline DielectricSplit dielectricSplit(glm::vec3 weight, glm::vec3 dir, float t, glm::vec3 nf, bool front,
                                       float ior, glm::vec3 absorption, float reflectProbability,
                                       float split) {
    // Beer's law over the distance travelled inside (the ray is leaving through a back face).
    if (!front) weight *= glm::exp(-absorption * t);
    float eta = front ? 1.0f / ior : ior;
    float cosI = std::clamp(-glm::dot(dir, nf), 0.0f, 1.0f);
    glm::vec3 refr;
    bool canRefract = refractDirection(dir, nf, eta, refr);
    float r0 = fresnelR0(1.0f, ior);
    // Schlick with the angle on the optically thinner side.
    float R = canRefract ? schlick(front ? cosI : std::clamp(-glm::dot(refr, nf), 0.0f, 1.0f), r0) : 1.0f;
    bool reflectRay;
    if (!canRefract) {
        reflectRay = true; // total internal reflection: reflect with probability 1
    } else {
        float P = reflectProbability;
        reflectRay = split < P;
        weight *= reflectRay ? R / P : (1.0f - R) / (1.0f - P);
    }
    return {weight, reflectRay ? reflectDirection(dir, nf) : refr, reflectRay};
}

} // namespace drt
