// The volumes library: densities, the march against Beer-Lambert and against a fine march, and the
// analytic sky at hard sun positions.
#include <gtest/gtest.h>

#include <cmath>

#include "volumes/sky.h"
#include "volumes/volume.h"

using namespace drt;

namespace {

VolumeDesc slab(float sigma) {
    VolumeDesc d;
    d.type = VolumeType::Homogeneous;
    d.boxMin = {-1.0f, -1.0f, -0.5f};
    d.boxMax = {1.0f, 1.0f, 0.5f};
    d.sigmaT = sigma;
    d.albedo = glm::vec3(0.5f);
    return d;
}

} // namespace

TEST(Volumes, HomogeneousMarchIsBeerLambertAtAnyStepAndJitter) {
    std::vector<Volume> v{Volume(slab(1.7f))};
    glm::vec3 org(0.2f, 0.1f, -3.0f), dir = glm::normalize(glm::vec3(0.1f, 0.05f, 1.0f));
    float t0, t1;
    ASSERT_TRUE(marchInterval(v, org, dir, INFINITY, t0, t1));
    for (float jitter : {0.0f, 0.37f, 0.999f})
        for (float scale : {1.0f, 0.1f}) {
            March m = marchVolumes(v, org, dir, t0, t1, 0.0f, jitter, {}, nullptr, scale);
            float T;
            glm::vec3 S;
            m.at(INFINITY, T, S);
            EXPECT_NEAR(T, std::exp(-1.7f * (t1 - t0)), 1e-5f);
            EXPECT_EQ(S, glm::vec3(0.0f)); // no lights: nothing scattered in
            // Half-way through: the transmittance of half the path.
            m.at(0.5f * (t0 + t1), T, S);
            EXPECT_NEAR(T, std::exp(-1.7f * 0.5f * (t1 - t0)), 1e-5f);
        }
}

TEST(Volumes, OpaqueMediumIsBlackToOneInAMillion) {
    // Optical depths from 5 to 100 across the slab: what passes is exp(-depth), or nothing once the
    // march stops, and never more than 1e-6 (a march that stopped at 1e-3 let 3.7e-3 through an
    // opaque box).
    for (float sigma : {5.0f, 12.0f, 30.0f, 100.0f}) {
        std::vector<Volume> v{Volume(slab(sigma))};
        glm::vec3 org(0.0f, 0.0f, -3.0f), dir(0.0f, 0.0f, 1.0f);
        float t0, t1;
        ASSERT_TRUE(marchInterval(v, org, dir, INFINITY, t0, t1));
        for (float jitter : {0.0f, 0.5f, 0.999f}) {
            March m = marchVolumes(v, org, dir, t0, t1, 0.0f, jitter, {}, nullptr);
            float T;
            glm::vec3 S;
            m.at(INFINITY, T, S);
            float exact = std::exp(-sigma * (t1 - t0));
            EXPECT_LE(T, std::max(1e-6f, 1.01f * exact)) << sigma;
            if (exact > 1e-5f) {
                EXPECT_NEAR(T, exact, 1e-3f * exact) << sigma;
            }
        }
    }
}

TEST(Volumes, SingleScatteringOfAPointLightMatchesQuadrature) {
    // A thin homogeneous slab lit by a point light beside the ray: the march equals a direct
    // numerical integral of T(t) sigma_s L(t) / (4 pi), within 0.5%.
    VolumeDesc d = slab(0.3f);
    std::vector<Volume> v{Volume(d)};
    MarchLight light;
    light.position = {1.5f, 0.0f, 0.0f};
    light.intensity = glm::vec3(2.0f);
    glm::vec3 org(0.0f, 0.0f, -3.0f), dir(0.0f, 0.0f, 1.0f);
    float t0, t1;
    ASSERT_TRUE(marchInterval(v, org, dir, INFINITY, t0, t1));
    March m = marchVolumes(v, org, dir, t0, t1, 0.0f, 0.5f, {light}, nullptr);
    float T;
    glm::vec3 S;
    m.at(INFINITY, T, S);
    double ref = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        double t = t0 + (i + 0.5) * (t1 - t0) / n;
        glm::dvec3 p = glm::dvec3(org) + glm::dvec3(dir) * t;
        glm::dvec3 toL = glm::dvec3(light.position) - p;
        double r = glm::length(toL);
        // Attenuation toward the light: the slab's thickness along that ray (it leaves through x = 1).
        double exitT = (1.0 - p.x) / (toL.x / r);
        double Ti = std::exp(-0.3 * (t - t0)), Tl = std::exp(-0.3 * exitT);
        ref += Ti * 0.3 * 0.5 * 2.0 / (r * r) * Tl / (4.0 * M_PI) * (t1 - t0) / n;
    }
    EXPECT_NEAR(S.x, ref, 5e-3 * ref);
    EXPECT_GT(m.stepsTaken, 50);
}

TEST(Volumes, VisibilityShadowsTheScatteredLight) {
    std::vector<Volume> v{Volume(slab(0.5f))};
    MarchLight light;
    light.position = {0.0f, 3.0f, 0.0f};
    light.intensity = glm::vec3(1.0f);
    glm::vec3 org(0.0f, 0.0f, -3.0f), dir(0.0f, 0.0f, 1.0f);
    float t0, t1;
    ASSERT_TRUE(marchInterval(v, org, dir, INFINITY, t0, t1));
    std::vector<float> lit(kVisibilityPoints, 1.0f), dark(kVisibilityPoints, 0.0f),
        half(kVisibilityPoints, 1.0f);
    for (int j = kVisibilityPoints / 2; j < kVisibilityPoints; ++j)
        half[size_t(j)] = 0.0f;
    auto scattered = [&](const std::vector<float>& vis) {
        float T;
        glm::vec3 S;
        marchVolumes(v, org, dir, t0, t1, 0.0f, 0.5f, {light}, vis.data()).at(INFINITY, T, S);
        return S.x;
    };
    float a = scattered(lit), b = scattered(dark), c = scattered(half);
    EXPECT_GT(a, 0.0f);
    EXPECT_EQ(b, 0.0f);
    EXPECT_GT(c, 0.3f * a);
    EXPECT_LT(c, 0.7f * a);
}

TEST(Volumes, SmokeIsDenseInsideZeroOutsideAndDrifts) {
    VolumeDesc d;
    d.type = VolumeType::Smoke;
    d.boxMin = glm::vec3(-1.0f);
    d.boxMax = glm::vec3(1.0f);
    Volume smoke(d);
    EXPECT_EQ(smoke.density({2.0f, 0.0f, 0.0f}, 0.0f), 0.0f);
    EXPECT_EQ(smoke.baseDensity({0.0f, 0.0f, 0.0f}), 1.0f);
    // Deterministic: the same seed, point and time give the same density; time moves it.
    Volume again(d);
    double moved = 0;
    for (int i = 0; i < 64; ++i) {
        glm::vec3 p(0.03f * float(i) - 0.9f, 0.1f, 0.2f);
        float a = smoke.density(p, 0.0f);
        EXPECT_EQ(a, again.density(p, 0.0f));
        EXPECT_GE(a, 0.0f);
        EXPECT_LE(a, 1.0f);
        moved += std::abs(a - smoke.density(p, 1.0f));
    }
    EXPECT_GT(moved, 0.1);
}

TEST(Sky, FiniteAndNonNegativeForEverySunPosition) {
    // Sun at the zenith, at the horizon, just below it and at the nadir; views all around.
    for (float sunY : {1.0f, 0.3f, 0.0f, -1e-4f, -0.5f, -1.0f})
        for (float turbidity : {1.7f, 3.0f, 10.0f}) {
            SkyDesc s;
            s.sunDirection = glm::vec3(std::sqrt(std::max(0.0f, 1.0f - sunY * sunY)), sunY, 0.0f);
            s.turbidity = turbidity;
            s.pollution = 0.5f;
            SkyModel sky(s);
            glm::vec3 e = sky.sunIrradiance();
            EXPECT_TRUE(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z));
            EXPECT_EQ(sky.sunUp(), sunY > 0.0f);
            if (!sky.sunUp()) {
                EXPECT_EQ(e, glm::vec3(0.0f));
            }
            for (int i = 0; i < 64; ++i)
                for (int j = 0; j < 32; ++j) {
                    float th = float(M_PI) * (float(j) + 0.5f) / 32.0f,
                          ph = 2.0f * float(M_PI) * float(i) / 64.0f;
                    glm::vec3 L = sky.radiance(
                        {std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)});
                    ASSERT_TRUE(std::isfinite(L.x) && std::isfinite(L.y) && std::isfinite(L.z)) << sunY;
                    ASSERT_GE(std::min(L.x, std::min(L.y, L.z)), 0.0f);
                }
        }
}

TEST(Sky, ClearSkyIsBlueAndBrightestNearTheSun) {
    SkyDesc s;
    s.sunDirection = glm::normalize(glm::vec3(0.0f, 0.5f, 1.0f));
    s.turbidity = 2.5f;
    SkyModel sky(s);
    glm::vec3 zenith = sky.radiance({0, 1, 0});
    EXPECT_GT(zenith.z, zenith.x); // blue overhead
    glm::vec3 nearSun = sky.radiance(glm::normalize(s.sunDirection + glm::vec3(0.0f, 0.05f, 0.0f)));
    glm::vec3 away = sky.radiance(glm::normalize(glm::vec3(0.0f, 0.5f, -1.0f)));
    EXPECT_GT(nearSun.y, away.y);
    // The sun reddens toward the horizon: less blue relative to red.
    SkyDesc low = s;
    low.sunDirection = glm::normalize(glm::vec3(0.0f, 0.05f, 1.0f));
    glm::vec3 high = sky.sunIrradiance(), setting = SkyModel(low).sunIrradiance();
    EXPECT_LT(setting.z / setting.x, high.z / high.x);
    // A clear noon sun gives on the order of 100 klux: 100-200 W/m^2 in drt's units.
    SkyDesc noon = s;
    noon.sunDirection = {0, 1, 0};
    float g = SkyModel(noon).sunIrradiance().y;
    EXPECT_GT(g, 100.0f);
    EXPECT_LT(g, 200.0f);
}

TEST(Volumes, MistOpticalDepthIsExactInDepthAndAngle) {
    // The closed form against a fine midpoint sum, for rays climbing, level and descending.
    VolumeDesc d;
    d.type = VolumeType::Mist;
    d.boxMin = {-50.0f, 0.0f, -50.0f};
    d.boxMax = {50.0f, 20.0f, 50.0f};
    d.sigmaT = 0.05f;
    d.falloff = 0.25f;
    Volume mist(d);
    glm::vec3 p(0.0f, 3.0f, 0.0f);
    for (glm::vec3 w :
         {glm::vec3(0.6f, 0.8f, 0.0f), glm::vec3(1.0f, 0.0f, 0.0f), glm::vec3(0.8f, -0.1f, 0.59f)}) {
        w = glm::normalize(w);
        float a, b;
        ASSERT_TRUE(mist.clip(p, w, a, b));
        double sum = 0;
        const int n = 100000;
        for (int i = 0; i < n; ++i)
            sum += d.sigmaT * mist.baseDensity(p + w * (a + (float(i) + 0.5f) * (b - a) / n)) * (b - a) / n;
        EXPECT_NEAR(mist.baseOpticalDepth(p, w, a, b), sum, 1e-4 * sum + 1e-7);
    }
}

TEST(Sky, AerialPerspectiveFadesDistantSurfacesToTheHorizon) {
    SkyDesc s;
    s.sunDirection = glm::normalize(glm::vec3(0.3f, 0.6f, 0.2f));
    s.turbidity = 4.0f;
    SkyModel sky(s);
    glm::vec3 d = glm::normalize(glm::vec3(1.0f, -0.05f, 0.3f)), T, S;
    sky.aerialPerspective(d, 0.0f, T, S);
    EXPECT_EQ(T, glm::vec3(1.0f));
    EXPECT_EQ(S, glm::vec3(0.0f));
    sky.aerialPerspective(d, 5000.0f, T, S);
    EXPECT_LT(T.z, T.x); // blue is scattered out first
    EXPECT_GT(T.x, 0.0f);
    // Far away, what is left is the horizon sky.
    glm::vec3 horizon = sky.radiance(glm::normalize(
        glm::vec3(d.x, 0.0f, d.z) / glm::length(glm::vec2(d.x, d.z)) + glm::vec3(0.0f, 0.05f, 0.0f)));
    sky.aerialPerspective(d, 1e8f, T, S);
    EXPECT_NEAR(S.y, horizon.y, 1e-3f * horizon.y);
    EXPECT_LT(T.y, 1e-3f);
    // The scene's scale: 1 unit = 1 km is 1000 m.
    SkyDesc km = s;
    km.metersPerUnit = 1000.0f;
    glm::vec3 Tk, Sk;
    SkyModel(km).aerialPerspective(d, 5.0f, Tk, Sk);
    sky.aerialPerspective(d, 5000.0f, T, S);
    EXPECT_NEAR(Tk.y, T.y, 1e-5f);
}

TEST(Volumes, PyramidTestNeverMissesABoxThatARayInsideMeets) {
    // Random pyramids (apex, four edge directions around a random axis) and random boxes: wherever
    // a ray with a direction inside the pyramid meets a box (Volume::clip), the test must say it may;
    // and it must also rule some boxes out (a test that always says yes would pass the first half).
    uint32_t state = 12345u;
    auto uniform = [&] {
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / 16777216.0f;
    };
    int met = 0, ruledOut = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        VolumeDesc d = slab(1.0f);
        glm::vec3 c(uniform() * 8.0f - 4.0f, uniform() * 8.0f - 4.0f, uniform() * 8.0f - 4.0f);
        glm::vec3 half(0.05f + uniform(), 0.05f + uniform(), 0.05f + uniform());
        d.boxMin = c - half, d.boxMax = c + half;
        std::vector<Volume> volumes;
        volumes.emplace_back(d);
        glm::vec3 apex(uniform() * 2.0f - 1.0f, uniform() * 2.0f - 1.0f, uniform() * 2.0f - 1.0f);
        glm::vec3 axis = glm::normalize(glm::vec3(uniform() - 0.5f, uniform() - 0.5f, uniform() - 0.5f));
        glm::vec3 u = glm::normalize(
            glm::cross(axis, std::abs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0)));
        glm::vec3 v = glm::cross(axis, u);
        float su = 0.01f + 0.5f * uniform(), sv = 0.01f + 0.5f * uniform();
        const glm::vec3 edges[4] = {
            glm::normalize(axis - su * u - sv * v), glm::normalize(axis + su * u - sv * v),
            glm::normalize(axis + su * u + sv * v), glm::normalize(axis - su * u + sv * v)};
        bool may = pyramidMayMeetVolumes(volumes, apex, edges);
        ruledOut += may ? 0 : 1;
        // Rays through the pyramid's cross-section (bilinear in the edges), corners and sides included.
        for (int a = 0; a <= 16; ++a)
            for (int b = 0; b <= 16; ++b) {
                float s = float(a) / 16.0f, t = float(b) / 16.0f;
                glm::vec3 dir = glm::normalize((1 - s) * (1 - t) * edges[0] + s * (1 - t) * edges[1] +
                                               s * t * edges[2] + (1 - s) * t * edges[3]);
                float t0, t1;
                if (!volumes[0].clip(apex, dir, t0, t1)) continue;
                ++met;
                ASSERT_TRUE(may) << "trial " << trial << ": a ray inside meets the box";
            }
    }
    EXPECT_GT(met, 100);
    EXPECT_GT(ruledOut, 1000);
}
