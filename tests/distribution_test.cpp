// Piecewise-constant densities and the hemisphere/sphere warps the environment light samples with:
// chi-square of samples against their pdf, pdfs that integrate to one, inverses that round-trip.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "chi2.h"
#include "sampling/distribution.h"
#include "sampling/warps.h"

using namespace drt;

namespace {

constexpr int kSamples = 200000;
constexpr double kSignificance = 0.01;

glm::vec2 uniform2(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    float a = u(rng), b = u(rng);
    return {std::min(a, 0x1.fffffep-1f), std::min(b, 0x1.fffffep-1f)};
}

/// A 7 x 5 grid of weights with empty cells, an empty row and one bright cell.
std::vector<float> unevenWeights() {
    std::vector<float> w(35);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (float& x : w)
        x = u(rng) < 0.25f ? 0.0f : u(rng);
    for (int x = 0; x < 7; ++x)
        w[size_t(2 * 7 + x)] = 0.0f; // row 2 empty
    w[size_t(4 * 7 + 3)] = 20.0f;
    return w;
}

/// Chi-square p-value of a 2D density's samples on a 28 x 20 histogram (4 x 4 cells per grid cell:
/// the density must also be uniform inside each cell) against its pdf.
double distribution2DChi2(const PiecewiseConstant2D& d, const std::function<float(glm::vec2)>& pdf) {
    const int nx = 28, ny = 20;
    std::vector<double> obs(nx * ny, 0.0), exp(nx * ny, 0.0);
    std::mt19937 rng(11);
    for (int i = 0; i < kSamples; ++i) {
        float p;
        glm::vec2 s = d.sample(uniform2(rng), &p);
        EXPECT_NEAR(p, d.pdf(s), 1e-4f * p);
        obs[size_t(std::min(int(s.y * ny), ny - 1) * nx + std::min(int(s.x * nx), nx - 1))] += 1;
    }
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x)
            exp[size_t(y * nx + x)] = kSamples * pdf({(x + 0.5f) / nx, (y + 0.5f) / ny}) / (nx * ny);
    return test::chi2Test(obs, exp);
}

} // namespace

TEST(Distribution, PiecewiseConstant2DMatchesPdfChiSquare) {
    PiecewiseConstant2D d(unevenWeights(), 7, 5);
    EXPECT_GT(distribution2DChi2(d, [&](glm::vec2 p) { return d.pdf(p); }), kSignificance);
}

TEST(Distribution, PiecewiseConstant2DPdfIsTheWeightsNormalised) {
    std::vector<float> w = unevenWeights();
    PiecewiseConstant2D d(w, 7, 5);
    double sum = 0;
    for (float x : w)
        sum += x;
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x)
            EXPECT_NEAR(d.pdf({(x + 0.3f) / 7, (y + 0.6f) / 5}), w[size_t(y * 7 + x)] / sum * 35.0, 1e-4)
                << x << ", " << y;
}

TEST(Distribution, PiecewiseConstant2DRejectsAWrongPdf) {
    // The same samples against the uniform density: the test can fail.
    PiecewiseConstant2D d(unevenWeights(), 7, 5);
    EXPECT_LT(distribution2DChi2(d, [](glm::vec2) { return 1.0f; }), 1e-6);
}

TEST(Distribution, PiecewiseConstant2DInverseRoundTrips) {
    PiecewiseConstant2D d(unevenWeights(), 7, 5);
    std::mt19937 rng(5);
    for (int i = 0; i < 1000; ++i) {
        glm::vec2 u = uniform2(rng);
        float p;
        glm::vec2 s = d.sample(u, &p);
        glm::vec2 back = d.invert(s);
        EXPECT_NEAR(back.x, u.x, 1e-4f);
        EXPECT_NEAR(back.y, u.y, 1e-4f);
    }
}

TEST(Distribution, AllZeroWeightsAreUniform) {
    PiecewiseConstant1D d(std::vector<float>(8, 0.0f));
    float p;
    int cell;
    EXPECT_NEAR(d.sample(0.3f, &p, &cell), 0.3f, 1e-6f);
    EXPECT_FLOAT_EQ(p, 1.0f);
    EXPECT_EQ(cell, 2);
}

TEST(Warps, CosineHemisphereMatchesPdfChiSquare) {
    // Histogram over (phi, cos theta) cells; the pdf integrated over a cell is exact in cos^2.
    const int nPhi = 16, nCos = 16;
    std::vector<double> obs(nPhi * nCos, 0.0), exp(nPhi * nCos, 0.0);
    std::mt19937 rng(7);
    for (int i = 0; i < kSamples; ++i) {
        glm::vec3 w = sampleCosineHemisphere(uniform2(rng));
        EXPECT_NEAR(glm::length(w), 1.0f, 1e-5f);
        float phi = std::atan2(w.y, w.x) + kPi;
        int a = std::min(int(phi / (2 * kPi) * nPhi), nPhi - 1), b = std::min(int(w.z * nCos), nCos - 1);
        obs[size_t(b * nPhi + a)] += 1;
    }
    for (int b = 0; b < nCos; ++b) {
        double c0 = double(b) / nCos, c1 = double(b + 1) / nCos;
        for (int a = 0; a < nPhi; ++a)
            exp[size_t(b * nPhi + a)] = kSamples * (c1 * c1 - c0 * c0) / nPhi; // int cos/pi dOmega
    }
    EXPECT_GT(test::chi2Test(obs, exp), kSignificance);
}

TEST(Warps, UniformSphereAndCosineHemisphereInvert) {
    std::mt19937 rng(9);
    for (int i = 0; i < 1000; ++i) {
        glm::vec2 u = uniform2(rng);
        glm::vec2 a = invertUniformSphere(sampleUniformSphere(u));
        glm::vec2 b = invertCosineHemisphere(sampleCosineHemisphere(u));
        EXPECT_NEAR(a.x, u.x, 1e-4f);
        EXPECT_NEAR(a.y, u.y, 1e-4f);
        EXPECT_NEAR(b.x, u.x, 1e-4f);
        EXPECT_NEAR(b.y, u.y, 1e-4f);
    }
}

TEST(Warps, UniformSphereMatchesPdfChiSquare) {
    const int nPhi = 16, nZ = 16;
    std::vector<double> obs(nPhi * nZ, 0.0), exp(nPhi * nZ, kSamples / double(nPhi * nZ));
    std::mt19937 rng(13);
    for (int i = 0; i < kSamples; ++i) {
        glm::vec3 w = sampleUniformSphere(uniform2(rng));
        float phi = std::atan2(w.y, w.x) + kPi;
        int a = std::min(int(phi / (2 * kPi) * nPhi), nPhi - 1);
        int b = std::min(int((w.z + 1.0f) * 0.5f * nZ), nZ - 1);
        obs[size_t(b * nPhi + a)] += 1;
    }
    EXPECT_GT(test::chi2Test(obs, exp), kSignificance);
}
