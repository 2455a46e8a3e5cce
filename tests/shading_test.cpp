// Shading tests: the packet shade stage against its paths and the naive twin, energy, roulette.
#include "render_helpers.h"
#include "renderer/integrator/packet/simd.h"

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
        RayHit1 r = rayOntoPlane(dir); // from -dir: the hit at t = 1 is the origin
        r.orgX = -dir.x;
        r.orgY = -dir.y;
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
    // The lights' columns; with two, three and 20 lights (permuted) and 40 (gathered), the lanes choosing
    // among them, the packet path through the columns gives what it gives without them (selects or
    // per-lane reads), lane for lane and bit for bit. The columns are read by AVX-512 only.
    if (!simd::kPermutes) GTEST_SKIP() << "the light columns are read with AVX-512 only";
    for (int count : {2, 3, 20, 40}) {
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
        ASSERT_EQ(tabled.stride, size_t(count + 15) / 16 * 16);
        for (int l = 0; l < count; ++l) {
            float w[LightSelection::kEntryWords];
            std::memcpy(w, &tabled.lights[size_t(l)], sizeof(w));
            for (int k = 0; k < LightSelection::kEntryWords; ++k)
                EXPECT_EQ(tabled.column(k)[l], w[k]);
        }
        untabled.columns.clear();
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
        // Every light sampled with few lights; with many, most of them (the dimmest are rarely chosen).
        int sampled = int(std::count_if(perLight.begin(), perLight.end(), [](int c) { return c > 0; }));
        for (int l = 0; l < count && count <= 3; ++l)
            EXPECT_GT(perLight[size_t(l)], 20) << count << " lights, light " << l;
        EXPECT_GE(sampled, count <= 3 ? count : count / 2) << count << " lights";
    }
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
            rh.hit.instID[i] = kInvalidId;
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

namespace {

/// shadePacket with the material columns against the per-lane copy, on quads of three materials
/// (and `extra` more that no mesh uses), bit for bit.
void expectColumnsGiveTheCopiedLanes(int extra) {
    Scene scene;
    scene.materials.resize(3 + size_t(extra));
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

} // namespace

TEST(Shading, MaterialLanesHoldTheRecordsWordByWordAndGiveTheSamePackets) {
    // Every record word by word, each column at least 32 words (the two-register permute's reach).
    for (size_t count : {31u, 40u}) {
        std::vector<Material> many(count);
        for (size_t i = 0; i < many.size(); ++i)
            many[i].diffuse = glm::vec3(0.01f * float(i)), many[i].phongExponent = float(i);
        std::vector<ShadeMaterial> records = shadeMaterials(many); // and the miss record
        ShadeMaterialLanes table(records);
        ASSERT_EQ(table.count, int(count + 1));
        ASSERT_EQ(table.stride, count + 1 <= 32 ? 32u : 48u);
        for (size_t r = 0; r < records.size(); ++r) {
            uint32_t w[16];
            std::memcpy(w, &records[r], sizeof(w));
            for (int k = 0; k < 16; ++k)
                EXPECT_EQ(table.column(k)[r], w[k]) << r << " " << k;
        }
    }
    if (!simd::kPermutes) GTEST_SKIP() << "the material columns are read with AVX-512 only";
    // With 3 materials (permuted) and with 37 unused ones more (gathered): a packet whose lanes hit
    // quads of four materials (glossy metal, plain, glass, and misses) gives with the columns the copy
    // path's results, lane for lane and bit for bit.
    for (int extra : {0, 37})
        expectColumnsGiveTheCopiedLanes(extra);
}
