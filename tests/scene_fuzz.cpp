// libFuzzer target for the scene loaders: the input is written to a file and loaded as a JSON scene,
// a .gltf or a .glb (chosen by its content). Loading may fail only with drt::Error.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include "common/error.h"
#include "renderer/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    static const std::string base = "/tmp/drt_fuzz_" + std::to_string(getpid());
    // The loader follows the content: binary glTF by its magic, glTF JSON by an "asset" key.
    std::string text(reinterpret_cast<const char*>(data), size);
    const char* ext = text.rfind("glTF", 0) == 0                    ? ".glb"
                      : text.find("\"asset\"") != std::string::npos ? ".gltf"
                                                                    : ".json";
    std::string path = base + ext;
    {
        std::ofstream out(path, std::ios::binary);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        drt::Scene s = drt::loadScene(path);
        glm::vec3 lo, hi;
        s.bounds(lo, hi);
    } catch (const drt::Error&) {
    }
    std::remove(path.c_str());
    return 0;
}
