// Reference image tests: every shipped scene against its stored render.
#include "render_helpers.h"
#include "renderer/film/metrics.h"

namespace {

/// Renders a shipped scene at the reference settings: 64x64, 16 spp, the default sampler.
Image renderForReference(const std::string& name, int frame) {
    Scene scene = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/" + name + ".json");
    if (frame >= 0) scene.setFrame(float(frame));
    RenderSettings s;
    s.width = s.height = 64;
    s.spp = 16;
    return Renderer(scene).render(s);
}

/// RMSE over all but the `drop` fraction of pixels that differ most (per pixel: the sum of its
/// channels' squared differences).
double trimmedRmse(const Image& a, const Image& b, double drop) {
    std::vector<double> e(a.pixels.size());
    for (size_t i = 0; i < e.size(); ++i) {
        glm::dvec3 d = glm::dvec3(a.pixels[i]) - glm::dvec3(b.pixels[i]);
        e[i] = glm::dot(d, d);
    }
    std::sort(e.begin(), e.end());
    size_t keep = e.size() - size_t(drop * double(e.size()));
    double sum = 0;
    for (size_t i = 0; i < keep; ++i)
        sum += e[i];
    return std::sqrt(sum / double(3 * keep));
}

/// `scene` at size x size by jittered-pixel at `spp` with the reference seed: the converged image the
/// pattern tests judge the default sampler's error against.
Image convergedImage(const Renderer& r, int size, int spp) {
    RenderSettings s;
    s.width = s.height = size;
    s.spp = spp;
    s.sampler = "jittered-pixel";
    s.samplerSeed = kReferenceSeed;
    return r.render(s);
}

} // namespace

/// A stored reference: its name (the .exr in tests/references), the scene in scenes/ and the frame.
struct ReferenceCase {
    const char* name;
    const char* scene;
    int frame;
};
class ReferenceImage : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(ReferenceImage, MatchesStoredReference) {
    // As Embree's tutorials do with --compare: a stored small render of every scene in scenes/,
    // regenerated only on purpose (DRT_UPDATE_REFERENCES=1 writes them; commit the change with the
    // reason). The render is deterministic on one ISA; what is left is Embree's kernels (and the
    // vector maths) of another: AVX2 against the AVX-512 most references were made with (many-lights'
    // on AVX2). There a few paths through glass and mirrors part and end elsewhere (many-lights, before
    // its boxes sank into the floor: 74 of 4,096 pixels, one by 1.07, 73 of them where a glass box's
    // bottom tied with the floor). Tolerance: mean |difference| at most 0.2% of the reference's mean,
    // and RMSE at most 1% of it over all pixels but the 1% that differ most.
    auto [name, scene, frame] = GetParam();
    std::string path = std::string(DRT_SOURCE_DIR) + "/tests/references/" + name + ".exr";
    Image img = renderForReference(scene, frame);
    if (std::getenv("DRT_UPDATE_REFERENCES")) {
        writeImage(img, path);
        GTEST_SKIP() << "wrote " << path;
    }
    Image ref = readImage(path);
    ASSERT_EQ(ref.width, img.width);
    double mean = meanValue(ref);
    ASSERT_GT(mean, 0.0);
    EXPECT_LE(trimmedRmse(img, ref, 0.01), 0.01 * mean) << name << " (RMSE " << rmse(img, ref) << ")";
    EXPECT_LE(meanAbsDiff(img, ref), 0.002 * mean) << name;
}

/// The stored references: every scene in scenes/ has at least one.
const ReferenceCase kReferences[] = {{"cornell", "cornell", -1},
                                     {"sampling", "sampling", -1},
                                     {"checker", "checker", -1},
                                     {"engine", "engine", -1},
                                     {"billiards", "billiards", 20},
                                     // The frame where the ashtray's smoke is in view.
                                     {"billiards_smoke", "billiards", 0},
                                     {"outdoor", "outdoor", -1},
                                     {"many-lights", "many-lights", -1},
                                     {"forest", "forest", -1}};

TEST(ReferenceImages, EveryShippedSceneIsComparedWithOne) {
    // Each scene file is rendered and compared by some MatchesStoredReference case (a new scene
    // without one fails here), and each case's stored image is there.
    for (const auto& entry : std::filesystem::directory_iterator(std::string(DRT_SOURCE_DIR) + "/scenes")) {
        if (entry.path().extension() != ".json") continue;
        std::string stem = entry.path().stem().string();
        bool compared = std::any_of(std::begin(kReferences), std::end(kReferences),
                                    [&](const ReferenceCase& c) { return stem == c.scene; });
        EXPECT_TRUE(compared) << entry.path() << " is compared with no reference image";
    }
    for (const ReferenceCase& c : kReferences)
        EXPECT_TRUE(
            std::filesystem::exists(std::string(DRT_SOURCE_DIR) + "/tests/references/" + c.name + ".exr"))
            << c.name;
}

INSTANTIATE_TEST_SUITE_P(Scenes, ReferenceImage, ::testing::ValuesIn(kReferences), [](const auto& param) {
    std::string n = param.param.name;
    std::replace(n.begin(), n.end(), '-', '_');
    return n;
});

TEST(SamplePatterns, NoLatticeRepeatsWithThePatternTile) {
    // The error of a 16-spp engine render against a converged one (another seed) carries no structure
    // that repeats with the 16-pixel pattern tile: tilePeriodicity within five deviations of its
    // chi-square mean, 256. When pixels 16 apart shared their sample values it was 482. (The glossy
    // many-light scene is no judge at 16 spp: its fireflies swamp the statistic.)
    Renderer r(loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/engine.json"));
    Image reference = convergedImage(r, 128, 1024);
    RenderSettings s;
    s.width = s.height = 128;
    double z = tilePeriodicity(r.render(s), reference, 16), sd = 16.0 * std::sqrt(2.0);
    EXPECT_LT(z, 256.0 + 5.0 * sd) << "tile periodicity " << z;
    if (std::getenv("DRT_TEST_DUMP")) std::printf("engine tile periodicity %.1f\n", z);
}

TEST(SamplePatterns, GlossyManyLightErrorHasNoSpectralPeak) {
    // Issue 30's glossy many-light scene at 16 spp: the error's power spectrum has no frequency far
    // above its neighbours, no more than random sampling's (seed 0 on the AMD EPYC host: 15.0 against
    // 12.1; noise alone gives about 15 at this size). With every tile's patterns alike (no relabelling)
    // the 16-pixel lattice gave 55.8 here, and 98 at 512x512 where random gives 19 (3 seeds; before
    // the scene's boxes sank 1 mm into the floor).
    Renderer r(loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/many-lights.json"));
    Image reference = convergedImage(r, 256, 64);
    RenderSettings s;
    s.width = s.height = 256;
    s.sampler = "random";
    double noise = spectralPeak(r.render(s), reference);
    s.sampler = "coop-sudoku";
    double peak = spectralPeak(r.render(s), reference);
    EXPECT_GT(noise, 5.0);
    EXPECT_LT(peak, 2.0 * noise) << "spectral peak " << peak << ", random's " << noise;
    if (std::getenv("DRT_TEST_DUMP"))
        std::printf("many-lights spectral peak %.1f, random %.1f\n", peak, noise);
}
