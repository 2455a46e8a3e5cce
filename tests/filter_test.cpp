// Reconstruction filters: their importance sampling against their densities (chi-square), the
// weighted samples' integral, and a rendered edge against each filter's closed-form edge response.
#include "chi2.h"
#include "render_helpers.h"

#include <random>

#include "renderer/film/filter.h"

namespace {

const FilterKind kAll[] = {FilterKind::Box, FilterKind::Gaussian, FilterKind::Mitchell,
                           FilterKind::BlackmanHarris};

/// The integral of f over [a, b] (fine midpoint rule).
double integral(const Filter& f, double a, double b) {
    const int n = 20000;
    double s = 0;
    for (int i = 0; i < n; ++i)
        s += f.evaluate(float(a + (b - a) * (i + 0.5) / n));
    return s * (b - a) / n;
}

} // namespace

TEST(Filter, ParametersArePbrtV4s) {
    Filter g(FilterKind::Gaussian), m(FilterKind::Mitchell), bh(FilterKind::BlackmanHarris);
    EXPECT_EQ(g.radius(), 1.5f);
    EXPECT_EQ(m.radius(), 2.0f);
    EXPECT_EQ(bh.radius(), 2.0f);
    // Gaussian of sigma 0.5 less its value at the radius: 0 there.
    EXPECT_NEAR(g.evaluate(0.0f), 1.0 - std::exp(-4.5), 1e-6);
    EXPECT_NEAR(g.evaluate(1.5f), 0.0, 1e-6);
    // Mitchell B = C = 1/3: 8/9 at the centre, 1/18 at half the radius, negative lobes beyond.
    EXPECT_NEAR(m.evaluate(0.0f), 8.0 / 9.0, 1e-6);
    EXPECT_NEAR(m.evaluate(1.0f), 1.0 / 18.0, 1e-6);
    EXPECT_LT(m.evaluate(1.5f), 0.0f);
    EXPECT_TRUE(m.signedLobes());
    EXPECT_FALSE(g.signedLobes());
    EXPECT_FALSE(bh.signedLobes());
    // Blackman-Harris: 1 at the centre, 6e-5 at the radius.
    EXPECT_NEAR(bh.evaluate(0.0f), 1.0, 1e-6);
    EXPECT_NEAR(bh.evaluate(2.0f), 6e-5, 1e-5);
    EXPECT_THROW(parseFilter("lanczos", "--filter"), Error);
    for (FilterKind k : kAll)
        EXPECT_EQ(parseFilter(filterName(k), "x"), k);
}

TEST(Filter, SamplesMatchTheirPdfChiSquare) {
    for (FilterKind k : kAll) {
        Filter f(k);
        const int bins = 64, n = 200000;
        std::vector<double> obs(bins, 0.0), exp(bins, 0.0);
        std::mt19937 rng(11);
        std::uniform_real_distribution<float> u01(0.0f, 1.0f);
        float r = f.radius();
        for (int i = 0; i < n; ++i) {
            float w;
            float x = f.sample(std::min(u01(rng), 0.99999994f), w);
            ASSERT_LE(std::abs(x), r);
            obs[size_t(std::clamp(int((x + r) / (2 * r) * bins), 0, bins - 1))] += 1;
        }
        for (int b = 0; b < bins; ++b) {
            double a = -r + 2.0 * r * b / bins, c = a + 2.0 * r / bins, s = 0;
            for (int j = 0; j < 64; ++j)
                s += f.pdf(float(a + (c - a) * (j + 0.5) / 64));
            exp[size_t(b)] = n * s * (c - a) / 64;
        }
        EXPECT_GT(test::chi2Test(obs, exp), 0.01) << filterName(k);
        // The round trip through the inverse.
        for (float u : {0.01f, 0.3f, 0.5f, 0.77f, 0.99f}) {
            float w;
            EXPECT_NEAR(f.invert(f.sample(u, w)), u, 1e-4f) << filterName(k);
        }
    }
}

TEST(Filter, WeightedSamplesIntegrateTheNormalisedFilter) {
    // E[w g(x)] = int f g / int f for any g: the edge step g = [x < a] at several a, from 4096
    // stratified samples (the weights' signs carry Mitchell's negative lobes).
    for (FilterKind k : kAll) {
        Filter f(k);
        double total = integral(f, -f.radius(), f.radius());
        for (float a : {-1.2f, -0.3f, 0.0f, 0.45f, 1.1f}) {
            const int n = 4096;
            double s = 0;
            for (int i = 0; i < n; ++i) {
                float w;
                float x = f.sample((i + 0.5f) / n, w);
                s += x < a ? w : 0.0;
            }
            double expect = std::abs(a) >= f.radius()
                                ? (a < 0 ? 0.0 : 1.0)
                                : integral(f, -f.radius(), std::max(-f.radius(), a)) / total;
            EXPECT_NEAR(s / n, expect, 2e-3) << filterName(k) << " at " << a;
        }
    }
}

TEST(Filter, RenderedEdgeMatchesTheClosedFormEdgeResponse) {
    // An emitting half-plane (radiance 1) beside black, seen straight down: each pixel is the
    // filter-weighted coverage of its footprint, int f(t) [x(centre + t) < edge] dt / int f, the
    // same in every row (the filter is separable and the edge straight).
    const int size = 16;
    Scene s;
    Material glow;
    glow.diffuse = glm::vec3(0.0f);
    glow.emission = glm::vec3(1.0f);
    s.materials.push_back(glow);
    s.camera.position = {0.0f, 10.0f, 0.0f};
    s.camera.target = {0.0f, 0.0f, 0.0f};
    s.camera.up = {0, 0, -1};
    s.camera.fovY = 10.0f;
    s.camera.focusDistance = 10.0f;
    s.camera.shutterClose = 0.0f;
    s.environment.color = glm::vec3(0.0f);
    double edge = groundPoint(s, 8.3, 8.0, size, size).x;
    s.meshes.push_back(makeQuad({-50, 0, -50}, {-50, 0, 50}, {float(edge), 0, 50}, {float(edge), 0, -50}));
    for (FilterKind k : kAll) {
        Filter f(k);
        RenderSettings rs;
        rs.width = rs.height = size;
        rs.spp = 4096;                 // Mitchell's signed weights (1.14 either sign) need them for 0.02
        rs.sampler = "jittered-pixel"; // distinct offsets on both axes, stratified
        rs.filter = k;
        Image img = Renderer(s).render(rs);
        double total = integral(f, -f.radius(), f.radius()), worst = 0;
        for (int x = 0; x < size; ++x) {
            // The film offset where the edge falls, from the pixel's centre.
            const int n = 4000;
            double covered = 0;
            for (int i = 0; i < n; ++i) {
                double t = -f.radius() + 2.0 * f.radius() * (i + 0.5) / n;
                if (groundPoint(s, x + 0.5 + t, 8.0, size, size).x < edge)
                    covered += f.evaluate(float(t)) * 2.0 * f.radius() / n;
            }
            double expect = covered / total;
            for (int y = 0; y < size; y += 5)
                worst = std::max(worst, std::abs(double(img.at(x, y).x) - expect));
        }
        EXPECT_LT(worst, 0.02) << filterName(k);
        if (std::getenv("DRT_TEST_DUMP")) std::printf("%s: worst %.4f\n", filterName(k), worst);
    }
}
