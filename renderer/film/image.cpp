#include "renderer/film/image.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <thread>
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

int srgbCode(float y) {
    return int(255.0f * linearToSrgb(y) + 0.5f);
}

namespace {

/// Where the 8-bit sRGB code steps up, and the code at each of 4096 equal cells of [0, 1]: a value's
/// code is its cell's, plus one where it reaches the next step. No cell holds two steps: the curve's
/// steepest slope is 12.92 x 255 codes per unit, 0.8 codes a cell.
struct SrgbSteps {
    std::array<float, 257> step; // step[k]: the least y of code k; step[256] above every y
    std::array<uint8_t, 4097> cell;

    SrgbSteps() {
        auto asFloat = [](uint32_t b) {
            float f;
            std::memcpy(&f, &b, 4);
            return f;
        };
        // Bisection over the bit patterns of [0, 1], which order as the floats do.
        step[0] = 0.0f;
        for (int k = 1; k < 256; ++k) {
            uint32_t lo = 0, hi = 0x3f800000u; // code(lo) < k <= code(hi)
            while (hi - lo > 1) {
                uint32_t mid = lo + (hi - lo) / 2;
                (srgbCode(asFloat(mid)) >= k ? hi : lo) = mid;
            }
            step[size_t(k)] = asFloat(hi);
        }
        step[256] = 2.0f;
        for (size_t b = 0; b < cell.size(); ++b) {
            cell[b] = uint8_t(srgbCode(float(b) / 4096.0f));
            assert(b == 4096 || step[size_t(cell[b]) + 2] >= float(b + 1) / 4096.0f);
        }
    }
};

} // namespace

void toSrgb8(const float* in, size_t count, const Display& display, unsigned char* out) {
    static const SrgbSteps steps;
    float scale = std::exp2(display.exposure);
    // 1024 channels at a time: the tone map (a loop that vectorises), then the codes by table.
    constexpr size_t kBlock = 1024;
    alignas(64) float y[kBlock];
    for (size_t k0 = 0; k0 < count; k0 += kBlock) {
        size_t n = std::min(kBlock, count - k0);
        if (display.toneMap == ToneMap::Clamp)
            for (size_t k = 0; k < n; ++k)
                y[k] = toneMapChannel(in[k0 + k] * scale, ToneMap::Clamp);
        else
            for (size_t k = 0; k < n; ++k)
                y[k] = toneMapChannel(in[k0 + k] * scale, ToneMap::Filmic);
        for (size_t k = 0; k < n; ++k) {
            int c = steps.cell[size_t(y[k] * 4096.0f)];
            out[k0 + k] = uint8_t(c + int(y[k] >= steps.step[size_t(c) + 1]));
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

void writeImage(const Image& img, const std::string& path, const Display& display, const Encoding& encoding) {
    placeImage(writeImageUnplaced(img, path, display, encoding), path);
}

void placeImage(const std::string& tmp, const std::string& path) {
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Error(path, "cannot rename finished image into place");
    }
}

std::string writeImageUnplaced(const Image& img, const std::string& path, const Display& display,
                               const Encoding& encoding) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw Error(path, "cannot write this image format: " + OIIO::geterror());
    bool floatFormat = isFloatFormat(path);
    OIIO::ImageSpec spec(img.width, img.height, 3,
                         floatFormat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "pixels are packed RGB floats");
    const float* linear = img.pixels.empty() ? nullptr : &img.pixels[0].x;
    std::vector<unsigned char> codes;
    if (!floatFormat) {
        codes.resize(img.pixels.size() * 3);
        toSrgb8(linear, codes.size(), display, codes.data());
        spec.attribute("oiio:ColorSpace", "sRGB");
    }
    if (floatFormat) spec.attribute("compression", encoding.exrCompression);
    // PNG's zlib at level 3, not 6: 0.6x the time for 2% larger files (a billiards frame), which
    // matters when frames are written while the next renders.
    spec.attribute("png:compressionLevel", 3);
    // No time stamp: the same render gives the same file, byte for byte (across MPI ranks too).
    spec.attribute("DateTime", "");
    // Temporary name beside the target, renamed once complete.
    std::string tmp = path + ".tmp" + std::to_string(getpid());
    bool ok = out->open(tmp, spec) &&
              (floatFormat ? out->write_image(OIIO::TypeDesc::FLOAT, linear)
                           : out->write_image(OIIO::TypeDesc::UINT8, codes.data())) &&
              out->close();
    if (!ok) {
        std::string msg = out->geterror();
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw Error(path, "cannot write image: " + msg);
    }
    return tmp;
}

std::vector<std::string> writeImagesUnplaced(const Image& img, const std::vector<std::string>& paths,
                                             const Display& display, const Encoding& encoding) {
    std::vector<std::string> tmps(paths.size());
    std::vector<std::exception_ptr> errors(paths.size());
    auto one = [&](size_t k) {
        try {
            tmps[k] = writeImageUnplaced(img, paths[k], display, encoding);
        } catch (...) {
            errors[k] = std::current_exception();
        }
    };
    // The first file on this thread, each other on one of its own.
    std::vector<std::thread> others;
    for (size_t k = 1; k < paths.size(); ++k)
        others.emplace_back(one, k);
    if (!paths.empty()) one(0);
    for (std::thread& t : others)
        t.join();
    for (const std::exception_ptr& e : errors)
        if (e) {
            std::error_code ec;
            for (const std::string& tmp : tmps)
                if (!tmp.empty()) std::filesystem::remove(tmp, ec);
            std::rethrow_exception(e);
        }
    return tmps;
}

void writeImages(const Image& img, const std::vector<std::string>& paths, const Display& display,
                 const Encoding& encoding) {
    std::vector<std::string> tmps = writeImagesUnplaced(img, paths, display, encoding);
    for (size_t k = 0; k < paths.size(); ++k)
        placeImage(tmps[k], paths[k]);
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
