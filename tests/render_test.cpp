// Render tests: packet vs naive, thread independence, sample ranges, AOVs, lens limits, sampling.
#include "render_helpers.h"
#include <filesystem>

TEST(Render, PacketEqualsNaiveOnCornell) {
    Renderer r(loadScene(kCornell));
    RenderStats ps, ns;
    expectPacketEqualsNaive(r, small(), ps, ns);
    EXPECT_EQ(ps.rays[0], uint64_t(96 * 96 * 16));
    EXPECT_GT(ps.rays[size_t(RayType::Refraction)], 0u);
    EXPECT_GT(ps.rays[size_t(RayType::Reflection)], 0u);
}

TEST(Render, PacketEqualsNaiveWithEveryFilter) {
    // The camera stage places samples by the filter for both twins alike (Mitchell: signed weights).
    Renderer r(loadScene(kCornell));
    for (FilterKind k : {FilterKind::Gaussian, FilterKind::Mitchell, FilterKind::BlackmanHarris}) {
        RenderStats ps, ns;
        RenderSettings s = small(4);
        s.filter = k;
        expectPacketEqualsNaive(r, s, ps, ns);
    }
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

TEST(Render, PacketEqualsNaiveOnManyLightsAtBenchSize) {
    // The bench's own render (512x512, 16 spp): 42 lights, mirrors, glass. At a mirror sphere's rim
    // the packet loop's and the per-ray vertex-normal sums once differed in the last bit (FMA
    // contraction), which moved one reflection ray across a light's edge: 1.9e-6 of the mean.
    Renderer r(loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/many-lights.json"));
    RenderSettings s;
    RenderStats ps, ns;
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

TEST(Render, EveryShippedSceneLooksAlikeThroughEveryTraceWidth) {
    // Every scene in scenes/ through 16-wide, 2x8, adaptive and coherent queries: Embree's traversals
    // differ only in the order they meet surfaces, so the images agree unless two surfaces lie at one
    // distance along a ray (coplanar faces: with many-lights' glass boxes on the floor's plane, before
    // they sank 1 mm into it, the coherent traversal's image differed by 2e-4 of the mean here).
    RenderSettings s = small(4);
    s.width = s.height = 64;
    for (const auto& entry : std::filesystem::directory_iterator(std::string(DRT_SOURCE_DIR) + "/scenes")) {
        if (entry.path().extension() != ".json") continue;
        Scene scene = loadScene(entry.path().string());
        if (scene.animation.frames > 20) scene.setFrame(20.0f); // (billiards: the balls in motion)
        Image first = Renderer(scene, TraceWidth::W16).render(s);
        double mean = meanValue(first);
        ASSERT_GT(mean, 0.0) << entry.path();
        for (TraceWidth w : {TraceWidth::W8x2, TraceWidth::Adaptive, TraceWidth::Coherent})
            EXPECT_LE(meanAbsDiff(first, Renderer(scene, w).render(s)), 1e-6 * mean)
                << entry.path() << " " << Tracer::widthName(w);
    }
}

TEST(Render, ThreadCountDoesNotChangeImage) {
    Renderer r(loadScene(kCornell));
    // The box, and Mitchell's signed sample weights (filter importance sampling).
    for (auto [mode, filter] :
         {std::pair{RenderMode::Packet, FilterKind::Box}, std::pair{RenderMode::Naive, FilterKind::Box},
          std::pair{RenderMode::Packet, FilterKind::Mitchell},
          std::pair{RenderMode::Naive, FilterKind::Mitchell}}) {
        RenderSettings s = small(4);
        s.mode = mode;
        s.filter = filter;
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

namespace {

/// Mean RMSE over three sampler seeds of coop-sudoku and of random at 16 spp, 64x64, against a
/// 1024-spp reference of per-pixel jittered samples of yet another seed (sharing no sample with
/// them; one seed's error at this size moves by about 10%).
std::pair<double, double> coopAndRandomError(const Scene& scene) {
    Renderer r(scene);
    RenderSettings s;
    s.width = s.height = 64;
    s.spp = 1024;
    s.sampler = "jittered-pixel";
    s.samplerSeed = kReferenceSeed;
    Image ref = r.render(s);
    s.spp = 16;
    s.tiling = "sudoku16";
    double coop = 0, random = 0;
    for (uint32_t seed : {0u, 1u, 2u}) {
        s.samplerSeed = seed;
        s.sampler = "coop-sudoku";
        coop += rmse(r.render(s), ref) / 3.0;
        s.sampler = "random";
        random += rmse(r.render(s), ref) / 3.0;
    }
    return {coop, random};
}

} // namespace

TEST(Sampling, CoopSudokuBeatsRandomOnSamplingScene) {
    // Section 4's claim on the soft-shadow/defocus/gloss scene at 16 spp.
    auto [coop, random] =
        coopAndRandomError(loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/sampling.json"));
    EXPECT_LT(coop, random) << "coop-sudoku " << coop << " random " << random;
    EXPECT_LT(coop, 0.8 * random);
    if (std::getenv("DRT_TEST_DUMP"))
        std::printf("sampling: coop %.4f random %.4f (%.3f)\n", coop, random, coop / random);
}

TEST(Sampling, LightChoiceIsStratifiedWithTwoLights) {
    // Two lights of similar power: the light is chosen from its own sampler dimension (by power),
    // so coop-sudoku stratifies the choice too and keeps its lead over random. With a hashed choice
    // outside the sampler (the code before), the choice noise was the same for every sampler.
    // Measured: 0.59x random over three seeds against an independent reference (one light: 0.55x);
    // with the hashed choice 0.80x (against a reference that shared its seed), which fails here.
    Scene scene = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/sampling.json");
    Light second = scene.lights[0];
    second.center = {-2.5f, 3.5f, 2.0f};
    second.normal = glm::normalize(glm::vec3(0.4f, -1.0f, -0.3f));
    second.intensity = {30.0f, 32.0f, 36.0f};
    scene.lights.push_back(second);
    auto [coop, random] = coopAndRandomError(scene);
    EXPECT_LT(coop, 0.65 * random) << "coop-sudoku " << coop << " random " << random;
    if (std::getenv("DRT_TEST_DUMP"))
        std::printf("two lights: coop %.4f random %.4f (%.3f)\n", coop, random, coop / random);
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
