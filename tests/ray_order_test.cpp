// Ray ordering beyond ray type (issue 32): the child-queue sort keeps every ray whole, its keys
// group rays that are close in origin and direction, and renders with any order equal ray-type order.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "common/error.h"
#include "render_helpers.h"
#include "renderer/integrator/packet/ray_order.h"
#include "sampling/hash.h"

namespace {

float unit(uint32_t i, uint32_t d) {
    return float(mixBits(hashWords(i, d)) >> 8) * 0x1p-24f;
}

/// n rays with origins in [0, 10)^3 and directions spread over the sphere; slot i, weight.x = i.
ChildQueue randomRays(size_t n) {
    ChildQueue q;
    q.makeRoom(n);
    for (size_t i = 0; i < n; ++i) {
        uint32_t k = uint32_t(i);
        glm::vec3 d = glm::normalize(glm::vec3(unit(k, 3), unit(k, 4), unit(k, 5)) * 2.0f - 1.0f);
        const float f[7] = {10 * unit(k, 0), 10 * unit(k, 1), 10 * unit(k, 2), d.x, d.y, d.z, unit(k, 6)};
        for (int j = 0; j < 7; ++j)
            q.field[j][i] = f[j];
        q.slot[i] = uint16_t(i);
        q.payload[i].weight = glm::vec3(float(i), 0.0f, 0.0f);
    }
    q.n = n;
    return q;
}

glm::vec3 origin(const ChildQueue& q, size_t j) {
    return {q.field[0][j], q.field[1][j], q.field[2][j]};
}
glm::vec3 direction(const ChildQueue& q, size_t j) {
    return {q.field[3][j], q.field[4][j], q.field[5][j]};
}

/// Mean over the queue's packets of 16 of the distinct direction octants and of the origins' box diagonal.
void packetSpread(const ChildQueue& q, double& octants, double& diagonal) {
    octants = diagonal = 0.0;
    size_t packets = q.size() / 16;
    for (size_t p = 0; p < packets; ++p) {
        std::set<int> seen;
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (size_t j = 16 * p; j < 16 * p + 16; ++j) {
            glm::vec3 d = direction(q, j);
            seen.insert(int(d.x < 0) | int(d.y < 0) << 1 | int(d.z < 0) << 2);
            lo = glm::min(lo, origin(q, j));
            hi = glm::max(hi, origin(q, j));
        }
        octants += double(seen.size()) / double(packets);
        diagonal += double(glm::length(hi - lo)) / double(packets);
    }
}

} // namespace

TEST(RayOrder, SortMovesEveryFieldWithItsRayAndLeavesTheHeadAlone) {
    for (RayOrder order : {RayOrder::Octant, RayOrder::Morton, RayOrder::Hash}) {
        const ChildQueue before = randomRays(500);
        ChildQueue q = before;
        RaySortScratch scratch;
        sortQueueTail(q, 100, order, scratch);
        ASSERT_EQ(q.size(), before.size());
        std::set<uint16_t> slots;
        for (size_t j = 0; j < q.size(); ++j) {
            size_t i = q.slot[j]; // where the ray came from
            if (j < 100) {
                EXPECT_EQ(i, j) << "the head stays";
            }
            for (int f = 0; f < 7; ++f)
                ASSERT_EQ(q.field[f][j], before.field[f][i]) << "field " << f;
            ASSERT_EQ(q.payload[j].weight.x, float(i));
            slots.insert(q.slot[j]);
        }
        EXPECT_EQ(slots.size(), q.size()) << "a permutation";
        // The tail is in key order over its own origins' bounds, stable within a key.
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (size_t j = 100; j < q.size(); ++j)
            lo = glm::min(lo, origin(q, j)), hi = glm::max(hi, origin(q, j));
        RayOrdering keys(order, lo, hi);
        for (size_t j = 101; j < q.size(); ++j) {
            uint32_t a = keys.key(origin(q, j - 1), direction(q, j - 1)),
                     b = keys.key(origin(q, j), direction(q, j));
            ASSERT_LE(a, b) << j;
            if (a == b) {
                EXPECT_LT(q.slot[j - 1], q.slot[j]) << "stable";
            }
        }
    }
}

TEST(RayOrder, SortedPacketsHoldRaysCloseInOriginAndDirection) {
    // 4096 rays (a wave's) spread over a box and the sphere: in queue order a packet of 16 spans
    // about 7.4 octants and most of the box.
    ChildQueue q = randomRays(4096);
    double octants0, diagonal0;
    packetSpread(q, octants0, diagonal0);
    EXPECT_GT(octants0, 6.5);
    RaySortScratch scratch;
    for (RayOrder order : {RayOrder::Octant, RayOrder::Morton, RayOrder::Hash}) {
        ChildQueue s = q;
        sortQueueTail(s, 0, order, scratch);
        double octants, diagonal;
        packetSpread(s, octants, diagonal);
        // Octant keys put one octant in a packet (but where two meet); hash groups (8 rays of a
        // cell and octant here) and Morton codes (direction bits interleaved with origin bits) give
        // fewer octants and a smaller box than queue order.
        if (order == RayOrder::Octant) {
            EXPECT_LT(octants, 1.2);
        }
        EXPECT_LT(octants, 0.5 * octants0) << int(order);
        EXPECT_LT(diagonal, 0.75 * diagonal0) << int(order);
    }
}

TEST(RayOrder, RendersEqualRayTypeOrder) {
    // The same rays with the same samples (keys are per sample, not per queue place): only the
    // order of each sample's additions changes.
    Renderer r(loadScene(kCornell));
    RenderSettings s = small();
    RenderStats base;
    Image type = r.render(s, &base);
    double mean = meanValue(type);
    ASSERT_GT(mean, 0.0);
    ASSERT_GT(base.rays[size_t(RayType::Reflection)] + base.rays[size_t(RayType::Refraction)], 1000u);
    for (RayOrder order : {RayOrder::Octant, RayOrder::Morton, RayOrder::Hash}) {
        s.rayOrder = order;
        RenderStats st;
        Image img = r.render(s, &st);
        EXPECT_LT(meanAbsDiff(img, type), 1e-6 * mean) << int(order);
        for (int t = 0; t < kRayTypeCount; ++t)
            EXPECT_EQ(st.rays[size_t(t)], base.rays[size_t(t)]) << rayTypeName(RayType(t));
    }
}

TEST(RayOrder, UnknownNameIsAnError) {
    EXPECT_EQ(parseRayOrder("morton", "--ray-order"), RayOrder::Morton);
    try {
        parseRayOrder("zigzag", "--ray-order");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("zigzag"), std::string::npos);
    }
}

TEST(RayOrder, CoherentTraversalRendersLikePackets) {
    // Coherent secondary packets with Embree's coherent traversal (TraceWidth::Coherent; 2x8 queries
    // without AVX-512): the same hits as incoherent 16-wide packets, instanced (the engine's 52
    // instances) and motion-blurred instances (billiards) included, and through the many-lights
    // scene's mirrors and glass. With its glass boxes' bottoms on the floor's plane (two surfaces at
    // one distance) 120 of 16,384 pixels moved (drt-render, 128x128, 16 spp, an AVX2 host).
    Scene billiards = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json");
    billiards.setFrame(20.0f);
    for (const Scene& scene : {loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/engine.json"), billiards,
                               loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/many-lights.json")}) {
        Renderer packets(scene, TraceWidth::W16), coherent(scene, TraceWidth::Coherent);
        RenderSettings s = small();
        s.width = s.height = 64;
        RenderStats ps, ss;
        Image a = packets.render(s, &ps), b = coherent.render(s, &ss);
        double mean = meanValue(a);
        ASSERT_GT(mean, 0.0);
        ASSERT_GT(ps.rays[size_t(RayType::Reflection)], 5000u);
        EXPECT_LT(meanAbsDiff(a, b), 1e-6 * mean);
        for (int t = 0; t < kRayTypeCount; ++t)
            EXPECT_EQ(ss.rays[size_t(t)], ps.rays[size_t(t)]) << rayTypeName(RayType(t));
    }
}

TEST(RayOrder, CoherentDirectionsTellsAMirrorsRaysFromARoughLobes) {
    // 16 directions about +z spread over cones of growing half-angle (uniform in solid angle): a
    // narrow cone's packet is coherent, a hemisphere's (a rough lobe's) is not.
    auto cone = [](float halfAngle) {
        alignas(64) RayHit16 rh{};
        for (int i = 0; i < kPacketSize; ++i) {
            float cosMax = std::cos(halfAngle), z = 1.0f - unit(uint32_t(i), 7) * (1.0f - cosMax);
            float phi = 6.2831853f * unit(uint32_t(i), 8), r = std::sqrt(std::max(0.0f, 1.0f - z * z));
            rh.ray.dirX[i] = r * std::cos(phi), rh.ray.dirY[i] = r * std::sin(phi), rh.ray.dirZ[i] = z;
        }
        return coherentDirections(rh.ray.dirX, rh.ray.dirY, rh.ray.dirZ, kPacketSize);
    };
    EXPECT_TRUE(cone(0.0f));        // a mirror's parallel rays
    EXPECT_TRUE(cone(0.25f));       // 14 degrees
    EXPECT_FALSE(cone(0.8f));       // 46 degrees
    EXPECT_FALSE(cone(1.5707963f)); // the hemisphere
    // Partial packets judge their own lanes only.
    alignas(64) RayHit16 rh{};
    for (int i = 0; i < kPacketSize; ++i)
        rh.ray.dirZ[i] = i < 4 ? 1.0f : -1.0f;
    EXPECT_TRUE(coherentDirections(rh.ray.dirX, rh.ray.dirY, rh.ray.dirZ, 4));
    EXPECT_FALSE(coherentDirections(rh.ray.dirX, rh.ray.dirY, rh.ray.dirZ, 8));
}
