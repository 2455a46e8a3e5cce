// The environment as a light (issue 27): its sampling density against its samples (chi-square),
// the mixture with the diffuse lobe against light-only and lobe-only estimates, and renders of
// convex diffuse objects and grounds under uniform and sun-spot environments against closed forms.
#include "render_helpers.h"

#include <random>

#include "chi2.h"
#include "renderer/kernels/environment_light.h"

namespace {

constexpr int kMapW = 64, kMapH = 32;

/// A lat-long map: a dim sky (0.05, bluer up), a dark ground half, and a 2 x 2-texel sun of
/// radiance 400 at polar angle ~40 degrees.
Environment sunMap() {
    Environment env;
    env.color = glm::vec3(0.0f);
    env.lightWidth = env.mapWidth = kMapW;
    env.lightHeight = env.mapHeight = kMapH;
    env.lightMap.assign(size_t(kMapW * kMapH), glm::vec3(0.0f));
    for (int y = 0; y < kMapH; ++y)
        for (int x = 0; x < kMapW; ++x) {
            float up = 1.0f - float(y) / float(kMapH);
            env.lightMap[size_t(y * kMapW + x)] =
                y < kMapH / 2 ? glm::vec3(0.04f, 0.05f, 0.06f + 0.04f * up) : glm::vec3(0.01f);
        }
    for (int y = 7; y < 9; ++y)
        for (int x = 20; x < 22; ++x)
            env.lightMap[size_t(y * kMapW + x)] = glm::vec3(400.0f, 380.0f, 350.0f);
    env.map = env.lightMap;
    return env;
}

/// Direction of lat-long point (u, v) (environmentRadiance's layout).
glm::dvec3 latLongDirection(double u, double v) {
    double phi = (u - 0.5) * 2.0 * M_PI, theta = v * M_PI;
    return {std::sin(phi) * std::sin(theta), std::cos(theta), -std::cos(phi) * std::sin(theta)};
}

/// Irradiance on a surface facing +y from the light's radiance, integrated texel by texel (each
/// texel's radiance constant; cos theta sin theta integrated exactly over its rows).
glm::dvec3 irradianceFacingUp(const EnvironmentLight& env) {
    glm::dvec3 e(0.0);
    for (int y = 0; y < kMapH / 2; ++y) {
        double t0 = M_PI * y / kMapH, t1 = M_PI * (y + 1) / kMapH;
        double cosSin = 0.5 * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0)); // int cos sin
        for (int x = 0; x < kMapW; ++x)
            e += glm::dvec3(env.radiance(glm::vec3(latLongDirection((x + 0.5) / kMapW, (y + 0.5) / kMapH)))) *
                 cosSin * (2.0 * M_PI / kMapW);
    }
    return e;
}

/// Mean and standard error of environmentLane's red estimate at a point facing +y (albedo 1, no
/// highlight) over n random sample pairs, with lobe fraction `lobe`.
std::pair<double, double> laneEstimate(const EnvironmentLight& env, float lobe, int n) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> u(0.0f, 0x1.fffffep-1f);
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
        LightLane l =
            environmentLane(env, 0, 0, 0, 1e-6f, 0, 1, 0, 0, 1, 0, 0, -1, 0, glm::vec3(1.0f), glm::vec3(1.0f),
                            glm::vec3(0.0f), 1.0f, glm::vec3(0.0f), 1.0f, u(rng), u(rng), lobe);
        double v = l.ok ? double(l.r) : 0.0;
        EXPECT_TRUE(std::isfinite(v));
        sum += v, sum2 += v * v;
    }
    double mean = sum / n;
    return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n)};
}

/// A scene lit only by `env`: a ground (albedo kd) seen straight down by groundPoint's camera.
Scene groundUnder(const Environment& env, float kd) {
    Scene s = planeUnderLight(0.0f);
    s.lights.clear();
    s.materials[0].diffuse = glm::vec3(kd);
    s.environment = env;
    return s;
}

/// A sphere of albedo kd that fills the view, under a uniform environment of radiance 1.
Scene sphereUnderWhite(float kd) {
    Scene s;
    Material m;
    m.diffuse = glm::vec3(kd);
    s.materials.push_back(m);
    s.meshes.push_back(makeSphere({0, 0, 0}, 1.0f, 256));
    s.environment.color = glm::vec3(1.0f);
    s.camera.position = {0, 0, 4};
    s.camera.target = {0, 0, 0};
    s.camera.fovY = 12.0f;
    s.camera.shutterClose = 0.0f;
    return s;
}

} // namespace

TEST(EnvironmentLight, SamplesMatchPdfChiSquare) {
    // Directions binned in (phi, theta), two bins a texel each way (the density is discontinuous at
    // texel edges only); the pdf integrated over each bin, pdf sin theta dtheta dphi (bounded where
    // the pdf itself is not, at the poles).
    EnvironmentLight env(sunMap());
    const int nPhi = 2 * kMapW, nTheta = 2 * kMapH, sub = 8, samples = 400000;
    std::vector<double> obs(nPhi * nTheta, 0.0), exp(nPhi * nTheta, 0.0);
    std::mt19937 rng(23);
    std::uniform_real_distribution<float> u(0.0f, 0x1.fffffep-1f);
    int mismatched = 0;
    for (int i = 0; i < samples; ++i) {
        float pdf;
        glm::vec3 d = env.sample({u(rng), u(rng)}, &pdf);
        ASSERT_GT(pdf, 0.0f);
        // (a direction on a texel's edge may fall in its neighbour: rare)
        mismatched += std::abs(pdf - env.pdf(d)) > 1e-3f * pdf;
        double phi = std::atan2(double(d.x), -double(d.z)) + M_PI,
               theta = std::acos(std::clamp(double(d.y), -1.0, 1.0));
        int a = std::min(int(phi / (2 * M_PI) * nPhi), nPhi - 1),
            b = std::min(int(theta / M_PI * nTheta), nTheta - 1);
        obs[size_t(b * nPhi + a)] += 1;
    }
    for (int b = 0; b < nTheta; ++b)
        for (int a = 0; a < nPhi; ++a)
            for (int j = 0; j < sub; ++j)
                for (int i = 0; i < sub; ++i) {
                    double phi = (a + (i + 0.5) / sub) / nPhi * 2 * M_PI - M_PI;
                    double theta = (b + (j + 0.5) / sub) / nTheta * M_PI;
                    glm::dvec3 d(std::sin(theta) * std::sin(phi), std::cos(theta),
                                 -std::sin(theta) * std::cos(phi));
                    exp[size_t(b * nPhi + a)] += samples * env.pdf(glm::vec3(d)) * std::sin(theta) *
                                                 (2 * M_PI / nPhi / sub) * (M_PI / nTheta / sub);
                }
    EXPECT_GT(test::chi2Test(obs, exp), 0.01);
    EXPECT_LT(mismatched, samples / 10000) << "samples whose density is not pdf's at their direction";
    // The same samples against a density that ignores the map's brightness: the test can fail.
    std::vector<double> flat(exp.size());
    for (int b = 0; b < nTheta; ++b)
        for (int a = 0; a < nPhi; ++a)
            flat[size_t(b * nPhi + a)] =
                samples * (std::cos(M_PI * b / nTheta) - std::cos(M_PI * (b + 1) / nTheta)) / (2.0 * nPhi);
    EXPECT_LT(test::chi2Test(obs, flat), 1e-6);
}

TEST(EnvironmentLight, IntegralIsTheTexelSumAndPdfIntegratesToOne) {
    Environment e = sunMap();
    EnvironmentLight env(e);
    // The texels' radiance times their exact solid angle.
    glm::dvec3 sum(0.0);
    for (int y = 0; y < kMapH; ++y) {
        double omega = 2 * M_PI / kMapW * (std::cos(M_PI * y / kMapH) - std::cos(M_PI * (y + 1) / kMapH));
        for (int x = 0; x < kMapW; ++x)
            sum += glm::dvec3(e.lightMap[size_t(y * kMapW + x)]) * omega;
    }
    EXPECT_NEAR(env.integral().x, sum.x, 2e-3 * sum.x);
    EXPECT_NEAR(env.integral().z, sum.z, 2e-3 * sum.z);
    // The density over the sphere in (phi, theta): d omega = sin theta dtheta dphi.
    double total = 0;
    const int n = 512;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double theta = (j + 0.5) / n * M_PI, phi = (i + 0.5) / n * 2 * M_PI;
            glm::dvec3 d(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
            total += env.pdf(glm::vec3(d)) * std::sin(theta) * (2 * M_PI * M_PI / (double(n) * n));
        }
    EXPECT_NEAR(total, 1.0, 1e-3);
    EXPECT_NEAR(EnvironmentLight(Environment{glm::vec3(2.0f)}).integral().y, 8.0 * M_PI, 1e-4);
}

TEST(EnvironmentLight, MixtureAgreesWithLightOnlyAndLobeOnlyEstimates) {
    // One point facing up under the sun map: the environment's density alone (0), the mixture (0.5)
    // and the diffuse lobe alone (1) estimate the same irradiance / pi, the mixture with the least
    // noise of the two that find both the sun and the sky.
    EnvironmentLight env(sunMap());
    double expected = irradianceFacingUp(env).x / M_PI;
    auto [light, lightErr] = laneEstimate(env, 0.0f, 400000);
    auto [mix, mixErr] = laneEstimate(env, 0.5f, 400000);
    auto [lobe, lobeErr] = laneEstimate(env, 1.0f, 400000);
    EXPECT_NEAR(light, expected, 4 * lightErr + 1e-3 * expected);
    EXPECT_NEAR(mix, expected, 4 * mixErr + 1e-3 * expected);
    EXPECT_NEAR(lobe, expected, 4 * lobeErr + 1e-3 * expected);
    EXPECT_LT(mixErr, lobeErr) << "the sun is a small bright region: the lobe alone seldom finds it";
    // Under a uniform sky the mixture beats the environment's (uniform) density alone.
    EnvironmentLight white(Environment{glm::vec3(1.0f)});
    auto [wl, wlErr] = laneEstimate(white, 0.0f, 100000);
    auto [wm, wmErr] = laneEstimate(white, 0.5f, 100000);
    EXPECT_NEAR(wl, 1.0, 4 * wlErr);
    EXPECT_NEAR(wm, 1.0, 4 * wmErr);
    EXPECT_LT(wmErr, wlErr);
}

TEST(EnvironmentLight, ConvexDiffuseObjectUnderUniformSkyIsItsAlbedo) {
    // A convex surface sees the whole environment over its hemisphere: radiance = albedo x 1.
    for (float kd : {0.5f, 1.0f}) {
        Renderer r(sphereUnderWhite(kd));
        RenderSettings rs;
        rs.width = rs.height = 32;
        rs.spp = 256;
        Image img = r.render(rs);
        double sum = 0;
        for (const glm::vec3& p : img.pixels)
            sum += p.y;
        EXPECT_NEAR(sum / double(img.pixels.size()), kd, 0.01 * kd) << "albedo " << kd;
    }
}

TEST(EnvironmentLight, IntensityScalesItsLight) {
    // The sphere under a white sky of intensity 2.5: 2.5 x its albedo.
    Scene s = sphereUnderWhite(0.4f);
    s.environment.intensity = 2.5f;
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 16;
    rs.spp = 256;
    EXPECT_NEAR(meanValue(r.render(rs)), 1.0, 0.01);
}

TEST(EnvironmentLight, SceneCanSayTheEnvironmentLightsNothing) {
    Scene s = sphereUnderWhite(0.5f);
    s.environment.lights = false;
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 16;
    rs.spp = 4;
    Image img = r.render(rs);
    EXPECT_EQ(maxComponent(img.at(8, 8)), 0.0f);
}

TEST(EnvironmentLight, SmallSunInAMapLightsAGroundToItsTexelSumWithLowNoise) {
    // Target of issue 27: within 2% of the texels' irradiance, at most 10% per-pixel noise at 16 spp.
    Environment e = sunMap();
    EnvironmentLight env(e);
    double expected = 0.5 / M_PI * irradianceFacingUp(env).x;
    Renderer r(groundUnder(e, 0.5f));
    RenderSettings rs;
    rs.width = rs.height = 32;
    rs.spp = 16; // (the default sampler: its cell centres unjittered, one fixed quadrature, gave 5.6% more)
    Image img = r.render(rs);
    double sum = 0, sum2 = 0;
    for (const glm::vec3& p : img.pixels)
        sum += p.x, sum2 += double(p.x) * p.x;
    double n = double(img.pixels.size()), mean = sum / n;
    double noise = std::sqrt(std::max(0.0, sum2 / n - mean * mean)) / mean;
    EXPECT_NEAR(mean, expected, 0.02 * expected);
    EXPECT_LT(noise, 0.10) << "per-pixel noise at 16 spp";
}

TEST(EnvironmentLight, PacketEqualsNaiveUnderASunMap) {
    Scene s = groundUnder(sunMap(), 0.5f);
    s.meshes.push_back(makeBox({-0.2f, 0.0f, -0.2f}, {0.2f, 0.3f, 0.2f}));
    s.meshes.back().material = 0;
    Renderer r(s);
    RenderStats ps, ns;
    RenderSettings rs = small();
    rs.width = rs.height = 48;
    expectPacketEqualsNaive(r, rs, ps, ns);
    EXPECT_GT(ps.rays[size_t(RayType::Shadow)], uint64_t(48 * 48 * 16 / 2));
}

TEST(EnvironmentLight, SharpHighlightUnderTheSkyIsSampledByItsOwnLobe) {
    // A Phong exponent of 2000 under the sun map: the mixture's highlight technique keeps every
    // sample within a small multiple of the mean (sampling the sky by its own density or by the
    // cosine alone, the highlight's peak value ks (n + 2) / (2 pi) made fireflies), and its estimate
    // agrees with the environment's density alone.
    EnvironmentLight env(sunMap());
    std::mt19937 rng(29);
    std::uniform_real_distribution<float> u(0.0f, 0x1.fffffep-1f);
    glm::vec3 d = glm::normalize(glm::vec3(0.3f, -0.7f, 0.4f));
    auto estimate = [&](float lobe, double* largest) {
        double sum = 0, top = 0;
        const int n = 400000;
        for (int i = 0; i < n; ++i) {
            LightLane l = environmentLane(env, 0, 0, 0, 1e-6f, 0, 1, 0, 0, 1, 0, d.x, d.y, d.z,
                                          glm::vec3(1.0f), glm::vec3(0.02f), glm::vec3(0.5f), 2000.0f,
                                          glm::vec3(0.0f), 1.0f, u(rng), u(rng), lobe);
            double v = l.ok ? double(l.g) : 0.0;
            sum += v, top = std::max(top, v);
        }
        *largest = top;
        return sum / n;
    };
    double topMix, topLight;
    double mix = estimate(0.5f, &topMix), light = estimate(0.0f, &topLight);
    EXPECT_NEAR(mix, light, 0.05 * light);
    EXPECT_LT(topMix, 50.0 * mix) << "largest sample against the mean";
}

TEST(EnvironmentLight, ShareOfLightChoiceDoesNotGrowWithTheGround) {
    // By power (pi r^2 of the scene's bounds) a 4 km ground gave the sky most choices; by
    // irradiance at the scene's centre its share is the same on a 40 m and a 4 km ground.
    auto share = [](float groundHalf) {
        Scene s = planeUnderLight(0.5f);
        s.meshes[0] = makeQuad({-groundHalf, 0, -groundHalf}, {-groundHalf, 0, groundHalf},
                               {groundHalf, 0, groundHalf}, {groundHalf, 0, -groundHalf});
        s.environment.color = glm::vec3(0.2f);
        EnvironmentLight env(s.environment);
        return LightSelection(s, &env).environmentPdf;
    };
    float small = share(20.0f), huge = share(2000.0f);
    EXPECT_GT(small, 0.05f);
    EXPECT_LT(small, 0.95f);
    EXPECT_FLOAT_EQ(small, huge);
}

TEST(EnvironmentLight, ClearSkyLightsTheShadowOfAWall) {
    // A wall's shadow on the ground under the Preetham sky and its sun: the sky's share, not black
    // (before the sky was a light: 0.0008 of the sunlit ground; a clear sky gives 10-25%).
    Scene s;
    Material g;
    g.diffuse = glm::vec3(0.5f);
    s.materials.push_back(g);
    s.meshes.push_back(makeQuad({-50, 0, -50}, {-50, 0, 50}, {50, 0, 50}, {50, 0, -50}));
    s.meshes.push_back(makeBox({-4, 0, 0}, {4, 4, 0.5f}));
    s.hasSky = true;
    s.sky.sunDirection = glm::vec3(0.0f, 0.6f, 1.0f); // the shadow falls toward -z
    applySky(s);
    s.camera.position = {0, 30, 0.01f};
    s.camera.target = {0, 0, 0};
    s.camera.up = {0, 0, -1}; // -z up in the image
    s.camera.fovY = 30.0f;
    s.camera.shutterClose = 0.0f;
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 64;
    rs.spp = 64;
    Image img = r.render(rs);
    auto luminance = [&](int x0, int y0) {
        double sum = 0;
        for (int y = y0; y < y0 + 4; ++y)
            for (int x = x0; x < x0 + 4; ++x) {
                glm::vec3 c = img.at(x, y);
                sum += 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
            }
        return sum / 16;
    };
    double shadow = luminance(30, 20), lit = luminance(30, 50);
    EXPECT_GT(shadow / lit, 0.1);
    EXPECT_LT(shadow / lit, 0.35);
    glm::vec3 c = img.at(31, 21);
    EXPECT_GT(c.z, c.x) << "sky light is blue";
}

TEST(EnvironmentLight, InverseRoundTrips) {
    // invert(sample(u)) = u, for the map and for a constant colour.
    for (const Environment& e : {sunMap(), Environment{glm::vec3(0.5f)}}) {
        EnvironmentLight env(e);
        std::mt19937 rng(31);
        std::uniform_real_distribution<float> u(0.0f, 0x1.fffffep-1f);
        int off = 0;
        for (int i = 0; i < 2000; ++i) {
            glm::vec2 a(u(rng), u(rng));
            float pdf;
            glm::vec2 b = env.invert(env.sample(a, &pdf));
            off += std::abs(b.x - a.x) > 1e-3f || std::abs(b.y - a.y) > 1e-3f;
        }
        EXPECT_LT(off, 4) << "(directions on a texel's edge may fall in its neighbour)";
    }
}
