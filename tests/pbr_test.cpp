#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "renderer/kernels/pbr.h"

using namespace drt;

namespace {

/// A metallic-roughness surface of base colour `base` (untextured).
PbrSurface surfaceOf(glm::vec3 base, float metallic, float roughness, float specular = 1.0f) {
    Material m;
    m.baseColor = base;
    m.metallic = metallic;
    m.roughness = roughness;
    setMetallicRoughness(m, specular);
    return pbrSurface(m, untexturedColors(m));
}

/// The view theta off the normal +z (toward the surface's viewer, away from it).
glm::vec3 viewAt(float theta) {
    return {std::sin(theta), 0.0f, std::cos(theta)};
}

/// The BRDF's diffuse and specular parts times the cosine integrated over the hemisphere (midpoint
/// rule in cos theta and phi, the cos theta steps squeezed toward the mirror direction's).
void hemisphereIntegral(const PbrSurface& s, glm::vec3 wo, glm::dvec3& diffuse, glm::dvec3& specular,
                        int nc = 2000, int np = 400) {
    diffuse = specular = glm::dvec3(0.0);
    const glm::vec3 n(0, 0, 1);
    for (int a = 0; a < nc; ++a) {
        // cos theta = 1 - x^2: fine steps near the normal, where sharp lobes about it live.
        double x0 = double(a) / nc, x1 = double(a + 1) / nc;
        double c0 = 1 - x0 * x0, c1 = 1 - x1 * x1, c = 0.5 * (c0 + c1), sn = std::sqrt(1 - c * c);
        for (int b = 0; b < np; ++b) {
            double phi = 2 * M_PI * (b + 0.5) / np;
            glm::vec3 wi(float(sn * std::cos(phi)), float(sn * std::sin(phi)), float(c));
            PbrEval e = evalPbr(s, n, wo, wi);
            double w = c * (c0 - c1) * 2 * M_PI / np;
            diffuse += glm::dvec3(e.diffuse) * w;
            specular += glm::dvec3(e.specular) * w;
        }
    }
}

/// The specular reflection's mean throughput from view wo (its sampling's estimate of the specular
/// part's albedo).
glm::dvec3 meanReflectionWeight(const PbrSurface& s, glm::vec3 wo, int count = 200000) {
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
    const glm::vec3 n(0, 0, 1);
    glm::dvec3 mean(0.0);
    for (int i = 0; i < count; ++i) {
        PbrReflection r = samplePbrReflection(s, n, n, wo, {U(rng), U(rng)});
        if (r.ok) mean += glm::dvec3(r.weight) / double(count);
    }
    return mean;
}

} // namespace

TEST(Pbr, SampledReflectionAgreesWithTheEvaluatedBrdf) {
    // For each surface and view: the reflection's mean weight (f cos / pdf by its own sampling) is the
    // specular part's integral over the hemisphere, and the pdf it reports is what evalPbr gives for
    // its direction.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
    const glm::vec3 n(0, 0, 1);
    for (float roughness : {0.3f, 0.6f, 1.0f})
        for (float metallic : {0.0f, 1.0f})
            for (float theta : {0.2f, 1.0f, 1.45f}) {
                PbrSurface s = surfaceOf({0.9f, 0.5f, 0.2f}, metallic, roughness);
                glm::vec3 wo = viewAt(theta);
                glm::dvec3 mean(0.0);
                const int count = 200000;
                for (int i = 0; i < count; ++i) {
                    PbrReflection r = samplePbrReflection(s, n, n, wo, {U(rng), U(rng)});
                    if (!r.ok) continue;
                    mean += glm::dvec3(r.weight) / double(count);
                    if (i % 97 == 0) {
                        PbrEval e = evalPbr(s, n, wo, r.dir);
                        ASSERT_NEAR(e.specularPdf, r.pdf, 1e-3f * r.pdf) << roughness << " " << theta;
                    }
                }
                glm::dvec3 diffuse, specular;
                hemisphereIntegral(s, wo, diffuse, specular);
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(mean[c], specular[c], 0.01 * specular[c] + 1e-4)
                        << "roughness " << roughness << " metallic " << metallic << " theta " << theta;
            }
}

TEST(Pbr, WhiteFurnaceKeepsEnergyBounded) {
    // A white surface (base colour 1) reflects at most what arrives, at every roughness and
    // metalness, seen from the normal to 46 degrees off it. Past that glTF's fresnel_mix is not
    // energy-conserving: its diffuse gives up the Fresnel at each light's half vector, not the
    // specular part's albedo, and a white dielectric reflects up to 1.19 at 74 degrees (roughness
    // 0.1): bounded, as the specification writes it.
    for (float roughness : {0.1f, 0.5f, 1.0f})
        for (float metallic : {0.0f, 0.5f, 1.0f})
            for (float theta : {0.0f, 0.8f, 1.3f}) {
                PbrSurface s = surfaceOf(glm::vec3(1.0f), metallic, roughness);
                glm::dvec3 diffuse, specular;
                hemisphereIntegral(s, viewAt(theta), diffuse, specular);
                // (the specular part by its own sampling: quadrature misses sharp lobes)
                double total = diffuse.x + meanReflectionWeight(s, viewAt(theta)).x;
                double bound = theta < 1.0f || metallic == 1.0f ? 1.0 : 1.2;
                EXPECT_LE(total, bound + 2e-3) << roughness << " " << metallic << " " << theta;
                EXPECT_GT(total, 0.3) << roughness << " " << metallic << " " << theta;
            }
}

TEST(Pbr, MetalLosesWhatSingleScatteringLoses) {
    // F0 = 1: what a metal reflects is GGX's single-scattering albedo. Smooth, nearly all; at
    // roughness 1 seen along the normal, D = 1 / pi makes the visible normals cosine-distributed
    // and their mirror directions 2 theta_h off the normal: those past 45 degrees leave below the
    // surface, the rest keep G1 of their direction: E = int_0^(pi/4) G1(cos 2t) 2 sin t cos t dt
    // (about 0.31: Kulla and Conty 2017's up to 60% loss).
    double expected = 0;
    const int steps = 100000;
    for (int k = 0; k < steps; ++k) {
        double t = (k + 0.5) / steps * M_PI / 4, c = std::cos(2 * t);
        expected += 2 * c / (c + 1) * 2 * std::sin(t) * std::cos(t) * (M_PI / 4) / steps;
    }
    EXPECT_NEAR(meanReflectionWeight(surfaceOf(glm::vec3(1.0f), 1.0f, 1.0f), viewAt(0.0f)).x, expected,
                0.01 * expected);
    EXPECT_GT(meanReflectionWeight(surfaceOf(glm::vec3(1.0f), 1.0f, 0.1f), viewAt(0.8f)).x, 0.97);
}

TEST(Pbr, PartMetalDiffuseGivesUpOnlyTheDielectricsFresnel) {
    // The diffuse part's albedo at normal incidence is (1 - metallic) base (1 - ~0.04): the metal's
    // Fresnel (base colour 0.9) does not take from it.
    PbrSurface s = surfaceOf({0.9f, 0.9f, 0.9f}, 0.5f, 0.5f);
    glm::dvec3 diffuse, specular;
    hemisphereIntegral(s, viewAt(0.0f), diffuse, specular);
    EXPECT_GT(diffuse.x, 0.45 * 0.9);
    EXPECT_LT(diffuse.x, 0.45);
    // KHR_materials_specular 0: no specular reflection, the whole base colour diffuse.
    PbrSurface matte = surfaceOf({0.5f, 0.5f, 0.5f}, 0.0f, 0.5f, 0.0f);
    hemisphereIntegral(matte, viewAt(0.7f), diffuse, specular);
    EXPECT_NEAR(diffuse.x, 0.5, 2e-3);
    EXPECT_EQ(specular.x, 0.0);
}

TEST(Pbr, SmoothSurfaceIsAMirrorWithSchlicksReflectance) {
    PbrSurface s = surfaceOf({0.9f, 0.6f, 0.3f}, 1.0f, 0.0f);
    ASSERT_TRUE(s.mirror());
    const glm::vec3 n(0, 0, 1);
    glm::vec3 wo = viewAt(1.0f);
    PbrReflection r = samplePbrReflection(s, n, n, wo, {0.3f, 0.7f});
    ASSERT_TRUE(r.ok);
    EXPECT_NEAR(r.dir.x, -wo.x, 1e-6f);
    EXPECT_NEAR(r.dir.z, wo.z, 1e-6f);
    EXPECT_EQ(r.pdf, 0.0f); // (no MIS against light samples: they find nothing of a mirror)
    EXPECT_NEAR(r.weight.y, schlick(std::cos(1.0f), 0.6f), 1e-6f);
    EXPECT_EQ(evalPbr(s, n, wo, {0.0f, 0.0f, 1.0f}).specular.x, 0.0f);
}
