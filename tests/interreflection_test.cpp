// Diffuse interreflection (issue 27, part 2): the white furnace, bounces against none, the twins
// alike with bounces, and the scene key and its bounds.
#include "render_helpers.h"

namespace {

/// A white (albedo 1) sphere resting on a white ground under a uniform environment of radiance 1:
/// with every bounce, radiance 1 everywhere (the white furnace).
Scene whiteFurnace() {
    Scene s;
    Material white;
    white.diffuse = glm::vec3(1.0f);
    s.materials.push_back(white);
    s.meshes.push_back(makeQuad({-40, 0, -40}, {-40, 0, 40}, {40, 0, 40}, {40, 0, -40}));
    s.meshes.push_back(makeSphere({0, 1, 0}, 1.0f, 128));
    s.environment.color = glm::vec3(1.0f);
    s.camera.position = {0.0f, 1.4f, 4.5f};
    s.camera.target = {0.0f, 0.6f, 0.0f};
    s.camera.fovY = 40.0f;
    s.camera.shutterClose = 0.0f;
    return s;
}

/// Mean luminance over the whole image and the lowest over its 8x8-pixel blocks.
std::pair<double, double> meanAndLowestBlock(const Image& img) {
    double sum = 0, lowest = 1e30;
    for (int by = 0; by < img.height; by += 8)
        for (int bx = 0; bx < img.width; bx += 8) {
            double block = 0;
            for (int y = by; y < by + 8; ++y)
                for (int x = bx; x < bx + 8; ++x)
                    block += img.at(x, y).y;
            sum += block;
            lowest = std::min(lowest, block / 64);
        }
    return {sum / double(img.width * img.height), lowest};
}

} // namespace

TEST(Interreflection, WhiteFurnaceIsOneEverywhere) {
    Renderer r(whiteFurnace());
    RenderSettings rs;
    rs.width = rs.height = 32;
    rs.spp = 128;
    rs.diffuseBounces = 24;
    auto [mean, lowest] = meanAndLowestBlock(r.render(rs));
    EXPECT_NEAR(mean, 1.0, 0.01);
    EXPECT_GT(lowest, 0.97) << "the darkest 8x8 block (near the contact)";
    // Without bounces the ground under the sphere and the sphere's underside are dark: the test
    // can fail.
    rs.diffuseBounces = 0;
    auto [direct, darkest] = meanAndLowestBlock(r.render(rs));
    EXPECT_LT(direct, 0.97);
    EXPECT_LT(darkest, 0.8);
}

TEST(Interreflection, PacketEqualsNaiveWithTwoBouncesOnCornell) {
    Renderer r(loadScene(kCornell));
    RenderStats ps, ns;
    RenderSettings s = small();
    s.width = s.height = 64;
    s.diffuseBounces = 2;
    expectPacketEqualsNaive(r, s, ps, ns);
    EXPECT_GT(ps.rays[size_t(RayType::Diffuse)], uint64_t(64 * 64 * 16 / 2));
    EXPECT_GT(double(ps.activeLanes[size_t(RayType::Diffuse)]) / double(ps.packets[size_t(RayType::Diffuse)]),
              15.0)
        << "diffuse rays queue into full packets";
}

TEST(Interreflection, BouncesBrightenAClosedRoomAndConverge) {
    // Cornell's ceiling is lit only by bounced light: black without bounces, lit with them, and the
    // extra light from a third bounce is less than from the second.
    Renderer r(loadScene(kCornell));
    RenderSettings rs = small(64);
    rs.width = rs.height = 32;
    auto ceiling = [&](int bounces) {
        rs.diffuseBounces = bounces;
        Image img = r.render(rs);
        double sum = 0;
        for (int x = 4; x < 28; ++x)
            sum += img.at(x, 0).y + img.at(x, 1).y;
        return sum / 48;
    };
    double b0 = ceiling(0), b1 = ceiling(1), b2 = ceiling(2), b3 = ceiling(3);
    EXPECT_LT(b0, 0.2 * b1);
    EXPECT_GT(b2, b1);
    EXPECT_LT(b3 - b2, b2 - b1);
}

TEST(Interreflection, SceneKeyAndItsBounds) {
    namespace fs = std::filesystem;
    fs::path dir = fs::temp_directory_path() / "drt_interreflection";
    fs::create_directories(dir);
    auto sceneWith = [&](const std::string& render) {
        std::ofstream(dir / "s.json")
            << R"({"render": )" << render << R"(, "materials": {"m": {"diffuse": 0.5}},
            "objects": [{"name": "g", "shape": "quad", "material": "m",
                         "vertices": [[-1,0,-1],[-1,0,1],[1,0,1],[1,0,-1]]}]})";
        return (dir / "s.json").string();
    };
    EXPECT_EQ(loadScene(sceneWith(R"({"diffuse_bounces": 3})")).diffuseBounces, 3);
    EXPECT_EQ(loadScene(sceneWith("{}")).diffuseBounces, 0);
    EXPECT_THROW(loadScene(sceneWith(R"({"diffuse_bounces": -1})")), Error);
    EXPECT_THROW(loadScene(sceneWith(R"({"diffuse_bounces": 65})")), Error);
    RenderSettings rs = small(1);
    rs.diffuseBounces = kMaxDiffuseBounces + 1;
    Renderer r(loadScene(sceneWith("{}")));
    EXPECT_THROW(r.render(rs), Error);
}

namespace {

/// A white ground with a box on it under a uniform sky of radiance 1, seen straight down.
Scene boxOnGround() {
    Scene s = planeUnderLight(0.0f);
    s.lights.clear();
    s.meshes.push_back(makeBox({-0.1f, 0.0f, -0.6f}, {0.1f, 0.4f, 0.6f}));
    s.environment.color = glm::vec3(1.0f);
    s.camera.fovY = 4.0f; // about 2 units of ground
    return s;
}

} // namespace

TEST(AmbientOcclusion, OpenGroundIsLitExactlyAndTheWallsFootIsDarker) {
    // Every AO ray from ground farther than the distance from the box is unblocked: exactly
    // albedo x radiance (no noise); next to the box about half the sky is gone.
    Scene s = boxOnGround();
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 64;
    rs.spp = 16;
    rs.aoDistance = 0.3f;
    Image img = r.render(rs);
    int x = 0;
    for (; x < 64; ++x) // the first pixel of the box's top, going right from the left edge
        if (groundPoint(s, x + 0.5, 32.5, 64, 64).x > -0.1) break;
    EXPECT_NEAR(img.at(2, 32).y, 0.5f, 1e-5f) << "open ground, more than 0.3 from the box";
    EXPECT_LT(img.at(x - 2, 32).y, 0.4f) << "the ground at the box's foot";
    EXPECT_GT(img.at(x - 2, 32).y, 0.2f);
    // With a distance past everything, AO is the environment light: the same mean.
    rs.aoDistance = 1e6f;
    rs.spp = 256;
    Image far = r.render(rs);
    RenderSettings env = rs;
    env.aoDistance = 0.0f;
    Image lit = r.render(env);
    EXPECT_NEAR(meanValue(far), meanValue(lit), 0.01 * meanValue(lit));
}

TEST(AmbientOcclusion, PacketEqualsNaive) {
    Renderer r(boxOnGround());
    RenderStats ps, ns;
    RenderSettings s = small();
    s.width = s.height = 48;
    s.aoDistance = 0.3f;
    s.aoSamples = 3;
    expectPacketEqualsNaive(r, s, ps, ns);
    EXPECT_GT(ps.rays[size_t(RayType::Ao)], uint64_t(48 * 48 * 16 * 2));
    EXPECT_EQ(ps.rays[size_t(RayType::Shadow)], 0u) << "AO carries the environment's light";
}
