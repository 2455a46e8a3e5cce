// Sharp Phong highlights (issue 31): light samples drawn from the light's area and from the highlight's
// lobe, combined by the balance heuristic, so a mirror-like highlight of a small light is bounded.
#include "render_helpers.h"

#include <random>

#include "renderer/kernels/light.h"

namespace {

/// A dark plane of Phong exponent `exponent` (specular 0.8) under a 0.3 x 0.3 rectangle of radiance
/// 100 at height 3, and one hit on it whose mirror direction goes to the rectangle's centre (or past
/// its edge by `offset`).
struct HighlightCase {
    Scene scene;
    glm::vec3 p, dir;
};
HighlightCase highlightCase(float exponent, float offset = 0.0f, float glossExponent = 0.0f) {
    HighlightCase c;
    Material m;
    m.diffuse = glm::vec3(0.05f);
    m.specular = glm::vec3(0.8f);
    m.phongExponent = exponent;
    if (glossExponent > 0.0f) m.reflect = glm::vec3(0.1f), m.glossExponent = glossExponent;
    c.scene.materials.push_back(m);
    c.scene.meshes.push_back(makeQuad({-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}));
    Light l;
    l.center = {0, 3, 0};
    l.normal = {0, -1, 0};
    l.size = glm::vec2(0.3f);
    l.intensity = glm::vec3(100.0f * 0.09f); // radiance 100
    l.visible = false;
    c.scene.lights.push_back(l);
    c.p = {-1.0f - offset, 0, 0};
    // From (-2 - offset, 3, 0) to p: its mirror direction meets the light's centre (offset 0: p is
    // halfway under the line to it) or 0.12 past it.
    c.dir = glm::normalize(glm::vec3(1.0f, -3.0f, 0.0f));
    return c;
}

/// lightLane's mean and largest sample (red channel) at the case's hit over `count` random samples.
void sampleLight(const HighlightCase& c, int count, double& mean, double& largest) {
    LightSelection sel(c.scene);
    const LightSelection::Entry& e = sel.lights[0];
    const Material& m = c.scene.materials[0];
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
    mean = 0, largest = 0;
    for (int i = 0; i < count; ++i) {
        LightLane o = lightLane<true, true, false>(
            c.p.x, c.p.y, c.p.z, 0.0f, 0, 1, 0, 0, 1, 0, c.dir.x, c.dir.y, c.dir.z, 1, 1, 1, m.diffuse.x,
            m.diffuse.y, m.diffuse.z, m.specular.x, m.specular.y, m.specular.z, m.phongExponent, m.reflect.x,
            m.reflect.y, m.reflect.z, m.glossExponent, e, U(rng), U(rng));
        double v = o.ok ? o.r : 0.0;
        mean += v / count;
        largest = std::max(largest, v);
    }
}

/// The same expectation by quadrature over the rectangle (a 2000 x 2000 grid of its area).
double quadrature(const HighlightCase& c) {
    const Material& m = c.scene.materials[0];
    const Light& l = c.scene.lights[0];
    const int n = 2000;
    double sum = 0;
    glm::vec3 mirror = c.dir - 2.0f * glm::dot(c.dir, glm::vec3(0, 1, 0)) * glm::vec3(0, 1, 0);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            glm::vec3 y =
                l.center + glm::vec3((float(i) + 0.5f) / n - 0.5f, 0, (float(j) + 0.5f) / n - 0.5f) * 0.3f;
            glm::vec3 w = y - c.p;
            float d2 = glm::dot(w, w);
            w /= std::sqrt(d2);
            float cosX = w.y, cosL = w.y;
            double ca = std::max(0.0f, glm::dot(w, mirror));
            // Diffuse and highlight under (1 - F), and the glossy lobe's F p_lobe / cosX (the light is
            // invisible: reflection rays cannot find it, the light sample takes all of it).
            float cosO = -c.dir.y;
            double F = m.glossExponent > 0.0f ? schlick(cosO, m.reflect.x) : 0.0;
            double f =
                (1.0 - F) * (m.diffuse.x / M_PI + m.specular.x * (m.phongExponent + 2.0) / (2.0 * M_PI) *
                                                      std::pow(ca, double(m.phongExponent)));
            if (m.glossExponent > 0.0f)
                f += F *
                     foldedLobePdf(w.x, w.y, w.z, mirror.x, mirror.y, mirror.z, 0, 1, 0, m.glossExponent) /
                     cosX;
            sum += f * 100.0 * cosX * cosL / d2 * (0.09 / (double(n) * n));
        }
    return sum;
}

} // namespace

TEST(Highlight, SharpHighlightsAreUnbiasedAndBounded) {
    // With and without a glossy reflection lobe (its light-sample share weighted against reflection rays).
    for (float gloss : {0.0f, 400.0f})
        for (float exponent : {200.0f, 1e4f, 1e5f})
            for (float offset : {0.0f, 0.12f}) { // (the mirror direction at the centre, and near the edge)
                HighlightCase c = highlightCase(exponent, offset, gloss);
                double mean, largest, exact = quadrature(c);
                sampleLight(c, 400000, mean, largest);
                EXPECT_NEAR(mean, exact, 0.02 * exact + 1e-4) << exponent << " " << offset << " " << gloss;
                // Bounded: the highlight reflects at most ks (n + 2) / (n + 1) of the light's radiance
                // per lobe sample, over the lobe's share of the samples (q = 3/4 here); the glossy lobe's
                // share of a light sample is bounded by its MIS weight only where rays can find the light.
                if (gloss == 0.0f) {
                    EXPECT_LT(largest, 100.0 * 0.8 / 0.75 * 1.05 + 5.0) << exponent << " " << offset;
                }
            }
}

TEST(Highlight, OnlySharpHighlightsSampleTheirLobe) {
    // Below kLobeSampledExponent the light's own sample stays (the same bits as before).
    HighlightCase c = highlightCase(kLobeSampledExponent * 0.5f);
    LightSelection sel(c.scene);
    const Material& m = c.scene.materials[0];
    HighlightSample h = highlightLobeSample(sel.lights[0], c.p.x, c.p.y, c.p.z, 0, 1, 0, c.dir.x, c.dir.y,
                                            c.dir.z, 0.15f, 2.4f, m.phongExponent, 0.3f, 0.6f);
    EXPECT_EQ(h.q, 0.0f);
    EXPECT_EQ(h.lu, 0.3f);
    EXPECT_EQ(h.lv, 0.6f);
    HighlightSample sharp = highlightLobeSample(sel.lights[0], c.p.x, c.p.y, c.p.z, 0, 1, 0, c.dir.x, c.dir.y,
                                                c.dir.z, 0.15f, 2.4f, 1e4f, 0.3f, 0.6f);
    EXPECT_FLOAT_EQ(sharp.q, 0.75f); // (ks / (ks + kd) = 0.94, at most 3/4)
    // A rectangle of size 0 is a point: only its own sample finds it.
    c.scene.lights[0].size = glm::vec2(0.0f);
    LightSelection point(c.scene);
    HighlightSample p = highlightLobeSample(point.lights[0], c.p.x, c.p.y, c.p.z, 0, 1, 0, c.dir.x, c.dir.y,
                                            c.dir.z, 0.15f, 2.4f, 1e4f, 0.3f, 0.6f);
    EXPECT_EQ(p.q, 0.0f);
}

TEST(Highlight, RenderedHighlightOfASmallLightHasNoFireflies) {
    // The issue's case: phong_exponent 1e5 under a small light made pixels 13x the light's radiance.
    std::string text = R"({"camera": {"position": [-2, 3, 0.001], "target": [-1, 0, 0], "fov": 20},
      "materials": {"m": {"diffuse": [0.05, 0.05, 0.05], "specular": 0.8, "phong_exponent": 100000}},
      "lights": [{"center": [0, 3, 0], "normal": [0, -1, 0], "size": 0.3, "intensity": [9, 9, 9], "visible": false}],
      "objects": [{"shape": "plane", "center": [0, 0, 0], "normal": [0, 1, 0], "size": 10, "material": "m"}]})";
    std::string path = ::testing::TempDir() + "sharp.json";
    std::ofstream(path) << text;
    Scene s = loadScene(path);
    Renderer r(s);
    RenderSettings rs = small(16);
    Image img = r.render(rs);
    float peak = 0.0f;
    for (const glm::vec3& p : img.pixels)
        peak = std::max(peak, p.x);
    EXPECT_GT(peak, 1.0f);                 // (the highlight is in view)
    EXPECT_LT(peak, 100.0f * 0.8f * 1.1f); // (at most ks times the light's radiance, with a margin)
}
