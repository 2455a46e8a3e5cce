#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "sampling/registry.h"
#include "sampling/sobol.h"
#include "sampling/zsobol.h"

using namespace drt;

namespace {

/// Sobol's second dimension from its definition: direction numbers of x + 1, one XOR per index bit.
uint32_t sobolDim1ByMatrix(uint32_t i) {
    uint32_t v = 1u << 31, x = 0;
    for (; i; i >>= 1, v ^= v >> 1)
        if (i & 1u) x ^= v;
    return x;
}

/// True when the points form a (0, m, 2)-net: for every split a + b = m, each of the 2^a x 2^b
/// elementary cells holds exactly one of the 2^m points.
bool isNet(const std::vector<glm::vec2>& p) {
    int m = 0;
    while ((size_t(1) << m) < p.size())
        ++m;
    if ((size_t(1) << m) != p.size()) return false;
    for (int a = 0; a <= m; ++a) {
        int nx = 1 << a, ny = 1 << (m - a);
        std::set<int> cells;
        for (const glm::vec2& q : p)
            cells.insert(int(q.x * float(nx)) * ny + int(q.y * float(ny)));
        if (cells.size() != p.size()) return false;
    }
    return true;
}

/// The 2D values of dimension d for every sample of the pixels in [x0, x0 + w) x [y0, y0 + w).
std::vector<glm::vec2> blockValues(const Sampler& s, int x0, int y0, int w, uint32_t spp, Dim d,
                                   uint32_t bounce = 0) {
    std::vector<glm::vec2> p;
    for (int y = y0; y < y0 + w; ++y)
        for (int x = x0; x < x0 + w; ++x)
            for (uint32_t i = 0; i < spp; ++i)
                p.push_back(s.get2D({{x, y}, i, bounce}, d));
    return p;
}

} // namespace

TEST(ZSobol, SecondDimensionEqualsItsGeneratorMatrix) {
    for (uint32_t i : {0u, 1u, 2u, 3u, 5u, 255u, 256u, 4097u, 0x12345u, 0xdeadbeefu, 0xffffffffu})
        EXPECT_EQ(sobolDim1Reversed(i), reverseBits(sobolDim1ByMatrix(i))) << i;
}

TEST(ZSobol, MortonCodeInterleavesTheAxes) {
    EXPECT_EQ(mortonCode(0, 0), 0u);
    EXPECT_EQ(mortonCode(1, 0), 1u);
    EXPECT_EQ(mortonCode(0, 1), 2u);
    EXPECT_EQ(mortonCode(3, 5), 0b100111u);
    EXPECT_EQ(mortonCode(0xffff, 0), 0x55555555u);
}

TEST(ZSobol, EachPixelsSamplesAreANetInEveryDimension) {
    // Power-of-two counts, odd ones (a binary last digit) among them, at the camera ray and deeper.
    for (uint32_t spp : {2u, 4u, 8u, 16u, 64u}) {
        ZSobolSampler s(spp);
        for (int px : {0, 7, 63, 64, 301})
            for (Dim d : {Dim::Pixel, Dim::Lens, Dim::Light, Dim::Gloss})
                for (uint32_t bounce : {0u, 2u})
                    EXPECT_TRUE(isNet(blockValues(s, px, 5, 1, spp, d, bounce)))
                        << "spp " << spp << " pixel " << px << " dim " << int(d) << " bounce " << bounce;
    }
}

TEST(ZSobol, NeighbouringPixelsTogetherFormLargerNets) {
    // Morton order: an aligned 2x2 block's samples are one net of 4 spp points, a 4x4 block's one of
    // 16 spp: the pixels' errors cancel between neighbours (blue noise). An unaligned block is not.
    ZSobolSampler s(16);
    for (Dim d : {Dim::Pixel, Dim::Light}) {
        EXPECT_TRUE(isNet(blockValues(s, 2, 6, 2, 16, d)));
        EXPECT_TRUE(isNet(blockValues(s, 4, 8, 4, 16, d)));
        EXPECT_TRUE(isNet(blockValues(s, 64 + 8, 16, 8, 16, d)));
        EXPECT_FALSE(isNet(blockValues(s, 1, 6, 2, 16, d)));
    }
}

TEST(ZSobol, OneDimensionalValuesAreStratifiedPerPixelAndBlock) {
    ZSobolSampler s(16);
    for (Dim d : {Dim::Time, Dim::LightChoice, Dim::Split}) {
        std::set<int> pixel, block;
        for (uint32_t i = 0; i < 16; ++i)
            pixel.insert(int(s.get1D({{9, 4}, i, 0}, d) * 16));
        for (int y = 4; y < 6; ++y)
            for (int x = 8; x < 10; ++x)
                for (uint32_t i = 0; i < 16; ++i)
                    block.insert(int(s.get1D({{x, y}, i, 0}, d) * 64));
        EXPECT_EQ(pixel.size(), 16u) << int(d);
        EXPECT_EQ(block.size(), 64u) << int(d);
    }
}

TEST(ZSobol, DimensionsTilesAndRoundsAreDecorrelated) {
    // Lens and light strata agree as often as independent shuffles do (1/16), pixels a tile apart
    // share no value, and a second round of samples is a net of its own with other values.
    ZSobolSampler s(16);
    int same = 0, shared = 0;
    for (int px = 0; px < 64; ++px)
        for (uint32_t i = 0; i < 16; ++i) {
            glm::vec2 a = s.get2D({{px, 0}, i, 0}, Dim::Lens), b = s.get2D({{px, 0}, i, 0}, Dim::Light);
            same += (int(a.x * 4) + 4 * int(a.y * 4)) == (int(b.x * 4) + 4 * int(b.y * 4));
            shared += s.get2D({{px, 0}, i, 0}, Dim::Light) == s.get2D({{px + 16, 0}, i, 0}, Dim::Light);
        }
    EXPECT_LT(same, 120);
    EXPECT_GT(same, 20);
    EXPECT_EQ(shared, 0);
    std::vector<glm::vec2> second;
    for (uint32_t i = 16; i < 32; ++i)
        second.push_back(s.get2D({{3, 3}, i, 0}, Dim::Gloss));
    EXPECT_TRUE(isNet(second));
    EXPECT_NE(second[0], s.get2D({{3, 3}, 0, 0}, Dim::Gloss));
}

TEST(ZSobol, ErrorOfNeighbouringPixelsCancels) {
    // Each pixel estimates the area under a diagonal edge with 4 samples. With independent errors
    // the mean of a 2x2 block has a quarter of a pixel's error variance; Morton-ordered nets make the
    // block's 16 points one net, so its error is far smaller (blue noise). The random sampler is the
    // control: its ratio must come out near 1.
    // The edge's area in the unit square, by the midpoint rule along y.
    double area = 0;
    for (int k = 0; k < 100000; ++k)
        area += std::min(1.0, std::max(0.0, 0.8 - 0.7 * (k + 0.5) / 100000)) / 100000;
    auto blockRatio = [area](const Sampler& s) {
        const int n = 64;
        std::vector<double> err(size_t(n * n));
        double pixelVar = 0, blockVar = 0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                double sum = 0;
                for (uint32_t i = 0; i < 4; ++i) {
                    glm::vec2 u = s.get2D({{x, y}, i, 0}, Dim::Light);
                    sum += u.x + 0.7 * u.y < 0.8 ? 1.0 : 0.0;
                }
                double e = sum / 4 - area;
                err[size_t(y * n + x)] = e, pixelVar += e * e;
            }
        for (int y = 0; y < n; y += 2)
            for (int x = 0; x < n; x += 2) {
                double b = err[size_t(y * n + x)] + err[size_t(y * n + x + 1)] +
                           err[size_t((y + 1) * n + x)] + err[size_t((y + 1) * n + x + 1)];
                blockVar += (b / 4) * (b / 4);
            }
        return (blockVar / ((n / 2) * (n / 2))) / (pixelVar / (n * n) / 4);
    };
    RandomSampler random(4);
    ZSobolSampler zsobol(4);
    EXPECT_NEAR(blockRatio(random), 1.0, 0.25);
    EXPECT_LT(blockRatio(zsobol), 0.55); // 0.39 here; pixels in row-major order: 0.84
}

TEST(ZSobol, LanesOfManyPixelsEqualOneAtATime) {
    // Lanes of one pixel share their upper digits (found once); lanes of several pixels, bounces or
    // rounds find every digit per lane: both must give each key's own value.
    for (uint32_t spp : {4u, 8u, 16u}) {
        ZSobolSampler s(spp);
        SampleKey keys[16];
        for (int i = 0; i < 16; ++i)
            keys[i] = {{i % 3 == 0 ? 5 : 21 + i, 7 + (i % 2)}, uint32_t(i) * 3u, uint32_t(i % 4 == 1)};
        for (int n : {1, 7, 16}) {
            SampleLanes lanes;
            lanes.set(keys, n);
            float u[16], v[16], t[16];
            s.get2DLanes(lanes, Dim::Gloss, u, v);
            s.get1DLanes(lanes, Dim::LightChoice, t);
            for (int i = 0; i < n; ++i) {
                EXPECT_EQ(glm::vec2(u[i], v[i]), s.get2D(keys[i], Dim::Gloss))
                    << "spp " << spp << " lane " << i;
                EXPECT_EQ(t[i], s.get1D(keys[i], Dim::LightChoice)) << "spp " << spp << " lane " << i;
            }
        }
    }
}
