// Bad input end to end: the test writes a corpus of malformed scene and glTF files, runs drt-render
// on each and checks the exit status (2), a single error line naming the file, and that no output
// image is left behind. Degenerate but valid input must render.
#include <gtest/gtest.h>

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
    std::string cmd = std::string("timeout 60 ") + DRT_RENDER_BIN + " " + args + " 2> '" + errFile.string() + "' > /dev/null";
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

std::string base64(const std::string& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
        out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
    }
    if (i + 1 == in.size()) {
        uint32_t v = uint8_t(in[i]) << 16;
        out += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
    } else if (i + 2 == in.size()) {
        uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
        out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
    }
    return out;
}

/// Bytes of one triangle: 3 float positions then 3 uint16 indices (+2 bytes padding).
std::string triangleBuffer(float nanAt = 0.0f) {
    float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    if (nanAt != 0.0f) pos[4] = nanAt;
    uint16_t idx[4] = {0, 1, 2, 0};
    std::string b(reinterpret_cast<const char*>(pos), sizeof pos);
    b.append(reinterpret_cast<const char*>(idx), sizeof idx);
    return b;
}

/// A small glTF with one triangle; `patch` edits pieces of its JSON text.
std::string gltf(const std::string& buffer, const std::string& accessorCount = "3", const std::string& indexAccessor = "1",
                 const std::string& nodes = R"([{"mesh":0}])", const std::string& extra = "",
                 const std::string& bufferUri = "") {
    std::string uri = bufferUri.empty() ? "data:application/octet-stream;base64," + base64(buffer) : bufferUri;
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":)" + nodes +
           R"(,"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":)" + indexAccessor + R"(}]}],)" +
           R"("accessors":[{"bufferView":0,"componentType":5126,"count":)" + accessorCount +
           R"(,"type":"VEC3","max":[1,1,0],"min":[0,0,0]},{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],)" +
           R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],)" +
           R"("buffers":[{"byteLength":)" + std::to_string(buffer.size()) + R"(,"uri":")" + uri + "\"}]" + extra + "}";
}

std::string glb(const std::string& json, const std::string& bin) {
    std::string j = json;
    while (j.size() % 4) j += ' ';
    std::string b = bin;
    while (b.size() % 4) b += '\0';
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    std::string out = "glTF" + u32(2) + u32(uint32_t(12 + 8 + j.size() + 8 + b.size()));
    out += u32(uint32_t(j.size())) + "JSON" + j + u32(uint32_t(b.size())) + std::string("BIN\0", 4) + b;
    return out;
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
    expectRejected(write("range.json", R"({"objects": [{"shape": "sphere", "segments": 100000000, "material": "x"}]})"),
                   "objects[0].segments: value out of range");
    expectRejected(write("keys.json", R"({"materials": {"m": {}}, "objects": [{"shape": "sphere", "material": "m",
        "keyframes": [{"frame": 2}, {"frame": 1}]}]})"), "increasing frames");
    expectRejected(write("singular.json", R"({"materials": {"m": {}}, "objects": [{"shape": "box", "material": "m", "scale": [1, 0, 1]}]})"),
                   "scale: must not be zero");
    expectRejected(write("gltfref.json", R"({"objects": [{"shape": "gltf", "file": "missing.glb"}]})"), "missing.glb");
    expectRejected((corpusDir() / "does-not-exist.json").string(), "cannot open");
}

TEST(BadInput, GltfFiles) {
    std::string tri = triangleBuffer();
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
    expectRejected(write("index_range.gltf", gltf(triangleBuffer().replace(36, 2, std::string("\x09\x00", 2)))),
                   "index 9 out of range");
    expectRejected(write("missing_buffer.gltf", gltf(tri, "3", "1", R"([{"mesh":0}])", "", "nothere.bin")), "invalid glTF");
    fs::create_directories(corpusDir() / "a_directory");
    expectRejected(write("dir_buffer.gltf", gltf(tri, "3", "1", R"([{"mesh":0}])", "", "a_directory")), "invalid glTF");
    expectRejected(write("cycle.gltf", gltf(tri, "3", "1", R"([{"mesh":0,"children":[1]},{"children":[0]}])")), "cycle");
    expectRejected(write("nan.gltf", gltf(triangleBuffer(std::nanf("")))), "NaN or Inf");
    expectRejected(write("inf_matrix.gltf", gltf(tri, "3", "1", R"([{"mesh":0,"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,1e39,0,0,1]}])")),
                   "NaN or Inf in its transform");
    expectRejected(write("singular.gltf", gltf(tri, "3", "1", R"([{"mesh":0,"scale":[1,0,1]}])")), "singular transform");
    expectRejected(write("draco.gltf", gltf(tri, "3", "1", R"([{"mesh":0}])",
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
    }
}

TEST(BadInput, CommandLineValues) {
    fs::path out = corpusDir() / "cli.png";
    std::string scene = std::string(DRT_SOURCE_DIR) + "/scenes/cornell.json";
    for (const char* args : {"--res 0x5", "--res banana", "--spp 0", "--mode fast", "--threads -1", "--sampler nope",
                             "--tiling hex", "--aperture -1", "--frame 3", "-o out.jpg"}) {
        fs::remove(out);
        RunResult r = runRender("'" + scene + "' -o '" + out.string() + "' " + args);
        EXPECT_EQ(r.status, 2) << args << ": " << r.err;
        EXPECT_FALSE(fs::exists(out)) << args;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    }
}
