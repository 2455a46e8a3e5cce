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

/// Writes an image with OpenImageIO; the format follows the extension (.exr float, .png sRGB
/// 8-bit). The file is written under a temporary name and renamed, so a failure leaves nothing.
void writeImage(const Image& img, const std::string& path);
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
