#pragma once
// What the render tests share: small settings, a plane-hit packet lane, shadow-ray comparison, a
// scene translation. (Helpers a test file does not use are not an error.)
#pragma GCC diagnostic ignored "-Wunused-function"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include "common/error.h"
#include "ground_view.h"
#include "renderer/integrator/camera_stage.h"
#include "renderer/integrator/shading.h"
#include "renderer/renderer.h"
#include "renderer/scene/camera.h"
#include "renderer/scene/shapes.h"
#include "sampling/warps.h"

using namespace drt;
using drt::test::groundPoint;
using drt::test::pixelMean;

namespace {

const std::string kCornell = std::string(DRT_SOURCE_DIR) + "/scenes/cornell.json";

/// `text` in a file of the running test's own (ctest runs tests side by side in one folder).
std::string writeText(const std::string& name, const std::string& text) {
    std::string path =
        ::testing::TempDir() + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

RenderSettings small(int spp = 16) {
    RenderSettings s;
    s.width = 96;
    s.height = 96;
    s.spp = spp;
    return s;
}

/// A ray from (0, 1, 0) along dir with its hit on triangle 0 of mesh 0 (the plane y = 0) at t = 1.
RayHit1 rayOntoPlane(glm::vec3 dir) {
    RayHit1 r{};
    r.orgY = 1.0f;
    r.dirX = dir.x;
    r.dirY = dir.y;
    r.dirZ = dir.z;
    r.tfar = 1.0f;
    r.geomID = 0;
    r.instID = kInvalidId; // (a placed mesh, not an instance)
    r.primID = 0;
    r.u = 0.25f;
    r.v = 0.25f;
    r.ngY = 1.0f;
    return r;
}

/// Lane i of a packet: rayOntoPlane(dir), its hit on mesh geomID (kInvalidId: a miss).
void setPlaneLane(RayHit16& rh, int i, glm::vec3 dir, uint32_t geomID = 0) {
    RayHit1 r = rayOntoPlane(dir);
    rh.ray.orgX[i] = r.orgX;
    rh.ray.orgY[i] = r.orgY;
    rh.ray.orgZ[i] = r.orgZ;
    rh.ray.dirX[i] = r.dirX;
    rh.ray.dirY[i] = r.dirY;
    rh.ray.dirZ[i] = r.dirZ;
    rh.ray.tfar[i] = r.tfar;
    rh.hit.geomID[i] = geomID;
    rh.hit.instID[i] = kInvalidId;
    rh.hit.primID[i] = 0;
    rh.hit.u[i] = r.u;
    rh.hit.v[i] = r.v;
    rh.hit.ngX[i] = 0.0f;
    rh.hit.ngY[i] = 1.0f;
    rh.hit.ngZ[i] = 0.0f;
}

/// Expects lane i's shadow rays of p and q to be the same, bit for bit; true when it has one.
bool expectSameShadowRay(const PacketShade& p, const PacketShade& q, int i) {
    EXPECT_EQ(p.shadow[i], q.shadow[i]) << i;
    if (!p.shadow[i]) return false;
    EXPECT_EQ(p.shadowLight[i], q.shadowLight[i]);
    EXPECT_EQ(p.sox[i], q.sox[i]);
    EXPECT_EQ(p.soy[i], q.soy[i]);
    EXPECT_EQ(p.soz[i], q.soz[i]);
    EXPECT_EQ(p.sdx[i], q.sdx[i]);
    EXPECT_EQ(p.sdy[i], q.sdy[i]);
    EXPECT_EQ(p.sdz[i], q.sdz[i]);
    EXPECT_EQ(p.scr[i], q.scr[i]);
    EXPECT_EQ(p.scg[i], q.scg[i]);
    EXPECT_EQ(p.scb[i], q.scb[i]);
    return true;
}

void translateScene(Scene& s, glm::vec3 d) {
    for (Mesh& m : s.meshes) {
        for (auto& p : m.positions)
            p += d;
        for (auto& p : m.positionsClose)
            p += d;
    }
    for (Light& l : s.lights)
        l.center += d;
    s.camera.position += d;
    s.camera.target += d;
}

} // namespace

namespace {

/// Packet and naive images of one scene: the same sample values and formulas, different code
/// (SoA loops and ray queues against one ray at a time), so they differ by float round-off only:
/// mean |difference| below 1e-6 of the mean pixel value (measured: 3e-7 on
/// the engine, 2e-9 on billiards: FMA contraction differs between the twins' loops), and at most 0.01% of
/// pixels off by more than 1% (rare flipped decisions, e.g. a reflect/refract split right at its threshold).
void expectPacketEqualsNaive(Renderer& r, RenderSettings s, RenderStats& ps, RenderStats& ns) {
    s.mode = RenderMode::Packet;
    Image packet = r.render(s, &ps);
    s.mode = RenderMode::Naive;
    Image naive = r.render(s, &ns);
    double mean = meanValue(naive);
    ASSERT_GT(mean, 0.0);
    EXPECT_LT(meanAbsDiff(packet, naive), 1e-6 * mean)
        << "mean |diff| " << meanAbsDiff(packet, naive) << " of a mean " << mean;
    EXPECT_LE(fractionDiffering(packet, naive, 0.01, 1e-3 * mean), 1e-4);
    for (int t = 0; t < kRayTypeCount; ++t)
        EXPECT_NEAR(double(ps.rays[size_t(t)]), double(ns.rays[size_t(t)]),
                    1e-3 * double(ps.rays[size_t(t)]) + 1)
            << rayTypeName(RayType(t));
    EXPECT_EQ(ps.nonfiniteSamples, 0u);
    EXPECT_EQ(ns.nonfiniteSamples, 0u);
}

Scene planeUnderLight(float lightSize) {
    Scene s;
    Material white;
    white.diffuse = glm::vec3(0.5f);
    s.materials.push_back(white);
    Mesh plane = makeQuad({-20, 0, -20}, {-20, 0, 20}, {20, 0, 20}, {20, 0, -20});
    s.meshes.push_back(plane);
    Light l;
    l.center = {0.6f, 1.0f, 0.2f};
    l.normal = {0, -1, 0};
    l.size = glm::vec2(lightSize);
    l.intensity = glm::vec3(2.0f);
    l.visible = false;
    s.lights.push_back(l);
    s.camera.position = {0.3f, 30.0f, 0.0f};
    s.camera.target = {0.3f, 0.0f, 0.0f};
    s.camera.up = {0, 0, -1};
    s.camera.fovY = 2.0f; // image spans about 1 unit on the plane
    s.camera.focusDistance = 30.0f;
    s.camera.shutterClose = 0.0f;
    return s;
}

} // namespace
