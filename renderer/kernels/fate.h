#pragma once
#include <cstdint>

#include "renderer/kernels/common.h"

namespace drt {

/// What becomes of a lane's reflection, as plain arithmetic (the packet loop vectorises it, the
/// naive twin calls it once per ray): the environment seen with weight (r, g, b) past the depth
/// limit, a traced ray with weight (r, g, b), or nothing (no reflection, or ended by roulette: traced
/// with probability w / rouletteWeight when its throughput w is below it, then carrying
/// rouletteWeight's share). `ok`: the lane has a reflection (r, g, b); `roulette` its Dim::Roulette
/// value (read only when the reflection is rouletted).
struct FateLane {
    float r, g, b;
    int32_t environment, traced;
};

__attribute__((always_inline)) inline FateLane fateLane(int32_t ok, int32_t depth, int maxDepth,
                                                        float rouletteWeight, float r, float g, float b,
                                                        float roulette) {
    int32_t past = int32_t(depth + 1 > maxDepth);
    float w = throughput(r, g, b), q = w / rouletteWeight;
    int32_t weak = int32_t(w < rouletteWeight);
    int32_t survives = (weak ^ 1) | int32_t(roulette < q);
    bool divide = weak & (past ^ 1);
    return {divide ? r / q : r, divide ? g / q : g, divide ? b / q : b, ok & past,
            ok & (past ^ 1) & survives};
}

} // namespace drt
