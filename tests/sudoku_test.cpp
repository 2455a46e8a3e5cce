#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "sampling/sudoku.h"

using namespace drt;

namespace {

// Figure 14 as printed in the paper, transcribed a second time, independently of sudoku.cpp.
const char* kFigure14 = R"(
 9  1  3  8 13 14 10 11  2 15 12  0  5  7  6  4
11  6  5 15  3  9  2  8 10  1  4  7 14 13  0 12
 0 12 14 10  7  4  6  1  5  3  9 13 15  2  8 11
 2 13  4  7 12  0 15  5 14  6  8 11  1  3 10  9
10  5  2 12 15  8 11  9  4 13  6 14  7  0  1  3
 7  0  9  3  5  6 13 14  1  2 10 15 11 12  4  8
 8 14 11  6  1  2  3  4  9  0  7 12 13 10 15  5
 4 15 13  1  0 12  7 10  3  5 11  8  2  6  9 14
 6  8  0  9 10 11  4 13  7 14 15  3 12  5  2  1
12  3 15 13  2  1 14  6  0  4  5 10  8  9 11  7
 5  7  1  2  8 15 12  3 11  9 13  6  0  4 14 10
14  4 10 11  9  5  0  7  8 12  1  2  6 15  3 13
 1  2  7  5 14 13  8  0 15 10  3  9  4 11 12  6
15  9  8  4  6 10  5 12 13 11  0  1  3 14  7  2
13 10  6 14 11  3  1 15 12  7  2  4  9  8  5  0
 3 11 12  0  4  7  9  2  6  8 14  5 10  1 13 15
)";

std::vector<int> parseDigits(std::istream& in, size_t count) {
    std::vector<int> d;
    int v;
    while (d.size() < count && in >> v)
        d.push_back(v);
    return d;
}

} // namespace

TEST(Sudoku, Figure14CopiedExactly) {
    std::istringstream in(kFigure14);
    std::vector<int> digits = parseDigits(in, 256);
    ASSERT_EQ(digits.size(), 256u);
    for (int r = 0; r < 16; ++r)
        for (int c = 0; c < 16; ++c)
            EXPECT_EQ(int(kPaperSudoku4[r][c]), digits[size_t(r * 16 + c)]) << r << "," << c;
}

TEST(Sudoku, Figure14MatchesPaperText) {
    // The paper's text, where the checkout has shared/ beside it: find the figure's first row and
    // read 256 numbers from there.
    std::ifstream paper(std::string(DRT_SOURCE_DIR) +
                        "/../shared/paper/interactive-distribution-ray-tracing-2006.txt");
    if (!paper) GTEST_SKIP() << "paper text not beside the checkout";
    std::stringstream ss;
    ss << paper.rdbuf();
    std::string text = ss.str();
    size_t at = text.find(" 9  1  3  8 13 14 10 11");
    ASSERT_NE(at, std::string::npos);
    std::istringstream in(text.substr(at));
    std::vector<int> digits = parseDigits(in, 256);
    ASSERT_EQ(digits.size(), 256u);
    for (int i = 0; i < 256; ++i)
        EXPECT_EQ(int(kPaperSudoku4[size_t(i / 16)][size_t(i % 16)]), digits[size_t(i)]);
}

TEST(Sudoku, ValidityCheckAcceptsSolutionsAndRejectsDefects) {
    EXPECT_TRUE(isValidSudoku(kPaperSudoku4));
    EXPECT_TRUE(isValidSudoku(kSudoku2));
    Sudoku4 bad = kPaperSudoku4;
    std::swap(bad[0][0], bad[0][1]); // rows stay permutations, columns break
    EXPECT_FALSE(isValidSudoku(bad));
    Sudoku4 swappedRows = kPaperSudoku4;
    std::swap(swappedRows[0], swappedRows[4]); // rows across bands: blocks break
    EXPECT_FALSE(isValidSudoku(swappedRows));
    // A Latin square that is not a sudoku: the cyclic square (r + c) mod 16.
    Sudoku4 latin;
    for (int r = 0; r < 16; ++r)
        for (int c = 0; c < 16; ++c)
            latin[r][c] = uint8_t((r + c) % 16);
    EXPECT_FALSE(isValidSudoku(latin));
}

TEST(Sudoku, GeneratedSolutionsAreValidAndDistinct) {
    std::set<Sudoku4> seen;
    for (uint32_t seed = 0; seed < 500; ++seed) {
        Sudoku4 s = transformSudoku(kPaperSudoku4, seed);
        ASSERT_TRUE(isValidSudoku(s)) << "seed " << seed;
        seen.insert(s);
        EXPECT_EQ(transformSudoku(kPaperSudoku4, seed), s); // deterministic
    }
    EXPECT_EQ(transformSudoku(kPaperSudoku4, 0), kPaperSudoku4);
    EXPECT_GT(seen.size(), 495u);
}
