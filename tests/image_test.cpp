// Display transform of 8-bit outputs: exposure, the filmic tone map, sRGB; float outputs linear.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <vector>

#include "common/error.h"
#include "renderer/film/image.h"
#include "renderer/film/metrics.h"

using namespace drt;

TEST(Image, FilmicToneMapIsMonotoneAndNeverClips) {
    // Strictly increasing from 0 and below 1 for any finite value; mid-grey lands mid-scale.
    float prev = toneMapChannel(0.0f, ToneMap::Filmic);
    EXPECT_EQ(prev, 0.0f);
    for (float x = 1e-3f; x < 1e4f; x *= 1.1f) {
        float y = toneMapChannel(x, ToneMap::Filmic);
        EXPECT_GT(y, prev) << x;
        EXPECT_LT(y, 1.0f) << x;
        prev = y;
    }
    float grey = linearToSrgb(toneMapChannel(0.18f, ToneMap::Filmic));
    EXPECT_GT(grey, 0.45f);
    EXPECT_LT(grey, 0.6f);
    // NaN, Inf and negative values display as black, never as NaN.
    EXPECT_EQ(toneMapChannel(NAN, ToneMap::Filmic), 0.0f);
    EXPECT_EQ(toneMapChannel(-1.0f, ToneMap::Filmic), 0.0f);
    EXPECT_EQ(toneMapChannel(INFINITY, ToneMap::Clamp), 0.0f);
}

TEST(Image, OverBrightPngKeepsItsGradationUnderTheDefaultToneMap) {
    // Whole stops from 1/16 to 16x white: with the default tone map each stays a distinct 8-bit
    // value below 255; clamped, every value from 1 up is 255.
    Image ramp(9, 1);
    for (int x = 0; x < 9; ++x)
        ramp.at(x, 0) = glm::vec3(std::exp2(float(x - 4)));
    std::string path = ::testing::TempDir() + "ramp.png";
    writeImage(ramp, path);
    Image back = readImage(path);
    for (int x = 1; x < 9; ++x)
        EXPECT_GT(back.at(x, 0).x, back.at(x - 1, 0).x) << x;
    EXPECT_LT(back.at(8, 0).x, 1.0f);
    writeImage(ramp, path, Display{0.0f, ToneMap::Clamp});
    Image clamped = readImage(path);
    for (int x = 0; x < 9; ++x)
        EXPECT_EQ(clamped.at(x, 0).x == 1.0f, x >= 4) << x;
}

TEST(Image, ExposureScalesPngAndLeavesExrLinear) {
    Image img(4, 4);
    for (auto& p : img.pixels)
        p = glm::vec3(0.125f);
    std::string png = ::testing::TempDir() + "exposure.png", exr = ::testing::TempDir() + "exposure.exr";
    // +2 EV on 0.125 clamps to 0.5 linear: sRGB 0.7354 (188/255).
    writeImage(img, png, Display{2.0f, ToneMap::Clamp});
    EXPECT_NEAR(readImage(png).at(1, 1).x, 188.0f / 255.0f, 1e-6f);
    writeImage(img, exr, Display{2.0f, ToneMap::Filmic});
    EXPECT_EQ(readImage(exr).at(1, 1).x, 0.125f);
    EXPECT_EQ(parseToneMap("filmic", "--tonemap"), ToneMap::Filmic);
    EXPECT_THROW(parseToneMap("aces", "--tonemap"), Error);
}

TEST(Image, Srgb8TableEqualsTheCurveForEveryValue) {
    // toSrgb8's step table against the tone map and sRGB curve value by value: every 61st float in
    // [0, 1] (17 M values, each step of the 255 among them), values over 1, NaN, Inf and negatives;
    // both tone maps and two exposures.
    std::vector<float> in;
    for (uint32_t b = 0; b <= 0x3f800000u; b += 61) {
        float f;
        std::memcpy(&f, &b, 4);
        in.push_back(f);
    }
    for (float x : {1.0f, 1.5f, 16.0f, 1e9f, 1e30f, NAN, INFINITY, -INFINITY, -0.5f, -0.0f})
        in.push_back(x);
    std::vector<unsigned char> out(in.size());
    for (ToneMap t : {ToneMap::Clamp, ToneMap::Filmic})
        for (float ev : {0.0f, -1.5f}) {
            Display d{ev, t};
            toSrgb8(in.data(), in.size(), d, out.data());
            size_t wrong = 0;
            for (size_t k = 0; k < in.size(); ++k)
                wrong += out[k] != srgbCode(toneMapChannel(in[k] * std::exp2(ev), t));
            EXPECT_EQ(wrong, 0u) << int(t) << " " << ev;
        }
    // The codes' ends and a known value: linear 0.5 is sRGB 0.7354, 187.5 rounded to 188.
    EXPECT_EQ(srgbCode(0.0f), 0);
    EXPECT_EQ(srgbCode(1.0f), 255);
    EXPECT_EQ(srgbCode(0.5f), 188);
}

TEST(Image, SeveralFilesAtOnceAllOrNone) {
    // One image to an EXR and a PNG at once: each as written alone (the EXR with either codec); a
    // second path in a missing folder fails the call and leaves no file, temporary or placed.
    Image img(37, 23);
    for (int y = 0; y < 23; ++y)
        for (int x = 0; x < 37; ++x)
            img.at(x, y) = glm::vec3(0.01f * float(x), 0.3f * float(y % 3), std::exp2(float(x - y) * 0.3f));
    std::string dir = ::testing::TempDir() + "many/";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    writeImages(img, {dir + "a.exr", dir + "a.png"}, Display{});
    writeImage(img, dir + "b.png");
    EXPECT_EQ(readImage(dir + "a.exr").pixels, img.pixels);
    EXPECT_EQ(readImage(dir + "a.png").pixels, readImage(dir + "b.png").pixels);
    Encoding raw{"none"};
    writeImages(img, {dir + "raw.exr"}, Display{}, raw);
    EXPECT_EQ(readImage(dir + "raw.exr").pixels, img.pixels);
    EXPECT_GT(std::filesystem::file_size(dir + "raw.exr"), std::filesystem::file_size(dir + "a.exr"));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    EXPECT_THROW(writeImages(img, {dir + "c.exr", dir + "missing/c.png"}, Display{}), Error);
    EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(Image, Rgba8ForTheWindowMatchesThePngWithinOneStep) {
    // The window's display conversion against writeImage's PNG: a ramp over 24 stops, exposure
    // +1, both tone maps, NaN/Inf/negative as black; at most one 8-bit step apart, alpha 255.
    Image img(300, 2);
    for (int x = 0; x < 300; ++x)
        img.at(x, 0) = glm::vec3(std::exp2(float(x) * 0.08f - 12.0f), float(x) / 300.0f, 0.5f);
    img.at(0, 1) = glm::vec3(NAN, INFINITY, -1.0f);
    img.at(1, 1) = glm::vec3(1e30f, 1e38f, 1e9f); // finite but huge (also after the exposure): white
    for (ToneMap t : {ToneMap::Filmic, ToneMap::Clamp}) {
        Display d{1.0f, t};
        std::vector<unsigned char> rgba;
        toRgba8(img, d, rgba);
        ASSERT_EQ(rgba.size(), img.pixels.size() * 4);
        std::string path = ::testing::TempDir() + "rgba8.png";
        writeImage(img, path, d);
        Image png = readImage(path);
        int worst = 0;
        for (size_t i = 0; i < img.pixels.size(); ++i) {
            for (int c = 0; c < 3; ++c) {
                int want = int(std::lround(png.pixels[i][c] * 255.0f));
                worst = std::max(worst, std::abs(int(rgba[4 * i + size_t(c)]) - want));
            }
            EXPECT_EQ(rgba[4 * i + 3], 255);
        }
        EXPECT_LE(worst, 1);
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(rgba[size_t(4 * 300 + c)], 0) << c; // pixel (0, 1): black
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(rgba[size_t(4 * 301 + c)], 255) << c; // pixel (1, 1): white
    }
}

TEST(Image, BgraOrderSwapsRedAndBlueOnly) {
    // The window's texture bytes (B, G, R, A) against the default order, pixel for pixel; a ramp
    // whose channels differ everywhere, so that a swap that did not happen shows.
    Image img(256, 1);
    for (int x = 0; x < 256; ++x)
        img.at(x, 0) = glm::vec3(float(x) / 255.0f, 0.5f * float(x) / 255.0f, 1.0f - float(x) / 255.0f);
    std::vector<unsigned char> rgba, bgra;
    toRgba8(img, Display{0.0f, ToneMap::Clamp, ByteOrder::Rgba}, rgba);
    toRgba8(img, Display{0.0f, ToneMap::Clamp, ByteOrder::Bgra}, bgra);
    ASSERT_EQ(bgra.size(), rgba.size());
    int differing = 0;
    for (size_t i = 0; i < rgba.size(); i += 4) {
        EXPECT_EQ(bgra[i], rgba[i + 2]);
        EXPECT_EQ(bgra[i + 1], rgba[i + 1]);
        EXPECT_EQ(bgra[i + 2], rgba[i]);
        EXPECT_EQ(bgra[i + 3], 255);
        differing += rgba[i] != rgba[i + 2] ? 1 : 0;
    }
    EXPECT_GT(differing, 250);
}

namespace {

/// A size x size grey image: 0.5 plus uniform noise in [-0.5, 0.5) (a fixed LCG stream from `seed`, the
/// same for every call with it) plus pattern(x, y).
Image noisyImage(int size, uint32_t seed, const std::function<float(int, int)>& pattern) {
    Image img(size, size);
    uint32_t state = seed;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            state = state * 1664525u + 1013904223u;
            img.at(x, y) = glm::vec3(0.5f + (float(state >> 8) / 16777216.0f - 0.5f) + pattern(x, y));
        }
    return img;
}

/// A faint pattern repeating every `period` pixels in x and y (a tenth of the noise's range).
float periodic(int x, int y, int period) {
    return 0.03f * std::sin(float(x % period) * 1.3f + float(y % period) * 0.7f);
}

} // namespace

TEST(Metrics, SpectralPeakIsLowForNoiseAndHighForAPeriod) {
    // White noise: the largest of about 32,000 exponentially distributed power ratios, ln(32768) / ln 2
    // = 15 (9-30 allowed). A faint 16-pixel pattern and a faint stripe of period 5, each a tenth of the
    // noise, put their power in a few frequencies (the stripe's spread over those about bin 51.2):
    // many times that.
    const int size = 256;
    Image ref(size, size);
    for (glm::vec3& p : ref.pixels)
        p = glm::vec3(0.5f);
    double white = spectralPeak(noisyImage(size, 777u, [](int, int) { return 0.0f; }), ref);
    EXPECT_GT(white, 9.0);
    EXPECT_LT(white, 30.0);
    Image lattice = noisyImage(size, 777u, [](int x, int y) { return periodic(x, y, 16); });
    Image stripes = noisyImage(
        size, 777u, [](int x, int) { return 0.03f * std::sin(float(x) * 2.0f * float(M_PI) / 5.0f); });
    EXPECT_GT(spectralPeak(lattice, ref), 5.0 * white);
    EXPECT_GT(spectralPeak(stripes, ref), 5.0 * white);
}

TEST(Metrics, TilePeriodicityIsChiSquareForNoiseAndLargeForALattice) {
    // White noise: the statistic is chi-square with 256 degrees of freedom (mean 256, sd 22.6);
    // the same noise plus a faint pattern repeating every 16 pixels (a tenth of the noise) is many
    // deviations above; a pattern of another period (17) is not counted as the tile's.
    const int size = 256;
    Image ref(size, size);
    for (glm::vec3& p : ref.pixels)
        p = glm::vec3(0.5f);
    Image noise = noisyImage(size, 12345u, [](int, int) { return 0.0f; });
    Image lattice = noisyImage(size, 12345u, [](int x, int y) { return periodic(x, y, 16); });
    Image other = noisyImage(size, 12345u, [](int x, int y) { return periodic(x, y, 17); });
    double sd = 16.0 * std::sqrt(2.0);
    EXPECT_NEAR(tilePeriodicity(noise, ref, 16), 256.0, 4.0 * sd);
    EXPECT_GT(tilePeriodicity(lattice, ref, 16), 256.0 + 10.0 * sd);
    EXPECT_NEAR(tilePeriodicity(other, ref, 16), 256.0, 4.0 * sd);
}
