// Bad input end to end: the test writes a corpus of malformed scene and glTF files, runs drt-render
// on each and checks the exit status (2), a single error line naming the file, and that no output
// image is left behind. Degenerate but valid input must render.
#include <gtest/gtest.h>

#include "gltf_builder.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace drt::test;

namespace {

struct RunResult {
    int status;
    std::string err;
};

/// A folder of this test process's own: CTest runs the tests of this file in parallel processes.
const fs::path& corpusDir() {
    static fs::path dir = [] {
        fs::path d = fs::path(::testing::TempDir()) / ("drt_bad_input_" + std::to_string(getpid()));
        fs::create_directories(d);
        return d;
    }();
    return dir;
}

RunResult runRender(const std::string& args) {
    fs::path errFile = corpusDir() / "stderr.txt";
    std::string cmd = std::string("timeout 60 ") + DRT_RENDER_BIN + " " + args + " 2> '" + errFile.string() +
                      "' > /dev/null";
    int rc = std::system(cmd.c_str());
    std::ifstream in(errFile);
    std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, err};
}

std::string write(const std::string& name, const std::string& bytes) {
    fs::path p = corpusDir() / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p.string();
}

void expectRejected(const std::string& file, const std::string& expect) {
    fs::path out = corpusDir() / "out.png";
    fs::remove(out);
    RunResult r = runRender("'" + file + "' -o '" + out.string() + "' --res 8x8 --spp 1");
    EXPECT_EQ(r.status, 2) << file << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << file;
    // One line, naming the file and what is wrong.
    ASSERT_FALSE(r.err.empty()) << file;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << "expected \"" << expect << "\" in: " << r.err;
    for (const auto& e : fs::directory_iterator(corpusDir()))
        EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "partial file left: " << e.path();
}

} // namespace

TEST(BadInput, SceneFiles) {
    expectRejected(write("empty.json", ""), "empty");
    expectRejected(write("truncated.json", R"({"camera": {"position": [0, 1)"), "invalid JSON");
    expectRejected(write("garbage.json", "\x89PNG\r\n\x1a\n...."), "invalid JSON");
    expectRejected(write("type.json", R"({"camera": {"fov": "wide"}})"), "camera.fov: expected a number");
    expectRejected(write("unknown.json", R"({"camra": {}})"), "camra: unknown key");
    expectRejected(
        write("range.json", R"({"objects": [{"shape": "sphere", "segments": 100000000, "material": "x"}]})"),
        "objects[0].segments: value out of range");
    expectRejected(
        write("keys.json", R"({"materials": {"m": {}}, "objects": [{"shape": "sphere", "material": "m",
        "keyframes": [{"frame": 2}, {"frame": 1}]}]})"),
        "increasing frames");
    expectRejected(
        write(
            "singular.json",
            R"({"materials": {"m": {}}, "objects": [{"shape": "box", "material": "m", "scale": [1, 0, 1]}]})"),
        "scale: must not be zero");
    expectRejected(write("gltfref.json", R"({"objects": [{"shape": "gltf", "file": "missing.glb"}]})"),
                   "missing.glb");
    expectRejected((corpusDir() / "does-not-exist.json").string(), "cannot open");
    expectRejected(write("filter.json", R"({"render": {"filter": "lanczos"}})"), "render.filter: expected");
}

TEST(BadInput, ValuesOutsideTheirPhysicalRange) {
    // Each passed silently before: infinite samples, an infinite light lighting nothing, reflecting
    // more than arrives, an object vanishing past float's range.
    auto scene = [](const std::string& material, const std::string& extra = "") {
        return R"({"materials": {"m": {)" + material +
               R"(}}, "objects": [{"shape": "sphere", "material": "m")" + extra + "}]}";
    };
    expectRejected(write("absorption.json", scene(R"("type": "dielectric", "absorption": [-1, 0, 0])")),
                   "materials.m.absorption: value out of range: -1, allowed at least 0");
    expectRejected(write("reflect.json", scene(R"("reflect": 2)")),
                   "materials.m.reflect: value out of range");
    expectRejected(write("diffuse.json", scene(R"("diffuse": [0.5, 1.5, 0.5])")), "materials.m.diffuse");
    expectRejected(write("emission.json", scene(R"("emission": -3)")), "materials.m.emission");
    expectRejected(write("metallic.json", scene(R"("type": "pbr", "metallic": 1.5)")),
                   "materials.m.metallic: value out of range");
    expectRejected(write("roughness.json", scene(R"("type": "pbr", "roughness": -0.1)")),
                   "materials.m.roughness: value out of range");
    // (a Phong key on a metallic-roughness material is a mistake, not ignored)
    expectRejected(write("pbrphong.json", scene(R"("type": "pbr", "gloss_exponent": 50)")),
                   "materials.m.gloss_exponent");
    expectRejected(write("intensity.json", R"({"lights": [{"type": "point", "intensity": 1e39}]})"),
                   "lights[0].intensity: value out of range: 1e+39");
    expectRejected(write("negative.json", R"({"lights": [{"type": "point", "intensity": [1, -1, 1]}]})"),
                   "lights[0].intensity: value out of range");
    expectRejected(
        write("albedo.json", R"({"volumes": [{"box": {"min": [0,0,0], "max": [1,1,1]}, "albedo": 2}]})"),
        "volumes[0].albedo: value out of range");
    expectRejected(write("far.json", scene("", R"(, "scale": [1e30, 1e30, 1e30])")), "past 1e18");
    expectRejected(write("overflow.json", R"({"materials": {"m": {}}, "objects": [{"shape": "box",
        "material": "m", "min": [-1e30, 0, 0], "max": [1e30, 1, 1], "scale": [1e30, 1, 1]}]})"),
                   "is not finite");
}

TEST(BadInput, BoundsAreTheirOwnValuesMinimum) {
    // A bound of the loader's own (stored as float) is accepted as the value itself: the double read
    // from the file used to be compared with the float bound (0.1 < 0.1f).
    fs::path out = corpusDir() / "bounds.png";
    std::string f = write("bounds.json", R"({"camera": {"fov": 0.1}, "animation": {"fps": 0.001},
        "materials": {"m": {"diffuse": 1, "reflect": 0}},
        "volumes": [{"box": {"min": [0,0,0], "max": [1,1,1]}, "falloff": 0.001}],
        "objects": [{"shape": "sphere", "material": "m"}]})");
    RunResult r = runRender("'" + f + "' -o '" + out.string() + "' --res 8x8 --spp 1");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(out));
}

TEST(BadInput, GltfFiles) {
    std::string tri = triangleBuffer();
    expectRejected(
        write("factor.gltf", gltf(tri, "3", "1", R"([{"mesh":0}])",
                                  R"(,"materials":[{"pbrMetallicRoughness":{"metallicFactor":1e999}}])")),
        "number overflow"); // (the JSON parser refuses it: no factor can be infinite)
    expectRejected(write("empty.gltf", ""), "empty");
    expectRejected(write("invalid.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": ["), "invalid glTF");
    expectRejected(write("magic.glb", "glTX" + std::string(40, '\0')), "invalid glTF");
    // The same GLB with its buffer in the BIN chunk (no uri), truncated mid-way.
    std::string binJson = gltf(tri);
    binJson.replace(binJson.find(",\"uri\":"), binJson.find("\"}]") - binJson.find(",\"uri\":") + 1, "");
    std::string whole = glb(binJson, tri);
    expectRejected(write("truncated.glb", whole.substr(0, whole.size() / 2)), "invalid glTF");
    expectRejected(write("accessor_range.gltf", gltf(tri, "3", "7")), "accessor");
    expectRejected(write("accessor_count.gltf", gltf(tri, "4000000000")), "exceed");
    expectRejected(
        write("index_range.gltf", gltf(triangleBuffer().replace(36, 2, std::string("\x09\x00", 2)))),
        "index 9 out of range");
    expectRejected(write("missing_buffer.gltf", gltf(tri, "3", "1", R"([{"mesh":0}])", "", "nothere.bin")),
                   "invalid glTF");
    fs::create_directories(corpusDir() / "a_directory");
    expectRejected(write("dir_buffer.gltf", gltf(tri, "3", "1", R"([{"mesh":0}])", "", "a_directory")),
                   "invalid glTF");
    expectRejected(
        write("cycle.gltf", gltf(tri, "3", "1", R"([{"mesh":0,"children":[1]},{"children":[0]}])")), "cycle");
    expectRejected(write("nan.gltf", gltf(triangleBuffer(std::nanf("")))), "NaN or Inf");
    expectRejected(
        write("inf_matrix.gltf",
              gltf(tri, "3", "1", R"([{"mesh":0,"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,1e39,0,0,1]}])")),
        "NaN or Inf in its transform");
    expectRejected(write("singular.gltf", gltf(tri, "3", "1", R"([{"mesh":0,"scale":[1,0,1]}])")),
                   "singular transform");
    expectRejected(
        write(
            "draco.gltf",
            gltf(
                tri, "3", "1", R"([{"mesh":0}])",
                R"(,"extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"])")),
        "unsupported required extension KHR_draco_mesh_compression");
    fs::path unreadable = corpusDir() / "unreadable.gltf";
    std::ofstream(unreadable) << gltf(tri);
    fs::permissions(unreadable, fs::perms::none);
    if (std::ifstream(unreadable).good()) {
        GTEST_LOG_(INFO) << "running as root: unreadable-file case skipped";
    } else {
        expectRejected(unreadable.string(), "invalid glTF");
    }
    fs::permissions(unreadable, fs::perms::owner_all);
}

TEST(BadInput, DegenerateButValidInputRenders) {
    fs::path out = corpusDir() / "ok.png";
    // An empty scene, and a glTF whose only triangle has zero area.
    std::string emptyScene = write("empty_scene.json", "{}");
    float pos[9] = {0, 0, 0, 1, 0, 0, 2, 0, 0};
    std::string flat(reinterpret_cast<const char*>(pos), sizeof pos);
    uint16_t idx[4] = {0, 1, 2, 0};
    flat.append(reinterpret_cast<const char*>(idx), sizeof idx);
    std::string zeroArea = write("zero_area.gltf", gltf(flat));
    for (const std::string& f : {emptyScene, zeroArea}) {
        fs::remove(out);
        RunResult r = runRender("'" + f + "' -o '" + out.string() + "' --res 8x8 --spp 1");
        EXPECT_EQ(r.status, 0) << f << ": " << r.err;
        EXPECT_TRUE(fs::exists(out)) << f;
        // The empty scene renders, and says so on stderr.
        if (f == emptyScene) {
            EXPECT_NE(r.err.find("warning: " + f + ": the scene has no objects"), std::string::npos) << r.err;
        }
    }
}

TEST(BadInput, CommandLineValues) {
    fs::path out = corpusDir() / "cli.png";
    std::string scene = std::string(DRT_SOURCE_DIR) + "/scenes/cornell.json";
    for (const char* args :
         {"--res 0x5", "--res banana", "--spp 0", "--mode fast", "--threads -1", "--sampler nope",
          "--tiling hex", "--aperture -1", "--frame 3", "-o out.jpg", "--aov colour", "--resume",
          "--mp4 v.mp4", "--exposure 99", "--tonemap aces", "--volume-step 0", "--timing-stride 3",
          "--timing-stride abc", "--timing-stride 99999999999999", "--timing-stride 512",
          // NaN and infinity passed CLI11's range checks (their comparisons are false).
          "--aperture nan", "--focus nan", "--time nan", "--phong-exp nan", "--light-size inf",
          "--roulette -nan", "--exposure nan", "--filter lanczos", "--diffuse-bounces -1",
          "--diffuse-bounces 65", "--ao -1", "--ao nan", "--ao inf", "--ao 1 --ao-samples 0",
          "--ao 1 --ao-samples 17"}) {
        fs::remove(out);
        RunResult r = runRender("'" + scene + "' -o '" + out.string() + "' " + args);
        EXPECT_EQ(r.status, 2) << args << ": " << r.err;
        EXPECT_FALSE(fs::exists(out)) << args;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    }
}
