#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace drt {

/// 16 patterns of 16 samples each on [0,1)^2 (section 4.2 of the paper): one pattern per pixel of a tile.
struct PatternSet {
    std::array<std::array<glm::vec2, 16>, 16> points;
};

/// The strategies of section 4.2, plus baselines, by their command-line names:
/// uncoop-hammersley, jittered, indep-sudoku, coop-sudoku, coop-latin-sudoku, coop-hammersley,
/// random (independent uniform) and owen-sobol (Owen-scrambled Sobol, Burley 2020; its 16 patterns
/// are consecutive 16-point blocks of one 256-point net, so they cooperate).
/// Builds the pattern set of a strategy; `seed` decorrelates the randomised ones (jittered, random,
/// owen-sobol, indep-sudoku). Throws drt::Error for an unknown name.
PatternSet makePatternSet(const std::string& strategy, uint32_t seed);

/// Radical inverse of i in base 2 (van der Corput), in [0,1).
float radicalInverse2(uint32_t i);
/// The n-point Hammersley set (i/n, radicalInverse2(i)).
std::vector<glm::vec2> hammersley(uint32_t n);
/// Point i of the first two Sobol dimensions, Owen-scrambled with `seed` (nested uniform scramble
/// by hashing, after Burley 2020).
glm::vec2 owenSobol(uint32_t i, uint32_t seed);

/// How patterns are laid on pixels: regular 4x4 tiles or 16x16 sudoku tiling (pattern index =
/// solution[y mod 16][x mod 16], section 4.2 and Figure 15).
enum class Tiling { Regular4, Sudoku16 };
Tiling parseTiling(const std::string& name);
const char* tilingName(Tiling t);
/// Pattern index (0..15) of pixel (x, y).
int tilePattern(Tiling t, int x, int y);

} // namespace drt
