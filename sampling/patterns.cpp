#include "patterns.h"
#include "registry.h"

#include <algorithm>

#include "common/error.h"
#include "hash.h"
#include "sobol.h"
#include "sudoku.h"

namespace drt {

namespace {

glm::vec2 cellCenter(int col, int row) {
    return {(float(col) + 0.5f) / 16.0f, (float(row) + 0.5f) / 16.0f};
}

/// The 16 cells (col, row) that hold digit d of a solution: a Latin-square pattern, stratified in 2D.
std::array<glm::ivec2, 16> digitCells(const Sudoku4& s, int d) {
    std::array<glm::ivec2, 16> cells;
    int n = 0;
    for (int r = 0; r < 16; ++r)
        for (int c = 0; c < 16; ++c)
            if (s[r][c] == d) cells[n++] = {c, r};
    return cells;
}

} // namespace

float radicalInverse2(uint32_t i) {
    return float(reverseBits(i) >> 8) * 0x1p-24f;
}

std::vector<glm::vec2> hammersley(uint32_t n) {
    std::vector<glm::vec2> p(n);
    for (uint32_t i = 0; i < n; ++i)
        p[i] = {float(i) / float(n), radicalInverse2(i)};
    return p;
}

glm::vec2 owenSobol(uint32_t i, uint32_t seed) {
    uint32_t sx = reverseBits(scrambleReversed(i, hashWords(seed, 0)));
    uint32_t sy = reverseBits(scrambleReversed(sobolDim1Reversed(i), hashWords(seed, 1)));
    return {bitsToUnitFloat(sx), bitsToUnitFloat(sy)};
}

PatternSet makePatternSet(const std::string& strategy, uint32_t seed) {
    PatternSet set;
    if (strategy == "uncoop-hammersley" || strategy == "coop-hammersley") {
        // 256-point Hammersley set split by its 4x4 cells; each cell's points in index order.
        std::vector<glm::vec2> h = hammersley(256);
        std::array<std::vector<glm::vec2>, 16> cells;
        for (const glm::vec2& p : h)
            cells[size_t(int(p.y * 4) * 4 + int(p.x * 4))].push_back(p);
        for (int k = 0; k < 16; ++k)
            for (int j = 0; j < 16; ++j) {
                if (strategy == "uncoop-hammersley") {
                    // Pattern k: all points of cell k, rescaled to the unit square.
                    glm::vec2 p = cells[size_t(k)][size_t(j)];
                    set.points[size_t(k)][size_t(j)] = {std::min(p.x * 4 - float(k % 4), kOneMinusEpsilon),
                                                        std::min(p.y * 4 - float(k / 4), kOneMinusEpsilon)};
                } else {
                    // Pattern k: the k-th point of every cell; together the 256-point set.
                    set.points[size_t(k)][size_t(j)] = cells[size_t(j)][size_t(k)];
                }
            }
    } else if (strategy == "jittered" || strategy == "random-patterns") {
        for (uint32_t k = 0; k < 16; ++k)
            for (uint32_t j = 0; j < 16; ++j) {
                uint32_t h = hashWords(seed, k, j, strategy == "random-patterns" ? 1u : 2u);
                glm::vec2 u(bitsToUnitFloat(h), bitsToUnitFloat(mixBits(h ^ 0x632be5abU)));
                if (strategy == "jittered") u = {(float(j % 4) + u.x) / 4.0f, (float(j / 4) + u.y) / 4.0f};
                set.points[k][j] = glm::min(u, glm::vec2(kOneMinusEpsilon));
            }
    } else if (strategy == "coop-sudoku" || strategy == "coop-latin-sudoku") {
        for (int k = 0; k < 16; ++k) {
            std::array<glm::ivec2, 16> cells = digitCells(kPaperSudoku4, k);
            for (int j = 0; j < 16; ++j) {
                glm::ivec2 c = cells[size_t(j)];
                if (strategy == "coop-sudoku") {
                    set.points[size_t(k)][size_t(j)] = cellCenter(c.x, c.y);
                } else {
                    // Perturbed inside the cell so that the 256 merged points form a Latin square:
                    // x sub-column from the row, y sub-row from the column, all distinct.
                    set.points[size_t(k)][size_t(j)] = {(float(c.x * 16 + c.y) + 0.5f) / 256.0f,
                                                        (float(c.y * 16 + c.x) + 0.5f) / 256.0f};
                }
            }
        }
    } else if (strategy == "indep-sudoku") {
        // Pattern k from a solution of its own: not cooperative.
        for (uint32_t k = 0; k < 16; ++k) {
            Sudoku4 s = transformSudoku(kPaperSudoku4, hashWords(seed, k, 77) | 1u);
            std::array<glm::ivec2, 16> cells = digitCells(s, 0);
            for (int j = 0; j < 16; ++j)
                set.points[k][size_t(j)] = cellCenter(cells[size_t(j)].x, cells[size_t(j)].y);
        }
    } else if (strategy == "owen-sobol") {
        for (uint32_t k = 0; k < 16; ++k)
            for (uint32_t j = 0; j < 16; ++j)
                set.points[k][j] = owenSobol(k * 16 + j, seed);
    } else {
        std::string known;
        for (const SamplerInfo& s : samplerRegistry())
            if (s.tiled) known += (known.empty() ? "" : ", ") + s.name;
        throw Error("--sampler", "unknown pattern strategy \"" + strategy + "\" (known: " + known + ")");
    }
    return set;
}

Tiling parseTiling(const std::string& name) {
    if (name == "regular4") return Tiling::Regular4;
    if (name == "sudoku16") return Tiling::Sudoku16;
    throw Error("--tiling", "unknown tiling \"" + name + "\" (known: regular4, sudoku16)");
}

const char* tilingName(Tiling t) {
    return t == Tiling::Regular4 ? "regular4" : "sudoku16";
}

int tilePattern(Tiling t, int x, int y) {
    int mx = ((x % 16) + 16) % 16, my = ((y % 16) + 16) % 16;
    if (t == Tiling::Regular4) return (my % 4) * 4 + (mx % 4);
    return kPaperSudoku4[size_t(my)][size_t(mx)];
}

} // namespace drt
