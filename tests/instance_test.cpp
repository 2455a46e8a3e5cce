// Instancing: prototypes stored once and placed by Embree instances render as their flattened copies.
#include "render_helpers.h"

#include "gltf_builder.h"
#include "renderer/kernels/surface.h"
#include "renderer/trace/tracer.h"

namespace {

/// A textured ground, a pbr sphere and a Phong box, each placed three times: moved, turned, scaled
/// unevenly and mirrored; a glossy floor reflects them.
const char* kInstancedScene = R"({
  "camera": {"position": [0, 4, 10], "target": [0, 1, 0], "fov": 45},
  "environment": {"color": [0.1, 0.1, 0.12]},
  "materials": {
    "floor": {"diffuse": [0.5, 0.5, 0.5], "reflect": 0.2, "gloss_exponent": 80},
    "gold": {"type": "pbr", "base_color": [0.9, 0.6, 0.2], "metallic": 1, "roughness": 0.3},
    "red": {"diffuse": [0.7, 0.1, 0.1], "specular": [0.3, 0.3, 0.3], "phong_exponent": 40},
    "tex": {"diffuse": [1, 1, 1], "texture": "TEXTURE"}
  },
  "lights": [{"center": [1, 6, 3], "normal": [0, -1, 0], "size": 2, "intensity": [60, 60, 60]}],
  "objects": [
    {"shape": "plane", "center": [0, 0, 0], "normal": [0, 1, 0], "size": 20, "material": "floor"},
    {"shape": "sphere", "center": [0, 1, 0], "radius": 0.8, "segments": 64, "material": "gold",
     "instances": [{"translate": [-3, 0, 0]}, {"translate": [0, 0.5, 0], "scale": [1.6, 0.7, 1]},
                   {"translate": [3, 0, 0], "rotate": [0, 0, 1, 30], "scale": [-1, 1, 1]}]},
    {"shape": "box", "min": [-0.5, 0, -0.5], "max": [0.5, 1, 0.5], "material": "red", "rotate": [0, 1, 0, 20],
     "instances": [{"translate": [-2, 0, -3]}, {"translate": [2, 0, -3], "scale": [1, 2, 0.5]}]},
    {"shape": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "tex",
     "instances": [{"translate": [-1.5, 0, 2], "scale": [2, 2, 2]}, {"translate": [1.5, 0, 2]}]}
  ]})";

Scene instancedScene() {
    std::string text = kInstancedScene;
    text.replace(text.find("TEXTURE"), 7, std::string(DRT_SOURCE_DIR) + "/scenes/textures/ball11.png");
    return loadScene(writeText("instanced.json", text));
}

} // namespace

TEST(Instances, JsonInstancesStoreThePrototypeOnce) {
    Scene s = instancedScene();
    ASSERT_EQ(s.prototypes.size(), 3u);
    ASSERT_EQ(s.instances.size(), 7u);
    size_t sphere = s.meshes[s.prototypes[0].meshes[0]].triangles.size();
    size_t box = s.meshes[s.prototypes[1].meshes[0]].triangles.size();
    size_t ball = s.meshes[s.prototypes[2].meshes[0]].triangles.size();
    EXPECT_EQ(s.instancedTriangleCount(), 3 * sphere + 2 * box + 2 * ball);
    EXPECT_EQ(s.prototypeTriangleCount(), sphere + box + ball);
    EXPECT_EQ(s.triangleCount(false), 2u); // (the floor: prototypes are not placed by themselves)
    glm::vec3 lo, hi;
    s.bounds(lo, hi);
    EXPECT_NEAR(hi.y, 2.0f, 1e-4f); // (the tall box: 2 x its height)
}

TEST(Instances, RenderAsTheirFlattenedTwin) {
    Scene inst = instancedScene();
    Scene flat = inst;
    flat.flattenInstances();
    ASSERT_TRUE(flat.instances.empty());
    Renderer ri(inst), rf(flat);
    RenderSettings rs = small(16);
    for (RenderMode mode : {RenderMode::Packet, RenderMode::Naive}) {
        rs.mode = mode;
        Image a = ri.render(rs), b = rf.render(rs);
        double mean = meanValue(b);
        ASSERT_GT(mean, 0.02);
        // The same samples: only round-off apart (Embree moves the ray into the prototype's space).
        std::printf("mode %d: mean |diff| %.3g of the mean, %.4f of pixels > 1%%\n", int(mode),
                    meanAbsDiff(a, b) / mean, fractionDiffering(a, b, 0.01, 1e-2 * mean));
        EXPECT_LT(meanAbsDiff(a, b), 2e-3 * mean) << int(mode);
        EXPECT_LE(fractionDiffering(a, b, 0.01, 1e-2 * mean), 0.01) << int(mode);
    }
}

TEST(Instances, PacketEqualsNaive) {
    Scene s = instancedScene();
    Renderer r(s);
    RenderStats ps, ns;
    expectPacketEqualsNaive(r, small(16), ps, ns);
}

TEST(Instances, NormalsFollowNonUniformScale) {
    // A unit sphere stretched 3x along x is an ellipsoid: its normal at p is (x / 9, y, z), normalised.
    std::string text = R"({"materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
      "objects": [{"shape": "sphere", "radius": 1, "segments": 512, "material": "m",
                   "instances": [{"scale": [3, 1, 1]}]}]})";
    Scene s = loadScene(writeText("ellipsoid.json", text));
    Tracer tracer(s, TraceWidth::Auto);
    int checked = 0;
    for (float a = -1.2f; a <= 1.2f; a += 0.2f) {
        RayHit1 r{};
        glm::vec3 target(2.4f * std::sin(a), 0.7f * std::cos(3.0f * a), 0.0f);
        glm::vec3 org(target.x, target.y, 5.0f), dir(0, 0, -1);
        r.orgX = org.x, r.orgY = org.y, r.orgZ = org.z, r.dirX = dir.x, r.dirY = dir.y, r.dirZ = dir.z;
        r.tfar = INFINITY, r.mask = ~0u;
        tracer.intersect1(r);
        ASSERT_NE(r.geomID, kInvalidId) << a;
        ASSERT_EQ(r.instID, 0u);
        LaneHit h = gatherHit(s, org, dir, r.tfar, 0.0f, r.geomID, r.instID, r.primID, r.u, r.v,
                              {r.ngX, r.ngY, r.ngZ});
        glm::vec3 p = h.p;
        EXPECT_NEAR(p.x * p.x / 9.0f + p.y * p.y + p.z * p.z, 1.0f, 2e-3f) << a;
        glm::vec3 expected = glm::normalize(glm::vec3(p.x / 9.0f, p.y, p.z));
        EXPECT_GT(glm::dot(h.nf, expected), 0.99995f) << a;
        EXPECT_GT(glm::dot(h.ngf, expected), 0.999f) << a; // (the facet's)
        ++checked;
    }
    EXPECT_GE(checked, 12);
}

/// Whether a ray along -z from (x, y, z) meets the front of what it hits in scene `path` (instanced,
/// or flattened first).
bool frontFrom(const std::string& path, bool flatten, glm::vec3 org) {
    Scene s = loadScene(path);
    if (flatten) s.flattenInstances();
    Tracer tracer(s, TraceWidth::Auto);
    glm::vec3 dir(0.0f, 0.0f, org.z > 0.0f ? -1.0f : 1.0f);
    RayHit1 r{};
    r.orgX = org.x, r.orgY = org.y, r.orgZ = org.z, r.dirZ = dir.z, r.tfar = INFINITY, r.mask = ~0u;
    tracer.intersect1(r);
    EXPECT_NE(r.geomID, kInvalidId);
    if (r.geomID == kInvalidId) return false;
    return gatherHit(s, org, dir, r.tfar, 0.0f, r.geomID, r.instID, r.primID, r.u, r.v, {r.ngX, r.ngY, r.ngZ})
        .front;
}

TEST(Instances, MirroringKeepsTheFrontFace) {
    // A glTF triangle without normals, used by two nodes, one mirrored in x: its winding turns, so the
    // side a ray meets as the front flips, on the instance as on its flattened copy (whose mirrored
    // edges' cross product turns).
    std::string nodes = R"([{"children": [1, 2]}, {"mesh": 0, "scale": [-1, 1, 1]}, {"mesh": 0}])";
    std::string gltf = writeText("mirrored.gltf", test::gltf(test::triangleBuffer(), "3", "1", nodes));
    ASSERT_EQ(loadScene(gltf).instances.size(), 2u);
    for (float z : {3.0f, -3.0f}) {
        bool plain = frontFrom(gltf, false, {0.25f, 0.25f, z});
        EXPECT_EQ(frontFrom(gltf, true, {0.25f, 0.25f, z}), plain) << z;
        EXPECT_EQ(frontFrom(gltf, false, {-0.25f, 0.25f, z}), !plain) << z;
        EXPECT_EQ(frontFrom(gltf, true, {-0.25f, 0.25f, z}), !plain) << z;
    }
    // With vertex normals the shading normal decides the front, mirrored or not (the normals turn
    // by the inverse transpose, which keeps them).
    std::string json = writeText("mirrored.json", R"({"materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
      "objects": [{"shape": "sphere", "radius": 1, "material": "m", "instances": [{"scale": [-1, 1, 1]}]}]})");
    for (float z : {3.0f, -3.0f}) {
        EXPECT_TRUE(frontFrom(json, false, {0.2f, 0.1f, z})) << z;
        EXPECT_TRUE(frontFrom(json, true, {0.2f, 0.1f, z})) << z;
    }
}

TEST(Instances, InstrumentedTracerFindsTheSameHits) {
    Scene s = instancedScene();
    Tracer plain(s, TraceWidth::W16), counted(s, TraceWidth::W16, true, true);
    Camera cam(s.camera, 64, 64);
    int hits = 0, same = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; x += 16) {
            RayHit16 a{}, b{};
            for (int i = 0; i < 16; ++i) {
                glm::vec3 o, d;
                float t;
                cam.generateRay({float(x + i) + 0.5f, float(y) + 0.5f}, {0.5f, 0.5f}, 0.0f, o, d, t);
                a.ray.orgX[i] = o.x, a.ray.orgY[i] = o.y, a.ray.orgZ[i] = o.z, a.ray.time[i] = t;
                a.ray.dirX[i] = d.x, a.ray.dirY[i] = d.y, a.ray.dirZ[i] = d.z;
                a.ray.tfar[i] = INFINITY, a.ray.mask[i] = ~0u;
            }
            b = a;
            plain.intersect(a, 16, true);
            counted.intersect(b, 16, true);
            for (int i = 0; i < 16; ++i) {
                hits += a.hit.instID[i] != kInvalidId;
                bool miss = a.hit.geomID[i] == kInvalidId;
                same += a.hit.geomID[i] == b.hit.geomID[i] && a.hit.instID[i] == b.hit.instID[i] &&
                        (miss || (a.hit.primID[i] == b.hit.primID[i] &&
                                  std::abs(a.ray.tfar[i] - b.ray.tfar[i]) <= 1e-4f * a.ray.tfar[i] &&
                                  std::abs(a.hit.ngX[i] * b.hit.ngY[i] - a.hit.ngY[i] * b.hit.ngX[i]) <=
                                      1e-4f * (std::abs(a.hit.ngX[i]) + std::abs(a.hit.ngY[i]) + 1e-12f) *
                                          (std::abs(b.hit.ngX[i]) + std::abs(b.hit.ngY[i]) + 1e-12f)));
            }
        }
    EXPECT_GT(hits, 400);
    EXPECT_GE(same, 64 * 64 - 8);
}

TEST(Instances, GltfNodesSharingAMeshBecomeInstances) {
    // One triangle used by three nodes, one of them under a scaled and moved parent.
    std::string nodes = R"([{"children": [1, 2, 3]}, {"mesh": 0, "translation": [2, 0, 0]},
        {"translation": [0, 3, 0], "scale": [2, 2, 2], "children": [4]}, {"mesh": 0},
        {"mesh": 0, "translation": [1, 0, 0]}])";
    Scene s = loadScene(writeText("shared.gltf", test::gltf(test::triangleBuffer(), "3", "1", nodes)));
    ASSERT_EQ(s.prototypes.size(), 1u);
    ASSERT_EQ(s.instances.size(), 3u);
    EXPECT_EQ(s.instancedTriangleCount(), 3u);
    EXPECT_EQ(s.triangleCount(false), 0u);
    glm::vec3 lo, hi;
    s.bounds(lo, hi);
    EXPECT_NEAR(hi.x, 4.0f, 1e-5f); // (the nested node: (1 + 1) x 2)
    EXPECT_NEAR(hi.y, 5.0f, 1e-5f); // (3 + 1 x 2)
    Scene one = loadScene(writeText("single.gltf", test::gltf(test::triangleBuffer())));
    EXPECT_TRUE(one.instances.empty()); // (a mesh one node uses is placed as before)
}

TEST(Instances, BadInstancesAreRefused) {
    auto error = [](const std::string& objects) {
        std::string text = R"({"materials": {"m": {}}, "objects": [)" + objects + "]}";
        try {
            loadScene(writeText("badinst.json", text));
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(error(R"({"shape": "box", "material": "m", "instances": []})").find("objects[0].instances"),
              std::string::npos);
    EXPECT_NE(error(R"({"shape": "box", "material": "m", "instances": [{"translate": [0, 0, 0]}],
                        "motion": {"translate": [1, 0, 0]}})")
                  .find("cannot move"),
              std::string::npos);
    EXPECT_NE(error(R"({"shape": "box", "material": "m", "instances": [{"scale": [0, 1, 1]}]})")
                  .find("objects[0].instances[0].scale"),
              std::string::npos);
    EXPECT_NE(error(R"({"shape": "box", "material": "m", "instances": [{"translate": [1e30, 0, 0]}]})")
                  .find("past 1e18"),
              std::string::npos);
    EXPECT_NE(error(R"({"shape": "box", "material": "m", "instances": [{"spin": 1}]})").find("unknown key"),
              std::string::npos);
}

TEST(Instances, CostTheirRecordsNotTheirTriangles) {
    // 100 placements of a 16,128-triangle sphere: Embree holds one sphere's BVH and 100 small records; the
    // flattened copy holds 100 spheres.
    std::string places;
    for (int i = 0; i < 100; ++i)
        places += std::string(i ? "," : "") + R"({"translate": [)" + std::to_string(i % 10) + ", 0, " +
                  std::to_string(i / 10) + "]}";
    Scene s = loadScene(writeText("many.json", R"({"materials": {"m": {}}, "objects": [{"shape": "sphere",
        "radius": 0.4, "segments": 128, "material": "m", "instances": [)" +
                                                   places + "]}]}"));
    Scene flat = s;
    flat.flattenInstances();
    ASSERT_EQ(s.instancedTriangleCount(), 100u * 16128u);
    Tracer a(s, TraceWidth::Auto), b(flat, TraceWidth::Auto);
    EXPECT_GT(a.embreeBytes(), a.geometryBufferBytes());
    EXPECT_EQ(b.geometryBufferBytes(), 100 * a.geometryBufferBytes());
    EXPECT_GT(b.embreeBytes(), 30 * a.embreeBytes());
    EXPECT_EQ(s.memory().instanceBytes, s.instances.capacity() * sizeof(Instance));
    EXPECT_GT(flat.memory().vertexBytes, 80 * s.memory().vertexBytes);
}

namespace {

/// A textured ball rolling (turning 40 degrees a frame about z while moving along x) and a box
/// sliding, keyed per frame, under a rectangle light: rigid motion as moving instances.
std::string rollingScene() {
    std::string keys, slide;
    for (int f = 0; f <= 4; ++f) {
        keys += std::string(f ? "," : "") + R"({"frame": )" + std::to_string(f) + R"(, "translate": [)" +
                std::to_string(-1.0f + 0.7f * float(f)) + R"(, 1, 0], "rotate": [0, 0, 1, )" +
                std::to_string(-40.0f * float(f)) + "]}";
        slide += std::string(f ? "," : "") + R"({"frame": )" + std::to_string(f) +
                 R"(, "translate": [1.5, 0, )" + std::to_string(-0.4f * float(f)) + "]}";
    }
    std::string text = R"({"animation": {"frames": 5, "shutter": 0.5},
      "camera": {"position": [0, 3, 7], "target": [0, 0.8, 0], "fov": 40},
      "materials": {"floor": {"diffuse": [0.5, 0.5, 0.5]}, "ball": {"diffuse": [1, 1, 1], "texture": "TEXTURE"},
                    "red": {"diffuse": [0.7, 0.1, 0.1], "specular": [0.2, 0.2, 0.2]}},
      "lights": [{"center": [0, 5, 2], "normal": [0, -1, 0], "size": 2, "intensity": [40, 40, 40]}],
      "objects": [
        {"shape": "plane", "center": [0, 0, 0], "normal": [0, 1, 0], "size": 20, "material": "floor"},
        {"shape": "sphere", "radius": 1, "segments": 64, "material": "ball", "keyframes": [)" +
                       keys + R"(]},
        {"shape": "box", "min": [-0.4, 0, -0.4], "max": [0.4, 0.8, 0.4], "material": "red", "keyframes": [)" +
                       slide + "]}]}";
    text.replace(text.find("TEXTURE"), 7, std::string(DRT_SOURCE_DIR) + "/scenes/textures/ball11.png");
    return text;
}

} // namespace

TEST(Instances, MovingInstancesBlurAsTheirBakedCopies) {
    // The same motion baked into moving meshes (Scene::flattenInstances: one vertex time step per
    // pose, chords between them) blurs the same within the chords' error (10-degree steps).
    Scene s = loadScene(writeText("rolling.json", rollingScene()));
    s.setFrame(1.0f);
    ASSERT_EQ(s.instances.size(), 2u);
    ASSERT_TRUE(s.instances[0].moving());
    Scene flat = s;
    flat.flattenInstances();
    ASSERT_TRUE(flat.instances.empty());
    Renderer ri(s), rf(flat);
    RenderSettings rs = small(64);
    Image a = ri.render(rs), b = rf.render(rs);
    double mean = meanValue(b);
    ASSERT_GT(mean, 0.02);
    std::printf("moving: mean |diff| %.3g of the mean, rmse %.3g\n", meanAbsDiff(a, b) / mean,
                rmse(a, b) / mean);
    EXPECT_LT(meanAbsDiff(a, b), 0.01 * mean);
    // The motion blurs: the frame differs from a still one.
    Scene still = s;
    for (Instance& in : still.instances)
        in.motion.clear(), in.animation.clear();
    Image c = Renderer(still).render(rs);
    EXPECT_GT(meanAbsDiff(a, c), 5.0 * meanAbsDiff(a, b));
}

TEST(Instances, MovingInstancesPacketEqualsNaive) {
    Scene s = loadScene(writeText("rolling.json", rollingScene()));
    Renderer r(s);
    r.setFrame(2.0f);
    RenderStats ps, ns;
    expectPacketEqualsNaive(r, small(16), ps, ns);
}
