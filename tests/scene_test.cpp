#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "gltf_builder.h"
#include "renderer/scene/scene.h"

using namespace drt;
using namespace drt::test;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
    std::string path = ::testing::TempDir() + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

std::string loadError(const std::string& path) {
    try {
        loadScene(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(SceneJson, CornellLoads) {
    Scene s = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/cornell.json");
    EXPECT_EQ(s.lights.size(), 1u);
    EXPECT_GT(s.triangleCount(false), 1000u);
    EXPECT_GT(s.triangleCount(true), 100u);
    auto f = s.features();
    for (const char* want :
         {"moving_geometry", "thin_lens", "area_lights", "gloss", "dielectric", "environment_light"})
        EXPECT_NE(std::find(f.begin(), f.end(), want), f.end()) << want;
    EXPECT_EQ(std::find(f.begin(), f.end(), "diffuse_bounces"), f.end());
    // Billiards' closed room says its environment lights nothing.
    auto b = loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/billiards.json").features();
    EXPECT_EQ(std::find(b.begin(), b.end(), "environment_light"), b.end());
}

TEST(SceneGltf, MetallicRoughnessMaterialsKeepTheirModel) {
    // A part-metal of roughness 0.5 and KHR_materials_specular 0.5: glTF's model with its own
    // parameters, no Phong lobe; the non-metal part's reflectance 0.04 x 0.5 at normal incidence.
    std::string text = gltf(triangleBuffer(), "3", "1", R"([{"mesh":0}])",
                            R"(,"materials":[{"pbrMetallicRoughness":{"baseColorFactor":[1,0.5,0.25,1],)"
                            R"("roughnessFactor":0.5,"metallicFactor":0.25},)"
                            R"("extensions":{"KHR_materials_specular":{"specularFactor":0.5}}}])");
    text.replace(text.find(R"("indices":1)"), 11, R"("indices":1,"material":0)");
    Scene s = loadScene(writeTemp("rough.gltf", text));
    ASSERT_EQ(s.meshes.size(), 1u);
    const Material& m = s.materials[s.meshes[0].material];
    EXPECT_TRUE(m.metallicRoughness);
    EXPECT_FLOAT_EQ(m.roughness, 0.5f);
    EXPECT_FLOAT_EQ(m.metallic, 0.25f);
    EXPECT_FLOAT_EQ(m.glossExponent, 0.0f);
    EXPECT_FLOAT_EQ(m.dielectricReflect, 0.02f);
    EXPECT_FLOAT_EQ(m.dielectricGrazing, 0.5f);
    EXPECT_NEAR(m.diffuse.y, 0.375f, 1e-6f);
    EXPECT_NEAR(m.reflect.x, 0.75f * 0.02f + 0.25f, 1e-6f);
    EXPECT_TRUE(m.glossy());
    // A non-metal of specularFactor 0 is the model's Lambertian exactly: a plain diffuse material.
    Material matte;
    matte.baseColor = glm::vec3(0.5f);
    setMetallicRoughness(matte, 0.0f);
    EXPECT_FALSE(matte.metallicRoughness);
    EXPECT_FALSE(matte.reflects());
    EXPECT_FLOAT_EQ(matte.diffuse.x, 0.5f);
}

TEST(SceneGltf, PrimitiveWithoutMaterialGetsBlendersDefaultSurface) {
    // (Blender renders such a mesh with its default material: a Principled grey 0.8, roughness 0.5)
    Scene s = loadScene(writeTemp("nomat.gltf", gltf(triangleBuffer(), "3", "1", R"([{"mesh":0}])", "")));
    const Material& m = s.materials[s.meshes[0].material];
    EXPECT_TRUE(m.metallicRoughness);
    EXPECT_FLOAT_EQ(m.diffuse.x, 0.8f);
    EXPECT_FLOAT_EQ(m.roughness, 0.5f);
    EXPECT_FLOAT_EQ(m.metallic, 0.0f);
}

TEST(SceneGltf, TransmissionVolumeAttenuatesByBeersLaw) {
    // KHR_materials_transmission with KHR_materials_volume: a dielectric whose absorption per unit
    // length is -ln(attenuationColor) / attenuationDistance; a colour of 0 is refused.
    auto load = [&](const std::string& color) {
        std::string text = gltf(triangleBuffer(), "3", "1", R"([{"mesh":0}])",
                                R"(,"materials":[{"extensions":{"KHR_materials_transmission":)"
                                R"({"transmissionFactor":1},"KHR_materials_ior":{"ior":1.4},)"
                                R"("KHR_materials_volume":{"attenuationDistance":2,"attenuationColor":)" +
                                    color + "}}}]");
        text.replace(text.find(R"("indices":1)"), 11, R"("indices":1,"material":0)");
        return loadScene(writeTemp("volume.gltf", text));
    };
    Scene s = load("[0.5, 1, 1]");
    const Material& m = s.materials[s.meshes[0].material];
    EXPECT_TRUE(m.dielectric);
    EXPECT_FLOAT_EQ(m.ior, 1.4f);
    EXPECT_NEAR(m.absorption.x, std::log(2.0f) / 2.0f, 1e-6f);
    EXPECT_EQ(m.absorption.y, 0.0f);
    try {
        load("[0, 1, 1]");
        FAIL() << "an attenuation colour of 0 loaded";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("attenuationColor"), std::string::npos) << e.what();
    }
}

TEST(SceneGltf, GetsBlendersWorldAndCyclesDiffuseBounces) {
    // A glTF file says nothing of the world: it gets Blender's default world grey, which lights it, and
    // Cycles' default 4 diffuse bounces (a JSON scene keeps 0).
    Scene s = loadScene(writeTemp("plain.gltf", gltf(triangleBuffer(), "3", "1", R"([{"mesh":0}])", "")));
    EXPECT_FLOAT_EQ(s.environment.color.x, 0.050876f);
    EXPECT_TRUE(s.environment.lights);
    EXPECT_EQ(s.diffuseBounces, 4);
    auto f = s.features();
    EXPECT_NE(std::find(f.begin(), f.end(), "environment_light"), f.end());
    EXPECT_NE(std::find(f.begin(), f.end(), "diffuse_bounces"), f.end());
}

TEST(SceneJson, EnvironmentLightsKeyAndIntensity) {
    Scene s =
        loadScene(writeTemp("envkeys.json", R"({"environment": {"color": [0.2, 0.2, 0.2], "intensity": 3,
        "lights": false}, "materials": {"m": {}}, "objects": [{"shape": "sphere", "material": "m"}]})"));
    EXPECT_FALSE(s.environment.lights);
    EXPECT_FLOAT_EQ(s.environment.intensity, 3.0f);
    EXPECT_THROW(loadScene(writeTemp("envbad.json", R"({"environment": {"lights": 1}, "materials": {"m": {}},
        "objects": [{"shape": "sphere", "material": "m"}]})")),
                 Error);
}

TEST(SceneJson, EmptySceneWarnsAndEmptyGeometryFails) {
    Scene empty = loadScene(writeTemp("empty.json", "{}"));
    ASSERT_EQ(empty.warnings.size(), 1u);
    EXPECT_NE(empty.warnings[0].find("no objects"), std::string::npos);
    EXPECT_TRUE(loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/cornell.json").warnings.empty());
}

TEST(SceneJson, ErrorsNameFileAndKey) {
    struct Case {
        const char* text;
        const char* expect;
    } cases[] = {
        {"", "scene file is empty"},
        {"{", "invalid JSON"},
        {"[]", "expected an object"},
        {R"({"camera": {"fov": "wide"}})", "camera.fov: expected a number"},
        {R"({"camera": {"fvo": 40}})", "camera.fvo: unknown key"},
        {R"({"objects": [{"shape": "sphere", "material": "nope"}]})",
         "objects[0].material: unknown material"},
        {R"({"objects": [{"shape": "cone"}]})", "objects[0].shape: expected"},
        {R"({"materials": {"a": {"ior": 0.5, "type": "dielectric"}}})",
         "materials.a.ior: value out of range"},
        {R"({"lights": [{"size": -1}]})", "lights[0].size: value out of range"},
        {R"({"camera": {"position": [0, 0, 1e999]}})", "invalid JSON"},
        {R"({"camera": {"position": [0, 0]}})", "camera.position: expected an array of 3 numbers"},
        {R"({"camera": {"position": [0, 5, 0], "target": [0, 0, 0], "up": [0, 1, 0]}})",
         "camera.up: is zero or parallel to the view direction"},
        {R"({"camera": {"path": [{"frame": 0, "position": [0, 0, 5], "target": [0, 0, 0], "up": [0, 0, -2]}]}})",
         "camera.path[0].up: is zero or parallel"},
        {R"({"objects": [{"shape": "gltf", "file": "points.gltf"}]})", "no triangles"},
    };
    // A glTF whose only primitive is points: no triangles, refused by name.
    {
        std::string points = gltf(triangleBuffer());
        points.replace(points.find(R"("indices":1)"), 11, R"("indices":1,"mode":0)");
        writeTemp("points.gltf", points);
    }
    int i = 0;
    for (const Case& c : cases) {
        std::string path = writeTemp("bad" + std::to_string(i++) + ".json", c.text);
        std::string err = loadError(path);
        EXPECT_NE(err.find(path), std::string::npos) << err;
        EXPECT_NE(err.find(c.expect), std::string::npos) << "for " << c.text << " got: " << err;
        EXPECT_EQ(err.find('\n'), std::string::npos);
    }
    EXPECT_NE(loadError("/nonexistent/scene.json").find("cannot open"), std::string::npos);
}

TEST(SceneGltf, EngineModelLoads) {
    const char* path = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
    if (!std::ifstream(path)) GTEST_SKIP() << "assimp-testmodels not installed";
    Scene s = loadScene(path);
    EXPECT_GT(s.triangleCount(false) + s.instancedTriangleCount(), 100000u);
    EXPECT_GT(s.instances.size(), 0u); // (its bolts and pistons: meshes several nodes use)
    EXPECT_LT(s.triangleCount(false) + s.prototypeTriangleCount(),
              s.triangleCount(false) + s.instancedTriangleCount());
    EXPECT_EQ(s.lights.size(), 1u);
    glm::vec3 lo, hi;
    s.bounds(lo, hi);
    EXPECT_GT(glm::length(hi - lo), 0.0f);
}

TEST(SceneGltf, BadFilesGiveOneLineErrors) {
    std::string glbMagicWrong = writeTemp("wrong.glb", "NOTGLTF-this-is-not-a-binary-gltf-file");
    std::string empty = writeTemp("empty.gltf", "");
    std::string badJson = writeTemp("bad.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
    std::string badIndex =
        writeTemp("index.gltf", R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[5]}],"scene":0})");
    std::string cycle = writeTemp(
        "cycle.gltf",
        R"({"asset":{"version":"2.0"},"nodes":[{"children":[1]},{"children":[0]}],"scenes":[{"nodes":[0]}]})");
    std::string draco = writeTemp(
        "draco.gltf",
        R"({"asset":{"version":"2.0"},"extensionsRequired":["KHR_draco_mesh_compression"],"extensionsUsed":["KHR_draco_mesh_compression"]})");
    for (const std::string& p : {glbMagicWrong, empty, badJson, badIndex, cycle, draco}) {
        std::string err = loadError(p);
        EXPECT_FALSE(err.empty()) << p;
        EXPECT_NE(err.find(p), std::string::npos) << err;
        EXPECT_EQ(err.find('\n'), std::string::npos) << err;
    }
    EXPECT_NE(loadError(cycle).find("cycle"), std::string::npos);
    EXPECT_NE(loadError(draco).find("KHR_draco_mesh_compression"), std::string::npos);
}

TEST(SceneGltf, AssimpTestModelsLoadOrFailCleanly) {
    // Debian's assimp-testmodels ships a corpus of broken glTF files (IndexOutOfRange, MissingBin,
    // RecursiveNodes, wrongTypes, BoxWithInfinites, draco, ...): each must load or throw drt::Error
    // with one line naming the file; nothing may crash.
    std::filesystem::path root = "/usr/share/assimp/models/glTF2";
    if (!std::filesystem::exists(root)) GTEST_SKIP() << "assimp-testmodels not installed";
    int loaded = 0, rejected = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
        std::string ext = e.path().extension().string();
        if (ext != ".gltf" && ext != ".glb") continue;
        if (std::filesystem::file_size(e.path()) > (8u << 20))
            continue; // big models: the engine test covers one
        try {
            Scene s = loadScene(e.path().string());
            ++loaded;
        } catch (const Error& err) {
            std::string msg = err.what();
            EXPECT_NE(msg.find(e.path().string()), std::string::npos) << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
            ++rejected;
        }
    }
    EXPECT_GT(loaded, 20);
    EXPECT_GT(rejected, 3);
    std::printf("assimp glTF corpus: %d loaded, %d rejected\n", loaded, rejected);
}

TEST(SceneJson, KeyframesInterpolateAndBlur) {
    std::string path =
        writeTemp("keys.json", R"({"materials": {"m": {}}, "animation": {"frames": 10, "shutter": 0.5},
        "camera": {"position": [0, 0, 9], "path": [{"frame": 0, "fov": 30, "aperture": 0}, {"frame": 8, "fov": 50, "aperture": 0.4,
                   "position": [0, 4, 9]}]},
        "objects": [{"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "m",
                     "keyframes": [{"frame": 0, "translate": [0, 0, 0]}, {"frame": 4, "translate": [4, 0, 0]}]}]})");
    Scene s = loadScene(path);
    ASSERT_EQ(s.instances.size(), 1u); // (a rigid object moving by keys: an instance of it)
    EXPECT_TRUE(s.instances[0].moving());
    s.setFrame(2.0f);
    glm::vec3 lo, hi;
    s.bounds(lo, hi);
    EXPECT_NEAR(lo.x, 1.0f, 1e-5f); // translated by 2 at frame 2
    // Shutter close at frame 2.5: translated by 2.5.
    EXPECT_NEAR(s.instances[0].worldAt(1.0f)[3].x, 2.5f, 1e-5f);
    EXPECT_NEAR(s.instances[0].worldAt(0.5f)[3].x, 2.25f, 1e-5f);
    EXPECT_NEAR(hi.x, 3.5f, 1e-5f);           // (the bounds cover the shutter)
    EXPECT_NEAR(s.camera.fovY, 35.0f, 1e-4f); // camera keys interpolate too
    EXPECT_NEAR(s.camera.aperture, 0.1f, 1e-6f);
    EXPECT_NEAR(s.camera.position.y, 1.0f, 1e-6f);
    s.setFrame(9.0f); // past the last key: holds it
    s.bounds(lo, hi);
    EXPECT_NEAR(lo.x, 3.0f, 1e-5f);
    EXPECT_NEAR(s.camera.fovY, 50.0f, 1e-4f);
}

namespace {

/// A unit sphere at (1, 2, 3) spinning about y: one key per frame, `degreesPerFrame` apart.
std::string spinningSphere(float degreesPerFrame, float shutter) {
    std::string keys;
    for (int f = 0; f <= 4; ++f)
        keys += std::string(f ? "," : "") + R"({"frame": )" + std::to_string(f) +
                R"(, "translate": [1, 2, 3], "rotate": [0, 1, 0, )" +
                std::to_string(degreesPerFrame * float(f)) + "]}";
    return R"({"materials": {"m": {}}, "animation": {"frames": 5, "shutter": )" + std::to_string(shutter) +
           R"(}, "objects": [{"shape": "sphere", "radius": 1, "segments": 32, "material": "m", "keyframes": [)" +
           keys + "]}]}";
}

} // namespace

TEST(SceneJson, SpinningObjectStaysRigidUnderMotionBlur) {
    // 170 degrees per frame, shutter half a frame: the shutter-close pose is between keys. A linear
    // blend of the two key matrices squashed it (to a third in the plane of rotation at 180 degrees);
    // rotation now interpolates along the arc, with time steps at most 10 degrees apart, so every
    // step is the sphere itself and Embree's linear interpolation between steps stays within
    // 1 - cos(5 deg) of it.
    Scene s = loadScene(writeTemp("spin.json", spinningSphere(170.0f, 0.5f)));
    s.setFrame(1.0f);
    ASSERT_EQ(s.instances.size(), 1u);
    const Instance& in = s.instances[0];
    ASSERT_TRUE(in.moving());
    EXPECT_GE(in.motion.size(), 9u); // 85 degrees in the shutter: 9 steps of 10.6 degrees at least
    const Mesh& m = s.meshes[s.prototypes[in.prototype].meshes[0]];
    // At every time, between the steps too (Embree interpolates an instance's rotation along the
    // arc, not a mesh's vertices along chords), the sphere keeps its radius about its centre.
    glm::vec3 c(1, 2, 3);
    float worst = 0.0f;
    for (int k = 0; k <= 64; ++k) {
        glm::mat4 w = in.worldAt(float(k) / 64.0f);
        EXPECT_NEAR(glm::length(glm::vec3(w[3]) - c), 0.0f, 1e-5f); // (turning about its own centre)
        for (const glm::vec3& p : m.positions)
            worst = std::max(worst, std::abs(glm::length(glm::vec3(w * glm::vec4(p, 1.0f)) - c) - 1.0f));
    }
    EXPECT_LT(worst, 1e-4f); // (the tessellated sphere's vertices lie on it)
    // The close pose is the key rotation 255 degrees about y.
    glm::vec3 x = glm::vec3(in.worldAt(1.0f) * glm::vec4(1, 0, 0, 0));
    EXPECT_NEAR(x.x, std::cos(glm::radians(255.0f)), 1e-4f);
    EXPECT_NEAR(x.z, -std::sin(glm::radians(255.0f)), 1e-4f);
    // A still object gets no inner steps.
    Scene still = loadScene(writeTemp("still.json", spinningSphere(0.0f, 0.5f)));
    still.setFrame(1.0f);
    EXPECT_EQ(still.instances[0].motion.size(), 2u);
}

TEST(SceneGltf, NodeAnimationDrivesFramesAndMotionBlur) {
    // One triangle under a node whose translation goes from 0 to (2, 0, 0) over one second.
    float keys[8] = {0.0f, 1.0f, 0, 0, 0, 2, 0, 0}; // times, then two VEC3 values
    std::string anim(reinterpret_cast<const char*>(keys), sizeof keys);
    std::string buf = test::triangleBuffer() + anim;
    std::string j =
        test::gltf(buf, "3", "1", R"([{"mesh":0}])",
                   R"(,"animations":[{"channels":[{"sampler":0,"target":{"node":0,"path":"translation"}}],)"
                   R"("samplers":[{"input":2,"output":3,"interpolation":"LINEAR"}]}])");
    // Append the animation's accessors and buffer views to the builder's.
    j.replace(j.find("\"type\":\"SCALAR\"}]"), std::string("\"type\":\"SCALAR\"}]").size(),
              R"("type":"SCALAR"},{"bufferView":2,"componentType":5126,"count":2,"type":"SCALAR"},)"
              R"({"bufferView":3,"componentType":5126,"count":2,"type":"VEC3"}])");
    j.replace(
        j.find("\"byteLength\":6}]"), std::string("\"byteLength\":6}]").size(),
        R"("byteLength":6},{"buffer":0,"byteOffset":44,"byteLength":8},{"buffer":0,"byteOffset":52,"byteLength":24}])");
    Scene s = loadScene(writeTemp("animated.gltf", j));
    ASSERT_EQ(s.instances.size(), 1u); // (an animated node's mesh: a moving instance of it)
    EXPECT_FALSE(s.instances[0].animation.empty());
    EXPECT_EQ(s.animation.frames, 25); // 1 s at 24 fps, frames 0..24
    s.setFrame(12.0f);
    EXPECT_NEAR(s.instances[0].worldAt(0.0f)[3].x, 1.0f, 1e-4f);
    EXPECT_NEAR(s.instances[0].worldAt(1.0f)[3].x, 12.5f / 12.0f, 1e-4f); // shutter 0.5 frame later
}

TEST(SceneJson, TexturedMaterialGivesItsSpheresTexcoords) {
    std::string dir = std::string(DRT_SOURCE_DIR) + "/scenes/textures/";
    std::string text =
        R"({"materials": {"ball": {"diffuse": 1, "texture": ")" + dir + R"(ball9.png"}, "plain": {}},
        "objects": [{"shape": "sphere", "material": "ball", "segments": 16},
                    {"shape": "sphere", "material": "plain", "segments": 16}]})";
    Scene s = loadScene(writeTemp("textured.json", text));
    ASSERT_TRUE(s.textures);
    EXPECT_EQ(s.textures->resolution(0), glm::ivec2(256, 128));
    ASSERT_EQ(s.meshes.size(), 2u);
    EXPECT_EQ(s.meshes[0].uvs.size(), s.meshes[0].positions.size());
    EXPECT_TRUE(s.meshes[1].uvs.empty());
    EXPECT_TRUE(s.materials[0].baseColorTexture.used());
    // Texture coordinates span the image: u over [0, 1] around, v from the north pole (0) to the south (1).
    float umax = 0, vmax = 0;
    for (glm::vec2 uv : s.meshes[0].uvs)
        umax = std::max(umax, uv.x), vmax = std::max(vmax, uv.y);
    EXPECT_FLOAT_EQ(umax, 1.0f);
    EXPECT_FLOAT_EQ(vmax, 1.0f);
    // A missing texture is one error naming the key and the file.
    std::string missing =
        loadError(writeTemp("missing_texture.json", R"({"materials": {"m": {"texture": "nothere.png"}}})"));
    EXPECT_NE(missing.find("materials.m.texture: cannot open"), std::string::npos) << missing;
    EXPECT_NE(missing.find("nothere.png"), std::string::npos) << missing;
}

TEST(SceneJson, VolumesAndSkyLoadAndBadOnesNameTheKey) {
    Scene s = loadScene(writeTemp(
        "volumes.json", R"({"materials": {"m": {}}, "objects": [{"shape": "sphere", "material": "m"}],
        "environment": {"sky": {"sun_direction": [0.3, 0.5, 0.2], "turbidity": 4}},
        "volumes": [{"type": "mist", "box": {"min": [-1, 0, -1], "max": [1, 1, 1]}, "sigma_t": 0.5, "falloff": 0.3}]})"));
    ASSERT_EQ(s.volumes.size(), 1u);
    EXPECT_EQ(s.volumes[0].type, VolumeType::Mist);
    EXPECT_FLOAT_EQ(s.volumes[0].sigmaT, 0.5f);
    EXPECT_TRUE(s.hasSky);
    EXPECT_EQ(s.environment.mapWidth, 256);
    ASSERT_EQ(s.lights.size(), 1u); // the sun
    EXPECT_EQ(s.lights[0].type, LightType::Distant);
    EXPECT_GT(glm::dot(s.lights[0].normal, glm::vec3(0, -1, 0)), 0.0f);
    auto f = s.features();
    EXPECT_NE(std::find(f.begin(), f.end(), "volumes"), f.end());
    EXPECT_NE(std::find(f.begin(), f.end(), "sky"), f.end());
    // The sun below the horizon: a black sky, no sun light.
    Scene night = loadScene(
        writeTemp("night.json", R"({"materials": {"m": {}}, "objects": [{"shape": "sphere", "material": "m"}],
        "environment": {"sky": {"sun_direction": [0.3, -0.5, 0.2]}}})"));
    EXPECT_TRUE(night.lights.empty());
    struct Case {
        const char* text;
        const char* message;
    };
    for (const Case& c : std::initializer_list<Case>{
             {R"({"volumes": [{"type": "fog", "box": {"min": [0,0,0], "max": [1,1,1]}}]})",
              "volumes[0].type: expected"},
             {R"({"volumes": [{"box": {"min": [0,0,0], "max": [1,0,1]}}]})",
              "volumes[0].box: max must exceed min"},
             {R"({"volumes": [{"type": "smoke"}]})", "volumes[0].box: missing"},
             {R"({"volumes": [{"box": {"min": [0,0,0], "max": [1,1,1]}, "sigma_t": -1}]})",
              "volumes[0].sigma_t: value out of range"},
             {R"({"environment": {"sky": {"sun_direction": [0, 0, 0]}}})",
              "environment.sky.sun_direction: must not be zero"},
             {R"({"environment": {"sky": {"turbidity": 30}}})",
              "environment.sky.turbidity: value out of range"},
         }) {
        std::string err = loadError(writeTemp("badvolume.json", c.text));
        EXPECT_NE(err.find(c.message), std::string::npos) << c.text << " -> " << err;
    }
}

TEST(Mesh, CornerNormalsAreEachTrianglesVertexNormalsAndOnlyForStaticMeshes) {
    std::string path =
        writeTemp("corners.json", R"({"materials": {"m": {}}, "animation": {"frames": 4, "shutter": 0.5},
        "objects": [{"shape": "sphere", "radius": 1, "segments": 12, "material": "m"},
                    {"shape": "sphere", "radius": 1, "segments": 12, "material": "m",
                     "motion": {"translate": [1, 0, 0]}}]})");
    Scene s = loadScene(path);
    ASSERT_EQ(s.meshes.size(), 2u);
    Mesh& still = s.meshes[0];
    ASSERT_FALSE(still.normals.empty());
    still.cacheCornerNormals();
    ASSERT_EQ(still.cornerNormals.size(), 3 * still.triangles.size());
    for (size_t t = 0; t < still.triangles.size(); ++t)
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(still.cornerNormals[3 * t + size_t(c)], still.normals[still.triangles[t][c]]);
    // A moving mesh's normals change with the ray's time: it keeps none (shading reads its vertices).
    Mesh& moving = s.meshes[1];
    ASSERT_TRUE(moving.moving());
    moving.cacheCornerNormals();
    EXPECT_TRUE(moving.cornerNormals.empty());
}
