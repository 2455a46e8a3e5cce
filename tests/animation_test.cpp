// Animation tests: motion blur, refits, the billiards path; instrumented traversal.
#include "render_helpers.h"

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
    // The balls are moving instances of their own spheres (rigid motion by keys).
    size_t moving = 0;
    for (const Instance& in : scene.instances)
        for (uint32_t mi : scene.prototypes[in.prototype].meshes)
            moving += in.moving() ? scene.meshes[mi].triangles.size() : 0;
    EXPECT_NEAR(double(moving), 16000.0, 1000.0);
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
    // Round balls at every frame's every time of the shutter (a blend of key matrices squashed the
    // spinning ones): each pose is a rotation (and uniform scale) of the ball about its centre.
    int balls = 0;
    for (int frame = 0; frame < 40; frame += 3) {
        scene.setFrame(float(frame));
        for (const Instance& in : scene.instances) {
            if (!in.moving() || scene.prototypes[in.prototype].name.rfind("ball", 0) != 0) continue;
            if (frame == 0) ++balls;
            for (int k = 0; k <= 16; ++k) {
                glm::mat3 l(in.worldAt(float(k) / 16.0f));
                glm::mat3 g = glm::transpose(l) * l; // (a rigid turn and uniform scale: s^2 times identity)
                for (int a = 0; a < 3; ++a)
                    for (int b = 0; b < 3; ++b)
                        ASSERT_NEAR(g[a][b], a == b ? g[0][0] : 0.0f, 1e-5f * g[0][0])
                            << scene.prototypes[in.prototype].name << " frame " << frame << " time " << k;
            }
        }
    }
    EXPECT_EQ(balls, 16);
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
