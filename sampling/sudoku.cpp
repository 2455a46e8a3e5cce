#include "sudoku.h"

#include <algorithm>
#include <vector>

#include "hash.h"

namespace drt {

// Figure 14 of the paper, digit for digit.
const Sudoku4 kPaperSudoku4 = {{
    {9, 1, 3, 8, 13, 14, 10, 11, 2, 15, 12, 0, 5, 7, 6, 4},
    {11, 6, 5, 15, 3, 9, 2, 8, 10, 1, 4, 7, 14, 13, 0, 12},
    {0, 12, 14, 10, 7, 4, 6, 1, 5, 3, 9, 13, 15, 2, 8, 11},
    {2, 13, 4, 7, 12, 0, 15, 5, 14, 6, 8, 11, 1, 3, 10, 9},
    {10, 5, 2, 12, 15, 8, 11, 9, 4, 13, 6, 14, 7, 0, 1, 3},
    {7, 0, 9, 3, 5, 6, 13, 14, 1, 2, 10, 15, 11, 12, 4, 8},
    {8, 14, 11, 6, 1, 2, 3, 4, 9, 0, 7, 12, 13, 10, 15, 5},
    {4, 15, 13, 1, 0, 12, 7, 10, 3, 5, 11, 8, 2, 6, 9, 14},
    {6, 8, 0, 9, 10, 11, 4, 13, 7, 14, 15, 3, 12, 5, 2, 1},
    {12, 3, 15, 13, 2, 1, 14, 6, 0, 4, 5, 10, 8, 9, 11, 7},
    {5, 7, 1, 2, 8, 15, 12, 3, 11, 9, 13, 6, 0, 4, 14, 10},
    {14, 4, 10, 11, 9, 5, 0, 7, 8, 12, 1, 2, 6, 15, 3, 13},
    {1, 2, 7, 5, 14, 13, 8, 0, 15, 10, 3, 9, 4, 11, 12, 6},
    {15, 9, 8, 4, 6, 10, 5, 12, 13, 11, 0, 1, 3, 14, 7, 2},
    {13, 10, 6, 14, 11, 3, 1, 15, 12, 7, 2, 4, 9, 8, 5, 0},
    {3, 11, 12, 0, 4, 7, 9, 2, 6, 8, 14, 5, 10, 1, 13, 15},
}};

const Sudoku2 kSudoku2 = {{{0, 1, 2, 3}, {2, 3, 0, 1}, {1, 0, 3, 2}, {3, 2, 1, 0}}};

bool isValidSudoku(const uint8_t* g, int n) {
    int size = n * n;
    auto at = [&](int r, int c) { return int(g[r * size + c]); };
    for (int i = 0; i < size; ++i) {
        std::vector<bool> row(size, false), col(size, false), block(size, false);
        for (int j = 0; j < size; ++j) {
            int a = at(i, j), b = at(j, i), c = at((i / n) * n + j / n, (i % n) * n + j % n);
            if (a >= size || b >= size || c >= size || row[a] || col[b] || block[c]) return false;
            row[a] = col[b] = block[c] = true;
        }
    }
    return true;
}

namespace {

/// A permutation of 0..n-1 from a seed.
std::vector<int> permutation(int n, uint32_t seed) {
    std::vector<int> p(n);
    for (int i = 0; i < n; ++i)
        p[i] = int(permuteIndex(uint32_t(i), uint32_t(n), seed));
    return p;
}

} // namespace

Sudoku4 transformSudoku(const Sudoku4& base, uint32_t seed) {
    if (seed == 0) return base;
    std::vector<int> digits = permutation(16, hashWords(seed, 1));
    std::vector<int> bands = permutation(4, hashWords(seed, 2)), stacks = permutation(4, hashWords(seed, 3));
    // Row r of the result is row rowMap[r] of the base; likewise for columns.
    int rowMap[16], colMap[16];
    for (int b = 0; b < 4; ++b) {
        std::vector<int> inBand = permutation(4, hashWords(seed, 4, uint32_t(b)));
        std::vector<int> inStack = permutation(4, hashWords(seed, 5, uint32_t(b)));
        for (int k = 0; k < 4; ++k) {
            rowMap[b * 4 + k] = bands[b] * 4 + inBand[k];
            colMap[b * 4 + k] = stacks[b] * 4 + inStack[k];
        }
    }
    bool transpose = hashWords(seed, 6) & 1u;
    Sudoku4 out;
    for (int r = 0; r < 16; ++r)
        for (int c = 0; c < 16; ++c) {
            int sr = rowMap[r], sc = colMap[c];
            uint8_t d = transpose ? base[sc][sr] : base[sr][sc];
            out[r][c] = uint8_t(digits[d]);
        }
    return out;
}

} // namespace drt
