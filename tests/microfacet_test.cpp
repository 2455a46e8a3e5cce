#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

#include "chi2.h"
#include "sampling/microfacet.h"

using namespace drt;

namespace {

constexpr int kSamples = 200000;
constexpr double kSignificance = 0.01;

glm::vec2 uniform2(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    float a = u(rng), b = u(rng);
    return {std::min(a, 0x1.fffffep-1f), std::min(b, 0x1.fffffep-1f)};
}

/// The view direction theta off +z in the xz plane.
glm::vec3 viewAt(float theta) {
    return {std::sin(theta), 0.0f, std::cos(theta)};
}

/// cos theta of the microfacet normal at fraction x of D's cdf (x = tan^2 / (alpha^2 + tan^2)):
/// cells whose edges follow it spread a sharp distribution over all of them.
double cosAtCdf(double x, double alpha) {
    double a2 = alpha * alpha;
    return std::sqrt((1.0 - x) / (1.0 + x * (a2 - 1.0)));
}

} // namespace

class GgxVisibleNormals : public ::testing::TestWithParam<std::tuple<float, float>> {};

// Histogram of the visible normals in (cos theta, phi) cells against the pdf integrated over each
// cell (midpoint rule in d(cos theta) d phi).
TEST_P(GgxVisibleNormals, MatchNormalPdfChiSquare) {
    auto [alpha, theta] = GetParam();
    glm::vec3 wo = viewAt(theta);
    std::mt19937 rng(11);
    const int nTheta = 16, nPhi = 32;
    std::vector<double> obs(nTheta * nPhi, 0.0), exp(nTheta * nPhi, 0.0);
    std::vector<double> edge(nTheta + 1);
    for (int t = 0; t <= nTheta; ++t)
        edge[t] = cosAtCdf(double(t) / nTheta, alpha);
    for (int i = 0; i < kSamples; ++i) {
        glm::vec3 h = sampleGgxVisibleNormal(wo, alpha, uniform2(rng));
        ASSERT_NEAR(glm::length(h), 1.0f, 1e-5f);
        ASSERT_GT(h.z, 0.0f);
        ASSERT_GE(glm::dot(h, wo), -1e-5f) << "a normal the view cannot see";
        float phi = std::atan2(h.y, h.x);
        if (phi < 0) phi += 2 * kPi;
        int ct = nTheta - 1;
        while (ct > 0 && double(h.z) > edge[ct])
            --ct;
        int cp = std::clamp(int(phi / (2 * kPi) * nPhi), 0, nPhi - 1);
        obs[ct * nPhi + cp] += 1;
    }
    const int steps = 48;
    for (int t = 0; t < nTheta; ++t)
        for (int p = 0; p < nPhi; ++p) {
            // Sub-cells even in D's cdf coordinate too (a sharp distribution's tail cell spans most
            // of the hemisphere).
            double sum = 0;
            for (int a = 0; a < steps; ++a) {
                double x = (t + double(a) / steps) / nTheta, dx = 1.0 / (nTheta * steps);
                double c1 = cosAtCdf(x, alpha), c0 = cosAtCdf(x + dx, alpha), c = 0.5 * (c0 + c1);
                double s = std::sqrt(std::max(0.0, 1 - c * c));
                for (int b = 0; b < steps / 4; ++b) {
                    double phi = 2 * kPi * (p + (b + 0.5) / (steps / 4)) / nPhi;
                    glm::vec3 h(float(s * std::cos(phi)), float(s * std::sin(phi)), float(c));
                    sum += ggxVisibleNormalPdf(wo, h, alpha) * (c1 - c0) * (2 * kPi / nPhi) / (steps / 4);
                }
            }
            exp[t * nPhi + p] = kSamples * sum;
        }
    EXPECT_GT(test::chi2Test(obs, exp), kSignificance) << "alpha " << alpha << " theta " << theta;
}

// Roughness from near-mirror to fully rough, views from normal to grazing.
INSTANTIATE_TEST_SUITE_P(AlphasAndViews, GgxVisibleNormals,
                         ::testing::Combine(::testing::Values(0.05f, 0.3f, 1.0f),
                                            ::testing::Values(0.0f, 0.8f, 1.4f)));

TEST(Microfacet, NormalDistributionAndVisibleNormalsIntegrateToOne) {
    // D's projected area is the surface's: the integral of D(h) cos(h) over the hemisphere is 1; the
    // visible normals' pdf integrates to 1 for any view (Smith's G1 normalises it).
    for (float alpha : {0.05f, 0.3f, 1.0f}) {
        const int nc = 4000, np = 64;
        double d = 0;
        // In x = D's cdf coordinate cells are even for sharp distributions too.
        for (int a = 0; a < nc; ++a) {
            double c0 = cosAtCdf(double(a + 1) / nc, alpha), c1 = cosAtCdf(double(a) / nc, alpha);
            double c = 0.5 * (c0 + c1);
            d += ggxD(float(c), alpha) * c * (c1 - c0) * 2 * kPi;
        }
        EXPECT_NEAR(d, 1.0, 2e-3) << "alpha " << alpha;
        for (float theta : {0.3f, 1.3f}) {
            glm::vec3 wo = viewAt(theta);
            double v = 0;
            for (int a = 0; a < nc; ++a) {
                double c0 = cosAtCdf(double(a + 1) / nc, alpha), c1 = cosAtCdf(double(a) / nc, alpha);
                double c = 0.5 * (c0 + c1), s = std::sqrt(1 - c * c);
                for (int p = 0; p < np; ++p) {
                    double phi = 2 * kPi * (p + 0.5) / np;
                    glm::vec3 h(float(s * std::cos(phi)), float(s * std::sin(phi)), float(c));
                    v += ggxVisibleNormalPdf(wo, h, alpha) * (c1 - c0) * 2 * kPi / np;
                }
            }
            EXPECT_NEAR(v, 1.0, 3e-3) << "alpha " << alpha << " theta " << theta;
        }
    }
}

TEST(Microfacet, VisibleNormalInverseRoundTrips) {
    std::mt19937 rng(12);
    for (float alpha : {0.05f, 0.5f, 1.0f})
        for (float theta : {0.0f, 0.7f, 1.5f}) {
            glm::vec3 wo = viewAt(theta);
            for (int i = 0; i < 500; ++i) {
                glm::vec2 u = uniform2(rng);
                glm::vec2 back = invertGgxVisibleNormal(wo, sampleGgxVisibleNormal(wo, alpha, u), alpha);
                // (u.y wraps at 1; where r is tiny, phi is lost to rounding)
                float dy = std::abs(back.y - u.y);
                EXPECT_NEAR(back.x, u.x, 2e-3f) << alpha << " " << theta;
                if (u.x > 1e-3f) {
                    EXPECT_LT(std::min(dy, 1.0f - dy), 2e-3f) << alpha << " " << theta;
                }
            }
        }
}

TEST(Microfacet, SmithMaskingMatchesItsClosedForms) {
    // G1 is 1 at normal incidence and falls toward grazing; G2 <= min(G1(o), G1(i)) and equals G1 when
    // one direction is the normal; V = G2 / (4 cosO cosI).
    for (float alpha : {0.1f, 0.6f, 1.0f}) {
        EXPECT_NEAR(ggxG1(1.0f, alpha), 1.0f, 1e-6f);
        EXPECT_LT(ggxG1(0.1f, alpha), ggxG1(0.5f, alpha));
        for (float co : {0.2f, 0.7f})
            for (float ci : {0.3f, 0.9f}) {
                float g2 = ggxG2(co, ci, alpha);
                EXPECT_LE(g2, std::min(ggxG1(co, alpha), ggxG1(ci, alpha)) + 1e-6f);
                EXPECT_NEAR(ggxVisibility(co, ci, alpha), g2 / (4 * co * ci), 1e-5f);
            }
        EXPECT_NEAR(ggxG2(1.0f, 0.4f, alpha), ggxG1(0.4f, alpha), 1e-6f);
    }
    // Lambda's closed form at tan theta = 1, alpha = 1: (sqrt(2) - 1) / 2.
    EXPECT_NEAR(ggxG1(std::sqrt(0.5f), 1.0f), 1.0 / (1.0 + (std::sqrt(2.0) - 1.0) / 2.0), 1e-6);
}
