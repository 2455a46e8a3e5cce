// Lighting tests: closed-form irradiance (Lambert), MIS of glossy reflections of lights, point lights.
#include "render_helpers.h"

TEST(Lighting, GlossyReflectionOfALightCountsOnce) {
    // A glossy plane (no diffuse, no highlight) reflecting a visible rectangular light out of the
    // camera's view. The light's image in the plane is estimated three ways: light samples and
    // reflection rays combined by MIS (the renderer), light samples alone (the light made invisible
    // to rays), reflection rays alone (the light replaced by an emitting quad). All three agree within
    // 1%; counting both strategies in full doubled the highlight.
    Scene base;
    base.camera.position = {0, 1, 3};
    base.camera.target = {0, -1, -3};
    base.camera.fovY = 30.0f;
    base.camera.shutterClose = 0.0f;
    Material plane;
    plane.name = "plane";
    plane.diffuse = glm::vec3(0.0f);
    plane.reflect = glm::vec3(0.5f);
    plane.glossExponent = 30.0f;
    base.materials.push_back(plane);
    base.meshes.push_back(makeQuad({-20, 0, -20}, {-20, 0, 20}, {20, 0, 20}, {20, 0, -20}));
    Light light;
    light.center = {0.0f, 1.5f, -3.0f};
    light.normal = glm::normalize(glm::vec3(0.0f, -1.5f, 3.0f));
    light.size = glm::vec2(1.0f);
    light.intensity = glm::vec3(20.0f);
    base.lights.push_back(light);

    Scene lightOnly = base;
    lightOnly.lights[0].visible = false;
    Scene raysOnly = base;
    raysOnly.lights.clear();
    Material emitter;
    emitter.emission = light.intensity / light.area();
    raysOnly.materials.push_back(emitter);
    glm::vec3 eu = light.edgeU(), ev = light.edgeV(), a = light.center - 0.5f * eu - 0.5f * ev;
    raysOnly.meshes.push_back(makeQuad(a, a + eu, a + eu + ev, a + ev));
    raysOnly.meshes.back().material = 1;

    RenderSettings s;
    s.width = s.height = 48;
    s.spp = 256;
    s.sampler = "random";
    double mis = meanValue(Renderer(base).render(s));
    double viaLight = meanValue(Renderer(lightOnly).render(s));
    double viaRays = meanValue(Renderer(raysOnly).render(s));
    ASSERT_GT(viaRays, 1e-3);
    EXPECT_NEAR(mis, viaRays, 0.01 * viaRays)
        << "mis " << mis << " rays " << viaRays << " light " << viaLight;
    EXPECT_NEAR(viaLight, viaRays, 0.01 * viaRays)
        << "mis " << mis << " rays " << viaRays << " light " << viaLight;
}

namespace {

/// Irradiance at p (normal n) from a uniformly emitting polygon of radiance L (Lambert's formula):
/// E = L/2 * sum_i theta_i (n . g_i), g_i the unit normal of the plane through p, v_i, v_{i+1}.
double polygonIrradiance(glm::dvec3 p, glm::dvec3 n, const std::vector<glm::dvec3>& verts, double L) {
    double sum = 0;
    for (size_t i = 0; i < verts.size(); ++i) {
        glm::dvec3 a = glm::normalize(verts[i] - p), b = glm::normalize(verts[(i + 1) % verts.size()] - p);
        double theta = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
        sum += theta * glm::dot(n, glm::normalize(glm::cross(a, b)));
    }
    return 0.5 * L * std::abs(sum);
}

} // namespace

struct LambertCase {
    const char* sampler;
    int spp;
};
class LambertTest : public ::testing::TestWithParam<LambertCase> {};

TEST_P(LambertTest, RectangleLightMatchesLambertFormula) {
    Scene s = planeUnderLight(0.8f);
    Renderer r(s);
    RenderSettings rs;
    rs.sampler = GetParam().sampler;
    rs.width = rs.height = 8;
    rs.spp = GetParam().spp;
    Image img = r.render(rs);
    const Light& l = s.lights[0];
    glm::dvec3 c(l.center), eu(l.edgeU()), ev(l.edgeV());
    std::vector<glm::dvec3> verts = {c - 0.5 * eu - 0.5 * ev, c + 0.5 * eu - 0.5 * ev,
                                     c + 0.5 * eu + 0.5 * ev, c - 0.5 * eu + 0.5 * ev};
    double L = 2.0 / double(l.area());
    double worst = 0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            double expected = pixelMean(s, x, y, 8, 8, [&](glm::dvec3 p) {
                return 0.5 / M_PI * polygonIrradiance(p, {0, 1, 0}, verts, L);
            });
            double got = img.at(x, y).x;
            worst = std::max(worst, std::abs(got - expected) / expected);
        }
    EXPECT_LT(worst, 0.01) << "worst relative error " << worst;
}

// Converged means within 1% at every pixel; less stratified samplers need more samples for it.
INSTANTIATE_TEST_SUITE_P(Samplers, LambertTest,
                         ::testing::Values(LambertCase{"jittered-pixel", 1024},
                                           LambertCase{"coop-sudoku", 4096}, LambertCase{"random", 16384}));

TEST(Lighting, LightSizeZeroIsPointLight) {
    // A zero-size light is exactly a point light of the same intensity with cosine falloff:
    // E = I cos(theta_light) cos(theta_surface) / r^2, with no sampling noise at all.
    Scene s = planeUnderLight(0.0f);
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 256;
    Image img = r.render(rs);
    glm::dvec3 lp(s.lights[0].center);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            double expected = pixelMean(s, x, y, 8, 8, [&](glm::dvec3 p) {
                glm::dvec3 d = lp - p;
                double r2 = glm::dot(d, d), cosT = d.y / std::sqrt(r2);
                return 0.5 / M_PI * 2.0 * cosT * cosT / r2;
            });
            // No light noise; what is left is the 16x16 jittered pixel estimate of a smooth function.
            EXPECT_NEAR(img.at(x, y).x, expected, 2e-3 * expected);
        }
    // A tiny light converges to the point light.
    Scene tiny = planeUnderLight(1e-3f);
    Image timg = Renderer(tiny).render(rs);
    // Sample points within 5e-4 of the centre change 1/r^2 by about 1e-3 each; averaged, 5e-4.
    EXPECT_LT(rmse(img, timg), 5e-4 * meanValue(img));
}

TEST(Lighting, GuidedLightChoiceInvertsTheCdf) {
    // pick(u) through the cdf's guide table is the number of the cdf's entries (but the last) at most
    // u, as a linear search gives it: for 3, 42 and 300 lights of random powers, dark ones at the
    // start, in the middle and at the end included (cdf steps of zero), at random u, at every
    // entry's value and the floats beside it, and at every bucket's edge.
    uint32_t state = 4242u;
    auto uniform = [&] {
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / 16777216.0f;
    };
    for (int count : {3, 42, 300}) {
        Scene scene;
        for (int i = 0; i < count; ++i) {
            Light l;
            l.center = glm::vec3(float(i), 2.0f, 0.0f);
            bool dark = i == 0 || i == count / 2 || i == count - 1;
            l.intensity = glm::vec3(dark ? 0.0f : std::pow(10.0f, 3.0f * uniform()));
            scene.lights.push_back(l);
        }
        LightSelection sel(scene, 10.0f);
        ASSERT_EQ(sel.choices(), size_t(count));
        std::vector<float> us;
        for (int k = 0; k < 20000; ++k)
            us.push_back(uniform());
        for (float c : sel.cdf)
            for (float u : {c, std::nextafter(c, 0.0f), std::nextafter(c, 1.0f)})
                us.push_back(u);
        for (size_t b = 0; b < sel.guide.size(); ++b)
            us.push_back(float(b) / float(sel.guide.size()));
        int mismatches = 0;
        for (float u : us) {
            if (!(u >= 0.0f && u < 1.0f)) continue;
            uint32_t linear = 0;
            for (size_t j = 0; j + 1 < sel.cdf.size(); ++j)
                linear += u >= sel.cdf[j] ? 1u : 0u;
            mismatches += sel.pick(u) != linear;
        }
        EXPECT_EQ(mismatches, 0) << count << " lights";
        EXPECT_GE(sel.guide.size(), 4 * sel.cdf.size());
        // The packet's branch-free search (pickLights) picks as pick, 16 lanes at a time.
        int packetMismatches = 0;
        for (size_t k = 0; k + 16 <= us.size(); k += 16) {
            uint32_t light[16];
            pickLights(sel, &us[k], 16, light);
            for (size_t i = 0; i < 16; ++i)
                packetMismatches += light[i] != sel.pick(us[k + i]);
        }
        EXPECT_EQ(packetMismatches, 0) << count << " lights";
        EXPECT_GE(sel.guideSteps, 1u);
    }
}
