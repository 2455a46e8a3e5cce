#include <gtest/gtest.h>

#include <set>

#include "sampling/pattern_sampler.h"
#include "sampling/patterns.h"
#include "sampling/registry.h"
#include "sampling/sudoku.h"

using namespace drt;

namespace {

/// True when every elementary interval of size 2^-a x 2^-(m-a), a = 0..m, holds exactly one point
/// of the 2^m points: the (0,m,2)-net property.
bool isZeroNet(const std::vector<glm::vec2>& pts, int m) {
    for (int a = 0; a <= m; ++a) {
        int nx = 1 << a, ny = 1 << (m - a);
        std::vector<int> count(size_t(nx * ny), 0);
        for (const glm::vec2& p : pts)
            ++count[size_t(int(p.y * float(ny)) * nx + int(p.x * float(nx)))];
        for (int c : count)
            if (c != 1) return false;
    }
    return true;
}

std::vector<glm::vec2> merged(const PatternSet& s) {
    std::vector<glm::vec2> out;
    for (const auto& pat : s.points)
        out.insert(out.end(), pat.begin(), pat.end());
    return out;
}

} // namespace

TEST(Patterns, CoopSudokuPatternsAreStratifiedLatinSquares) {
    PatternSet s = makePatternSet("coop-sudoku", 0);
    for (const auto& pat : s.points) {
        std::set<int> rows, cols, blocks;
        for (const glm::vec2& p : pat) {
            int c = int(p.x * 16), r = int(p.y * 16);
            rows.insert(r);
            cols.insert(c);
            blocks.insert((r / 4) * 4 + c / 4);
        }
        EXPECT_EQ(rows.size(), 16u);   // one sample per 1x16 row
        EXPECT_EQ(cols.size(), 16u);   // one per 16x1 column
        EXPECT_EQ(blocks.size(), 16u); // one per 4x4 block
    }
}

TEST(Patterns, CoopSudokuMergesIntoLattice) {
    std::set<std::pair<int, int>> cells;
    for (const glm::vec2& p : merged(makePatternSet("coop-sudoku", 0))) {
        float fx = p.x * 16 - std::floor(p.x * 16), fy = p.y * 16 - std::floor(p.y * 16);
        EXPECT_FLOAT_EQ(fx, 0.5f); // cell centres
        EXPECT_FLOAT_EQ(fy, 0.5f);
        cells.insert({int(p.x * 16), int(p.y * 16)});
    }
    EXPECT_EQ(cells.size(), 256u);
}

TEST(Patterns, CoopLatinSudokuMergesIntoLatinSquare) {
    PatternSet s = makePatternSet("coop-latin-sudoku", 0);
    std::set<int> xs, ys;
    for (const glm::vec2& p : merged(s)) {
        xs.insert(int(p.x * 256));
        ys.insert(int(p.y * 256));
    }
    EXPECT_EQ(xs.size(), 256u);
    EXPECT_EQ(ys.size(), 256u);
    // Each pattern keeps the sudoku pattern's cells.
    PatternSet coop = makePatternSet("coop-sudoku", 0);
    for (int k = 0; k < 16; ++k)
        for (int j = 0; j < 16; ++j) {
            EXPECT_EQ(int(s.points[k][j].x * 16), int(coop.points[k][j].x * 16));
            EXPECT_EQ(int(s.points[k][j].y * 16), int(coop.points[k][j].y * 16));
        }
}

TEST(Patterns, CoopHammersleyMergesIntoHammersley) {
    std::vector<glm::vec2> m = merged(makePatternSet("coop-hammersley", 0)), h = hammersley(256);
    auto key = [](glm::vec2 p) { return std::make_pair(p.x, p.y); };
    std::set<std::pair<float, float>> a, b;
    for (auto p : m)
        a.insert(key(p));
    for (auto p : h)
        b.insert(key(p));
    EXPECT_EQ(a, b);
    // And each pattern holds one point of every 4x4 cell.
    for (const auto& pat : makePatternSet("coop-hammersley", 0).points) {
        std::set<int> cells;
        for (auto p : pat)
            cells.insert(int(p.y * 4) * 4 + int(p.x * 4));
        EXPECT_EQ(cells.size(), 16u);
    }
}

TEST(Patterns, UncoopHammersleyPatternsShareOneCell) {
    // Every pattern is one cell of the 256-point set rescaled, so all patterns look alike: the
    // merged set piles up (it is not 256 distinct 1/256 strata in x).
    std::set<int> xs;
    for (auto p : merged(makePatternSet("uncoop-hammersley", 0)))
        xs.insert(int(p.x * 256));
    EXPECT_LT(xs.size(), 200u);
}

TEST(Patterns, OwenSobolKeepsNetProperty) {
    for (uint32_t seed : {0u, 1u, 42u, 0xabcdefu}) {
        std::vector<glm::vec2> pts;
        for (uint32_t i = 0; i < 256; ++i)
            pts.push_back(owenSobol(i, seed));
        EXPECT_TRUE(isZeroNet(pts, 8)) << "seed " << seed;
        // Every aligned block of 16 is a (0,4,2)-net: the 16 patterns are each stratified.
        for (int b = 0; b < 16; ++b)
            EXPECT_TRUE(
                isZeroNet(std::vector<glm::vec2>(pts.begin() + b * 16, pts.begin() + b * 16 + 16), 4));
    }
    // Scrambling changes the points.
    EXPECT_NE(owenSobol(5, 1).x, owenSobol(5, 2).x);
    // A test that can fail: plain random points are not a net.
    std::vector<glm::vec2> random;
    PatternSet r = makePatternSet("random-patterns", 3);
    for (auto p : merged(r))
        random.push_back(p);
    EXPECT_FALSE(isZeroNet(random, 8));
}

TEST(Patterns, HammersleyIsNet) {
    EXPECT_TRUE(isZeroNet(hammersley(256), 8));
}

TEST(Patterns, IndepSudokuPatternsComeFromDifferentPuzzles) {
    PatternSet s = makePatternSet("indep-sudoku", 0);
    std::set<std::pair<int, int>> cells;
    for (const auto& pat : s.points) {
        std::set<int> rows, cols;
        for (auto p : pat) {
            rows.insert(int(p.y * 16));
            cols.insert(int(p.x * 16));
            cells.insert({int(p.x * 16), int(p.y * 16)});
        }
        EXPECT_EQ(rows.size(), 16u);
        EXPECT_EQ(cols.size(), 16u);
    }
    EXPECT_LT(cells.size(), 256u); // not cooperative: cells repeat across patterns
}

TEST(Patterns, AllStrategiesInUnitSquare) {
    for (const SamplerInfo& info : samplerRegistry()) {
        if (!info.tiled) continue;
        const std::string& name = info.name;
        PatternSet s = makePatternSet(name, 7);
        for (const auto& pat : s.points)
            for (auto p : pat) {
                ASSERT_GE(p.x, 0.0f) << name;
                ASSERT_LT(p.x, 1.0f) << name;
                ASSERT_GE(p.y, 0.0f) << name;
                ASSERT_LT(p.y, 1.0f) << name;
            }
    }
}

TEST(Tiling, SudokuTilingFollowsSolution) {
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x) {
            EXPECT_EQ(tilePattern(Tiling::Sudoku16, x, y), kPaperSudoku4[y % 16][x % 16]);
            EXPECT_EQ(tilePattern(Tiling::Regular4, x, y), (y % 4) * 4 + x % 4);
        }
    // Every 16x16 tile, and every row of it, uses each pattern once.
    std::set<int> row;
    for (int x = 0; x < 16; ++x)
        row.insert(tilePattern(Tiling::Sudoku16, x, 3));
    EXPECT_EQ(row.size(), 16u);
}

TEST(PatternSampler, PixelUsesItsWholePatternAt16spp) {
    PatternSampler s("coop-sudoku", Tiling::Sudoku16, 16);
    PatternSet set = makePatternSet("coop-sudoku", 0);
    for (int x = 0; x < 16; ++x) {
        std::set<std::pair<float, float>> got, want;
        for (uint32_t i = 0; i < 16; ++i) {
            glm::vec2 p = s.get2D({{x, 2}, i, 0}, Dim::Pixel);
            got.insert({p.x, p.y});
        }
        for (auto p : set.points[size_t(s.patternOf(x, 2, Dim::Pixel))])
            want.insert({p.x, p.y});
        EXPECT_EQ(got, want);
    }
}

TEST(PatternSampler, TileCooperatesInEveryDimension) {
    // The 16 pixels of a tile that use the 16 patterns together cover the 256-point lattice, in
    // each 2D dimension; the time values of those 256 samples fill 256 strata.
    for (Tiling t : {Tiling::Regular4, Tiling::Sudoku16})
        for (Dim d : {Dim::Pixel, Dim::Lens, Dim::Light, Dim::Gloss}) {
            PatternSampler s("coop-sudoku", t, 16);
            std::set<std::pair<int, int>> cells;
            std::set<int> timeStrata;
            std::set<int> patterns;
            for (int y = 0; y < 16; ++y)
                for (int x = 0; x < 16; ++x) {
                    int p = s.patternOf(x, y, d);
                    if (patterns.count(p)) continue;
                    patterns.insert(p);
                    for (uint32_t i = 0; i < 16; ++i) {
                        glm::vec2 v = s.get2D({{x, y}, i, 0}, d);
                        cells.insert({int(v.x * 16), int(v.y * 16)});
                    }
                }
            EXPECT_EQ(patterns.size(), 16u);
            EXPECT_EQ(cells.size(), 256u) << tilingName(t);
        }
    PatternSampler s("coop-sudoku", Tiling::Sudoku16, 16);
    std::set<int> strata, seen;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            int p = s.patternOf(x, y, Dim::Time);
            if (!seen.insert(p).second) continue;
            std::set<int> own;
            for (uint32_t i = 0; i < 16; ++i) {
                float t = s.get1D({{x, y}, i, 0}, Dim::Time);
                strata.insert(int(t * 256));
                own.insert(int(t * 16));
            }
            EXPECT_EQ(own.size(), 16u); // each pixel's own times are stratified too
        }
    EXPECT_EQ(strata.size(), 256u);
}

TEST(PatternSampler, CoopSudokuJittersLightGlossAndChoiceInsideTheirCells) {
    // Two pixels with the same light pattern (in different tiles) take the same 16 cells of the
    // 16x16 grid, at different points inside them: not one fixed set of 256 points image-wide.
    PatternSampler s("coop-sudoku", Tiling::Sudoku16, 16);
    for (Dim d : {Dim::Light, Dim::Gloss}) {
        int p = s.patternOf(3, 5, d), x = 16;
        while (s.patternOf(x + 3, 5, d) != p)
            x += 16;
        int centred = 0, same = 0;
        for (uint32_t i = 0; i < 16; ++i) {
            glm::vec2 a = s.get2D({{3, 5}, i, 0}, d), b = s.get2D({{x + 3, 5}, i, 0}, d);
            EXPECT_EQ(int(a.x * 16), int(b.x * 16));
            EXPECT_EQ(int(a.y * 16), int(b.y * 16));
            same += a == b;
            centred += std::abs(a.x * 16 - std::floor(a.x * 16) - 0.5f) < 1e-4f;
        }
        EXPECT_EQ(same, 0);
        EXPECT_LT(centred, 3);
    }
    // The light choice likewise: the same 16 strata of 256, at points of each pixel's own (the two
    // patterns' values were equal before: one quadrature of the lights image-wide).
    {
        int p = s.patternOf(3, 5, Dim::LightChoice), x = 16;
        while (s.patternOf(x + 3, 5, Dim::LightChoice) != p)
            x += 16;
        int same = 0;
        for (uint32_t i = 0; i < 16; ++i) {
            float a = s.get1D({{3, 5}, i, 0}, Dim::LightChoice),
                  b = s.get1D({{x + 3, 5}, i, 0}, Dim::LightChoice);
            EXPECT_EQ(int(a * 256), int(b * 256));
            same += a == b;
        }
        EXPECT_EQ(same, 0);
    }
    // The camera's dimensions keep their cell centres (the pixel's 16x16 sub-pixel grid).
    glm::vec2 c = s.get2D({{3, 5}, 0, 0}, Dim::Pixel);
    EXPECT_NEAR(c.x * 16 - std::floor(c.x * 16), 0.5f, 1e-5f);
}

TEST(PatternSampler, AlignedBlocksCooperateBelow16spp) {
    // Paper Figure 11: at 1 spp a 4x4 pixel block is one packet and must hold all 16 patterns of
    // every dimension; at 4 spp a 2x2 block is one packet: four distinct patterns whose 16 samples
    // fill every cell of the 4x4 grid in each 2D dimension and 16 of the 1D strata. Checked on every
    // aligned block of a 64x64 region, both tilings. (With the earlier per-dimension offsets a 4x4
    // block held 12 of the 16 light patterns on average.)
    const Dim all[] = {Dim::Pixel, Dim::Lens, Dim::Light, Dim::Gloss, Dim::Time, Dim::LightChoice};
    for (Tiling t : {Tiling::Regular4, Tiling::Sudoku16}) {
        PatternSampler one("coop-sudoku", t, 1);
        for (int by = 0; by < 64; by += 4)
            for (int bx = 0; bx < 64; bx += 4)
                for (Dim d : all) {
                    std::set<int> patterns;
                    for (int y = by; y < by + 4; ++y)
                        for (int x = bx; x < bx + 4; ++x)
                            patterns.insert(one.patternOf(x, y, d));
                    ASSERT_EQ(patterns.size(), 16u)
                        << tilingName(t) << " dim " << int(d) << " block " << bx << "," << by;
                }
        PatternSampler four("coop-sudoku", t, 4);
        for (int by = 0; by < 64; by += 2)
            for (int bx = 0; bx < 64; bx += 2)
                for (Dim d : all) {
                    std::set<int> patterns, cells;
                    for (int y = by; y < by + 2; ++y)
                        for (int x = bx; x < bx + 2; ++x) {
                            patterns.insert(four.patternOf(x, y, d));
                            for (uint32_t i = 0; i < 4; ++i) {
                                SampleKey k{{x, y}, i, 0};
                                if (d == Dim::Time || d == Dim::LightChoice) {
                                    cells.insert(int(four.get1D(k, d) * 16));
                                } else {
                                    glm::vec2 v = four.get2D(k, d);
                                    cells.insert(int(v.y * 4) * 4 + int(v.x * 4));
                                }
                            }
                        }
                    ASSERT_EQ(patterns.size(), 4u) << tilingName(t) << " dim " << int(d);
                    ASSERT_EQ(cells.size(), 16u)
                        << tilingName(t) << " dim " << int(d) << " block " << bx << "," << by;
                }
    }
}

TEST(PatternSampler, FourSppPrefixIsOnePerQuadrant) {
    PatternSampler s("coop-sudoku", Tiling::Sudoku16, 4);
    for (int x = 0; x < 32; ++x)
        for (Dim d : {Dim::Pixel, Dim::Light}) {
            std::set<int> quads;
            for (uint32_t i = 0; i < 4; ++i) {
                glm::vec2 v = s.get2D({{x, 5}, i, 0}, d);
                quads.insert(int(v.y * 2) * 2 + int(v.x * 2));
            }
            EXPECT_EQ(quads.size(), 4u);
        }
}

TEST(PatternSampler, StableAndDecorrelated) {
    PatternSampler a("coop-sudoku", Tiling::Sudoku16, 16), b("coop-sudoku", Tiling::Sudoku16, 16);
    int sameCell = 0;
    for (int x = 0; x < 64; ++x)
        for (uint32_t i = 0; i < 16; ++i) {
            SampleKey k{{x, 9}, i, 0};
            EXPECT_EQ(a.get2D(k, Dim::Lens), b.get2D(k, Dim::Lens));
            EXPECT_EQ(a.get1D(k, Dim::Time), b.get1D(k, Dim::Time));
            glm::vec2 l = a.get2D(k, Dim::Lens), g = a.get2D(k, Dim::Light);
            sameCell += (int(l.x * 4) == int(g.x * 4)) && (int(l.y * 4) == int(g.y * 4));
        }
    // Independent pairings share a 4x4 cell 1/16 of the time: about 64 of 1024.
    EXPECT_LT(sameCell, 120);
}

TEST(PatternSampler, BatchEqualsOneAtATime) {
    for (uint32_t spp : {1u, 2u, 4u, 16u, 64u, 300u}) {
        PatternSampler s("coop-sudoku", Tiling::Sudoku16, spp);
        // Runs inside one round of 16, across a round's end, and past 256 samples.
        for (uint32_t first : {0u, 1u, 8u, 16u, 250u, 272u}) {
            if (first >= spp) continue;
            uint32_t count = std::min(16u, spp - first);
            for (Dim d : {Dim::Pixel, Dim::Lens, Dim::Light, Dim::Gloss}) {
                float u[16], v[16];
                s.get2DBatch({5, 11}, first, count, 0, d, u, v);
                for (uint32_t i = 0; i < count; ++i)
                    EXPECT_EQ(glm::vec2(u[i], v[i]), s.get2D({{5, 11}, first + i, 0}, d));
            }
            for (Dim d : {Dim::Time, Dim::LightChoice}) {
                float batch[16];
                s.get1DBatch({5, 11}, first, count, 0, d, batch);
                for (uint32_t i = 0; i < count; ++i)
                    EXPECT_EQ(batch[i], s.get1D({{5, 11}, first + i, 0}, d));
            }
        }
    }
}

TEST(PatternSampler, CameraBatchEqualsOneAtATime) {
    // The camera rays' one call (Pixel, Lens, Time) against get2D and get1D, with and without the
    // lens and time, inside a round, across a round's end and past the value tables.
    for (uint32_t spp : {1u, 2u, 4u, 16u, 64u, 300u}) {
        PatternSampler s("coop-sudoku", Tiling::Sudoku16, spp);
        for (uint32_t first : {0u, 1u, 8u, 16u, 250u, 272u}) {
            if (first >= spp) continue;
            uint32_t count = std::min(16u, spp - first);
            for (glm::ivec2 pixel : {glm::ivec2(5, 11), glm::ivec2(16, 3), glm::ivec2(1023, 77)})
                for (int parts = 0; parts < 4; ++parts) {
                    float fu[16], fv[16], lu[16], lv[16], t[16];
                    bool lens = parts & 1, time = parts & 2;
                    s.getCameraBatch(pixel, first, count, fu, fv, lens ? lu : nullptr, lv,
                                     time ? t : nullptr);
                    for (uint32_t i = 0; i < count; ++i) {
                        SampleKey k{pixel, first + i, 0};
                        EXPECT_EQ(glm::vec2(fu[i], fv[i]), s.get2D(k, Dim::Pixel))
                            << spp << " " << first << " " << i;
                        if (lens) {
                            EXPECT_EQ(glm::vec2(lu[i], lv[i]), s.get2D(k, Dim::Lens)) << spp << " " << first;
                        }
                        if (time) {
                            EXPECT_EQ(t[i], s.get1D(k, Dim::Time)) << spp << " " << first;
                        }
                    }
                }
        }
    }
}

TEST(PatternSampler, LanesEqualOneAtATime) {
    // A packet's lanes: one pixel's samples in order, one pixel's out of order, several pixels,
    // camera rays mixed with bounced ones, and bounced lanes only (allBounced: no pattern lookup);
    // every dimension, 2D and 1D.
    for (uint32_t spp : {1u, 4u, 16u, 300u}) {
        PatternSampler s("coop-sudoku", Tiling::Sudoku16, spp);
        for (int shape = 0; shape < 5; ++shape) {
            SampleKey keys[16];
            for (uint32_t i = 0; i < 16; ++i) {
                uint32_t sample = (shape == 1 ? 15u - i : i) % spp;
                glm::ivec2 pixel = shape >= 2 ? glm::ivec2(int(i % 4), int(i / 4)) : glm::ivec2(7, 3);
                uint32_t bounce = shape == 3 ? i % 3 : shape == 4 ? 1u + i % 2 : 0u;
                keys[i] = {pixel, sample, bounce};
            }
            // One SampleLanes for every dimension (its hash prefixes are computed once and reused),
            // first holding other keys, so that set() must drop the prefixes it had.
            SampleLanes lanes;
            SampleKey other[16];
            for (uint32_t i = 0; i < 16; ++i)
                other[i] = {{int(i) + 20, 9}, i, 1u};
            lanes.set(other, 16);
            float scratch[16];
            s.get1DLanes(lanes, Dim::Roulette, scratch);
            lanes.set(keys, 16);
            EXPECT_EQ(lanes.allBounced, shape == 4);
            for (uint32_t d = 0; d < kDimCount; ++d) {
                float u[16], v[16], v1[16];
                s.get2DLanes(lanes, Dim(d), u, v);
                s.get1DLanes(lanes, Dim(d), v1);
                for (int i = 0; i < 16; ++i) {
                    EXPECT_EQ(glm::vec2(u[i], v[i]), s.get2D(keys[i], Dim(d)))
                        << "spp " << spp << " shape " << shape << " dim " << d;
                    EXPECT_EQ(v1[i], s.get1D(keys[i], Dim(d)))
                        << "spp " << spp << " shape " << shape << " dim " << d;
                }
            }
        }
    }
}

TEST(PatternSampler, LightChoiceDoesNotAliasWithTheLightIndex) {
    // 16 spp: each pixel's 16 light choices are one per sixteenth, and within its sixteenth each
    // sits at a fine stratum that varies with the sixteenth. With 64 equal lights (index floor(64 u))
    // a pixel then chooses lights of every residue mod 4; a fixed fine stratum per pixel (the comb
    // (c + p / 16) / 16) chose only one residue: every fourth light, 2.7x jittered-pixel's error.
    PatternSampler s("coop-sudoku", Tiling::Sudoku16, 16);
    int combs = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            std::set<int> residues, sixteenths;
            for (uint32_t k = 0; k < 16; ++k) {
                float u = s.get1D({{x, y}, k, 0}, Dim::LightChoice);
                residues.insert(int(u * 64.0f) % 4);
                sixteenths.insert(int(u * 16.0f));
            }
            EXPECT_EQ(sixteenths.size(), 16u) << x << "," << y; // still stratified per pixel
            combs += residues.size() < 3;
        }
    EXPECT_LE(combs, 10) << "pixels whose 16 choices fall on at most 2 residues of 4";
}
