// Far lights: shadows of small objects under the sun and under lights kilometres away, a sun over
// a ground of any size, and a wide sun's irradiance.
#include "render_helpers.h"

namespace {

constexpr int kSize = 64;

/// A grey ground (albedo 0.5) spanning +-half, seen from 30 units straight above the origin
/// (about 2.1 units across the image), a 0.3-unit box on it at the origin, no environment light;
/// all of it scaled by `scale` and then moved by `shift` along the ground.
Scene groundWithBox(float half, float scale = 1.0f, glm::vec2 shift = glm::vec2(0.0f)) {
    Scene s;
    Material grey;
    grey.diffuse = glm::vec3(0.5f);
    s.materials.push_back(grey);
    auto at = [&](float x, float y, float z) {
        return glm::vec3(x * scale + shift.x, y * scale, z * scale + shift.y);
    };
    s.meshes.push_back(
        makeQuad(at(-half, 0, -half), at(-half, 0, half), at(half, 0, half), at(half, 0, -half)));
    s.meshes.push_back(makeBox(at(-0.15f, 0.0f, -0.15f), at(0.15f, 0.3f, 0.15f)));
    s.camera.position = at(0.0f, 30.0f, 0.0f);
    s.camera.target = at(0.0f, 0.0f, 0.0f);
    s.camera.up = {0, 0, -1};
    s.camera.fovY = 4.0f;
    s.camera.focusDistance = 30.0f * scale;
    s.camera.shutterClose = 0.0f;
    s.environment.color = glm::vec3(0.0f);
    return s;
}

/// A sun of irradiance 1 shining along `dir` (unit), `diameter` degrees wide.
Light sun(glm::vec3 dir, float diameter) {
    Light l;
    l.type = LightType::Distant;
    l.normal = dir;
    l.intensity = glm::vec3(1.0f);
    l.angularDiameter = glm::radians(diameter);
    return l;
}

Image renderGround(const Scene& s, int spp = 16) {
    RenderSettings rs;
    rs.width = rs.height = kSize;
    rs.spp = spp;
    return Renderer(s).render(rs);
}

/// Mean red value of the pixels whose ground point (in the unscaled, unshifted frame of
/// groundWithBox) satisfies `inside`.
double meanWhere(const Scene& s, const Image& img, const std::function<bool(glm::dvec3)>& inside,
                 int* count = nullptr) {
    // The camera's frame undone: it sits 30 units (scaled) above the box.
    double scale = double(s.camera.position.y) / 30.0;
    glm::dvec3 shift(s.camera.position.x, 0.0, s.camera.position.z);
    double sum = 0;
    int n = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x)
            if (inside((groundPoint(s, x + 0.5, y + 0.5, kSize, kSize) - shift) / scale))
                sum += img.at(x, y).x, ++n;
    if (count) *count = n;
    return n ? sum / n : 0.0;
}

/// Light falling at 45 degrees toward +x: the box's shadow lies on x in (0.15, 0.45), |z| < 0.15
/// (inside by 1/16 unit: positions at a million units are 1/16-unit steps).
bool inShadow(glm::dvec3 p) {
    return p.x > 0.22 && p.x < 0.38 && std::abs(p.z) < 0.08;
}
bool inSun(glm::dvec3 p) {
    return p.x < -0.3 || std::abs(p.z) > 0.3;
}

/// Expects the box's shadow dark and the ground around it lit as a 45-degree sun of irradiance 1
/// lights albedo 0.5: 0.5 / pi cos 45.
void expectBoxShadow(const Scene& s, const char* what) {
    Image img = renderGround(s);
    int nShadow = 0, nSun = 0;
    double shadow = meanWhere(s, img, inShadow, &nShadow), lit = meanWhere(s, img, inSun, &nSun);
    ASSERT_GT(nShadow, 10);
    ASSERT_GT(nSun, 100);
    EXPECT_NEAR(lit, 0.5 / M_PI * std::sqrt(0.5), 0.01 * lit) << what;
    EXPECT_LT(shadow, 0.02 * lit) << what << ": the box casts no shadow";
}

} // namespace

TEST(FarLights, SmallBoxCastsItsShadowUnderTheSunOnAHugeGround) {
    // An 8 km ground: the sun's shadow rays used to stop 2.3 units short of the surface.
    Scene s = groundWithBox(4000.0f);
    s.lights.push_back(sun(glm::normalize(glm::vec3(1, -1, 0)), 0.0f));
    expectBoxShadow(s, "sun over 8 km");
}

TEST(FarLights, ContactShadowsAtAMillionUnitsAndAtScale1e5) {
    // The box's shadow on a ground 1e6 from the origin (along z: along x, the direction of the
    // shadow, positions are 1/16-unit steps there; the ground's height keeps its precision: the
    // shadow rays' offset follows the error of the ground's own height, not 8 ulps of 1e6 = 0.5 units,
    // which lifted them over the box) and on a ground scaled down by 1e-5 (a fixed 1e-6 offset was a
    // third of the box).
    for (auto [scale, shift] : {std::pair{1.0f, glm::vec2(0.0f, -1e6f)}, std::pair{1e-5f, glm::vec2(0.0f)},
                                std::pair{1e-5f, glm::vec2(3e-3f, 1e-3f)}}) {
        Scene s = groundWithBox(20.0f, scale, shift);
        s.lights.push_back(sun(glm::normalize(glm::vec3(1, -1, 0)), 0.0f));
        std::string what = "scale " + std::to_string(scale) + ", shift " + std::to_string(shift.y);
        expectBoxShadow(s, what.c_str());
    }
}

TEST(FarLights, SmallBoxCastsItsShadowUnderARectangleLight14KmAway) {
    // A 200-unit rectangle 14 km away along the 45-degree diagonal, intensity set for irradiance 1
    // at the origin (I cos / r^2 with the light facing it: I = r^2).
    Scene s = groundWithBox(20.0f);
    Light l;
    glm::vec3 dir = glm::normalize(glm::vec3(1, -1, 0));
    l.center = -14000.0f * dir;
    l.normal = dir;
    l.size = glm::vec2(200.0f);
    l.intensity = glm::vec3(14000.0f * 14000.0f);
    l.visible = false;
    s.lights.push_back(l);
    expectBoxShadow(s, "rectangle 14 km away");
}

TEST(FarLights, SunLightsAGroundOf1e18) {
    // The sun's power over the scene (pi r^2 E) and a far square's intensity (E far^2) overflow
    // float at these sizes, and Embree's Ng's squared length from 1e10; a distant light is a
    // direction and an irradiance and must not care. (Past 1e19 Embree's Ng itself overflows: the
    // loaders refuse such triangles, see BadInput.)
    for (float half : {1e10f, 1e15f, 1e18f}) {
        Scene s = groundWithBox(half);
        s.lights.push_back(sun(glm::normalize(glm::vec3(1, -1, 0)), 0.53f));
        Image img = renderGround(s, 4);
        double lit = meanWhere(s, img, inSun);
        EXPECT_NEAR(lit, 0.5 / M_PI * std::sqrt(0.5), 0.01 * lit) << "ground of " << half;
    }
}

TEST(FarLights, WideSunGivesExactlyItsIrradiance) {
    // Straight down onto the ground: whatever the sun's size, the ground facing it receives its
    // irradiance (1), so albedo 0.5 shows 0.5 / pi (a square of the disc's solid angle fell 5.3%
    // short at 30 degrees).
    for (float diameter : {0.53f, 10.0f, 30.0f, 90.0f}) {
        Scene s = groundWithBox(20.0f);
        s.meshes.pop_back(); // no box
        s.lights.push_back(sun({0, -1, 0}, diameter));
        Image img = renderGround(s, 64);
        double mean = meanWhere(s, img, [](glm::dvec3) { return true; });
        EXPECT_NEAR(mean, 0.5 / M_PI, 2e-3 * 0.5 / M_PI) << diameter << " degrees";
    }
}

TEST(FarLights, MirrorsShowTheSunAndGlossyLobesDoNotCountItTwice) {
    // A sun of irradiance 1 and 20 degrees straight overhead has radiance 1 / (pi sin^2 10) = 10.556.
    // A mirror ground seen from straight above shows it (no light sample takes a mirror's sun); a
    // glossy ground of lobe exponent 50 reflects what its light samples bring, the lobe's mass inside
    // the cone, 1 - cos^51 10 = 0.542 of it (its reflection rays add nothing: 2x if they did). A camera
    // ray straight at the sun sees the black world. Both twins.
    double radiance = 1.0 / (M_PI * std::pow(std::sin(glm::radians(10.0)), 2.0));
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive})
        for (float gloss : {0.0f, 50.0f}) {
            Scene s = groundWithBox(20.0f);
            s.meshes.pop_back(); // no box
            s.materials[0].diffuse = glm::vec3(0.0f);
            s.materials[0].reflect = glm::vec3(1.0f);
            s.materials[0].glossExponent = gloss;
            s.camera.fovY = 0.2f;
            s.lights.push_back(sun({0, -1, 0}, 20.0f));
            RenderSettings rs;
            rs.width = rs.height = 16;
            rs.spp = 64;
            rs.mode = mode;
            double mean = meanValue(Renderer(s).render(rs));
            double want =
                gloss == 0.0f ? radiance : radiance * (1.0 - std::pow(std::cos(glm::radians(10.0)), 51.0));
            EXPECT_NEAR(mean, want, 0.03 * want) << "gloss " << gloss << " mode " << int(mode);
            // The same when the reflection is past the depth limit (it ends in the sky).
            RenderSettings limited = rs;
            limited.maxDepth = 0;
            double ended = meanValue(Renderer(s).render(limited));
            EXPECT_NEAR(ended, want, 0.03 * want)
                << "past the depth limit: gloss " << gloss << " mode " << int(mode);
            s.camera.position = glm::vec3(0.0f, 1.0f, 0.0f);
            s.camera.target = glm::vec3(0.0f, 30.0f, 0.0f);
            EXPECT_EQ(meanValue(Renderer(s).render(rs)), 0.0) << "the camera sees the sun";
        }
}

#include <cstdio>
