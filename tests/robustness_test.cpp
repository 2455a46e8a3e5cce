// Robustness tests: far from the origin, shared edges and vertices, origin offsets.
#include "render_helpers.h"
#include "renderer/kernels/dielectric.h"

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
    // Traced by the renderer's own tracer, so the test holds the renderer's choice of mode.
    for (int shape : {0, 1, 2}) {
        bool sphere = shape > 0;
        Scene scene;
        Mesh m = sphere ? makeSphere(glm::vec3(0.3f, -0.2f, 0.1f), 1.0f, 24, shape == 2)
                        : makeBox(glm::vec3(-1.0f), glm::vec3(1.0f));
        scene.meshes.push_back(m);
        scene.materials.push_back(Material{});
        Renderer renderer(scene, TraceWidth::W16);
        const Tracer& tracer = renderer.tracer();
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
                if (glm::length(from - center) > 2.0f && glm::dot(d, glm::normalize(target - center)) > -0.2f)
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
                ADD_FAILURE() << "miss from " << from.x << "," << from.y << "," << from.z << " dir " << d.x
                              << "," << d.y << "," << d.z;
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
        EXPECT_EQ(misses, 0) << name;
        EXPECT_EQ(packetMisses, 0) << name;
    }
}

TEST(Robustness, PartPacketsIgnoreTheirEmptyLanes) {
    // A packet of n < 16 rays leaves its other lanes as they were: stale rays, or garbage. Every query
    // width gives the active lanes the single-ray answers and traces nothing else. (Where Embree
    // emulates 16-wide queries, on hosts without AVX-512, it traces every lane with tnear <= tfar
    // whatever the valid mask says, and Debian's Embree asserts that such a lane's ray is finite.)
    // Meshes in the top level and in instances (the engine's), rays from a circle around a box.
    std::string text = R"({"materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
      "objects": [{"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "m"},
                  {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "m",
                   "instances": [{"translate": [0, 2, 0]}, {"translate": [0, -2, 0]}]}]})";
    Scene scene = loadScene(writeText("part_packets.json", text));
    for (TraceWidth w : {TraceWidth::W16, TraceWidth::W8x2, TraceWidth::Adaptive, TraceWidth::Coherent}) {
        Tracer tracer(scene, w);
        int hits = 0, rays = 0;
        for (int n = 1; n < kPacketSize; ++n) {
            alignas(64) RayHit16 p;
            alignas(64) Ray16 shadow;
            for (int i = 0; i < kPacketSize; ++i) {
                // Rays from a circle around the box towards points spread over it; half of them miss.
                float a = 0.4f * float(i);
                glm::vec3 from(5.0f * std::cos(a), 0.5f, 5.0f * std::sin(a)),
                    to(0.3f * float(i % 5) - 0.6f, 0.0f, 0.0f);
                glm::vec3 d = glm::normalize(to - from + glm::vec3(0.0f, 4.5f * float(i % 3 - 1), 0.0f));
                storeRay(p.ray, i, from, d, 0.0f, INFINITY);
                storeRay(shadow, i, from, d, 0.0f, 10.0f);
                if (i >= n) // (the lanes past n: a valid interval, NaN and huge coordinates)
                    for (Ray16* r : {&p.ray, &shadow}) {
                        r->orgX[i] = r->dirY[i] = std::nanf("");
                        r->orgZ[i] = 1.3e36f;
                    }
            }
            tracer.intersect(p, n, false);
            tracer.occluded(shadow, n, false);
            for (int i = 0; i < n; ++i) {
                RayHit1 one{};
                one.orgX = shadow.orgX[i], one.orgY = shadow.orgY[i], one.orgZ = shadow.orgZ[i];
                one.dirX = shadow.dirX[i], one.dirY = shadow.dirY[i], one.dirZ = shadow.dirZ[i];
                one.tfar = INFINITY;
                one.mask = ~0u;
                RayHit1 blocked = one;
                blocked.tfar = 10.0f;
                tracer.intersect1(one);
                EXPECT_EQ(p.hit.geomID[i], one.geomID) << Tracer::widthName(w) << " n " << n << " lane " << i;
                EXPECT_EQ(p.ray.tfar[i], one.tfar) << Tracer::widthName(w) << " n " << n << " lane " << i;
                EXPECT_EQ(shadow.tfar[i] == -INFINITY, tracer.occluded1(blocked)) << Tracer::widthName(w);
                hits += one.geomID != kInvalidId;
                ++rays;
            }
        }
        EXPECT_GT(hits, rays / 4); // (both hits and misses are tested)
        EXPECT_LT(hits, 3 * rays / 4);
    }
}

TEST(Robustness, OffsetIsAFewUlpsAtAnyScale) {
    auto ulp = [](float x) { return std::nextafter(std::abs(x), INFINITY) - std::abs(x); };
    for (float scale : {1e-5f, 1e-3f, 1.0f, 5.0f, 1e3f, 1e6f, 1e7f}) {
        // Along y, the offset is a few ulps of the point's y (or of the ray's reach, if larger),
        // whatever its other coordinates: a floor far from the origin keeps its height's precision.
        glm::vec3 p(1e3f * scale, -0.5f * scale, 0.25f * scale), n(0.0f, 1.0f, 0.0f);
        for (float reach : {0.0f, 0.1f * scale, 30.0f * scale}) {
            glm::vec3 q = offsetRayOrigin(p, n, reach);
            float e = ulp(std::max(std::abs(p.y), reach));
            float moved = q.y - p.y;
            EXPECT_GE(moved, 2.0f * e) << scale << " " << reach; // clear of the rounding
            EXPECT_LE(moved, 8.0f * e) << scale << " " << reach; // but no more than a few ulps
            EXPECT_EQ(q.x, p.x);
            EXPECT_EQ(q.z, p.z);
        }
        // A tilted normal takes each coordinate's error along it (|n| weighted).
        glm::vec3 t = glm::normalize(glm::vec3(1.0f, 1.0f, 0.0f));
        float off = originOffset(p, t, 0.0f);
        EXPECT_GE(off, 2.0f * (t.x * ulp(p.x) + t.y * ulp(p.y))) << scale;
        EXPECT_LE(off, 8.0f * (t.x * ulp(p.x) + t.y * ulp(p.y))) << scale;
    }
    // At 1e-5 scale the offset is far below the scene's size (a fixed 1e-6 was 10% of a box).
    EXPECT_LT(originOffset({1e-5f, 3e-6f, 2e-5f}, {0, 1, 0}, 1e-4f), 1e-10f);
}

TEST(Robustness, DielectricChoiceFollowsFresnel) {
    // The reflect/refract choice is made with probability R (Fresnel), so each choice has weight 1:
    // glass of index 1 (R = 0) always refracts, straight on, and its weight stays the path's (with the
    // paper's constant probability 1/4 it reflected a quarter of the paths with weight 0 and sent the
    // rest on with 4/3: 12.6% more noise through an invisible slab at 64 spp).
    glm::vec3 n(0.0f, 0.0f, 1.0f), w(0.3f, 0.5f, 0.7f);
    for (float cosI : {1.0f, 0.7f, 0.2f, 0.02f}) {
        glm::vec3 d(std::sqrt(1.0f - cosI * cosI), 0.0f, -cosI);
        for (float split : {1e-6f, 0.1f, 0.3f, 0.6f, 0.99f}) { // (R is 0 to rounding, below 1e-8)
            DielectricSplit s = dielectricSplit(w, d, 1.0f, n, true, 1.0f, glm::vec3(0.0f), split);
            EXPECT_FALSE(s.reflect) << cosI << " " << split;
            EXPECT_EQ(s.weight, w);
            EXPECT_NEAR(glm::length(s.dir - d), 0.0f, 1e-6f);
        }
    }
    // Glass of index 1.5: reflection with probability R and weight 1, so the fraction of splits in
    // [0, 1) that reflect is R itself; total internal reflection from inside always reflects.
    for (float cosI : {1.0f, 0.5f, 0.1f}) {
        glm::vec3 d(std::sqrt(1.0f - cosI * cosI), 0.0f, -cosI);
        glm::vec3 t;
        ASSERT_TRUE(refractDirection(d, n, 1.0f / 1.5f, t));
        float R = fresnelDielectric(cosI, -t.z, 1.0f / 1.5f);
        int reflected = 0;
        const int steps = 10000;
        for (int k = 0; k < steps; ++k) {
            DielectricSplit s =
                dielectricSplit(w, d, 1.0f, n, true, 1.5f, glm::vec3(0.0f), (k + 0.5f) / steps);
            reflected += s.reflect;
            EXPECT_EQ(s.weight, w);
        }
        EXPECT_NEAR(double(reflected) / steps, R, 1.0 / steps) << cosI;
    }
    glm::vec3 grazing(0.9f, 0.0f, -std::sqrt(1.0f - 0.81f));
    DielectricSplit tir = dielectricSplit(w, grazing, 0.0f, n, false, 1.5f, glm::vec3(0.0f), 0.99f);
    EXPECT_TRUE(tir.reflect);
    EXPECT_EQ(tir.weight, w);
}
