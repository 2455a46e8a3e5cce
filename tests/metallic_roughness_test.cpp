#include "render_helpers.h"

#include <random>

#include "renderer/kernels/pbr.h"

namespace {

/// A metallic-roughness material.
Material pbrMaterial(glm::vec3 base, float metallic, float roughness) {
    Material m;
    m.baseColor = base;
    m.metallic = metallic;
    m.roughness = roughness;
    setMetallicRoughness(m, 1.0f);
    return m;
}

/// A plane of material m seen 45 degrees off its normal through a narrow view (every pixel sees the
/// origin's neighbourhood), a visible 2 x 2 rectangle in the view's mirror direction facing the
/// origin (so light samples and reflection rays both find it); black world.
Scene planeUnderMirroredLight(const Material& m) {
    Scene s = planeUnderLight(2.0f);
    s.materials[0] = m;
    Light& l = s.lights[0];
    l.center = {0.0f, 3.0f, -3.0f};
    l.normal = glm::normalize(glm::vec3(0.0f, -1.0f, 1.0f));
    l.intensity = glm::vec3(4.0f);
    l.visible = true;
    s.environment.color = glm::vec3(0.0f);
    s.camera.position = {0.0f, 20.0f, 20.0f};
    s.camera.target = {0.0f, 0.0f, 0.0f};
    s.camera.up = {0, 1, 0};
    s.camera.fovY = 0.2f;
    s.camera.focusDistance = 28.0f;
    s.addLightGeometry();
    return s;
}

/// The radiance plane point p sends toward the camera (at `eye`) from the rectangle light: the BRDF
/// times the cosines over the squared distance, integrated over the light (n x n midpoints).
double radianceFromLight(const Scene& s, const PbrSurface& surf, glm::dvec3 p, glm::dvec3 eye, int n = 24) {
    const Light& l = s.lights[0];
    glm::vec3 eu = l.edgeU(), ev = l.edgeV();
    double area = glm::length(glm::cross(glm::dvec3(eu), glm::dvec3(ev)));
    double le = double(l.intensity.x) / area;
    glm::vec3 wo = glm::vec3(glm::normalize(eye - p)), nrm(0, 1, 0);
    double sum = 0;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            glm::dvec3 y = glm::dvec3(l.center) + glm::dvec3(eu) * ((a + 0.5) / n - 0.5) +
                           glm::dvec3(ev) * ((b + 0.5) / n - 0.5);
            glm::dvec3 d = y - p;
            double r2 = glm::dot(d, d);
            glm::vec3 wi = glm::vec3(d / std::sqrt(r2));
            double cosL = -glm::dot(glm::dvec3(wi), glm::dvec3(l.normal));
            if (cosL <= 0 || wi.y <= 0) continue;
            PbrEval e = evalPbr(surf, nrm, wo, wi);
            sum += double(e.diffuse.x + e.specular.x) * wi.y * cosL / r2 * le * area / (n * n);
        }
    return sum;
}

} // namespace

TEST(MetallicRoughness, HighlightOfALightIsItsIntegralUnderMis) {
    // A glossy metal and a glossy dielectric reflecting a rectangle that both techniques find (light
    // samples and the GGX reflection rays, weighted by MIS; here the rays take about 90% of the
    // weight): the image within 3% of the light's integral of the BRDF at the origin. Counting either
    // technique whole is up to 2x too bright.
    for (float metallic : {1.0f, 0.0f}) {
        Scene s = planeUnderMirroredLight(pbrMaterial(glm::vec3(0.9f), metallic, 0.3f));
        Material& m = s.materials[0];
        PbrSurface surf = pbrSurface(m, untexturedColors(m));
        double expected = radianceFromLight(s, surf, glm::dvec3(0.0), glm::dvec3(s.camera.position), 64);
        RenderSettings rs;
        rs.width = rs.height = 4;
        rs.spp = 1024;
        Renderer r(s);
        for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
            rs.mode = mode;
            EXPECT_NEAR(meanValue(r.render(rs)), expected, 0.03 * expected)
                << "metallic " << metallic << (mode == RenderMode::Naive ? " naive" : "");
        }
    }
}

TEST(MetallicRoughness, MetalSphereInAWhiteFurnaceReflectsItsSingleScatteringAlbedo) {
    // A metal sphere of F0 = 1 in a white world: the pixel at its centre (seen along the normal)
    // shows what its reflection keeps, the GGX albedo of samplePbrReflection's mean weight, in both
    // twins (within 1%, 1024 samples).
    Scene s;
    s.materials.push_back(pbrMaterial(glm::vec3(1.0f), 1.0f, 0.5f));
    s.meshes.push_back(makeSphere({0, 0, 0}, 1.0f, 96));
    s.environment.color = glm::vec3(1.0f);
    s.camera.position = {0, 0, 20};
    s.camera.target = {0, 0, 0};
    s.camera.fovY = 0.5f;
    s.camera.focusDistance = 20.0f;
    const Material& m = s.materials[0];
    PbrSurface surf = pbrSurface(m, untexturedColors(m));
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
    double expected = 0;
    const int count = 400000;
    for (int i = 0; i < count; ++i) {
        PbrReflection refl = samplePbrReflection(surf, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {U(rng), U(rng)});
        expected += refl.ok ? refl.weight.x / count : 0.0;
    }
    ASSERT_LT(expected, 0.95); // (GGX at roughness 0.5 loses some)
    RenderSettings rs;
    rs.width = rs.height = 4;
    rs.spp = 1024;
    Renderer r(s);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        Image img = r.render(rs);
        for (int y = 1; y < 3; ++y)
            for (int x = 1; x < 3; ++x)
                EXPECT_NEAR(img.at(x, y).x, expected, 0.01 * expected) << x << "," << y;
    }
}

TEST(MetallicRoughness, PacketEqualsNaive) {
    // Spheres of every kind (metals, a textured part-metal, dielectrics, a mirror, a matte of specular 0) on
    // a rough floor, under a rectangle, a point and a spot light and a constant world that lights them, with
    // two diffuse bounces and AO off.
    std::string text = R"({
      "camera": {"position": [0, 5, 9], "target": [0, 0.5, 0], "fov": 40},
      "environment": {"color": [0.2, 0.22, 0.25]},
      "render": {"diffuse_bounces": 2},
      "materials": {
        "floor": {"type": "pbr", "base_color": [0.5, 0.5, 0.5], "roughness": 0.5},
        "gold": {"type": "pbr", "base_color": [0.9, 0.6, 0.2], "metallic": 1, "roughness": 0.3},
        "half": {"type": "pbr", "base_color": [0.2, 0.6, 0.9], "metallic": 0.5, "roughness": 0.7,
                 "texture": "TEXTURE"},
        "plastic": {"type": "pbr", "base_color": [0.8, 0.1, 0.1], "roughness": 0.2},
        "mirror": {"type": "pbr", "base_color": [0.9, 0.9, 0.9], "metallic": 1, "roughness": 0},
        "matte": {"type": "pbr", "base_color": [0.7, 0.7, 0.2], "roughness": 1, "specular": 0},
        "phong": {"diffuse": [0.4, 0.4, 0.4], "reflect": 0.1, "gloss_exponent": 50}
      },
      "lights": [
        {"center": [2, 5, 2], "normal": [-0.3, -1, -0.3], "size": 1.5, "intensity": [60, 60, 60]},
        {"type": "point", "center": [-4, 3, 1], "intensity": [20, 18, 15]},
        {"type": "spot", "center": [0, 6, -3], "normal": [0, -1, 0.5], "intensity": [30, 30, 30]}
      ],
      "objects": [
        {"name": "floor", "shape": "plane", "center": [0, 0, 0], "normal": [0, 1, 0], "size": 30, "material": "floor"},
        {"name": "a", "shape": "sphere", "center": [-3, 1, 0], "radius": 1, "material": "gold"},
        {"name": "b", "shape": "sphere", "center": [-1, 1, 0], "radius": 1, "material": "half"},
        {"name": "c", "shape": "sphere", "center": [1, 1, 0], "radius": 1, "material": "plastic"},
        {"name": "d", "shape": "sphere", "center": [3, 1, 0], "radius": 1, "material": "mirror"},
        {"name": "e", "shape": "sphere", "center": [-1, 1, -2.5], "radius": 1, "material": "matte"},
        {"name": "f", "shape": "sphere", "center": [1, 1, -2.5], "radius": 1, "material": "phong"}
      ]})";
    text.replace(text.find("TEXTURE"), 7, std::string(DRT_SOURCE_DIR) + "/scenes/textures/ball11.png");
    std::string path = ::testing::TempDir() + "pbr_spheres.json";
    std::ofstream(path) << text;
    Scene s = loadScene(path);
    Renderer r(s);
    RenderSettings rs = small(16);
    RenderStats ps, ns;
    expectPacketEqualsNaive(r, rs, ps, ns);
    EXPECT_GT(ps.rays[size_t(RayType::Diffuse)], 0u);
    EXPECT_GT(ps.rays[size_t(RayType::Reflection)], 0u);
}
