#pragma once
#include <array>
#include <cstdint>

namespace drt {

/// An order-4 sudoku solution: 16x16 digits 0..15, each row, column and 4x4 block a permutation.
using Sudoku4 = std::array<std::array<uint8_t, 16>, 16>;
/// An order-2 sudoku solution: 4x4 digits 0..3.
using Sudoku2 = std::array<std::array<uint8_t, 4>, 4>;

/// The order-4 solution of the paper's Figure 14, used for both the cooperative patterns and tiling.
extern const Sudoku4 kPaperSudoku4;
/// An order-2 solution in the form of the paper's Figure 12 (its digits are not in the paper's text;
/// this is the standard cyclic solution 0 1 2 3 / 2 3 0 1 / 1 0 3 2 / 3 2 1 0).
extern const Sudoku2 kSudoku2;

/// True when every row, column and n x n block of the n^2 x n^2 grid is a permutation of 0..n^2-1.
bool isValidSudoku(const uint8_t* grid, int order);
inline bool isValidSudoku(const Sudoku4& s) {
    return isValidSudoku(&s[0][0], 4);
}
inline bool isValidSudoku(const Sudoku2& s) {
    return isValidSudoku(&s[0][0], 2);
}

/// A further valid solution made from `base` by validity-preserving transforms chosen by `seed`:
/// relabel digits, permute rows within bands, bands, columns within stacks, stacks, and transpose.
/// Deterministic; seed 0 returns `base` unchanged.
Sudoku4 transformSudoku(const Sudoku4& base, uint32_t seed);

} // namespace drt
