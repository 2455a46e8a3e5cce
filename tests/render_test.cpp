// Render tests: packet vs naive, thread independence, lens and light limits, robustness far from
// the origin and on shared edges, and a closed-form irradiance check.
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
/// mean |difference| below 1e-4 of the mean pixel value, and at most 0.01% of pixels off by more
/// than 1% (rare flipped decisions, e.g. a reflect/refract split right at its threshold).
void expectPacketEqualsNaive(Renderer& r, RenderSettings s, RenderStats& ps, RenderStats& ns) {
    s.mode = RenderMode::Packet;
    Image packet = r.render(s, &ps);
    s.mode = RenderMode::Naive;
    Image naive = r.render(s, &ns);
    double mean = meanValue(naive);
    ASSERT_GT(mean, 0.0);
    EXPECT_LT(meanAbsDiff(packet, naive), 1e-4 * mean) << "mean |diff| " << meanAbsDiff(packet, naive);
    EXPECT_LE(fractionDiffering(packet, naive, 0.01, 1e-3 * mean), 1e-4);
    for (int t = 0; t < kRayTypeCount; ++t)
        EXPECT_NEAR(double(ps.rays[size_t(t)]), double(ns.rays[size_t(t)]),
                    1e-3 * double(ps.rays[size_t(t)]) + 1)
            << rayTypeName(RayType(t));
    EXPECT_EQ(ps.nonfiniteSamples, 0u);
    EXPECT_EQ(ns.nonfiniteSamples, 0u);
}

} // namespace

TEST(Render, PacketEqualsNaiveOnCornell) {
    Renderer r(loadScene(kCornell));
    RenderStats ps, ns;
    expectPacketEqualsNaive(r, small(), ps, ns);
    EXPECT_EQ(ps.rays[0], uint64_t(96 * 96 * 16));
    EXPECT_GT(ps.rays[size_t(RayType::Refraction)], 0u);
    EXPECT_GT(ps.rays[size_t(RayType::Reflection)], 0u);
}

TEST(Render, PacketEqualsNaiveOnBilliardsWithMotionBlur) {
    Scene scene = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json");
    scene.setFrame(20.0f);
    Renderer r(scene);
    RenderStats ps, ns;
    RenderSettings s = small();
    s.width = s.height = 64;
    expectPacketEqualsNaive(r, s, ps, ns);
}

TEST(Render, SecondaryPacketsAreFullAndShadowPacketsHoldOneLight) {
    // The two-light engine scene: shadow rays queue by light and secondary rays by type, so packets
    // leave full (before the queues, shadow packets mixed both lights at 7.4 of 16 lanes).
    Renderer r(loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/engine.json"));
    ASSERT_EQ(r.scene().lights.size(), 2u);
    RenderStats st;
    RenderSettings s = small();
    s.width = s.height = 64;
    s.timingStride = 1; // every packet timed: the parts cannot exceed the whole
    r.render(s, &st);
    for (RayType t : {RayType::Primary, RayType::Shadow, RayType::Reflection}) {
        double mean = double(st.activeLanes[size_t(t)]) / double(st.packets[size_t(t)]);
        EXPECT_GT(mean, 15.0) << rayTypeName(t);
    }
    EXPECT_GT(st.embreeSeconds(), 0.0);
    EXPECT_GE(st.tileSeconds, st.embreeSeconds() + st.shadeSeconds);
}

TEST(Render, TimesARandomOneInStrideOfThePackets) {
    // Only a random 1 in timingStride of the queries are timed (the rest estimated): the count of
    // timed queries per ray type is binomial(packets, 1/stride); with stride 1 all are timed but
    // the few a descheduled thread's interval cut.
    Renderer r(loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/engine.json"));
    RenderSettings s = small();
    s.width = s.height = 128;
    for (int stride : {1, 16}) {
        s.timingStride = stride;
        RenderStats st;
        r.render(s, &st);
        for (RayType t : {RayType::Primary, RayType::Shadow, RayType::Reflection}) {
            double n = double(st.packets[size_t(t)]), p = 1.0 / stride,
                   timed = double(st.timedQueries[size_t(t)]);
            ASSERT_GT(n, 2000.0) << rayTypeName(t);
            if (stride == 1) {
                EXPECT_LE(timed, n) << rayTypeName(t);
                EXPECT_GE(timed, 0.99 * n) << rayTypeName(t);
            } else {
                double sigma = std::sqrt(n * p * (1.0 - p));
                EXPECT_NEAR(timed, n * p, 5.0 * sigma) << rayTypeName(t);
            }
            EXPECT_GT(st.traceSeconds[size_t(t)], 0.0) << rayTypeName(t);
        }
        EXPECT_GT(st.shadeSeconds, 0.0);
    }
    s.timingStride = 3;
    EXPECT_THROW(r.render(s), Error);
}

TEST(Render, EveryShippedSceneHasNoNonFiniteSamples) {
    // nonfinite_samples counts what the renderer had to blacken; every scene in scenes/ must need none.
    int scenes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(std::string(DRT_SOURCE_DIR) + "/scenes")) {
        if (entry.path().extension() != ".json") continue;
        Scene scene = loadScene(entry.path().string());
        if (scene.animation.frames > 20) scene.setFrame(20.0f);
        Renderer r(scene);
        RenderSettings s = small(4);
        s.width = s.height = 48;
        for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
            s.mode = mode;
            RenderStats st;
            Image img = r.render(s, &st);
            EXPECT_EQ(st.nonfiniteSamples, 0u) << entry.path();
            EXPECT_GT(meanValue(img), 0.0) << entry.path();
        }
        ++scenes;
    }
    EXPECT_GE(scenes, 5);
}

TEST(Camera, UpParallelToViewFallsBackToAnotherAxis) {
    // The loaders refuse such an up; a camera made in code (or an interpolated path) falls back to
    // the world axis least aligned with the view instead of producing NaN rays.
    CameraDesc d;
    d.position = {0, 5, 0};
    d.target = {0, 0, 0};
    d.up = {0, 1, 0};
    d.aperture = 0.2f;
    Camera cam(d, 16, 16);
    for (float x : {0.5f, 8.0f, 15.5f}) {
        glm::vec3 org, dir;
        float t;
        cam.generateRay({x, 3.0f}, {0.3f, 0.7f}, 0.5f, org, dir, t);
        EXPECT_TRUE(std::isfinite(dir.x) && std::isfinite(dir.y) && std::isfinite(dir.z));
        EXPECT_NEAR(glm::length(dir), 1.0f, 1e-5f);
        EXPECT_LT(dir.y, -0.9f); // still looking down
    }
}

TEST(Shading, NoShippedMaterialReflectsMoreThanItReceives) {
    // Diffuse plus highlight are clamped to 1 per channel at load and get only what the reflection's
    // Schlick weight leaves; the reflection keeps its whole lobe. Directional albedo at several view
    // angles, every material of every scene in scenes/ (kd 0.9 + ks 0.4, as the billiard balls had,
    // reflected 1.3x what arrived).
    int materials = 0;
    for (const auto& entry : std::filesystem::directory_iterator(std::string(DRT_SOURCE_DIR) + "/scenes")) {
        if (entry.path().extension() != ".json") continue;
        Scene scene = loadScene(entry.path().string());
        for (const Material& m : scene.materials) {
            if (m.dielectric) continue;
            for (float cosO : {1.0f, 0.7f, 0.3f, 0.05f}) {
                glm::vec3 a = materialAlbedo(m, cosO);
                EXPECT_LE(std::max(a.x, std::max(a.y, a.z)), 1.0f + 2e-3f)
                    << entry.path() << " " << m.name << " cos " << cosO;
            }
            ++materials;
        }
    }
    EXPECT_GT(materials, 20);
    // The bound can fail: a material past it, as the loader would have taken it before clamping.
    Material hot;
    hot.diffuse = glm::vec3(0.9f);
    hot.specular = glm::vec3(0.4f);
    EXPECT_GT(materialAlbedo(hot, 1.0f).x, 1.1f);
}

TEST(Shading, GlossyLobeKeepsItsEnergyAtGrazingAngles) {
    // A ray at 85 degrees off the normal onto a glossy plane of exponent 1: half the lobe lies below
    // the surface. Every sample must still leave a reflection ray above the surface, weighted by
    // Schlick's F (dropping the samples below lost about half of the reflected energy).
    Scene scene;
    scene.materials.push_back(Material{});
    scene.materials[0].diffuse = glm::vec3(0.0f);
    scene.materials[0].reflect = glm::vec3(0.5f);
    scene.materials[0].glossExponent = 1.0f;
    scene.meshes.push_back(makeQuad({-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}));
    std::unique_ptr<Sampler> sampler = makeSampler("random", 16, "sudoku16");
    ShadingSettings settings;
    LightSelection lights(scene);
    ShadingContext ctx{scene, *sampler, settings, lights};
    float theta = glm::radians(85.0f);
    glm::vec3 dir(std::sin(theta), -std::cos(theta), 0.0f);
    float F = schlick(std::cos(theta), 0.5f);
    int children = 0;
    double weight = 0;
    const int n = 4096;
    for (int i = 0; i < n; ++i) {
        RayHit1 r{};
        r.orgX = -dir.x;
        r.orgY = -dir.y;
        r.orgZ = 0.0f;
        r.dirX = dir.x;
        r.dirY = dir.y;
        r.dirZ = dir.z;
        r.tfar = 1.0f;
        r.geomID = 0;
        r.primID = 0;
        r.u = 0.25f;
        r.v = 0.25f;
        r.ngX = 0.0f;
        r.ngY = 1.0f;
        r.ngZ = 0.0f;
        ShadeResult res;
        shade(ctx, r, PathState::start(SampleKey{{i % 64, i / 64}, 0, 0}), res);
        if (!res.child) continue;
        ++children;
        weight += res.childState.weight.x;
        EXPECT_GE(res.childDir.y, 0.0f);
    }
    EXPECT_EQ(children, n);
    EXPECT_NEAR(weight / n, F, 1e-5);
}

TEST(Shading, RectangleLightsOnlyTakeTheirShortPathWithTheSameValues) {
    // Two rectangle lights (one glossy, one plain material; lanes choosing either light): the packet
    // path's rectangles-only variant against the general one (the same selection with the flag
    // cleared) gives the same shadow rays and contributions, lane for lane and bit for bit.
    Scene scene;
    scene.materials.push_back(Material{});
    scene.materials[0].diffuse = glm::vec3(0.4f, 0.3f, 0.2f);
    scene.materials[0].reflect = glm::vec3(0.04f);
    scene.materials[0].glossExponent = 80.0f;
    scene.materials[0].specular = glm::vec3(0.2f);
    scene.meshes.push_back(makeQuad({-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}));
    Light a, b;
    a.center = {0.0f, 2.0f, 0.0f}, a.size = {1.6f, 0.5f}, a.intensity = glm::vec3(14.0f);
    b.center = {1.0f, 3.0f, 2.0f}, b.size = {0.6f, 0.6f}, b.intensity = glm::vec3(3.0f);
    scene.lights = {a, b};
    LightSelection rects(scene), general(scene);
    ASSERT_TRUE(rects.rectsOnly);
    general.rectsOnly = false;
    std::unique_ptr<Sampler> sampler = makeSampler("coop-sudoku", 16, "sudoku16");
    ShadingSettings settings;
    const std::vector<ShadeMaterial> records = shadeMaterials(scene.materials);
    ShadingContext withRects{scene, *sampler, settings, rects, 0.0f, records.data()};
    ShadingContext withGeneral{scene, *sampler, settings, general, 0.0f, records.data()};
    int shadows = 0, second = 0;
    for (int base = 0; base < 1024; base += kPacketSize) {
        alignas(64) RayHit16 rh{};
        PathState st[kPacketSize];
        for (int i = 0; i < kPacketSize; ++i) {
            int k = base + i;
            float wobble = 0.3f * std::sin(0.1f * float(k)), tilt = 0.2f * std::cos(0.07f * float(k));
            setPlaneLane(rh, i, glm::normalize(glm::vec3(wobble, -1.0f, tilt)));
            st[i] = PathState::start(SampleKey{{k % 32, k / 32}, uint32_t(i), 0});
        }
        alignas(64) PacketShade p, q;
        shadePacket(withRects, rh, st, kPacketSize, p);
        shadePacket(withGeneral, rh, st, kPacketSize, q);
        for (int i = 0; i < kPacketSize; ++i)
            if (expectSameShadowRay(p, q, i)) ++shadows, second += p.shadowLight[i] == 1;
    }
    EXPECT_GT(shadows, 900);
    EXPECT_GT(second, 20); // both lights were sampled
    // A distant or point light anywhere: the general path.
    Light sun;
    sun.type = LightType::Distant;
    scene.lights.push_back(sun);
    EXPECT_FALSE(LightSelection(scene).rectsOnly);
    scene.lights = {a};
    scene.lights[0].type = LightType::Point;
    EXPECT_FALSE(LightSelection(scene).rectsOnly);
}

TEST(Shading, LightWordTableGivesTheLanesTheirLightsParameters) {
    // Up to 16 lights word by word; with two and three lights (the lanes choosing among them) the
    // packet path through the table gives what it gives without it, lane for lane and bit for bit.
    for (int count : {2, 3}) {
        Scene scene;
        scene.materials.push_back(Material{});
        scene.materials[0].diffuse = glm::vec3(0.4f, 0.3f, 0.2f);
        scene.materials[0].reflect = glm::vec3(0.04f);
        scene.materials[0].glossExponent = 80.0f;
        scene.meshes.push_back(makeQuad({-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}));
        for (int l = 0; l < count; ++l) {
            Light light;
            light.center = {float(l) - 1.0f, 2.0f + float(l), 0.5f * float(l)};
            light.size = {0.5f + 0.2f * float(l), 0.4f};
            light.intensity = {4.0f + 3.0f * float(l), 3.0f + 2.0f * float(l), 2.0f + float(l)};
            scene.lights.push_back(light);
        }
        LightSelection tabled(scene), untabled(scene);
        ASSERT_EQ(tabled.table.size(), 1u);
        for (int l = 0; l < count; ++l) {
            float w[LightSelection::kEntryWords];
            std::memcpy(w, &tabled.lights[size_t(l)], sizeof(w));
            for (int k = 0; k < LightSelection::kEntryWords; ++k)
                EXPECT_EQ(tabled.table[0].field(k)[l], w[k]);
        }
        untabled.table.clear();
        std::unique_ptr<Sampler> sampler = makeSampler("coop-sudoku", 16, "sudoku16");
        ShadingSettings settings;
        const std::vector<ShadeMaterial> records = shadeMaterials(scene.materials);
        ShadingContext a{scene, *sampler, settings, tabled, 0.0f, records.data()};
        ShadingContext b{scene, *sampler, settings, untabled, 0.0f, records.data()};
        std::vector<int> perLight(size_t(count), 0);
        for (int base = 0; base < 1024; base += kPacketSize) {
            alignas(64) RayHit16 rh{};
            PathState st[kPacketSize];
            for (int i = 0; i < kPacketSize; ++i) {
                int k = base + i;
                setPlaneLane(rh, i, glm::normalize(glm::vec3(0.3f * std::sin(0.1f * float(k)), -1.0f, 0.2f)));
                st[i] = PathState::start(SampleKey{{k % 32, k / 32}, uint32_t(i), 0});
            }
            alignas(64) PacketShade p, q;
            shadePacket(a, rh, st, kPacketSize, p);
            shadePacket(b, rh, st, kPacketSize, q);
            for (int i = 0; i < kPacketSize; ++i)
                if (expectSameShadowRay(p, q, i)) perLight[p.shadowLight[i] % uint32_t(count)] += 1;
        }
        for (int l = 0; l < count; ++l)
            EXPECT_GT(perLight[size_t(l)], 20) << count << " lights, light " << l;
    }
    // More than 16 lights: no table (the lanes' entries are read one by one).
    Scene many;
    many.lights.resize(17);
    EXPECT_TRUE(LightSelection(many).table.empty());
}

TEST(Shading, RouletteOnWeakReflectionsKeepsTheExpectedWeight) {
    // A weak mirror (F = 0.05 at normal incidence) under a roulette threshold of 0.25: about
    // F / 0.25 of the lanes trace a reflection ray, each carrying 0.25, so the mean weight stays F
    // (binomial bounds, 4 sigma); the packet path makes the same choices as the per-ray one.
    Scene scene;
    scene.materials.push_back(Material{});
    scene.materials[0].diffuse = glm::vec3(0.0f);
    scene.materials[0].reflect = glm::vec3(0.05f);
    scene.meshes.push_back(makeQuad({-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}));
    std::unique_ptr<Sampler> sampler = makeSampler("coop-sudoku", 16, "sudoku16");
    ShadingSettings settings;
    settings.rouletteWeight = 0.25f;
    LightSelection lights(scene);
    const std::vector<ShadeMaterial> records = shadeMaterials(scene.materials);
    ShadingContext ctx{scene, *sampler, settings, lights, 0.0f, records.data()};
    glm::vec3 dir(0.0f, -1.0f, 0.0f);
    const float F = 0.05f, q = F / settings.rouletteWeight;
    const int n = 16384;
    int children = 0;
    double weight = 0;
    for (int base = 0; base < n; base += kPacketSize) {
        alignas(64) RayHit16 rh{};
        PathState st[kPacketSize];
        RayHit1 single[kPacketSize];
        for (int i = 0; i < kPacketSize; ++i) {
            int k = base + i;
            const RayHit1& r = single[i] = rayOntoPlane(dir);
            rh.ray.orgX[i] = r.orgX;
            rh.ray.orgY[i] = r.orgY;
            rh.ray.orgZ[i] = r.orgZ;
            rh.ray.dirX[i] = r.dirX;
            rh.ray.dirY[i] = r.dirY;
            rh.ray.dirZ[i] = r.dirZ;
            rh.ray.tfar[i] = r.tfar;
            rh.hit.geomID[i] = 0;
            rh.hit.primID[i] = 0;
            rh.hit.u[i] = r.u;
            rh.hit.v[i] = r.v;
            rh.hit.ngX[i] = 0.0f;
            rh.hit.ngY[i] = 1.0f;
            rh.hit.ngZ[i] = 0.0f;
            st[i] = PathState::start(SampleKey{{k % 128, k / 128 % 128}, uint32_t(k / 16384), 0});
        }
        alignas(64) PacketShade packet;
        shadePacket(ctx, rh, st, kPacketSize, packet);
        for (int i = 0; i < kPacketSize; ++i) {
            ShadeResult res;
            shade(ctx, single[i], st[i], res);
            ASSERT_EQ(res.child, packet.child[i] != 0);
            if (!res.child) continue;
            ++children;
            weight += res.childState.weight.x;
            EXPECT_FLOAT_EQ(res.childState.weight.x, settings.rouletteWeight);
            EXPECT_FLOAT_EQ(packet.childState[i].weight.x, res.childState.weight.x);
        }
    }
    double sigma = std::sqrt(double(q) * (1.0 - double(q)) / n);
    EXPECT_NEAR(double(children) / n, q, 4.0 * sigma);
    EXPECT_NEAR(weight / n, F, 4.0 * sigma * settings.rouletteWeight);
    // Throughput at or above the threshold is never rouletted.
    settings.rouletteWeight = 0.05f;
    int traced = 0;
    for (int k = 0; k < 1024; ++k) {
        ShadeResult res;
        shade(ctx, rayOntoPlane(dir), PathState::start(SampleKey{{k % 32, k / 32}, 0, 0}), res);
        traced += res.child ? 1 : 0;
    }
    EXPECT_EQ(traced, 1024);
}

TEST(Lighting, GlossyReflectionOfALightCountsOnce) {
    // A glossy plane (no diffuse, no highlight) reflecting a visible rectangular light out of the
    // camera's view. The light's image in the plane is estimated three ways: light samples and
    // reflection rays combined by MIS (the renderer), light samples alone (the light made invisible
    // to rays), reflection rays alone (the light replaced by an emitting quad). All three agree within
    // 1%; counting both strategies in full doubled the highlight.
    Scene base;
    base.camera.position = {0, 1, 3};
    base.camera.target = {0, -1, -3};
    base.camera.fovY = 30.0f;
    base.camera.shutterClose = 0.0f;
    Material plane;
    plane.name = "plane";
    plane.diffuse = glm::vec3(0.0f);
    plane.reflect = glm::vec3(0.5f);
    plane.glossExponent = 30.0f;
    base.materials.push_back(plane);
    base.meshes.push_back(makeQuad({-20, 0, -20}, {-20, 0, 20}, {20, 0, 20}, {20, 0, -20}));
    Light light;
    light.center = {0.0f, 1.5f, -3.0f};
    light.normal = glm::normalize(glm::vec3(0.0f, -1.5f, 3.0f));
    light.size = glm::vec2(1.0f);
    light.intensity = glm::vec3(20.0f);
    base.lights.push_back(light);

    Scene lightOnly = base;
    lightOnly.lights[0].visible = false;
    Scene raysOnly = base;
    raysOnly.lights.clear();
    Material emitter;
    emitter.emission = light.intensity / light.area();
    raysOnly.materials.push_back(emitter);
    glm::vec3 eu = light.edgeU(), ev = light.edgeV(), a = light.center - 0.5f * eu - 0.5f * ev;
    raysOnly.meshes.push_back(makeQuad(a, a + eu, a + eu + ev, a + ev));
    raysOnly.meshes.back().material = 1;

    RenderSettings s;
    s.width = s.height = 48;
    s.spp = 256;
    s.sampler = "random";
    double mis = meanValue(Renderer(base).render(s));
    double viaLight = meanValue(Renderer(lightOnly).render(s));
    double viaRays = meanValue(Renderer(raysOnly).render(s));
    ASSERT_GT(viaRays, 1e-3);
    EXPECT_NEAR(mis, viaRays, 0.01 * viaRays)
        << "mis " << mis << " rays " << viaRays << " light " << viaLight;
    EXPECT_NEAR(viaLight, viaRays, 0.01 * viaRays)
        << "mis " << mis << " rays " << viaRays << " light " << viaLight;
}

TEST(Render, TraceWidthsGiveTheSameImage) {
    Scene scene = loadScene(kCornell);
    Renderer a(scene, TraceWidth::W16), b(scene, TraceWidth::W8x2), c(scene, TraceWidth::Adaptive);
    Image ia = a.render(small(4)), ib = b.render(small(4)), ic = c.render(small(4));
    EXPECT_LT(rmse(ia, ib), 1e-4 * meanValue(ia));
    EXPECT_LT(rmse(ia, ic), 1e-4 * meanValue(ia));
}

TEST(Render, ThreadCountDoesNotChangeImage) {
    Renderer r(loadScene(kCornell));
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        RenderSettings s = small(4);
        s.mode = mode;
        s.threads = 1;
        Image one = r.render(s);
        s.threads = 2;
        Image two = r.render(s);
        Image again = r.render(s);
        ASSERT_EQ(one.pixels.size(), two.pixels.size());
        EXPECT_EQ(maxAbsDiff(one, two), 0.0);
        EXPECT_EQ(maxAbsDiff(two, again), 0.0);
    }
}

TEST(Render, ApertureZeroEqualsPinhole) {
    Scene scene = loadScene(kCornell);
    scene.camera.aperture = 0.0f;
    Renderer r(scene);
    RenderSettings s = small(4);
    Image lens = r.render(s);
    s.pinhole = true;
    Image pinhole = r.render(s);
    EXPECT_EQ(maxAbsDiff(lens, pinhole), 0.0);
    // And a real aperture changes the image (the comparison above can fail).
    Scene wide = loadScene(kCornell);
    wide.camera.aperture = 0.5f;
    Image blurred = Renderer(wide).render(small(4));
    EXPECT_GT(meanAbsDiff(blurred, pinhole), 1e-3);
}

TEST(Render, NoNanOrInfInTestScenes) {
    for (float aperture : {0.0f, 0.3f})
        for (float lightSize : {0.0f, 1.3f, 5.0f}) {
            Scene scene = loadScene(kCornell);
            scene.camera.aperture = aperture;
            for (auto& l : scene.lights)
                l.size = glm::vec2(lightSize);
            for (auto& m : scene.materials)
                if (m.reflects()) m.glossExponent = 1.0f; // widest lobe: most rays below the horizon
            Renderer r(scene);
            for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
                RenderSettings s = small(4);
                s.mode = mode;
                RenderStats st;
                Image img = r.render(s, &st);
                // The renderer blackens non-finite samples, so count those rather than look at the image.
                EXPECT_EQ(st.nonfiniteSamples, 0u) << aperture << " " << lightSize;
                EXPECT_GT(meanValue(img), 0.01);
            }
        }
}

TEST(Robustness, FarFromOriginHasNoShadowAcne) {
    Scene base = loadScene(kCornell);
    base.camera.aperture = 0.0f;
    // The glass sphere's reflect/refract split amplifies any change of path into noise; make it
    // a mirror so that every difference left is geometric.
    for (Material& m : base.materials)
        if (m.dielectric) {
            m.dielectric = false;
            m.reflect = glm::vec3(0.9f);
            m.diffuse = glm::vec3(0.05f);
        }
    Scene far = base;
    translateScene(far, glm::vec3(1e5f, 1e5f, -1e5f));
    RenderSettings s = small(16);
    Image a = Renderer(base).render(s), b = Renderer(far).render(s);
    if (std::getenv("DRT_TEST_DUMP")) {
        writeImage(a, "far_base.png");
        writeImage(b, "far_moved.png");
    }
    // Acne darkens lit surfaces in speckles; the moved image must match the original up to the
    // coarser float grid (ulp at 1e5 is 0.008 units): mean difference below 2% of the mean, and
    // at most 2% of pixels differing by more than 10%.
    double mean = meanValue(a);
    EXPECT_LT(meanAbsDiff(a, b), 0.02 * mean);
    // Noise in penumbrae and in the glass sphere moves with the coarser grid; acne would darken
    // whole lit surfaces. Compare 8x8-pixel block means.
    int bad = 0;
    double worst = 0;
    for (int by = 0; by < a.height; by += 8)
        for (int bx = 0; bx < a.width; bx += 8) {
            double sa = 0, sb = 0;
            for (int y = by; y < by + 8; ++y)
                for (int x = bx; x < bx + 8; ++x) {
                    sa += a.at(x, y).x + a.at(x, y).y + a.at(x, y).z;
                    sb += b.at(x, y).x + b.at(x, y).y + b.at(x, y).z;
                }
            double rel = std::abs(sa - sb) / std::max(sa, 0.05 * 192);
            worst = std::max(worst, rel);
            if (rel > 0.1) ++bad;
        }
    // Worst block measured here: about 15%, in the moving sphere's noisy penumbra; with offsets
    // switched off the mean difference alone exceeds its bound by 1.7x.
    EXPECT_LE(bad, 4) << bad << " blocks differ by over 10%";
    EXPECT_LT(worst, 0.25);
    EXPECT_NEAR(meanValue(b), mean, 0.02 * mean); // acne darkens: the mean would drop further
}

TEST(Robustness, RaysAtSharedEdgesAndVerticesHitClosedMesh) {
    // A closed box and a closed sphere; rays from outside aimed exactly at vertices and edge
    // midpoints must hit (never pass between triangles), and rays from inside must hit too: as
    // single rays and as 16-ray packets. This is the test that keeps Embree's robust mode on: without
    // it, rays aimed exactly at the box's corners pass between its triangles.
    // The textured sphere repeats its seam and pole vertices at identical positions: as closed.
    for (bool robust : {true})
        for (int shape : {0, 1, 2}) {
            bool sphere = shape > 0;
            Scene scene;
            Mesh m = sphere ? makeSphere(glm::vec3(0.3f, -0.2f, 0.1f), 1.0f, 24, shape == 2)
                            : makeBox(glm::vec3(-1.0f), glm::vec3(1.0f));
            scene.meshes.push_back(m);
            scene.materials.push_back(Material{});
            Tracer tracer(scene, TraceWidth::W16, robust);
            std::vector<glm::vec3> targets;
            for (const glm::uvec3& t : m.triangles)
                for (int k = 0; k < 3; ++k) {
                    glm::vec3 a = m.positions[t[k]], b = m.positions[t[(k + 1) % 3]];
                    targets.push_back(a);
                    targets.push_back(0.5f * (a + b));
                }
            glm::vec3 center = sphere ? glm::vec3(0.3f, -0.2f, 0.1f) : glm::vec3(0.0f);
            std::vector<std::pair<glm::vec3, glm::vec3>> rays;
            for (const glm::vec3& target : targets)
                for (glm::vec3 from :
                     {center + glm::vec3(7.0f, 3.0f, 5.0f), center + glm::vec3(-4.0f, 6.0f, -3.0f),
                      center + glm::vec3(0.01f, -0.02f, 0.03f)}) {
                    glm::vec3 d = glm::normalize(target - from);
                    if (glm::length(from - center) > 2.0f &&
                        glm::dot(d, glm::normalize(target - center)) > -0.2f)
                        continue; // from outside, only points clearly facing the eye: a ray that only
                                  // grazes a silhouette vertex does not pass through the mesh
                    rays.push_back({from, d});
                }
            int misses = 0, packetMisses = 0;
            for (size_t k = 0; k < rays.size(); ++k) {
                auto [from, d] = rays[k];
                RayHit1 r{};
                r.orgX = from.x;
                r.orgY = from.y;
                r.orgZ = from.z;
                r.dirX = d.x;
                r.dirY = d.y;
                r.dirZ = d.z;
                r.tfar = INFINITY;
                r.mask = ~0u;
                tracer.intersect1(r);
                if (r.geomID == kInvalidId && ++misses < 5)
                    ADD_FAILURE() << "miss from " << from.x << "," << from.y << "," << from.z << " dir "
                                  << d.x << "," << d.y << "," << d.z;
            }
            for (size_t k = 0; k < rays.size(); k += kPacketSize) {
                alignas(64) RayHit16 p;
                int n = int(std::min<size_t>(kPacketSize, rays.size() - k));
                for (int i = 0; i < n; ++i)
                    storeRay(p.ray, i, rays[k + size_t(i)].first, rays[k + size_t(i)].second, 0.0f, INFINITY);
                tracer.intersect(p, n, false);
                for (int i = 0; i < n; ++i)
                    packetMisses += p.hit.geomID[i] == kInvalidId ? 1 : 0;
            }
            EXPECT_GT(rays.size(), 100u);
            const char* name = shape == 0 ? "box" : (shape == 1 ? "sphere" : "textured sphere");
            EXPECT_EQ(misses, 0) << name << (robust ? ", robust" : "");
            EXPECT_EQ(packetMisses, 0) << name << (robust ? ", robust" : "");
        }
}

namespace {

/// Irradiance at p (normal n) from a uniformly emitting polygon of radiance L (Lambert's formula):
/// E = L/2 * sum_i theta_i (n . g_i), g_i the unit normal of the plane through p, v_i, v_{i+1}.
double polygonIrradiance(glm::dvec3 p, glm::dvec3 n, const std::vector<glm::dvec3>& verts, double L) {
    double sum = 0;
    for (size_t i = 0; i < verts.size(); ++i) {
        glm::dvec3 a = glm::normalize(verts[i] - p), b = glm::normalize(verts[(i + 1) % verts.size()] - p);
        double theta = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
        sum += theta * glm::dot(n, glm::normalize(glm::cross(a, b)));
    }
    return 0.5 * L * std::abs(sum);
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

struct LambertCase {
    const char* sampler;
    int spp;
};
class LambertTest : public ::testing::TestWithParam<LambertCase> {};

TEST_P(LambertTest, RectangleLightMatchesLambertFormula) {
    Scene s = planeUnderLight(0.8f);
    Renderer r(s);
    RenderSettings rs;
    rs.sampler = GetParam().sampler;
    rs.width = rs.height = 8;
    rs.spp = GetParam().spp;
    Image img = r.render(rs);
    const Light& l = s.lights[0];
    glm::dvec3 c(l.center), eu(l.edgeU()), ev(l.edgeV());
    std::vector<glm::dvec3> verts = {c - 0.5 * eu - 0.5 * ev, c + 0.5 * eu - 0.5 * ev,
                                     c + 0.5 * eu + 0.5 * ev, c - 0.5 * eu + 0.5 * ev};
    double L = 2.0 / double(l.area());
    double worst = 0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            double expected = pixelMean(s, x, y, 8, 8, [&](glm::dvec3 p) {
                return 0.5 / M_PI * polygonIrradiance(p, {0, 1, 0}, verts, L);
            });
            double got = img.at(x, y).x;
            worst = std::max(worst, std::abs(got - expected) / expected);
        }
    EXPECT_LT(worst, 0.01) << "worst relative error " << worst;
}

// Converged means within 1% at every pixel; less stratified samplers need more samples for it.
INSTANTIATE_TEST_SUITE_P(Samplers, LambertTest,
                         ::testing::Values(LambertCase{"jittered-pixel", 1024},
                                           LambertCase{"coop-sudoku", 4096}, LambertCase{"random", 16384}));

TEST(Lighting, LightSizeZeroIsPointLight) {
    // A zero-size light is exactly a point light of the same intensity with cosine falloff:
    // E = I cos(theta_light) cos(theta_surface) / r^2, with no sampling noise at all.
    Scene s = planeUnderLight(0.0f);
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 256;
    Image img = r.render(rs);
    glm::dvec3 lp(s.lights[0].center);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            double expected = pixelMean(s, x, y, 8, 8, [&](glm::dvec3 p) {
                glm::dvec3 d = lp - p;
                double r2 = glm::dot(d, d), cosT = d.y / std::sqrt(r2);
                return 0.5 / M_PI * 2.0 * cosT * cosT / r2;
            });
            // No light noise; what is left is the 16x16 jittered pixel estimate of a smooth function.
            EXPECT_NEAR(img.at(x, y).x, expected, 2e-3 * expected);
        }
    // A tiny light converges to the point light.
    Scene tiny = planeUnderLight(1e-3f);
    Image timg = Renderer(tiny).render(rs);
    // Sample points within 5e-4 of the centre change 1/r^2 by about 1e-3 each; averaged, 5e-4.
    EXPECT_LT(rmse(img, timg), 5e-4 * meanValue(img));
}

namespace {

/// RMSE of coop-sudoku and of random at 16 spp against a 1024-spp reference with independent
/// per-pixel jittered samples, 64x64.
std::pair<double, double> coopAndRandomError(const Scene& scene) {
    Renderer r(scene);
    RenderSettings s;
    s.width = s.height = 64;
    s.spp = 1024;
    s.sampler = "jittered-pixel";
    Image ref = r.render(s);
    s.spp = 16;
    s.sampler = "coop-sudoku";
    s.tiling = "sudoku16";
    double coop = rmse(r.render(s), ref);
    s.sampler = "random";
    return {coop, rmse(r.render(s), ref)};
}

} // namespace

TEST(Sampling, CoopSudokuBeatsRandomOnSamplingScene) {
    // Section 4's claim on the soft-shadow/defocus/gloss scene at 16 spp.
    auto [coop, random] =
        coopAndRandomError(loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/sampling.json"));
    EXPECT_LT(coop, random) << "coop-sudoku " << coop << " random " << random;
    EXPECT_LT(coop, 0.8 * random);
}

TEST(Sampling, LightChoiceIsStratifiedWithTwoLights) {
    // Two lights of similar power: the light is chosen from its own sampler dimension (by power),
    // so coop-sudoku stratifies the choice too and keeps its lead over random. With a hashed choice
    // outside the sampler (the code before), the choice noise was the same for every sampler.
    // Measured: 0.54x random (one light: 0.53x); with the hashed choice 0.80x, which fails here.
    Scene scene = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/sampling.json");
    Light second = scene.lights[0];
    second.center = {-2.5f, 3.5f, 2.0f};
    second.normal = glm::normalize(glm::vec3(0.4f, -1.0f, -0.3f));
    second.intensity = {30.0f, 32.0f, 36.0f};
    scene.lights.push_back(second);
    auto [coop, random] = coopAndRandomError(scene);
    EXPECT_LT(coop, 0.6 * random) << "coop-sudoku " << coop << " random " << random;
}

TEST(Animation, SpinningSphereRendersLikeTheStillSphere) {
    // A diffuse sphere spinning 170 degrees per frame about the view's vertical, motion-blurred over
    // half a frame, looks like the still sphere: rotation is rigid under blur. (Blending the key
    // matrices squashed it, shrinking its silhouette at shutter close.)
    auto sceneText = [](float degreesPerFrame) {
        std::string keys;
        for (int f = 0; f <= 3; ++f)
            keys += std::string(f ? "," : "") + "{\"frame\": " + std::to_string(f) +
                    ", \"rotate\": [0, 1, 0, " + std::to_string(degreesPerFrame * float(f)) + "]}";
        return std::string(R"({"camera": {"position": [0, 0, 4], "target": [0, 0, 0], "fov": 40},
            "environment": {"color": [0, 0, 0]}, "animation": {"frames": 4, "shutter": 0.5},
            "materials": {"m": {"diffuse": [0.8, 0.8, 0.8]}},
            "lights": [{"center": [2, 3, 4], "normal": [-0.4, -0.6, -0.7], "size": 1, "intensity": [30, 30, 30]}],
            "objects": [{"shape": "sphere", "radius": 1, "segments": 48, "material": "m", "keyframes": [)") +
               keys + "]}]}";
    };
    auto render = [&](float degrees) {
        std::string path = ::testing::TempDir() + "spin" + std::to_string(int(degrees)) + ".json";
        std::ofstream(path) << sceneText(degrees);
        Scene scene = loadScene(path);
        scene.setFrame(1.0f);
        RenderSettings s = small(16);
        s.width = s.height = 64;
        return Renderer(scene).render(s);
    };
    Image spin = render(170.0f), still = render(0.0f);
    auto covered = [](const Image& img) {
        int n = 0;
        for (const auto& p : img.pixels)
            n += p.x + p.y + p.z > 0.0f ? 1 : 0;
        return n;
    };
    // Same silhouette to within the anti-aliased rim (a third squashed would lose ~20% of it), and
    // the same shading to within sampling noise.
    EXPECT_NEAR(double(covered(spin)), double(covered(still)), 0.01 * double(covered(still)));
    EXPECT_LT(meanAbsDiff(spin, still), 0.02 * meanValue(still));
}

TEST(Animation, RefitBetweenFramesEqualsFreshBuild) {
    // Only moving meshes are rewritten between frames; the image must equal one from a renderer
    // built at that frame from scratch.
    Scene scene = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json");
    RenderSettings s;
    s.width = s.height = 48;
    s.spp = 4;
    Renderer moving(scene);
    moving.setFrame(40.0f);
    Image refit = moving.render(s);
    Scene at40 = scene;
    at40.setFrame(40.0f);
    Image fresh = Renderer(at40).render(s);
    EXPECT_LT(rmse(refit, fresh), 1e-6 + 1e-4 * meanValue(fresh));
    // And the frame differs from frame 0 (the balls and the camera moved).
    Image first = Renderer(scene).render(s);
    EXPECT_GT(meanAbsDiff(first, fresh), 1e-3);
}

TEST(Animation, BilliardsSceneMatchesThePaper) {
    Scene scene = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json");
    EXPECT_EQ(scene.animation.frames, 200);
    // Figure 1: about 16,000 moving triangles in the balls and 280,000 static ones.
    EXPECT_NEAR(double(scene.triangleCount(true)), 16000.0, 1000.0);
    EXPECT_NEAR(double(scene.triangleCount(false)), 280000.0, 15000.0);
    auto f = scene.features();
    for (const char* want :
         {"moving_geometry", "motion_blur", "area_lights", "gloss", "dielectric", "thin_lens"})
        EXPECT_NE(std::find(f.begin(), f.end(), want), f.end()) << want;
    // The break: the cue ball moves fast at frame 0, and balls are spread later.
    Renderer r(scene);
    RenderSettings s;
    s.width = s.height = 32;
    s.spp = 1;
    for (int frame : {0, 100, 199}) {
        r.setFrame(float(frame));
        RenderStats st;
        Image img = r.render(s, &st);
        EXPECT_EQ(st.nonfiniteSamples, 0u) << frame;
        EXPECT_GT(meanValue(img), 1e-3) << frame;
    }
    // Round balls at every frame's every motion time step (a blend of key matrices squashed the
    // spinning ones): each ball's vertices stay at one distance from their centroid.
    int balls = 0;
    for (int frame = 0; frame < 40; frame += 3) {
        scene.setFrame(float(frame));
        for (const Mesh& m : scene.meshes) {
            if (!m.animated() || m.name.rfind("ball", 0) != 0) continue;
            if (frame == 0) ++balls;
            for (unsigned k = 0; k < m.timeSteps(); ++k) {
                const auto& pos = m.stepPositions(k);
                // The centre: the middle of the bounds (the vertex set is point-symmetric, and
                // textured spheres repeat their seam and pole vertices, which would bias a mean).
                glm::vec3 bl(1e9f), bh(-1e9f);
                for (const glm::vec3& p : pos)
                    bl = glm::min(bl, p), bh = glm::max(bh, p);
                glm::vec3 c = 0.5f * (bl + bh);
                float lo = 1e9f, hi = 0.0f;
                for (const glm::vec3& p : pos)
                    lo = std::min(lo, glm::length(p - c)), hi = std::max(hi, glm::length(p - c));
                ASSERT_LT(hi - lo, 1e-3f * hi) << m.name << " frame " << frame << " step " << k;
            }
        }
    }
    EXPECT_EQ(balls, 16);
}

namespace {

/// Renders a shipped scene at the reference settings: 64x64, 16 spp, the default sampler.
Image renderForReference(const std::string& name, int frame) {
    Scene scene = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/" + name + ".json");
    if (frame >= 0) scene.setFrame(float(frame));
    RenderSettings s;
    s.width = s.height = 64;
    s.spp = 16;
    return Renderer(scene).render(s);
}

} // namespace

/// A stored reference: its name (the .exr in tests/references), the scene in scenes/ and the frame.
struct ReferenceCase {
    const char* name;
    const char* scene;
    int frame;
};
class ReferenceImage : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(ReferenceImage, MatchesStoredReference) {
    // As Embree's tutorials do with --compare: a stored small render of every scene in scenes/,
    // regenerated only on purpose (DRT_UPDATE_REFERENCES=1 writes them; commit the change with the
    // reason). Tolerance: RMSE at most 1% of the reference's mean and mean |difference| at most
    // 0.2% of it: the render is deterministic, so what is left is Embree's traversal on other ISAs.
    auto [name, scene, frame] = GetParam();
    std::string path = std::string(DRT_SOURCE_DIR) + "/tests/references/" + name + ".exr";
    Image img = renderForReference(scene, frame);
    if (std::getenv("DRT_UPDATE_REFERENCES")) {
        writeImage(img, path);
        GTEST_SKIP() << "wrote " << path;
    }
    Image ref = readImage(path);
    ASSERT_EQ(ref.width, img.width);
    double mean = meanValue(ref);
    ASSERT_GT(mean, 0.0);
    EXPECT_LE(rmse(img, ref), 0.01 * mean) << name;
    EXPECT_LE(meanAbsDiff(img, ref), 0.002 * mean) << name;
}

TEST(ReferenceImages, EveryShippedSceneHasOne) {
    for (const auto& entry : std::filesystem::directory_iterator(std::string(DRT_SOURCE_DIR) + "/scenes")) {
        if (entry.path().extension() != ".json") continue;
        std::string ref =
            std::string(DRT_SOURCE_DIR) + "/tests/references/" + entry.path().stem().string() + ".exr";
        EXPECT_TRUE(std::filesystem::exists(ref)) << entry.path() << " has no reference image";
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ReferenceImage,
                         ::testing::Values(ReferenceCase{"cornell", "cornell", -1},
                                           ReferenceCase{"sampling", "sampling", -1},
                                           ReferenceCase{"checker", "checker", -1},
                                           ReferenceCase{"engine", "engine", -1},
                                           ReferenceCase{"billiards", "billiards", 20},
                                           // The frame where the ashtray's smoke is in view.
                                           ReferenceCase{"billiards_smoke", "billiards", 0},
                                           ReferenceCase{"outdoor", "outdoor", -1}),
                         [](const auto& param) { return std::string(param.param.name); });

TEST(Robustness, OffsetIsAFewUlpsAtAnyScale) {
    for (float scale : {1e-3f, 1.0f, 5.0f, 1e3f, 1e5f, 1e7f}) {
        glm::vec3 p(scale, -0.5f * scale, 0.25f * scale), n(0.0f, 1.0f, 0.0f);
        glm::vec3 q = offsetRayOrigin(p, n);
        float ulp = std::nextafter(scale, INFINITY) - scale;
        float moved = q.y - p.y;
        EXPECT_GE(moved, 4.0f * ulp) << scale;          // clear of the surface's rounding
        EXPECT_LE(moved, 16.0f * ulp + 2e-6f) << scale; // but no more than a few ulps
        EXPECT_EQ(q.x, p.x);
    }
}

namespace {

/// A pinhole view straight down -z at an emitting backdrop (radiance 2) behind a homogeneous slab
/// z in [-0.5, 0.5] of extinction sigma, no lights: every pixel is 2 exp(-sigma * path).
Scene slabScene(float sigma, VolumeType type = VolumeType::Homogeneous) {
    Scene s;
    Material backdrop;
    backdrop.diffuse = glm::vec3(0.0f);
    backdrop.emission = glm::vec3(2.0f);
    s.materials.push_back(backdrop);
    s.meshes.push_back(makeQuad({-50, -50, -10}, {50, -50, -10}, {50, 50, -10}, {-50, 50, -10}));
    VolumeDesc v;
    v.type = type;
    v.boxMin = {-20.0f, -20.0f, -0.5f};
    v.boxMax = {20.0f, 20.0f, 0.5f};
    v.sigmaT = sigma;
    v.albedo = glm::vec3(0.7f);
    s.volumes.push_back(v);
    s.camera.position = {0.0f, 0.0f, 10.0f};
    s.camera.target = {0.0f, 0.0f, 0.0f};
    s.camera.fovY = 10.0f;
    s.camera.focusDistance = 10.0f;
    s.camera.shutterClose = 0.0f;
    return s;
}

} // namespace

TEST(Volumes, HomogeneousSlabInFrontOfABackdropIsBeerLambert) {
    Scene s = slabScene(0.8f);
    Renderer r(s);
    RenderSettings rs = small(16);
    rs.width = rs.height = 16;
    Camera cam(s.camera, rs.width, rs.height);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        RenderStats st;
        Image img = r.render(rs, &st);
        EXPECT_GT(st.volumeRays, 0u);
        for (int y = 0; y < rs.height; ++y)
            for (int x = 0; x < rs.width; ++x) {
                glm::vec3 o, d;
                float t;
                cam.generatePinholeRay({float(x) + 0.5f, float(y) + 0.5f}, 0.0f, o, d, t);
                double expected = 2.0 * std::exp(-0.8 * 1.0 / std::abs(double(d.z)));
                EXPECT_NEAR(img.at(x, y).x, expected, 1e-3 * expected) << x << "," << y;
            }
    }
}

TEST(Volumes, ZeroDensityRendersBitIdenticalToNoVolume) {
    // Cornell with a zero-extinction medium filling it, against Cornell without: the same bits.
    Scene base = loadScene(kCornell);
    glm::vec3 lo, hi;
    base.bounds(lo, hi);
    Scene withVolume = base;
    VolumeDesc v;
    v.type = VolumeType::Smoke;
    v.boxMin = lo;
    v.boxMax = hi;
    v.sigmaT = 0.0f;
    withVolume.volumes.push_back(v);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        RenderSettings rs = small(4);
        rs.mode = mode;
        Image a = Renderer(base).render(rs), b = Renderer(withVolume).render(rs);
        EXPECT_EQ(maxAbsDiff(a, b), 0.0);
    }
}

TEST(Volumes, PacketMarchMatchesAFinePerRayMarch) {
    // Smoke lit by a light above, with geometry in it: one volume ray per packet against every
    // ray marching itself with steps 8 times finer.
    Scene s = loadScene(kCornell);
    glm::vec3 lo, hi;
    s.bounds(lo, hi);
    VolumeDesc v;
    v.type = VolumeType::Smoke;
    v.boxMin = lo + 0.1f * (hi - lo);
    v.boxMax = hi - 0.1f * (hi - lo);
    v.sigmaT = 6.0f / glm::length(hi - lo);
    v.albedo = glm::vec3(0.9f);
    s.volumes.push_back(v);
    Renderer r(s);
    RenderSettings rs = small(16);
    rs.mode = RenderMode::Packet;
    RenderStats ps;
    Image packet = r.render(rs, &ps);
    rs.mode = RenderMode::Naive;
    rs.volumeStepScale = 0.125f;
    RenderStats ns;
    Image reference = r.render(rs, &ns);
    Image none;
    {
        RenderSettings off = small(16);
        off.volumes = false;
        none = r.render(off);
    }
    double mean = meanValue(reference);
    // The medium changes the image by more than 5% (7.3% measured); the packet march differs from the
    // fine per-ray march by less than 5% of that change (0.5% measured).
    EXPECT_GT(meanAbsDiff(reference, none), 0.05 * mean) << "the medium must show";
    EXPECT_LT(meanAbsDiff(packet, reference), 0.05 * meanAbsDiff(reference, none))
        << "packet vs fine per-ray march";
    // One volume ray per primary packet (per ray in naive mode) whose ray meets the medium's box.
    EXPECT_LE(ps.volumeRays, ps.packets[0]);
    EXPECT_GT(ps.volumeRays, ps.packets[0] / 2);
    EXPECT_LE(ns.volumeRays, ns.rays[0]);
    EXPECT_GT(ns.volumeRays, ns.rays[0] / 2);
    std::printf(
        "packet vs fine per-ray march: mean |diff| %.4f%% of the mean; medium changes the image by %.2f%%\n",
        100.0 * meanAbsDiff(packet, reference) / mean, 100.0 * meanAbsDiff(reference, none) / mean);
    EXPECT_TRUE(allFinite(packet));
}

TEST(Volumes, StillCameraAndStillTimeGiveIdenticalFrames) {
    Scene s = slabScene(0.5f, VolumeType::Smoke);
    s.volumes[0].noise = 0.5f;
    s.lights.push_back(Light{});
    s.lights[0].type = LightType::Point;
    s.lights[0].center = {0.0f, 5.0f, 0.0f};
    s.lights[0].intensity = glm::vec3(20.0f);
    s.animation.frames = 10;
    Renderer r(s);
    RenderSettings rs = small(4);
    r.setFrame(3.0f);
    Image a = r.render(rs);
    Image b = r.render(rs);
    EXPECT_EQ(maxAbsDiff(a, b), 0.0);
    r.setFrame(6.0f);
    Image c = r.render(rs);
    EXPECT_GT(maxAbsDiff(a, c), 0.0) << "the smoke drifts between frames";
    r.setFrame(3.0f);
    EXPECT_EQ(maxAbsDiff(a, r.render(rs)), 0.0);
}

TEST(Volumes, SunAtAndBelowTheHorizonGivesNoNan) {
    for (float sunY : {0.5f, 0.0f, -0.2f}) {
        Scene s = loadScene(kCornell);
        s.hasSky = true;
        s.sky.sunDirection = glm::vec3(0.7f, sunY, 0.3f);
        applySky(s);
        RenderStats st;
        Image img = Renderer(s).render(small(4), &st);
        EXPECT_TRUE(allFinite(img));
        EXPECT_EQ(st.nonfiniteSamples, 0u);
    }
}

TEST(Render, SampleRangesAccumulateToTheFullRender) {
    // Progressive rendering (the viewer): samples [4k, 4k + 4) of a 16-spp sampler, four passes
    // averaged, equal the 16-spp render up to float summation order (packet and naive).
    Scene s = loadScene(kCornell);
    Renderer r(s);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        RenderSettings rs = small(16);
        rs.mode = mode;
        Image full = r.render(rs);
        Image acc(rs.width, rs.height);
        for (int k = 0; k < 4; ++k) {
            rs.firstSample = 4 * k;
            rs.sampleCount = 4;
            Image pass = r.render(rs);
            for (size_t i = 0; i < acc.pixels.size(); ++i)
                acc.pixels[i] += 0.25f * pass.pixels[i];
        }
        EXPECT_LT(maxAbsDiff(full, acc), 1e-5 * (1.0 + meanValue(full) * 10.0));
        rs.firstSample = 12;
        rs.sampleCount = 8; // past spp
        EXPECT_THROW(r.render(rs), Error);
    }
}

TEST(Render, AccumulatedPassesEqualTheirImagesAddedUp) {
    // renderInto adds each pass into the sum and writes the mean on the render threads: bit for bit
    // what adding up render()'s images does (the viewer's passes), and it checks its images.
    Renderer r(loadScene(kCornell));
    RenderSettings rs = small(8);
    rs.sampleCount = 2;
    Image sum(rs.width, rs.height), mean(rs.width, rs.height), refSum(rs.width, rs.height),
        refMean(rs.width, rs.height);
    for (int k = 0; k < 4; ++k) {
        rs.firstSample = 2 * k;
        float w = 2.0f, scale = 1.0f / float(2 * (k + 1));
        r.renderInto(rs, Accumulation{&sum, &mean, w, scale});
        Image pass = r.render(rs);
        for (size_t i = 0; i < pass.pixels.size(); ++i) {
            refSum.pixels[i] += pass.pixels[i] * w;
            refMean.pixels[i] = refSum.pixels[i] * scale;
        }
        ASSERT_EQ(maxAbsDiff(mean, refMean), 0.0) << "pass " << k;
    }
    EXPECT_GT(meanValue(mean), 0.0);
    // With a display image: the same mean, and its RGBA8 bytes exactly toRgba8's of that mean.
    Progressive prog(small(8), 2, 8);
    Image progMean;
    std::vector<unsigned char> rgba, want;
    Display d{1.5f, ToneMap::Filmic};
    ASSERT_TRUE(prog.pass(r, progMean, rgba, d));
    ASSERT_TRUE(prog.pass(r, progMean, rgba, d));
    toRgba8(progMean, d, want);
    ASSERT_EQ(rgba.size(), want.size());
    EXPECT_TRUE(rgba == want);
    RenderSettings four = small(8);
    four.sampleCount = 4; // the two passes' samples in one render: equal up to float round-off
    Image ref = r.render(four);
    EXPECT_LE(maxAbsDiff(progMean, ref), 1e-5 * (1.0 + maxAbsDiff(ref, Image(ref.width, ref.height))));
    size_t nonBlack = 0;
    for (size_t i = 0; i < rgba.size(); i += 4)
        nonBlack += rgba[i] | rgba[i + 1] | rgba[i + 2] ? 1 : 0;
    EXPECT_GT(nonBlack, rgba.size() / 8); // an image, not a cleared buffer
    Image small1(rs.width - 1, rs.height);
    EXPECT_THROW(r.renderInto(rs, Accumulation{&small1, &mean, 1.0f, 1.0f}), Error);
    rs.tileStride = 2;
    EXPECT_THROW(r.renderInto(rs, Accumulation{&sum, &mean, 1.0f, 1.0f}), Error);
}

TEST(Instrumented, SameImageAsEmbreeTrianglesAndCountsTests) {
    // Meshes as user geometry with the project's own ray-triangle test: the same hits (so the same
    // image up to round-off at edges), and triangle-test counts per ray type, equal across thread counts.
    Scene s = loadScene(kCornell);
    Renderer normal(s), counted(s, TraceWidth::Auto, true);
    RenderSettings rs = small(4);
    RenderStats a, b;
    Image x = normal.render(rs, &a), y = counted.render(rs, &b);
    double mean = meanValue(x);
    EXPECT_LT(meanAbsDiff(x, y), 1e-3 * mean);
    EXPECT_LE(fractionDiffering(x, y, 0.01, 1e-3 * mean), 2e-3);
    for (int t = 0; t < 3; ++t) {
        EXPECT_EQ(a.triangleTests[size_t(t)], 0u);
        EXPECT_GT(b.triangleTests[size_t(t)], b.rays[size_t(t)]) << t; // at least one test per ray
    }
    rs.threads = 1;
    RenderStats c;
    counted.render(rs, &c);
    EXPECT_EQ(c.triangleTests, b.triangleTests);
    // Moving geometry too: a frame of billiards (motion-blurred balls).
    Scene bill = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json");
    bill.setFrame(20.0f);
    Image p = Renderer(bill).render(rs), q = Renderer(bill, TraceWidth::Auto, true).render(rs);
    EXPECT_LT(meanAbsDiff(p, q), 2e-3 * meanValue(p));
}

TEST(Render, AovsGiveDepthAndNormalOfTheCameraRays) {
    // The plane y = 0 seen from 30 above: the depth AOV is the box-filtered hit distance, the normal
    // AOV the plane's +y; the image itself is unchanged by asking for them.
    Scene s = planeUnderLight(0.5f);
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 16;
    Aovs aovs;
    Image with = r.render(rs, nullptr, &aovs), without = r.render(rs);
    EXPECT_EQ(maxAbsDiff(with, without), 0.0);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            double expected = pixelMean(
                s, x, y, 8, 8, [&](glm::dvec3 p) { return glm::length(p - glm::dvec3(s.camera.position)); });
            EXPECT_NEAR(aovs.depth.at(x, y).x, expected, 2e-3 * expected);
            EXPECT_NEAR(aovs.normal.at(x, y).y, 1.0f, 1e-5f);
        }
    rs.mode = RenderMode::Naive;
    Aovs naive;
    r.render(rs, nullptr, &naive);
    EXPECT_LT(maxAbsDiff(naive.depth, aovs.depth), 1e-4);
}

TEST(Instrumented, FindsTheSameHitsAsEmbreeTriangles) {
    // Rays from the billiards camera in random directions and at random times (moving balls), one
    // at a time and as packets, through Embree's triangles and through the instrumented user
    // geometry: the same triangle, distance, barycentrics and normal side for all but edge-grazing
    // rays (at most 0.1%).
    Scene s = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json");
    s.setFrame(20.0f);
    Tracer normal(s, TraceWidth::W16), counted(s, TraceWidth::W16, true, true);
    std::unique_ptr<Sampler> rng = makeSampler("random", 1, "sudoku16");
    const int n = 4096;
    int same = 0, hits = 0, packetSame = 0;
    for (int k = 0; k < n; k += kPacketSize) {
        alignas(64) RayHit16 a, b;
        for (int i = 0; i < kPacketSize; ++i) {
            glm::vec2 u = rng->get2D({{k + i, 0}, 0, 0}, Dim::Pixel),
                      w = rng->get2D({{k + i, 1}, 0, 0}, Dim::Lens);
            // A uniform direction on the sphere (z = 1 - 2u, azimuth 2 pi v).
            float z = 1.0f - 2.0f * u.x, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2.0f * kPi * u.y;
            glm::vec3 d(r * std::cos(phi), r * std::sin(phi), z);
            glm::vec3 o = s.camera.position + glm::vec3(w.x - 0.5f, 0.0f, w.y - 0.5f);
            float time = rng->get1D({{k + i, 2}, 0, 0}, Dim::Time);
            storeRay(a.ray, i, o, d, time, INFINITY);
            storeRay(b.ray, i, o, d, time, INFINITY);
            RayHit1 r1{}, r2{};
            for (RayHit1* hitRay : {&r1, &r2}) {
                hitRay->orgX = o.x;
                hitRay->orgY = o.y;
                hitRay->orgZ = o.z;
                hitRay->dirX = d.x;
                hitRay->dirY = d.y;
                hitRay->dirZ = d.z;
                hitRay->tfar = INFINITY;
                hitRay->time = time;
                hitRay->mask = ~0u;
            }
            normal.intersect1(r1);
            counted.intersect1(r2);
            hits += r1.geomID != kInvalidId;
            same +=
                r1.geomID == r2.geomID && r1.primID == r2.primID &&
                (r1.geomID == kInvalidId || (std::abs(r1.tfar - r2.tfar) <= 1e-4f * r1.tfar &&
                                             std::abs(r1.u - r2.u) < 1e-3f && std::abs(r1.v - r2.v) < 1e-3f &&
                                             r1.ngX * r2.ngX + r1.ngY * r2.ngY + r1.ngZ * r2.ngZ > 0.0f));
        }
        normal.intersect(a, kPacketSize, false);
        counted.intersect(b, kPacketSize, false);
        for (int i = 0; i < kPacketSize; ++i)
            packetSame += a.hit.geomID[i] == b.hit.geomID[i] && a.hit.primID[i] == b.hit.primID[i];
    }
    EXPECT_GT(hits, n / 2);
    EXPECT_GE(same, n - n / 1000) << "single rays";
    EXPECT_GE(packetSame, n - n / 1000) << "packets";
}

TEST(Shading, MaterialRecordsMarkWhatNeedsTheLaneByLanePath) {
    // shadePacket's per-material records: a plain glossy metal keeps its parameters; emission, glass
    // and a texture make a record special; glass and the trailing miss record carry zeros.
    std::vector<Material> m(4);
    m[0].diffuse = glm::vec3(0.2f), m[0].specular = glm::vec3(0.1f), m[0].reflect = glm::vec3(0.6f),
    m[0].glossExponent = 50.0f;
    m[1].emission = glm::vec3(3.0f);
    m[2].dielectric = true, m[2].reflect = glm::vec3(0.04f);
    m[3].diffuse = glm::vec3(0.5f), m[3].baseColorTexture.image = 0;
    ASSERT_TRUE(m[3].textured());
    std::vector<ShadeMaterial> r = shadeMaterials(m);
    ASSERT_EQ(r.size(), 5u);
    EXPECT_EQ(r[0].surface, 1);
    EXPECT_EQ(r[0].special, 0);
    EXPECT_EQ(r[0].kd[1], 0.2f);
    EXPECT_EQ(r[0].ks[2], 0.1f);
    EXPECT_EQ(r[0].rf[0], 0.6f);
    EXPECT_EQ(r[0].glossN, 50.0f);
    EXPECT_EQ(r[0].lit + r[0].reflects + r[0].glossy, 3);
    EXPECT_EQ(r[1].special, 1);
    EXPECT_EQ(r[1].surface, 1);
    EXPECT_EQ(r[2].special, 1);
    EXPECT_EQ(r[2].surface, 2);
    EXPECT_EQ(r[2].rf[0], 0.0f);
    EXPECT_EQ(r[2].lit + r[2].reflects + r[2].glossy, 0);
    EXPECT_EQ(r[3].special, 1);
    EXPECT_EQ(r[3].kd[0], 0.5f); // the untextured value; the lane path multiplies the texture in
    EXPECT_EQ(r[4].surface, 0);
    EXPECT_EQ(r[4].special, 0);
    EXPECT_EQ(r[4].phongN, 1.0f);
    EXPECT_EQ(r[4].kd[0] + r[4].ks[0] + r[4].rf[0] + r[4].glossN, 0.0f);
}

TEST(Shading, MaterialLanesHoldTheRecordsWordByWordAndGiveTheSamePackets) {
    // Up to 32 records word by word; more than 32: none (the packet path copies lane by lane then).
    std::vector<Material> many(40);
    for (size_t i = 0; i < many.size(); ++i)
        many[i].diffuse = glm::vec3(0.01f * float(i)), many[i].phongExponent = float(i);
    EXPECT_EQ(ShadeMaterialLanes(shadeMaterials(many)).count, 0);
    many.resize(31); // 31 and the miss record: 32
    std::vector<ShadeMaterial> records = shadeMaterials(many);
    ShadeMaterialLanes table(records);
    ASSERT_EQ(table.count, 32);
    for (size_t r = 0; r < records.size(); ++r) {
        uint32_t w[16];
        std::memcpy(w, &records[r], sizeof(w));
        for (int k = 0; k < 16; ++k)
            EXPECT_EQ(table.word[k][r], w[k]) << r << " " << k;
    }
    // A packet whose lanes hit quads of four materials (glossy metal, plain, glass, and misses):
    // shadePacket with the table gives the copy path's results, lane for lane and bit for bit.
    Scene scene;
    scene.materials.resize(3);
    scene.materials[0].diffuse = glm::vec3(0.2f), scene.materials[0].specular = glm::vec3(0.3f);
    scene.materials[0].phongExponent = 40.0f, scene.materials[0].reflect = glm::vec3(0.5f);
    scene.materials[0].glossExponent = 60.0f;
    scene.materials[1].diffuse = glm::vec3(0.6f, 0.5f, 0.4f);
    scene.materials[2].dielectric = true;
    for (uint32_t m = 0; m < 3; ++m) {
        scene.meshes.push_back(makeQuad({-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}));
        scene.meshes.back().material = m;
    }
    Light light;
    light.center = {0.0f, 3.0f, 0.0f};
    scene.lights = {light};
    std::unique_ptr<Sampler> sampler = makeSampler("coop-sudoku", 16, "sudoku16");
    ShadingSettings settings;
    LightSelection lights(scene);
    std::vector<ShadeMaterial> sceneRecords = shadeMaterials(scene.materials);
    ShadeMaterialLanes sceneTable(sceneRecords);
    ShadingContext copied{scene, *sampler, settings, lights, 0.0f, sceneRecords.data()};
    ShadingContext permuted{scene, *sampler, settings, lights, 0.0f, sceneRecords.data(), &sceneTable};
    int children = 0, shadows = 0;
    for (int base = 0; base < 512; base += kPacketSize) {
        alignas(64) RayHit16 rh{};
        PathState st[kPacketSize];
        for (int i = 0; i < kPacketSize; ++i) {
            int k = base + i;
            setPlaneLane(rh, i, glm::normalize(glm::vec3(0.2f * std::sin(0.3f * float(k)), -1.0f, 0.1f)),
                         k % 4 == 3 ? kInvalidId : uint32_t(k % 4));
            st[i] = PathState::start(SampleKey{{k % 16, k / 16}, uint32_t(i), 0});
        }
        alignas(64) PacketShade p, q;
        shadePacket(permuted, rh, st, kPacketSize, p);
        shadePacket(copied, rh, st, kPacketSize, q);
        for (int i = 0; i < kPacketSize; ++i) {
            EXPECT_EQ(p.r[i], q.r[i]);
            EXPECT_EQ(p.g[i], q.g[i]);
            EXPECT_EQ(p.b[i], q.b[i]);
            ASSERT_EQ(p.child[i], q.child[i]);
            shadows += expectSameShadowRay(p, q, i);
            if (p.child[i]) {
                ++children;
                EXPECT_EQ(p.childType[i], q.childType[i]);
                EXPECT_EQ(p.cdx[i], q.cdx[i]);
                EXPECT_EQ(p.cdy[i], q.cdy[i]);
                EXPECT_EQ(p.cdz[i], q.cdz[i]);
                EXPECT_EQ(p.childState[i].weight, q.childState[i].weight);
            }
        }
    }
    EXPECT_GT(shadows, 150);
    EXPECT_GT(children, 150);
}
