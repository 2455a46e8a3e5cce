// Rough dielectrics (KHR_materials_transmission with roughness): GGX reflection and refraction.
#include "render_helpers.h"

#include <array>
#include <random>

#include "gltf_builder.h"
#include "renderer/kernels/dielectric.h"

namespace {

/// Mean weight (over both choices) and mean cosine between the new direction and the smooth
/// split's refraction, for a ray at `degrees` from the normal into glass of `ior`.
struct SplitStats {
    double weight = 0, refracted = 0, spread = 0;
};
SplitStats splitStats(float degrees, float ior, float alpha, int count = 200000) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
    glm::vec3 n(0, 0, 1), dir(std::sin(glm::radians(degrees)), 0.0f, -std::cos(glm::radians(degrees)));
    glm::vec3 smooth;
    refractDirection(dir, n, 1.0f / ior, smooth);
    SplitStats s;
    int refr = 0;
    for (int i = 0; i < count; ++i) {
        DielectricSplit d = roughDielectricSplit(glm::vec3(1.0f), dir, 1.0f, n, true, ior, glm::vec3(0.0f),
                                                 alpha, U(rng), {U(rng), U(rng)});
        s.weight += d.weight.x / count;
        if (!d.reflect && d.weight.x > 0.0f) s.spread += glm::dot(d.dir, smooth), ++refr;
    }
    s.refracted = double(refr) / count;
    s.spread /= std::max(refr, 1);
    return s;
}

} // namespace

TEST(RoughDielectric, TendsToTheSmoothSplitAsRoughnessVanishes) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
    glm::vec3 n(0, 0, 1), dir = glm::normalize(glm::vec3(0.5f, 0.2f, -1.0f));
    for (int i = 0; i < 2000; ++i) {
        float split = U(rng);
        DielectricSplit a =
            dielectricSplit(glm::vec3(1.0f), dir, 1.0f, n, true, 1.5f, glm::vec3(0.0f), split);
        DielectricSplit b = roughDielectricSplit(glm::vec3(1.0f), dir, 1.0f, n, true, 1.5f, glm::vec3(0.0f),
                                                 1e-5f, split, {U(rng), U(rng)});
        if (std::abs(split - 0.04f) < 1e-3f) continue; // (at Fresnel's reflectance the choice may flip)
        ASSERT_EQ(a.reflect, b.reflect) << split;
        EXPECT_GT(glm::dot(a.dir, b.dir), 0.99999f);
        EXPECT_NEAR(b.weight.x, 1.0f, 1e-4f);
    }
}

TEST(RoughDielectric, KeepsEnergyWithinItsSingleScatteringLoss) {
    // Weights are at most 1 (a sample never creates light); at roughness 0.3 little is lost
    // (G1 of the new direction), at roughness 1 and grazing more, but never all.
    for (float degrees : {0.0f, 45.0f, 75.0f}) {
        SplitStats s3 = splitStats(degrees, 1.5f, 0.09f), s1 = splitStats(degrees, 1.5f, 1.0f);
        EXPECT_LE(s3.weight, 1.0 + 1e-6) << degrees;
        EXPECT_GT(s3.weight, degrees < 60.0f ? 0.97 : 0.9) << degrees;
        EXPECT_LT(s1.weight, s3.weight) << degrees;
        EXPECT_GT(s1.weight, 0.5) << degrees;
    }
}

TEST(RoughDielectric, MatchedIndexStaysInvisible) {
    // ior 1: no reflection, and every microfacet passes the ray straight on.
    SplitStats s = splitStats(30.0f, 1.0f, 0.25f);
    EXPECT_NEAR(s.refracted, 1.0, 1e-9);
    EXPECT_GT(s.spread, 0.99999);
    EXPECT_GT(s.weight, 0.97);
}

TEST(RoughDielectric, RefractionSpreadsWithRoughness) {
    SplitStats a = splitStats(30.0f, 1.5f, 0.01f), b = splitStats(30.0f, 1.5f, 0.09f),
               c = splitStats(30.0f, 1.5f, 0.36f);
    EXPECT_GT(a.spread, 0.999);
    EXPECT_GT(a.spread, b.spread);
    EXPECT_GT(b.spread, c.spread);
    EXPECT_GT(c.spread, 0.5);
    EXPECT_NEAR(a.refracted, 0.958, 0.01); // (Fresnel's transmittance at 30 degrees, about 95.8%)
}

namespace {

/// A glowing checkerboard behind a slab of glass of `roughness`, seen through it (glowing: glass
/// takes no light samples and casts black shadows, so a lit board would be dark behind it).
Image throughSlab(float roughness, RenderMode mode) {
    std::string text =
        R"({"camera": {"position": [0, 6, 0], "target": [0, 0, 0], "up": [0, 0, -1], "fov": 30},
      "environment": {"color": [0, 0, 0]},
      "materials": {"glass": {"type": "dielectric", "ior": 1.5, "roughness": ROUGH},
                    "a": {"diffuse": [0, 0, 0], "emission": [1, 1, 1]},
                    "b": {"diffuse": [0, 0, 0], "emission": [0.05, 0.05, 0.05]}},
      "lights": [{"center": [0, 5, 0], "normal": [0, -1, 0], "size": 4, "intensity": [30, 30, 30], "visible": false}],
      "objects": [
        {"shape": "box", "min": [-2, 1.2, -2], "max": [2, 1.5, 2], "material": "glass"},
        {"shape": "checker", "corner": [-3, 0, -3], "size": 6, "count": 12, "materials": ["a", "b"]}]})";
    text.replace(text.find("ROUGH"), 5, std::to_string(roughness));
    Scene s = loadScene(writeText("slab.json", text));
    Renderer r(s);
    RenderSettings rs = small(64);
    rs.mode = mode;
    return r.render(rs);
}

double contrast(const Image& img) {
    // The spread of the middle's pixels about their mean (the checks' contrast through the slab).
    double sum = 0, sq = 0;
    int n = 0;
    for (int y = 32; y < 64; ++y)
        for (int x = 32; x < 64; ++x) {
            double v = img.at(x, y).x;
            sum += v, sq += v * v, ++n;
        }
    double mean = sum / n;
    return std::sqrt(std::max(0.0, sq / n - mean * mean)) / mean;
}

} // namespace

TEST(RoughDielectric, RoughGlassBlursWhatIsBehindIt) {
    double smooth = contrast(throughSlab(0.0f, RenderMode::Packet));
    double rough = contrast(throughSlab(0.4f, RenderMode::Packet));
    std::printf("contrast through the slab: smooth %.3f, roughness 0.4 %.3f\n", smooth, rough);
    EXPECT_GT(smooth, 0.5);
    EXPECT_LT(rough, 0.5 * smooth);
}

TEST(RoughDielectric, PacketEqualsNaive) {
    Image p = throughSlab(0.3f, RenderMode::Packet), n = throughSlab(0.3f, RenderMode::Naive);
    double mean = meanValue(n);
    ASSERT_GT(mean, 0.01);
    EXPECT_LT(meanAbsDiff(p, n), 1e-6 * mean);
}

TEST(RoughDielectric, GltfTransmissionKeepsItsRoughnessAndJsonRefusesItOnPhong) {
    std::string text =
        test::gltf(test::triangleBuffer(), "3", "1", R"([{"mesh":0}])",
                   R"(,"materials":[{"pbrMetallicRoughness":{"roughnessFactor":0.3},)"
                   R"("extensions":{"KHR_materials_transmission":{"transmissionFactor":1}}}])");
    text.replace(text.find(R"("indices":1)"), 11, R"("indices":1,"material":0)");
    Scene s = loadScene(writeText("rough.gltf", text));
    const Material& m = s.materials[s.meshes[0].material];
    EXPECT_TRUE(m.roughDielectric());
    EXPECT_FLOAT_EQ(m.glassRoughness, 0.3f);
    for (const std::string& w : s.warnings)
        EXPECT_EQ(w.find("rough transmission"), std::string::npos) << w;
    try {
        loadScene(writeText("roughphong.json", R"({"materials": {"m": {"roughness": 0.2}}})"));
        FAIL() << "a Phong material took a roughness";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("materials.m.roughness"), std::string::npos) << e.what();
    }
}

namespace {

/// A light sample's density and f cos (`eval(wi)`) summed over the hemisphere above (`up`) or below the
/// surface +z by quadrature (800 x 800 in cos theta and phi), against the split they stand for: the
/// chance that 200,000 splits of a ray along dir (from outside: `front`) leave on that side by
/// reflection (`reflect`) or refraction, and their mean weight there. Returns {pdf sum, chance,
/// f cos sum, mean weight}.
template <class Eval>
std::array<double, 4> lightSampleAgainstSplit(glm::vec3 dir, bool front, bool reflect, bool up, float alpha,
                                              Eval eval) {
    double pdfSum = 0.0, fSum = 0.0;
    constexpr int kSteps = 800;
    for (int a = 0; a < kSteps; ++a)
        for (int b = 0; b < kSteps; ++b) {
            float c = (float(a) + 0.5f) / kSteps, phi = 2.0f * float(M_PI) * (float(b) + 0.5f) / kSteps;
            float s = std::sqrt(1.0f - c * c);
            RoughGlassLobe r = eval(glm::vec3(s * std::cos(phi), s * std::sin(phi), up ? c : -c));
            double dw = 2.0 * M_PI / (double(kSteps) * kSteps);
            pdfSum += r.pdf * dw, fSum += r.fCos * dw;
        }
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
    double chance = 0.0, weight = 0.0;
    constexpr int kSplits = 200000;
    for (int i = 0; i < kSplits; ++i) {
        DielectricSplit d = roughDielectricSplit(glm::vec3(1.0f), dir, 1.0f, {0, 0, 1}, front, 1.5f,
                                                 glm::vec3(0.0f), alpha, U(rng), {U(rng), U(rng)});
        if (d.reflect != reflect || !((d.dir.z > 0.0f) == up) || d.dir.z == 0.0f) continue;
        chance += 1.0 / kSplits, weight += d.weight.x / kSplits;
    }
    return {pdfSum, chance, fSum, weight};
}

glm::vec3 rayAt(float degrees) {
    return {std::sin(glm::radians(degrees)), 0.0f, -std::cos(glm::radians(degrees))};
}

} // namespace

TEST(RoughDielectric, LightSampleReflectionMatchesTheSplitsReflection) {
    // roughGlassReflection's density sums to the split's chance of a reflection above the surface and
    // its f cos to their mean weight, at 30 and 70 degrees and alpha 0.09 and 0.5.
    glm::vec3 n(0, 0, 1);
    for (float degrees : {30.0f, 70.0f})
        for (float alpha : {0.09f, 0.5f}) {
            glm::vec3 dir = rayAt(degrees);
            auto [pdfSum, reflected, fSum, weight] =
                lightSampleAgainstSplit(dir, true, true, true, alpha, [&](glm::vec3 wi) {
                    return roughGlassReflection(-dir, wi, n, 1.5f, alpha);
                });
            EXPECT_NEAR(pdfSum, reflected, 0.02 * reflected + 2e-3) << degrees << " " << alpha;
            EXPECT_NEAR(fSum, weight, 0.02 * weight + 2e-3) << degrees << " " << alpha;
        }
}

TEST(RoughDielectric, LightSampleTransmissionMatchesTheSplitsRefraction) {
    // roughGlassTransmission from inside the glass (index 1.5 to 1): its density over the hemisphere
    // across the surface sums to the split's chance of a refraction out and its f cos to their mean
    // weight, at 20 and 35 degrees (below the critical angle, 41.8) and alpha 0.09 and 0.5.
    glm::vec3 n(0, 0, 1);
    for (float degrees : {20.0f, 35.0f})
        for (float alpha : {0.09f, 0.5f}) {
            glm::vec3 dir = rayAt(degrees);
            auto [pdfSum, refracted, fSum, weight] =
                lightSampleAgainstSplit(dir, false, false, false, alpha, [&](glm::vec3 wi) {
                    return roughGlassTransmission(-dir, wi, n, 1.5f, 1.0f, alpha);
                });
            ASSERT_GT(refracted, 0.3);
            EXPECT_NEAR(pdfSum, refracted, 0.02 * refracted) << degrees << " " << alpha;
            EXPECT_NEAR(fSum, weight, 0.02 * weight) << degrees << " " << alpha;
        }
}

namespace {

/// A lamp lit scene (JSON text whose lamp says "visible": VISIBLE) rendered at 64 spp with the lamp
/// visible to rays or not, in `mode`.
Image renderLampScene(const std::string& name, std::string text, bool visible, RenderMode mode) {
    text.replace(text.find("VISIBLE"), 7, visible ? "true" : "false");
    Scene s = loadScene(writeText(name + (visible ? "_seen" : "_unseen") + ".json", text));
    RenderSettings rs = small(48);
    rs.spp = 64;
    rs.mode = mode;
    return Renderer(s).render(rs);
}

/// The lamp's light through the glass is the same whether the glass's rays can find the lamp (MIS with
/// the light samples) or only light samples bring it; both twins alike.
void expectRaysAndLightSamplesShareTheLamp(const std::string& name, const std::string& text) {
    Image unseen = renderLampScene(name, text, false, RenderMode::Packet),
          seen = renderLampScene(name, text, true, RenderMode::Packet);
    double a = meanValue(unseen), b = meanValue(seen);
    ASSERT_GT(a, 0.01);
    EXPECT_NEAR(b, a, 0.03 * a);
    Image naive = renderLampScene(name, text, true, RenderMode::Naive);
    EXPECT_LT(meanAbsDiff(seen, naive), 1e-6 * b);
}

} // namespace

TEST(RoughDielectric, LightSamplesAndRefractionRaysShareTheLamp) {
    // A lamp under a clear rough slab (index 1.5, black world), seen from above through it: the rays
    // leaving the slab's underside against the light samples taken from inside.
    expectRaysAndLightSamplesShareTheLamp(
        "under", R"({"camera": {"position": [0, 4, 0.01], "target": [0, 0, 0], "fov": 30},
      "environment": {"color": [0, 0, 0]},
      "materials": {"glass": {"type": "dielectric", "ior": 1.5, "roughness": 0.4}},
      "lights": [{"center": [0, 0.2, 0], "normal": [0, 1, 0], "size": 1, "intensity": [5, 5, 5],
                  "visible": VISIBLE}],
      "objects": [{"shape": "box", "min": [-3, 1.2, -3], "max": [3, 1.5, 3], "material": "glass"}]})");
}

TEST(RoughDielectric, LightSamplesAndReflectionRaysShareTheLamp) {
    // A rough slab over a black ground (dark inside, so that only its outside's reflection reaches the
    // lamp) lit by one lamp beside the view, its reflection seen from above: the reflection rays
    // against the light samples.
    expectRaysAndLightSamplesShareTheLamp(
        "lamp", R"({"camera": {"position": [0, 3, 3], "target": [0, 1.5, 0], "fov": 25},
      "environment": {"color": [0, 0, 0]},
      "materials": {"glass": {"type": "dielectric", "ior": 1.5, "roughness": 0.5, "absorption": [80, 80, 80]},
                    "black": {"diffuse": [0, 0, 0]}},
      "lights": [{"center": [0, 3.5, -3], "normal": [0, -0.6, 1], "size": 2, "intensity": [20, 20, 20],
                  "visible": VISIBLE}],
      "objects": [
        {"shape": "box", "min": [-3, 1.2, -3], "max": [3, 1.5, 3], "material": "glass"},
        {"shape": "box", "min": [-4, 0, -4], "max": [4, 0.1, 4], "material": "black"}]})");
}
