#include "renderer/film/image.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <unistd.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>

#include "common/error.h"

namespace drt {

float linearToSrgb(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

float toneMapChannel(float x, ToneMap t) {
    x = std::isfinite(x) ? std::max(x, 0.0f) : 0.0f;
    if (t == ToneMap::Clamp) return std::min(x, 1.0f);
    // Narkowicz 2015: x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), which tends to 2.51 / 2.43;
    // divided by that, it maps 0.18 to 0.26 (sRGB 0.55) and 16 to 0.986, and reaches 1 only at infinity.
    constexpr float a = 2.51f, b = 0.03f, c = 2.43f, d = 0.59f, e = 0.14f;
    x = std::min(x, 1e9f); // the curve is 1 to 8 bits there, and x * x stays finite
    return x * (a * x + b) / ((x * (c * x + d) + e) * (a / c));
}

namespace {

/// Table indices (0..4096) of `count` channel values through the tone map (a loop that vectorises).
template <ToneMap T> void toneMapIndices(const float* in, size_t count, float scale, int32_t* out) {
    for (size_t k = 0; k < count; ++k)
        out[k] = int32_t(toneMapChannel(in[k] * scale, T) * 4096.0f + 0.5f);
}

} // namespace

void toRgba8(const glm::vec3* pixels, size_t count, const Display& display, unsigned char* rgba) {
    // The sRGB curve in 8 bits, one 32-bit word per entry so that a pixel is three lookups and ORs.
    static const std::vector<uint32_t> srgb = [] {
        std::vector<uint32_t> t(4097);
        for (size_t j = 0; j < t.size(); ++j)
            t[j] = uint32_t(std::lround(255.0f * linearToSrgb(float(j) / 4096.0f)));
        return t;
    }();
    float scale = std::exp2(display.exposure);
    const float* in = &pixels->x;
    // 256 pixels at a time: the tone map over their channels into table indices, then one 32-bit
    // RGBA word per pixel.
    constexpr size_t kPixels = 256;
    alignas(64) int32_t idx[3 * kPixels];
    for (size_t p0 = 0; p0 < count; p0 += kPixels) {
        size_t n = std::min(kPixels, count - p0);
        if (display.toneMap == ToneMap::Clamp)
            toneMapIndices<ToneMap::Clamp>(in + 3 * p0, 3 * n, scale, idx);
        else
            toneMapIndices<ToneMap::Filmic>(in + 3 * p0, 3 * n, scale, idx);
        unsigned char* out = rgba + 4 * p0;
        // Little-endian words: the first channel in the lowest byte.
        int first = display.order == ByteOrder::Bgra ? 2 : 0, last = 2 - first;
        for (size_t i = 0; i < n; ++i) {
            uint32_t word = srgb[size_t(idx[3 * i + first])] | srgb[size_t(idx[3 * i + 1])] << 8 |
                            srgb[size_t(idx[3 * i + last])] << 16 | 0xff000000u;
            std::memcpy(out + 4 * i, &word, 4);
        }
    }
}

void toRgba8(const Image& img, const Display& display, std::vector<unsigned char>& rgba) {
    rgba.resize(img.pixels.size() * 4);
    toRgba8(img.pixels.data(), img.pixels.size(), display, rgba.data());
}

bool isFloatFormat(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext == ".exr" || ext == ".hdr" || ext == ".tif" || ext == ".tiff";
}

ToneMap parseToneMap(const std::string& name, const std::string& what) {
    if (name == "filmic") return ToneMap::Filmic;
    if (name == "clamp") return ToneMap::Clamp;
    throw Error(what, "expected filmic or clamp, got \"" + name + "\"");
}

void writeImage(const Image& img, const std::string& path, const Display& display) {
    placeImage(writeImageUnplaced(img, path, display), path);
}

void placeImage(const std::string& tmp, const std::string& path) {
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Error(path, "cannot rename finished image into place");
    }
}

std::string writeImageUnplaced(const Image& img, const std::string& path, const Display& display) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw Error(path, "cannot write this image format: " + OIIO::geterror());
    bool floatFormat = isFloatFormat(path);
    OIIO::ImageSpec spec(img.width, img.height, 3,
                         floatFormat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    std::vector<float> data(size_t(img.width) * size_t(img.height) * 3);
    float scale = std::exp2(display.exposure);
    for (size_t i = 0; i < img.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            data[3 * i + size_t(c)] =
                floatFormat ? img.pixels[i][c]
                            : linearToSrgb(toneMapChannel(img.pixels[i][c] * scale, display.toneMap));
    if (!floatFormat) spec.attribute("oiio:ColorSpace", "sRGB");
    // PNG's zlib at level 3, not 6: 0.6x the time for 2% larger files (a billiards frame), which
    // matters when frames are written while the next renders.
    spec.attribute("png:compressionLevel", 3);
    // No time stamp: the same render gives the same file, byte for byte (across MPI ranks too).
    spec.attribute("DateTime", "");
    // Temporary name beside the target, renamed once complete.
    std::string tmp = path + ".tmp" + std::to_string(getpid());
    if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, data.data()) || !out->close()) {
        std::string msg = out->geterror();
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw Error(path, "cannot write image: " + msg);
    }
    return tmp;
}

Image readImage(const std::string& path) {
    OIIO::ImageBuf buf(path);
    if (!buf.read(0, 0, true, OIIO::TypeDesc::FLOAT))
        throw Error(path, "cannot read image: " + buf.geterror());
    const OIIO::ImageSpec& spec = buf.spec();
    Image img(spec.width, spec.height);
    std::vector<float> px(size_t(spec.width) * size_t(spec.height) * 3, 0.0f);
    buf.get_pixels(OIIO::ROI(0, spec.width, 0, spec.height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, px.data());
    for (size_t i = 0; i < img.pixels.size(); ++i)
        img.pixels[i] = {px[3 * i], px[3 * i + 1], px[3 * i + 2]};
    return img;
}

double rmse(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) throw Error("rmse", "images differ in size");
    double sum = 0.0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            double d = double(a.pixels[i][c]) - double(b.pixels[i][c]);
            sum += d * d;
        }
    return std::sqrt(sum / double(std::max<size_t>(1, a.pixels.size() * 3)));
}

double maxAbsDiff(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) throw Error("maxAbsDiff", "images differ in size");
    double m = 0.0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            m = std::max(m, std::abs(double(a.pixels[i][c]) - double(b.pixels[i][c])));
    return m;
}

double meanAbsDiff(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) throw Error("meanAbsDiff", "images differ in size");
    double sum = 0.0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            sum += std::abs(double(a.pixels[i][c]) - double(b.pixels[i][c]));
    return a.pixels.empty() ? 0.0 : sum / double(a.pixels.size() * 3);
}

double meanValue(const Image& img) {
    double sum = 0.0;
    for (const auto& p : img.pixels)
        sum += double(p.x) + double(p.y) + double(p.z);
    return img.pixels.empty() ? 0.0 : sum / double(img.pixels.size() * 3);
}

double fractionDiffering(const Image& a, const Image& b, double relative, double floor) {
    if (a.width != b.width || a.height != b.height) throw Error("fractionDiffering", "images differ in size");
    size_t off = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            double x = a.pixels[i][c], y = b.pixels[i][c];
            if (std::abs(x - y) > relative * std::max({std::abs(x), std::abs(y), floor})) {
                ++off;
                break;
            }
        }
    return a.pixels.empty() ? 0.0 : double(off) / double(a.pixels.size());
}

bool allFinite(const Image& img) {
    return std::all_of(img.pixels.begin(), img.pixels.end(), [](const glm::vec3& p) {
        return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    });
}

} // namespace drt
