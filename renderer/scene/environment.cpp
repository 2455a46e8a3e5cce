#include <algorithm>
#include <cmath>
#include <filesystem>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "common/error.h"
#include "renderer/scene/scene.h"
#include "sampling/warps.h"

namespace drt {

namespace {
constexpr int kPrefilteredWidth = 128; // lat-long resolution after the box prefilter
constexpr int kSkyWidth = 256;         // lat-long resolution of the analytic sky
constexpr int kLightWidth = 2048;      // the widest map lighting samples
} // namespace

void loadEnvironmentMap(Environment& env, const std::string& baseDir) {
    std::filesystem::path p(env.mapPath);
    if (p.is_relative() && !baseDir.empty()) p = std::filesystem::path(baseDir) / p;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec))
        throw Error(p.string(), "environment map is not a readable file");
    OIIO::ImageBuf src(p.string());
    if (!src.read(0, 0, true, OIIO::TypeDesc::FLOAT))
        throw Error(p.string(), "cannot read environment map: " + src.geterror());
    // Box-prefilter the lat-long map down to a small, blurry one: glossy and refracted lookups
    // then need a single bilinear fetch. Lighting keeps it at full resolution (box-reduced past
    // kLightWidth).
    int nc = std::min(3, src.spec().nchannels);
    auto reduced = [&](int w, std::vector<glm::vec3>& out) {
        int h = std::max(1, w / 2);
        OIIO::ImageBuf small =
            w == src.spec().width && h == src.spec().height
                ? src
                : OIIO::ImageBufAlgo::resize(src, "box", 0.0f, OIIO::ROI(0, w, 0, h, 0, 1, 0, 3));
        if (small.has_error())
            throw Error(p.string(), "cannot prefilter environment map: " + small.geterror());
        std::vector<float> px(size_t(w) * size_t(h) * 3, 0.0f);
        small.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, px.data());
        out.assign(size_t(w) * size_t(h), glm::vec3(0.0f));
        for (size_t i = 0; i < out.size(); ++i) {
            glm::vec3 c(px[3 * i], px[3 * i + (nc > 1 ? 1 : 0)], px[3 * i + (nc > 2 ? 2 : 0)]);
            if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z)) c = glm::vec3(0.0f);
            out[i] = glm::max(c, glm::vec3(0.0f));
        }
        return h;
    };
    env.mapWidth = std::min(kPrefilteredWidth, src.spec().width);
    env.mapHeight = reduced(env.mapWidth, env.map);
    env.lightWidth = std::min(kLightWidth, src.spec().width);
    env.lightHeight = reduced(env.lightWidth, env.lightMap);
}

void applySky(Scene& scene) {
    // A sky applied before (the viewer changes it): its sun goes first.
    if (scene.skySunLight >= 0 && size_t(scene.skySunLight) < scene.lights.size())
        scene.lights.erase(scene.lights.begin() + scene.skySunLight);
    scene.skySunLight = -1;
    SkyModel sky(scene.sky);
    // The sky as a lat-long map in environmentRadiance's layout: u from atan2(x, -z), v from acos(y).
    Environment& env = scene.environment;
    env.mapWidth = kSkyWidth;
    env.mapHeight = kSkyWidth / 2;
    env.map.assign(size_t(env.mapWidth) * size_t(env.mapHeight), glm::vec3(0.0f));
    for (int j = 0; j < env.mapHeight; ++j)
        for (int i = 0; i < env.mapWidth; ++i) {
            float phi = ((float(i) + 0.5f) / float(env.mapWidth) - 0.5f) * 2.0f * kPi;
            float theta = (float(j) + 0.5f) / float(env.mapHeight) * kPi;
            glm::vec3 d(std::sin(phi) * std::sin(theta), std::cos(theta), -std::cos(phi) * std::sin(theta));
            env.map[size_t(j) * size_t(env.mapWidth) + size_t(i)] = sky.radiance(d);
        }
    env.lightMap = env.map;
    env.lightWidth = env.mapWidth;
    env.lightHeight = env.mapHeight;
    if (!sky.sunUp()) return;
    Light sun;
    sun.type = LightType::Distant;
    sun.normal = -sky.sunDirection();
    sun.intensity = sky.sunIrradiance() * env.intensity;
    sun.angularDiameter = kGltfSunAngularDiameter;
    sun.visible = false;
    scene.skySunLight = int(scene.lights.size());
    scene.lights.push_back(sun);
}

glm::vec3 environmentRadiance(const Environment& env, glm::vec3 d) {
    if (env.map.empty()) return env.color * env.intensity;
    // Lat-long with +y up: u from the azimuth, v from the polar angle.
    float u = 0.5f + std::atan2(d.x, -d.z) * (0.5f * kInvPi);
    float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) * kInvPi;
    float x = u * float(env.mapWidth) - 0.5f, y = v * float(env.mapHeight) - 0.5f;
    int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    float fx = x - float(x0), fy = y - float(y0);
    auto at = [&](int ix, int iy) {
        ix = ((ix % env.mapWidth) + env.mapWidth) % env.mapWidth;
        iy = std::clamp(iy, 0, env.mapHeight - 1);
        return env.map[size_t(iy) * size_t(env.mapWidth) + size_t(ix)];
    };
    glm::vec3 c = (at(x0, y0) * (1.0f - fx) + at(x0 + 1, y0) * fx) * (1.0f - fy) +
                  (at(x0, y0 + 1) * (1.0f - fx) + at(x0 + 1, y0 + 1) * fx) * fy;
    return c * env.intensity;
}

} // namespace drt
