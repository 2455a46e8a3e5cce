#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace drt {

/// Linear RGB float image, rows top to bottom.
struct Image {
    int width = 0, height = 0;
    std::vector<glm::vec3> pixels;

    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h), glm::vec3(0.0f)) {}
    glm::vec3& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
    const glm::vec3& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

/// How scene radiance becomes a display value in 8-bit outputs (PNG, JPEG): scaled by 2^exposure,
/// tone mapped per channel, then encoded with the sRGB transfer function. Float outputs (EXR, HDR,
/// TIFF) stay linear and scene-referred: neither exposure nor tone map touches them.
enum class ToneMap {
    Filmic, // Narkowicz's fit of the ACES filmic curve, scaled to approach 1: never clips
    Clamp,  // none: values above 1 clip
};
/// Byte order of toRgba8's 8-bit words in memory: R, G, B, A, or B, G, R, A (what OpenGL uploads
/// and blits to a window without converting, with software GL as with most drivers).
enum class ByteOrder { Rgba, Bgra };
struct Display {
    float exposure = 0.0f; // EV: stops above (+) or below (-) the scene's radiance
    ToneMap toneMap = ToneMap::Filmic;
    ByteOrder order = ByteOrder::Rgba; // of toRgba8's words (files are written as RGBA whatever this says)
};
/// The tone map's curve on one linear channel (after exposure); in [0, 1).
float toneMapChannel(float x, ToneMap t);
/// The sRGB transfer function of a linear value in [0, 1].
float linearToSrgb(float c);
/// The image through `display` as 8-bit RGBA (alpha 255, in display.order) into `rgba` (4 bytes per pixel):
/// what writeImage puts in a PNG, within one 8-bit step (the sRGB curve from a 4096-entry table). For
/// interactive display, every frame.
void toRgba8(const Image& img, const Display& display, std::vector<unsigned char>& rgba);
/// toRgba8 of `count` pixels at `in` into `rgba` (4 bytes each): the same bytes pixel for pixel,
/// for callers that convert as they go (the renderer's tiles, for the window).
void toRgba8(const glm::vec3* in, size_t count, const Display& display, unsigned char* rgba);
/// The 8-bit sRGB code of a tone-mapped channel y in [0, 1], rounded to nearest: what a PNG stores.
int srgbCode(float y);
/// srgbCode of `count` channel values through `display`'s exposure and tone map, from a table of the
/// codes' steps: equal to srgbCode(toneMapChannel(x * 2^exposure)) for every x, 4x faster.
void toSrgb8(const float* in, size_t count, const Display& display, unsigned char* out);
/// True when `path`'s format is written as linear floats (EXR, HDR, TIFF).
bool isFloatFormat(const std::string& path);
/// How files are encoded where a format has a choice: OpenEXR's lossless codec ("zip", the default;
/// "piz", "zips", "rle", "none").
struct Encoding {
    std::string exrCompression = "zip";
};
/// ToneMap by name ("filmic", "clamp"); throws drt::Error naming `what` otherwise.
ToneMap parseToneMap(const std::string& name, const std::string& what);

/// Writes an image with OpenImageIO; the format follows the extension (.exr float, .png sRGB
/// 8-bit through `display`). The file is written under a temporary name and renamed, so a failure
/// leaves nothing.
void writeImage(const Image& img, const std::string& path, const Display& display = {},
                const Encoding& encoding = {});
/// writeImage in two steps: the file under a temporary name beside `path` (returned), then renamed
/// into place (placeImage), so a caller can record the frame between the two.
std::string writeImageUnplaced(const Image& img, const std::string& path, const Display& display = {},
                               const Encoding& encoding = {});
void placeImage(const std::string& temporary, const std::string& path);
/// writeImageUnplaced of one image to several files at once (one thread each: an EXR's and a PNG's
/// compression overlap); the temporary names in the order of `paths`. On a failure none is left and
/// the first error is thrown.
std::vector<std::string> writeImagesUnplaced(const Image& img, const std::vector<std::string>& paths,
                                             const Display& display, const Encoding& encoding = {});
/// writeImagesUnplaced, then every file placed.
void writeImages(const Image& img, const std::vector<std::string>& paths, const Display& display,
                 const Encoding& encoding = {});
/// Reads an RGB image (any format OpenImageIO reads) as linear floats.
Image readImage(const std::string& path);

/// Root-mean-square difference over all pixels and channels.
double rmse(const Image& a, const Image& b);
/// Largest absolute channel difference.
double maxAbsDiff(const Image& a, const Image& b);
/// Mean absolute difference over all pixels and channels.
double meanAbsDiff(const Image& a, const Image& b);
/// Mean over all pixels and channels.
double meanValue(const Image& img);
/// Fraction of pixels with some channel differing by more than `relative` of max(|a|, |b|, floor).
double fractionDiffering(const Image& a, const Image& b, double relative, double floor);
/// True when every channel of every pixel is finite.
bool allFinite(const Image& img);

} // namespace drt
