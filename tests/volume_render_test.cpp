// Volume render tests: Beer-Lambert slabs, packet marches against per-ray ones, the sky.
#include "render_helpers.h"

namespace {

/// A pinhole view straight down -z at an emitting backdrop (radiance 2) behind a homogeneous slab
/// z in [-0.5, 0.5] of extinction sigma, no lights: every pixel is 2 exp(-sigma * path).
Scene slabScene(float sigma, VolumeType type = VolumeType::Homogeneous) {
    Scene s;
    Material backdrop;
    backdrop.diffuse = glm::vec3(0.0f);
    backdrop.emission = glm::vec3(2.0f);
    s.materials.push_back(backdrop);
    s.meshes.push_back(makeQuad({-50, -50, -10}, {50, -50, -10}, {50, 50, -10}, {-50, 50, -10}));
    VolumeDesc v;
    v.type = type;
    v.boxMin = {-20.0f, -20.0f, -0.5f};
    v.boxMax = {20.0f, 20.0f, 0.5f};
    v.sigmaT = sigma;
    v.albedo = glm::vec3(0.7f);
    s.volumes.push_back(v);
    s.camera.position = {0.0f, 0.0f, 10.0f};
    s.camera.target = {0.0f, 0.0f, 0.0f};
    s.camera.fovY = 10.0f;
    s.camera.focusDistance = 10.0f;
    s.camera.shutterClose = 0.0f;
    return s;
}

} // namespace

TEST(Volumes, HomogeneousSlabInFrontOfABackdropIsBeerLambert) {
    Scene s = slabScene(0.8f);
    Renderer r(s);
    RenderSettings rs = small(16);
    rs.width = rs.height = 16;
    Camera cam(s.camera, rs.width, rs.height);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        RenderStats st;
        Image img = r.render(rs, &st);
        EXPECT_GT(st.volumeRays, 0u);
        for (int y = 0; y < rs.height; ++y)
            for (int x = 0; x < rs.width; ++x) {
                glm::vec3 o, d;
                float t;
                cam.generatePinholeRay({float(x) + 0.5f, float(y) + 0.5f}, 0.0f, o, d, t);
                double expected = 2.0 * std::exp(-0.8 * 1.0 / std::abs(double(d.z)));
                EXPECT_NEAR(img.at(x, y).x, expected, 1e-3 * expected) << x << "," << y;
            }
    }
}

TEST(Volumes, ZeroDensityRendersBitIdenticalToNoVolume) {
    // Cornell with a zero-extinction medium filling it, against Cornell without: the same bits.
    Scene base = loadScene(kCornell);
    glm::vec3 lo, hi;
    base.bounds(lo, hi);
    Scene withVolume = base;
    VolumeDesc v;
    v.type = VolumeType::Smoke;
    v.boxMin = lo;
    v.boxMax = hi;
    v.sigmaT = 0.0f;
    withVolume.volumes.push_back(v);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        RenderSettings rs = small(4);
        rs.mode = mode;
        Image a = Renderer(base).render(rs), b = Renderer(withVolume).render(rs);
        EXPECT_EQ(maxAbsDiff(a, b), 0.0);
    }
}

TEST(Volumes, PacketMarchMatchesAFinePerRayMarch) {
    // Smoke lit by a light above, with geometry in it: one volume ray per packet against every
    // ray marching itself with steps 8 times finer.
    Scene s = loadScene(kCornell);
    glm::vec3 lo, hi;
    s.bounds(lo, hi);
    VolumeDesc v;
    v.type = VolumeType::Smoke;
    v.boxMin = lo + 0.1f * (hi - lo);
    v.boxMax = hi - 0.1f * (hi - lo);
    v.sigmaT = 6.0f / glm::length(hi - lo);
    v.albedo = glm::vec3(0.9f);
    s.volumes.push_back(v);
    Renderer r(s);
    RenderSettings rs = small(16);
    rs.mode = RenderMode::Packet;
    RenderStats ps;
    Image packet = r.render(rs, &ps);
    rs.mode = RenderMode::Naive;
    rs.volumeStepScale = 0.125f;
    RenderStats ns;
    Image reference = r.render(rs, &ns);
    Image none;
    {
        RenderSettings off = small(16);
        off.volumes = false;
        none = r.render(off);
    }
    double mean = meanValue(reference);
    // The medium changes the image by more than 5% (7.3% measured); the packet march differs from the
    // fine per-ray march by less than 5% of that change (0.5% measured).
    EXPECT_GT(meanAbsDiff(reference, none), 0.05 * mean) << "the medium must show";
    EXPECT_LT(meanAbsDiff(packet, reference), 0.05 * meanAbsDiff(reference, none))
        << "packet vs fine per-ray march";
    // One volume ray per primary packet (per ray in naive mode) whose ray meets the medium's box,
    // and one per reflection and refraction ray that does (both twins).
    auto secondary = [](const RenderStats& st) {
        return st.rays[size_t(RayType::Reflection)] + st.rays[size_t(RayType::Refraction)];
    };
    EXPECT_LE(ps.volumeRays, ps.packets[0] + secondary(ps));
    EXPECT_GT(ps.volumeRays, ps.packets[0] / 2);
    EXPECT_LE(ns.volumeRays, ns.rays[0] + secondary(ns));
    EXPECT_GT(ns.volumeRays, ns.rays[0] / 2);
    std::printf(
        "packet vs fine per-ray march: mean |diff| %.4f%% of the mean; medium changes the image by %.2f%%\n",
        100.0 * meanAbsDiff(packet, reference) / mean, 100.0 * meanAbsDiff(reference, none) / mean);
    EXPECT_TRUE(allFinite(packet));
}

TEST(Volumes, StillCameraAndStillTimeGiveIdenticalFrames) {
    Scene s = slabScene(0.5f, VolumeType::Smoke);
    s.volumes[0].noise = 0.5f;
    s.lights.push_back(Light{});
    s.lights[0].type = LightType::Point;
    s.lights[0].center = {0.0f, 5.0f, 0.0f};
    s.lights[0].intensity = glm::vec3(20.0f);
    s.animation.frames = 10;
    Renderer r(s);
    RenderSettings rs = small(4);
    r.setFrame(3.0f);
    Image a = r.render(rs);
    Image b = r.render(rs);
    EXPECT_EQ(maxAbsDiff(a, b), 0.0);
    r.setFrame(6.0f);
    Image c = r.render(rs);
    EXPECT_GT(maxAbsDiff(a, c), 0.0) << "the smoke drifts between frames";
    r.setFrame(3.0f);
    EXPECT_EQ(maxAbsDiff(a, r.render(rs)), 0.0);
}

TEST(Volumes, SunAtAndBelowTheHorizonGivesNoNan) {
    for (float sunY : {0.5f, 0.0f, -0.2f}) {
        Scene s = loadScene(kCornell);
        s.hasSky = true;
        s.sky.sunDirection = glm::vec3(0.7f, sunY, 0.3f);
        applySky(s);
        RenderStats st;
        Image img = Renderer(s).render(small(4), &st);
        EXPECT_TRUE(allFinite(img));
        EXPECT_EQ(st.nonfiniteSamples, 0u);
    }
}

TEST(Volumes, ShadowRaysAreAttenuatedByTheMediaTheyCross) {
    // A point light beside a ground patch, a homogeneous box around the light (which camera rays
    // miss): the ground is lit by exp(-sigma x the shadow ray's length inside the box) of the light
    // (Beer-Lambert, exact for a point light), and unattenuated with the volumes turned off.
    Scene s = planeUnderLight(0.0f);
    glm::dvec3 lp(4.0, 1.0, 0.0);
    s.lights[0].center = glm::vec3(lp);
    s.lights[0].normal = glm::normalize(glm::vec3(0.3f, 0.0f, 0.0f) - glm::vec3(lp));
    VolumeDesc v;
    v.type = VolumeType::Homogeneous;
    v.boxMin = {3.0f, 0.0f, -1.0f};
    v.boxMax = {5.0f, 2.0f, 1.0f};
    v.sigmaT = 1.5f;
    v.albedo = glm::vec3(0.0f);
    s.volumes.push_back(v);
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 64;
    Image img = r.render(rs);
    rs.volumes = false;
    Image clear = r.render(rs);
    glm::dvec3 ln(s.lights[0].normal);
    for (int y = 0; y < 8; y += 3)
        for (int x = 0; x < 8; x += 3) {
            auto lit = [&](bool medium) {
                return pixelMean(s, x, y, 8, 8, [&](glm::dvec3 p) {
                    glm::dvec3 d = lp - p;
                    double r2 = glm::dot(d, d), len = std::sqrt(r2);
                    double cosS = d.y / len, cosL = -glm::dot(ln, d) / len;
                    double inside = len * (4.0 - 3.0) / (lp.x - p.x); // x from 3 to the light's 4
                    double t = medium ? std::exp(-1.5 * inside) : 1.0;
                    return 0.5 / M_PI * 2.0 * cosS * cosL / r2 * t;
                });
            };
            EXPECT_NEAR(img.at(x, y).x, lit(true), 5e-3 * lit(true)) << x << ", " << y;
            EXPECT_NEAR(clear.at(x, y).x, lit(false), 5e-3 * lit(false)) << x << ", " << y;
        }
}

TEST(Volumes, PacketEqualsNaiveWithShadowsThroughSmoke) {
    Scene scene = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json");
    scene.setFrame(20.0f);
    Renderer r(scene);
    RenderSettings s;
    s.width = s.height = 48;
    s.spp = 4;
    s.volumes = true;
    // Only the shadows: the camera's march differs between the twins by design (one volume ray a packet).
    RenderStats ps, ns;
    s.mode = RenderMode::Packet;
    Image packet = r.render(s, &ps);
    s.mode = RenderMode::Naive;
    Image naive = r.render(s, &ns);
    EXPECT_EQ(ps.rays[size_t(RayType::Shadow)], ns.rays[size_t(RayType::Shadow)]);
    EXPECT_LT(meanAbsDiff(packet, naive), 2e-3 * meanValue(naive));
}

TEST(Volumes, ReflectedRaysAreDimmedByTheMediaTheyCross) {
    // A mirror at 45 degrees turns the camera's view from -z to +x, toward an emitting backdrop (2)
    // behind a homogeneous box x in [1, 2] that camera rays never enter: the mirror shows
    // 2 exp(-sigma x the reflected ray's path in the box); with the volumes off, 2.
    Scene s;
    Material backdrop, mirror;
    backdrop.diffuse = glm::vec3(0.0f);
    backdrop.emission = glm::vec3(2.0f);
    mirror.diffuse = glm::vec3(0.0f);
    mirror.reflect = glm::vec3(1.0f);
    s.materials = {backdrop, mirror};
    s.meshes.push_back(makeQuad({5, -50, 50}, {5, 50, 50}, {5, 50, -50}, {5, -50, -50})); // facing -x
    s.meshes.push_back(makeQuad({-1, -1, -1}, {1, -1, -3}, {1, 1, -3}, {-1, 1, -1}));     // plane x + z = -2
    s.meshes.back().material = 1;
    VolumeDesc v;
    v.type = VolumeType::Homogeneous;
    v.boxMin = {1.5f, -20.0f, -20.0f};
    v.boxMax = {2.5f, 20.0f, 20.0f};
    v.sigmaT = 0.7f;
    v.albedo = glm::vec3(0.0f);
    s.volumes.push_back(v);
    s.camera.position = {0.0f, 0.0f, 5.0f};
    s.camera.target = {0.0f, 0.0f, 0.0f};
    s.camera.fovY = 4.0f;
    s.camera.shutterClose = 0.0f;
    Renderer r(s);
    RenderSettings rs = small(4);
    rs.width = rs.height = 8;
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        rs.volumes = true;
        Image img = r.render(rs);
        rs.volumes = false;
        Image clear = r.render(rs);
        // The reflected rays run along +x (within the view's 2 degrees): about 1 unit in the box.
        EXPECT_NEAR(img.at(4, 4).x, 2.0 * std::exp(-0.7), 0.01);
        EXPECT_NEAR(clear.at(4, 4).x, 2.0, 1e-4);
    }
}

TEST(Volumes, MirrorsShowTheLightTheMediaScatter) {
    // The mirror of the test above in front of a black backdrop, the box (albedo 0.9) lit from above by
    // a sun: the mirror shows the light the box scatters toward it, as a camera at the mirror image of
    // the eye sees it directly (without the mirror). Reflected rays march the media (4x coarser
    // steps); before, they were only dimmed by them and the mirror showed black. Both twins.
    auto scene = [](bool mirrored) {
        Scene s;
        Material backdrop, mirror;
        backdrop.diffuse = glm::vec3(0.0f);
        mirror.diffuse = glm::vec3(0.0f);
        mirror.reflect = glm::vec3(1.0f);
        s.materials = {backdrop, mirror};
        s.meshes.push_back(makeQuad({5, -50, 50}, {5, 50, 50}, {5, 50, -50}, {5, -50, -50}));
        if (mirrored) {
            s.meshes.push_back(makeQuad({-1, -1, -1}, {1, -1, -3}, {1, 1, -3}, {-1, 1, -1}));
            s.meshes.back().material = 1;
        }
        VolumeDesc v;
        v.type = VolumeType::Homogeneous;
        v.boxMin = {1.5f, -1.0f, -20.0f}; // (a unit of it above the view: the sun crosses that)
        v.boxMax = {2.5f, 1.0f, 20.0f};
        v.sigmaT = 0.7f;
        v.albedo = glm::vec3(0.9f);
        s.volumes.push_back(v);
        Light sun;
        sun.type = LightType::Distant;
        sun.normal = {0.0f, -1.0f, 0.0f};
        sun.intensity = glm::vec3(3.0f);
        sun.angularDiameter = glm::radians(0.53f);
        s.lights.push_back(sun);
        s.environment.color = glm::vec3(0.0f);
        // The eye, or its mirror image in the plane x + z = -2 looking along +x.
        s.camera.position = mirrored ? glm::vec3(0.0f, 0.0f, 5.0f) : glm::vec3(-7.0f, 0.0f, -2.0f);
        s.camera.target = mirrored ? glm::vec3(0.0f, 0.0f, 0.0f) : glm::vec3(0.0f, 0.0f, -2.0f);
        s.camera.fovY = 4.0f;
        s.camera.shutterClose = 0.0f;
        return s;
    };
    RenderSettings rs = small(16);
    rs.width = rs.height = 8;
    rs.volumes = true;
    double direct = meanValue(Renderer(scene(false)).render(rs));
    ASSERT_GT(direct, 0.01);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        double seen = meanValue(Renderer(scene(true)).render(rs));
        EXPECT_NEAR(seen, direct, 0.03 * direct) << int(mode);
    }
}

TEST(Volumes, AoRaysAreDimmedByTheMediaTheyCross) {
    // A white sky over a ground of albedo 0.5 and, above it, a homogeneous slab y in [0.1, 0.2] of
    // extinction 2 that scatters nothing (albedo 0): an AO ray of length 1 at cos theta = mu crosses
    // it along min(1, 0.2 / mu) - 0.1 / mu (nothing below mu = 0.1), so the ground receives
    // 2 int_0^1 exp(-2 x that) mu dmu of the sky; camera rays (near vertical) cross it once more.
    Scene s = planeUnderLight(0.0f);
    s.lights.clear();
    s.environment.color = glm::vec3(1.0f);
    VolumeDesc v;
    v.type = VolumeType::Homogeneous;
    v.boxMin = {-50.0f, 0.1f, -50.0f};
    v.boxMax = {50.0f, 0.2f, 50.0f};
    v.sigmaT = 2.0f;
    v.albedo = glm::vec3(0.0f);
    s.volumes.push_back(v);
    Renderer r(s);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 256;
    rs.aoDistance = 1.0f;
    rs.aoSamples = 8;
    double sky = 0.0;
    const int steps = 20000;
    for (int k = 0; k < steps; ++k) {
        double mu = (k + 0.5) / steps;
        double inside = std::max(0.0, std::min(1.0, 0.2 / mu) - 0.1 / mu); // a ray of length 1 may stop short
        sky += 2.0 * std::exp(-2.0 * inside) * mu / steps;
    }
    double expected = 0.5 * sky * std::exp(-0.2);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        EXPECT_NEAR(meanValue(r.render(rs)), expected, 0.01 * expected) << int(mode);
    }
}
