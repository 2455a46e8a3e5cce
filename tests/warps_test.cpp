#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "chi2.h"
#include "sampling/fastmath.h"
#include "sampling/warps.h"

using namespace drt;

namespace {

constexpr int kSamples = 200000;
constexpr double kSignificance = 0.01;

/// Integrates f over the rectangle [x0,x1]x[y0,y1] with an n x n midpoint rule.
double integrate(const std::function<double(double, double)>& f, double x0, double x1, double y0, double y1,
                 int n = 16) {
    double sum = 0, dx = (x1 - x0) / n, dy = (y1 - y0) / n;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            sum += f(x0 + (i + 0.5) * dx, y0 + (j + 0.5) * dy);
    return sum * dx * dy;
}

glm::vec2 uniform2(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    float a = u(rng), b = u(rng);
    return {std::min(a, 0x1.fffffep-1f), std::min(b, 0x1.fffffep-1f)};
}

} // namespace

/// Chi-square p-value of a disc warp's samples against the uniform-disc pdf on a 20x20 grid.
double diskChi2(const std::function<glm::vec2(glm::vec2)>& warp, uint32_t seed) {
    std::mt19937 rng(seed);
    const int n = 20; // cells on [-1,1]^2
    std::vector<double> obs(n * n, 0.0), exp(n * n, 0.0);
    for (int i = 0; i < kSamples; ++i) {
        glm::vec2 p = warp(uniform2(rng));
        EXPECT_LE(glm::length(p), 1.0f + 1e-6f);
        int cx = std::clamp(int((p.x + 1) * 0.5 * n), 0, n - 1),
            cy = std::clamp(int((p.y + 1) * 0.5 * n), 0, n - 1);
        obs[cy * n + cx] += 1;
    }
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
            exp[y * n + x] =
                kSamples *
                integrate([](double a, double b) { return a * a + b * b <= 1 ? uniformDiskPdf() : 0.0; },
                          -1 + 2.0 * x / n, -1 + 2.0 * (x + 1) / n, -1 + 2.0 * y / n, -1 + 2.0 * (y + 1) / n,
                          64);
    return test::chi2Test(obs, exp);
}

TEST(Warps, DiskMatchesPdfChiSquare) {
    EXPECT_GT(diskChi2(sampleUniformDisk, 1), kSignificance);
}

TEST(Warps, DiskRejectsWrongPdf) {
    // The test itself must fail a wrong warp: r = u1 (not sqrt) concentrates samples at the centre.
    auto wrong = [](glm::vec2 u) {
        return u.y * glm::vec2(std::cos(2 * kPi * u.x), std::sin(2 * kPi * u.x));
    };
    EXPECT_LT(diskChi2(wrong, 2), 1e-6);
}

TEST(Warps, DiskInverseRoundTrips) {
    std::mt19937 rng(3);
    for (int i = 0; i < 1000; ++i) {
        glm::vec2 u = uniform2(rng);
        glm::vec2 back = invertUniformDisk(sampleUniformDisk(u));
        EXPECT_NEAR(back.y, u.y, 1e-5f);
        if (u.y > 1e-3f) {
            EXPECT_NEAR(std::fmod(back.x - u.x + 1.5f, 1.0f) - 0.5f, 0.0f, 1e-4f);
        }
    }
}

TEST(Warps, RectangleMatchesPdfChiSquare) {
    std::mt19937 rng(4);
    const int n = 16;
    std::vector<double> obs(n * n, 0.0), exp(n * n, kSamples * centeredSquarePdf() / (n * n));
    for (int i = 0; i < kSamples; ++i) {
        glm::vec2 p = sampleCenteredSquare(uniform2(rng));
        ASSERT_GE(p.x, -0.5f);
        ASSERT_LT(p.x, 0.5f);
        obs[std::clamp(int((p.y + 0.5f) * n), 0, n - 1) * n + std::clamp(int((p.x + 0.5f) * n), 0, n - 1)] +=
            1;
        glm::vec2 u = invertCenteredSquare(p);
        ASSERT_NEAR(sampleCenteredSquare(u).x, p.x, 1e-6f);
    }
    EXPECT_GT(test::chi2Test(obs, exp), kSignificance);
}

class PhongLobe : public ::testing::TestWithParam<float> {};

TEST_P(PhongLobe, MatchesPdfChiSquare) {
    float exponent = GetParam();
    std::mt19937 rng(5);
    const int nTheta = 16, nPhi = 32;
    // Cells in (cos theta, phi) on the upper hemisphere; the cos theta edges follow the lobe's cdf
    // (cos^(n+1) uniform), so that sharp lobes (2048, 4096) still spread over every cell.
    auto edge = [&](int t) { return std::pow(double(t) / nTheta, 1.0 / (double(exponent) + 1.0)); };
    std::vector<double> obs(nTheta * nPhi, 0.0), exp(nTheta * nPhi, 0.0);
    for (int i = 0; i < kSamples; ++i) {
        glm::vec3 w = samplePhongLobe(uniform2(rng), exponent);
        ASSERT_NEAR(glm::length(w), 1.0f, 1e-5f);
        ASSERT_GE(w.z, 0.0f);
        float phi = std::atan2(w.y, w.x);
        if (phi < 0) phi += 2 * kPi;
        int ct = std::clamp(int(std::pow(double(w.z), double(exponent) + 1.0) * nTheta), 0, nTheta - 1);
        int cp = std::clamp(int(phi / (2 * kPi) * nPhi), 0, nPhi - 1);
        obs[ct * nPhi + cp] += 1;
    }
    // Solid angle d omega = d(cos theta) d phi.
    // The pdf does not depend on phi: integrate it over each cos theta band (fine midpoint steps,
    // the sharp lobes rise steeply inside their bands), then share the band out over phi.
    for (int t = 0; t < nTheta; ++t) {
        const int steps = 4096;
        double a = edge(t), b = edge(t + 1), band = 0;
        for (int k = 0; k < steps; ++k)
            band += phongLobePdf(float(a + (k + 0.5) * (b - a) / steps), exponent);
        band *= (b - a) / steps * 2 * kPi;
        for (int p = 0; p < nPhi; ++p)
            exp[t * nPhi + p] = kSamples * band / nPhi;
    }
    EXPECT_GT(test::chi2Test(obs, exp), kSignificance) << "exponent " << exponent;
}

INSTANTIATE_TEST_SUITE_P(Exponents, PhongLobe, ::testing::Values(1.0f, 10.0f, 100.0f, 2048.0f, 4096.0f));

TEST(Warps, PhongLobePdfIntegratesToOne) {
    for (float n : {0.0f, 1.0f, 32.0f, 2048.0f}) {
        double sum = 0;
        const int steps = 200000;
        for (int i = 0; i < steps; ++i)
            sum += phongLobePdf(float((i + 0.5) / steps), n) * 2 * kPi / steps;
        EXPECT_NEAR(sum, 1.0, 1e-3) << "exponent " << n;
    }
}

TEST(Warps, PhongLobeInverseRoundTrips) {
    std::mt19937 rng(6);
    for (int i = 0; i < 1000; ++i) {
        glm::vec2 u = uniform2(rng);
        glm::vec2 back = invertPhongLobe(samplePhongLobe(u, 20.0f), 20.0f);
        EXPECT_NEAR(back.y, u.y, 2e-4f);
    }
}

class UniformCone : public ::testing::TestWithParam<float> {};

/// 1 - cos(half) without cancellation.
float versine(double half) {
    return float(2.0 * std::sin(0.5 * half) * std::sin(0.5 * half));
}

// Histogram of the cone's samples in (1 - cos theta, phi) cells against the pdf integrated over
// each (the pdf is constant: a cell's share is its solid angle over the cone's).
TEST_P(UniformCone, MatchesPdfChiSquare) {
    float versMax = versine(GetParam());
    std::mt19937 rng(7);
    const int nTheta = 16, nPhi = 32;
    std::vector<double> obs(nTheta * nPhi, 0.0), exp(nTheta * nPhi, 0.0);
    for (int i = 0; i < kSamples; ++i) {
        glm::vec3 w = sampleUniformCone(uniform2(rng), versMax);
        ASSERT_NEAR(glm::length(w), 1.0f, 1e-5f);
        float phi = std::atan2(w.y, w.x);
        if (phi < 0) phi += 2 * kPi;
        double vers = (double(w.x) * w.x + double(w.y) * w.y) / (1.0 + double(w.z));
        ASSERT_LE(vers, versMax * (1.0 + 1e-5));
        int ct = std::clamp(int(vers / versMax * nTheta), 0, nTheta - 1);
        int cp = std::clamp(int(phi / (2 * kPi) * nPhi), 0, nPhi - 1);
        obs[ct * nPhi + cp] += 1;
    }
    // A cell's solid angle: d(1 - cos theta) d phi.
    double cell = double(versMax) / nTheta * 2 * kPi / nPhi;
    for (int t = 0; t < nTheta; ++t)
        for (int p = 0; p < nPhi; ++p)
            exp[t * nPhi + p] =
                kSamples * double(uniformConePdf(versMax * (t + 0.5f) / nTheta, versMax)) * cell;
    EXPECT_GT(test::chi2Test(obs, exp), kSignificance) << "half-angle " << GetParam();
}

// Half-angles from the sun's (0.27 degrees) to a 30-degree diameter's and a hemisphere's.
INSTANTIATE_TEST_SUITE_P(HalfAngles, UniformCone, ::testing::Values(0.0046f, 0.26f, 0.8f, 1.5707963f));

TEST(Warps, UniformConePdfIntegratesToOneAndInverts) {
    for (float half : {0.0046f, 0.26f, 1.2f}) {
        float versMax = versine(half);
        // The pdf over 1 - cos theta in [0, 2 versMax] (zero past the cone).
        double sum = 0;
        const int steps = 400000;
        for (int i = 0; i < steps; ++i)
            sum += uniformConePdf(float(2.0 * versMax * (i + 0.5) / steps), versMax) * 2 * kPi * 2.0 *
                   versMax / steps;
        EXPECT_NEAR(sum, 1.0, 1e-4) << "half-angle " << half;
        std::mt19937 rng(8);
        for (int i = 0; i < 200; ++i) {
            glm::vec2 u = uniform2(rng);
            glm::vec2 back = invertUniformCone(sampleUniformCone(u, versMax), versMax);
            EXPECT_NEAR(back.x, u.x, 1e-4f);
            EXPECT_NEAR(back.y, u.y, 1e-4f);
        }
    }
}

TEST(Frame, OrthonormalAroundEveryAxisAndNearE0) {
    std::vector<glm::vec3> hard = {{1, 0, 0},
                                   {-1, 0, 0},
                                   {0, 1, 0},
                                   {0, 0, 1},
                                   {0, 0, -1},
                                   glm::normalize(glm::vec3(1, 1e-7f, 0)),
                                   glm::normalize(glm::vec3(1, 0, 1e-4f)),
                                   glm::normalize(glm::vec3(-1, 1e-6f, 1e-6f)),
                                   glm::normalize(glm::vec3(0.9f, 0.43589f, 0))};
    std::mt19937 rng(7);
    for (int i = 0; i < 1000; ++i) {
        std::normal_distribution<float> g;
        hard.push_back(glm::normalize(glm::vec3(g(rng), g(rng), g(rng))));
    }
    for (glm::vec3 w : hard) {
        Frame f = Frame::aroundDirection(w);
        EXPECT_NEAR(glm::length(f.u), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::length(f.v), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(f.u, f.v), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(f.u, f.w), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(f.v, f.w), 0.0f, 1e-5f);
        // Right-handed, so the lobe's +z maps onto w.
        EXPECT_NEAR(glm::dot(glm::cross(f.u, f.v), f.w), 1.0f, 1e-5f);
        glm::vec3 back = f.toWorld(f.toLocal(glm::vec3(0.3f, -0.2f, 0.9f)));
        EXPECT_NEAR(back.x, 0.3f, 1e-5f);
        ASSERT_TRUE(std::isfinite(f.u.x) && std::isfinite(f.v.y));
    }
}

TEST(Fresnel, SchlickLimits) {
    float r0 = fresnelR0(1.0f, 1.5f);
    EXPECT_NEAR(r0, 0.04f, 1e-6f);
    EXPECT_FLOAT_EQ(schlick(1.0f, r0), r0);    // normal incidence
    EXPECT_FLOAT_EQ(schlick(0.0f, r0), 1.0f);  // grazing incidence
    EXPECT_FLOAT_EQ(schlick(-0.1f, r0), 1.0f); // below the horizon clamps to grazing
    EXPECT_FLOAT_EQ(schlick(1.5f, r0), r0);    // round-off above 1 clamps
    float prev = 1.0f;
    for (int i = 0; i <= 100; ++i) { // monotone in the angle
        float f = schlick(i / 100.0f, r0);
        EXPECT_LE(f, prev + 1e-7f);
        prev = f;
    }
}

TEST(Fresnel, DielectricLimitsAndBrewster) {
    // Normal incidence: ((n1 - n2) / (n1 + n2))^2 from either side; matched indices: 0 at every angle.
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f, 1.0f / 1.5f), 0.04f, 1e-6f);
    EXPECT_NEAR(fresnelDielectric(1.0f, 1.0f, 1.5f), 0.04f, 1e-6f);
    for (float c : {1.0f, 0.5f, 0.01f})
        EXPECT_EQ(fresnelDielectric(c, c, 1.0f), 0.0f) << c;
    // At Brewster's angle (tan = n2 / n1) the p part vanishes: R = Rs / 2, with Rs = cos^2(2 theta)
    // for 1 -> 1.5 (theta_i + theta_t = 90 degrees).
    float thetaB = std::atan(1.5f), cosI = std::cos(thetaB), sinT = std::sin(thetaB) / 1.5f;
    float cosT = std::sqrt(1.0f - sinT * sinT);
    float rs = (cosI - 1.5f * cosT) / (cosI + 1.5f * cosT);
    EXPECT_NEAR(fresnelDielectric(cosI, cosT, 1.0f / 1.5f), 0.5f * rs * rs, 1e-6f);
    // Grazing incidence reflects everything.
    EXPECT_NEAR(fresnelDielectric(0.0f, std::sqrt(1.0f - 1.0f / 2.25f), 1.0f / 1.5f), 1.0f, 1e-6f);
}

TEST(Fresnel, TotalInternalReflection) {
    // Leaving glass (eta = 1.5) the critical angle is asin(1/1.5) = 41.8 degrees.
    glm::vec3 n(0, 0, 1), out;
    float crit = std::asin(1.0f / 1.5f);
    glm::vec3 below(std::sin(crit - 0.01f), 0, -std::cos(crit - 0.01f));
    glm::vec3 above(std::sin(crit + 0.01f), 0, -std::cos(crit + 0.01f));
    EXPECT_TRUE(refractDirection(below, n, 1.5f, out));
    EXPECT_NEAR(glm::length(out), 1.0f, 1e-5f);
    EXPECT_FALSE(refractDirection(above, n, 1.5f, out));
    // Grazing entry into glass always refracts, at most at the critical angle.
    glm::vec3 grazing = glm::normalize(glm::vec3(1, 0, -1e-6f));
    ASSERT_TRUE(refractDirection(grazing, n, 1.0f / 1.5f, out));
    EXPECT_NEAR(std::asin(out.x), crit, 1e-3f);
    // Snell's law at 30 degrees.
    glm::vec3 d(std::sin(0.5236f), 0, -std::cos(0.5236f));
    ASSERT_TRUE(refractDirection(d, n, 1.0f / 1.5f, out));
    EXPECT_NEAR(std::sin(0.5236f), 1.5f * out.x, 1e-5f);
}

TEST(Warps, ReflectionIsMirror) {
    glm::vec3 n(0, 1, 0), d = glm::normalize(glm::vec3(1, -1, 0));
    glm::vec3 r = reflectDirection(d, n);
    EXPECT_NEAR(r.x, d.x, 1e-6f);
    EXPECT_NEAR(r.y, -d.y, 1e-6f);
}

TEST(FastMath, SinCos2PiMatchesLibm) {
    double worst = 0;
    for (int i = 0; i < 100000; ++i) {
        float u = float(i) / 100000.0f, s, c;
        sinCos2Pi(u, s, c);
        worst = std::max({worst, std::abs(double(s) - std::sin(2 * M_PI * u)),
                          std::abs(double(c) - std::cos(2 * M_PI * u))});
    }
    EXPECT_LT(worst, 5e-7);
    float s, c;
    sinCos2Pi(0.25f, s, c);
    EXPECT_EQ(s, 1.0f);
    EXPECT_EQ(c, 0.0f);
}

TEST(FastMath, Exp2MatchesLibmAndClampsItsRange) {
    // Relative error against double exp2 over the normal range, on a grid and at the ends.
    double worst = 0;
    for (int i = -126000; i <= 127000; i += 7) {
        float z = float(i) / 1000.0f;
        worst = std::max(worst, std::abs(double(fastExp2(z)) / std::exp2(double(z)) - 1.0));
    }
    EXPECT_LT(worst, 3e-7);
    EXPECT_EQ(fastExp2(0.0f), 1.0f);
    EXPECT_EQ(fastExp2(10.0f), 1024.0f);
    EXPECT_EQ(fastExp2(-126.0f), std::ldexp(1.0f, -126));
    // Below -126 (no denormals) 0, above 128 +inf, and the clamp's ends themselves.
    for (float z : {-126.6f, -127.0f, -500.0f, -1e30f, -INFINITY})
        EXPECT_EQ(fastExp2(z), 0.0f) << z;
    for (float z : {128.0f, 129.0f, 1e30f, INFINITY})
        EXPECT_EQ(fastExp2(z), INFINITY) << z;
    EXPECT_TRUE(std::isfinite(fastExp2(127.4f)));
}

TEST(FastMath, Log2AndPowMatchLibm) {
    double worstLog = 0, worstPow = 0;
    for (int i = 1; i < 200000; ++i) {
        float x = std::ldexp(float(i) / 200000.0f + 0.5f, (i % 61) - 30); // mantissas of every octave
        double l = std::log2(double(x));
        worstLog = std::max(worstLog, std::abs(double(fastLog2(x)) - l) / std::max(1.0, std::abs(l)));
    }
    // Near 1, where pow with large exponents needs log2's relative accuracy.
    for (float x : {1.0f - 0x1p-24f, 1.0f + 0x1p-23f, 0.999f, 1.001f}) {
        double l = std::log2(double(x));
        EXPECT_NEAR(fastLog2(x) / l, 1.0, 1e-5) << x;
    }
    EXPECT_EQ(fastLog2(1.0f), 0.0f);
    EXPECT_EQ(fastLog2(8.0f), 3.0f);
    // Either side of sqrt(2), where the mantissa moves to the next octave, and a denormal-free low end.
    for (uint32_t b :
         {0x3fb504f2u, 0x3fb504f3u, 0x3fb504f4u, 0x3f3504f3u, 0x3f3504f4u, 0x00800000u, 0x7f7fffffu}) {
        float x;
        std::memcpy(&x, &b, 4);
        double l = std::log2(double(x));
        EXPECT_NEAR(fastLog2(x), l, 2e-7 * std::max(1.0, std::abs(l))) << b;
    }
    // The Phong lobes' pow: cosines in (0, 1] to exponents up to 2048.
    for (float n : {1.0f, 20.0f, 80.0f, 300.0f, 2048.0f})
        for (int i = 1; i <= 1000; ++i) {
            float c = 1.0f - float(i) * 1e-4f;
            double ref = std::pow(double(c), double(n));
            if (ref < 1e-30) continue;
            worstPow = std::max(worstPow, std::abs(double(fastPow(c, n)) / ref - 1.0));
        }
    EXPECT_LT(worstLog, 2e-7);
    EXPECT_LT(worstPow, 2e-5);
    EXPECT_EQ(fastPow(0.0f, 80.0f), 0.0f);
    EXPECT_EQ(fastPow(1.0f, 2048.0f), 1.0f);
}

TEST(FastMath, AllFiniteFindsEveryNaNAndInfinity) {
    // Finite values up to the largest float pass; one NaN, +Inf or -Inf anywhere fails, at every
    // position of arrays longer and shorter than a vector.
    for (size_t n : {1u, 7u, 16u, 48u, 100u}) {
        std::vector<float> v(n);
        for (size_t i = 0; i < n; ++i)
            v[i] = (i % 2 ? -1.0f : 1.0f) * std::ldexp(1.0f, int(i % 200) - 100);
        v[0] = 3.40282347e38f;
        EXPECT_TRUE(allFinite(v.data(), n)) << n;
        for (float bad : {NAN, INFINITY, -INFINITY})
            for (size_t at = 0; at < n; ++at) {
                std::vector<float> w = v;
                w[at] = bad;
                EXPECT_FALSE(allFinite(w.data(), n)) << n << " " << at << " " << bad;
            }
    }
    EXPECT_TRUE(allFinite(nullptr, 0));
}
