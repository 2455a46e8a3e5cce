#include <gtest/gtest.h>

#include <memory>

#include <set>

#include "sampling/hash.h"
#include "sampling/registry.h"
#include "sampling/sampler.h"

using namespace drt;

TEST(Hash, PermuteIndexIsBijection) {
    for (uint32_t n : {1u, 2u, 3u, 7u, 16u, 17u, 64u, 100u, 256u}) {
        for (uint32_t seed : {0u, 1u, 0xdeadbeefu, 12345u}) {
            std::set<uint32_t> seen;
            for (uint32_t i = 0; i < n; ++i) {
                uint32_t p = permuteIndex(i, n, seed);
                ASSERT_LT(p, n);
                seen.insert(p);
            }
            EXPECT_EQ(seen.size(), n) << "n " << n << " seed " << seed;
        }
    }
}

TEST(Sampler, JitteredIsStratifiedPerPixel) {
    // 16 spp: each of the 4x4 strata of [0,1)^2 holds exactly one sample, for every dimension.
    JitteredSampler s(16);
    for (int px = 0; px < 8; ++px)
        for (Dim d : {Dim::Pixel, Dim::Lens, Dim::Light, Dim::Gloss}) {
            std::set<int> strata;
            for (uint32_t i = 0; i < 16; ++i) {
                glm::vec2 u = s.get2D({{px, 3}, i, 0}, d);
                ASSERT_GE(u.x, 0.0f);
                ASSERT_LT(u.x, 1.0f);
                strata.insert(int(u.x * 4) + 4 * int(u.y * 4));
            }
            EXPECT_EQ(strata.size(), 16u);
        }
}

TEST(Sampler, JitteredNRooksForNonSquareCounts) {
    JitteredSampler s(8);
    std::set<int> xs, ys;
    for (uint32_t i = 0; i < 8; ++i) {
        glm::vec2 u = s.get2D({{5, 9}, i, 0}, Dim::Light);
        xs.insert(int(u.x * 8));
        ys.insert(int(u.y * 8));
    }
    EXPECT_EQ(xs.size(), 8u);
    EXPECT_EQ(ys.size(), 8u);
}

TEST(Sampler, JitteredTimeIsStratified1D) {
    JitteredSampler s(16);
    std::set<int> cells;
    for (uint32_t i = 0; i < 16; ++i)
        cells.insert(int(s.get1D({{1, 2}, i, 0}, Dim::Time) * 16));
    EXPECT_EQ(cells.size(), 16u);
}

TEST(Sampler, DimensionsAreDecorrelated) {
    // The stratum a sample lands in must differ between dimensions (a shared permutation would
    // make lens and light samples move together).
    JitteredSampler s(16);
    int same = 0;
    for (int px = 0; px < 64; ++px)
        for (uint32_t i = 0; i < 16; ++i) {
            glm::vec2 a = s.get2D({{px, 0}, i, 0}, Dim::Lens), b = s.get2D({{px, 0}, i, 0}, Dim::Light);
            same += (int(a.x * 4) + 4 * int(a.y * 4)) == (int(b.x * 4) + 4 * int(b.y * 4));
        }
    // Independent shuffles agree 1/16 of the time: about 64 of 1024.
    EXPECT_LT(same, 120);
    EXPECT_GT(same, 20);
}

TEST(Sampler, ValuesArePureFunctions) {
    // Two samplers made alike give every key the same values, whatever else was drawn before (in a
    // different order: no state carries from one call to the next), and a deeper bounce others.
    JitteredSampler a(16), b(16);
    RandomSampler r1(16), r2(16);
    for (uint32_t i = 0; i < 16; ++i)
        a.get2D({{i, 5}, 15 - i, 1}, Dim::Light), r1.get1D({{5, int(i)}, i, 2}, Dim::Split);
    for (uint32_t i = 0; i < 16; ++i) {
        SampleKey k{{17, 33}, i, 0};
        EXPECT_EQ(a.get2D(k, Dim::Gloss), b.get2D(k, Dim::Gloss));
        EXPECT_EQ(r1.get1D(k, Dim::Split), r2.get1D(k, Dim::Split));
        SampleKey deeper = k;
        deeper.bounce = 1;
        EXPECT_NE(a.get2D(k, Dim::Gloss), a.get2D(deeper, Dim::Gloss));
    }
}

TEST(Sampler, RandomIsUniform) {
    // Mean and variance of hashed uniforms over many keys.
    RandomSampler r(1);
    double sum = 0, sum2 = 0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        float u = r.get1D({{i % 317, i / 317}, 0, 0}, Dim::Time);
        sum += u;
        sum2 += u * u;
    }
    EXPECT_NEAR(sum / n, 0.5, 0.005);
    EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0 / 12.0, 0.002);
}

TEST(Sampler, BatchEqualsOneAtATime) {
    // The batch calls' own loops (a pixel's seed hoisted, runs starting past sample 0) against one
    // value at a time, for the jittered sampler and a pattern sampler; runs that leave the pixel's
    // table (past spp) take the per-key values too.
    std::vector<std::unique_ptr<Sampler>> samplers;
    for (uint32_t spp : {1u, 4u, 16u, 64u, 10u})
        samplers.push_back(std::make_unique<JitteredSampler>(spp));
    samplers.push_back(makeSampler("coop-sudoku", 16, "sudoku16"));
    samplers.push_back(makeSampler("owen-sobol", 16, "regular4"));
    for (uint32_t spp : {1u, 8u, 16u})
        samplers.push_back(makeSampler("zsobol", spp, "sudoku16"));
    for (const auto& s : samplers)
        for (uint32_t first : {0u, 3u})
            for (uint32_t count : {1u, 7u, 13u}) {
                for (Dim d : {Dim::Pixel, Dim::Lens, Dim::Light, Dim::Gloss}) {
                    float u[64], v[64];
                    s->get2DBatch({3, 7}, first, count, 0, d, u, v);
                    for (uint32_t i = 0; i < count; ++i)
                        EXPECT_EQ(glm::vec2(u[i], v[i]), s->get2D({{3, 7}, first + i, 0}, d))
                            << s->name() << " first " << first << " sample " << i;
                }
                float t[64];
                s->get1DBatch({3, 7}, first, count, 0, Dim::Time, t);
                for (uint32_t i = 0; i < count; ++i)
                    EXPECT_EQ(t[i], s->get1D({{3, 7}, first + i, 0}, Dim::Time)) << s->name();
            }
}

TEST(Sampler, LanesOfARunEqualTheirKeys) {
    // setRun (the renderer's camera packets at 16 spp and above) against set() of the same keys:
    // every lane and every shared flag, for full and partial packets.
    for (int n : {1, 5, 16})
        for (uint32_t first : {0u, 3u, 250u}) {
            SampleKey keys[16];
            for (int i = 0; i < n; ++i)
                keys[i] = SampleKey{{37, 11}, first + uint32_t(i), 0};
            SampleLanes a, b;
            a.set(keys, n);
            b.setRun({37, 11}, first, n);
            ASSERT_EQ(a.count, b.count);
            EXPECT_EQ(a.bounced, b.bounced);
            EXPECT_TRUE(a.onePixelRun);
            EXPECT_EQ(a.onePixelRun, b.onePixelRun);
            EXPECT_EQ(a.maxSample, b.maxSample);
            // Hash prefixes asked for, then a run of other keys set: setRun must drop them.
            b.hashPrefixes();
            b.setRun({36, 11}, first, n);
            b.hashPrefixes();
            b.setRun({37, 11}, first, n);
            const uint32_t* pa = a.hashPrefixes();
            const uint32_t* pb = b.hashPrefixes();
            for (int i = 0; i < n; ++i) {
                EXPECT_EQ(a.x[i], b.x[i]);
                EXPECT_EQ(a.y[i], b.y[i]);
                EXPECT_EQ(a.sample[i], b.sample[i]);
                EXPECT_EQ(a.bounce[i], b.bounce[i]);
                EXPECT_EQ(pa[i], hashWords(37u, 11u, first + uint32_t(i)));
                EXPECT_EQ(pb[i], pa[i]);
            }
        }
}

TEST(Sampler, LanesSummarizedEqualLanesFilled) {
    // summarize() over keys written lane by lane finds what fill() finds: a run of one pixel, a run
    // with a gap, two pixels, a bounced lane, and partial packets.
    auto check = [](const std::vector<SampleKey>& keys) {
        SampleLanes a, b;
        int n = int(keys.size());
        a.fill(n, [&](int i) -> const SampleKey& { return keys[size_t(i)]; });
        for (int i = 0; i < n; ++i) {
            const SampleKey& k = keys[size_t(i)];
            b.x[i] = k.pixel.x, b.y[i] = k.pixel.y, b.sample[i] = k.sample, b.bounce[i] = k.bounce;
        }
        b.summarize(n);
        EXPECT_EQ(a.count, b.count);
        EXPECT_EQ(a.bounced, b.bounced);
        EXPECT_EQ(a.onePixelRun, b.onePixelRun);
        EXPECT_EQ(a.allBounced, b.allBounced);
        EXPECT_EQ(a.maxSample, b.maxSample);
        const uint32_t* pa = a.hashPrefixes();
        const uint32_t* pb = b.hashPrefixes();
        for (int i = 0; i < n; ++i)
            EXPECT_EQ(pa[i], pb[i]);
        return b;
    };
    std::vector<SampleKey> run, gap, pixels, bounced, allBounced;
    for (uint32_t i = 0; i < 16; ++i) {
        run.push_back({{4, 9}, 32 + i, 0});
        gap.push_back({{4, 9}, i < 8 ? i : i + 1, 0});
        pixels.push_back({{int(i % 2), 9}, i, 0});
        bounced.push_back({{4, 9}, i, i == 5 ? 2u : 0u});
        allBounced.push_back({{4, 9}, i, 1u + i % 3});
    }
    EXPECT_TRUE(check(run).onePixelRun);
    EXPECT_FALSE(check(gap).onePixelRun);
    EXPECT_FALSE(check(pixels).onePixelRun);
    SampleLanes b = check(bounced);
    EXPECT_TRUE(b.bounced);
    EXPECT_FALSE(b.onePixelRun);
    EXPECT_FALSE(b.allBounced);
    EXPECT_TRUE(check(allBounced).allBounced);
    EXPECT_FALSE(check(run).allBounced);
    EXPECT_EQ(check(std::vector<SampleKey>(run.begin(), run.begin() + 5)).maxSample, 36u);
}

TEST(Sampler, SeedChangesEveryStream) {
    // A reference render takes another seed than the renders it judges (drt-error, drt-stats): with
    // the same one they share their hashed values (every bounce's), and the measured error is too
    // low. Every sampler's values, camera and bounced, must move with the seed.
    for (const SamplerInfo& info : samplerRegistry()) {
        auto a = makeSampler(info.name, 16u, Tiling::Sudoku16, 0u),
             b = makeSampler(info.name, 16u, Tiling::Sudoku16, 7u);
        int same = 0, total = 0;
        for (uint32_t bounce : {0u, 1u})
            for (uint32_t k = 0; k < 16; ++k)
                for (Dim d : {Dim::Pixel, Dim::Light, Dim::Gloss}) {
                    SampleKey key{{3, 5}, k, bounce};
                    same += a->get2D(key, d) == b->get2D(key, d);
                    ++total;
                }
        EXPECT_LT(same, total / 4) << info.name << ": " << same << " of " << total << " values unchanged";
    }
}
