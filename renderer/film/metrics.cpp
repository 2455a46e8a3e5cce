#include "renderer/film/metrics.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "common/error.h"

namespace drt {

namespace {

double luminance(glm::vec3 c) {
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

OIIO::ImageBuf toBuf(const Image& img) {
    OIIO::ImageBuf buf(OIIO::ImageSpec(img.width, img.height, 3, OIIO::TypeDesc::FLOAT));
    buf.set_pixels(OIIO::ROI(0, img.width, 0, img.height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT,
                   img.pixels.data());
    return buf;
}

void checkSizes(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw Error("compare", "images differ in size (" + std::to_string(a.width) + "x" +
                                   std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" +
                                   std::to_string(b.height) + ")");
}

/// In-place iterative radix-2 FFT of a power-of-two length.
void fft(std::vector<std::complex<double>>& x) {
    size_t n = x.size();
    for (size_t i = 1, j = 0; i < n; ++i) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1)
            j ^= bit;
        j ^= bit;
        if (i < j) std::swap(x[i], x[j]);
    }
    for (size_t len = 2; len <= n; len <<= 1) {
        std::complex<double> w = std::polar(1.0, -2.0 * M_PI / double(len));
        for (size_t i = 0; i < n; i += len) {
            std::complex<double> wk = 1.0;
            for (size_t k = 0; k < len / 2; ++k, wk *= w) {
                std::complex<double> u = x[i + k], v = x[i + k + len / 2] * wk;
                x[i + k] = u + v;
                x[i + k + len / 2] = u - v;
            }
        }
    }
}

size_t nextPow2(size_t n) {
    size_t p = 1;
    while (p < n)
        p <<= 1;
    return p;
}

} // namespace

double ssim(const Image& a, const Image& b) {
    checkSizes(a, b);
    int w = a.width, h = a.height;
    std::vector<double> la(size_t(w * h)), lb(size_t(w * h));
    for (size_t i = 0; i < la.size(); ++i) {
        la[i] = std::clamp(luminance(a.pixels[i]), 0.0, 1.0);
        lb[i] = std::clamp(luminance(b.pixels[i]), 0.0, 1.0);
    }
    const int r = 5;
    double kernel[11], ksum = 0;
    for (int i = -r; i <= r; ++i)
        ksum += kernel[i + r] = std::exp(-0.5 * i * i / (1.5 * 1.5));
    for (double& k : kernel)
        k /= ksum;
    const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    double total = 0;
    int count = 0;
    for (int y = r; y < h - r; ++y)
        for (int x = r; x < w - r; ++x) {
            double ma = 0, mb = 0, saa = 0, sbb = 0, sab = 0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    double k = kernel[dy + r] * kernel[dx + r];
                    double va = la[size_t((y + dy) * w + x + dx)], vb = lb[size_t((y + dy) * w + x + dx)];
                    ma += k * va;
                    mb += k * vb;
                    saa += k * va * va;
                    sbb += k * vb * vb;
                    sab += k * va * vb;
                }
            double va = saa - ma * ma, vb = sbb - mb * mb, cov = sab - ma * mb;
            total += ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
            ++count;
        }
    return count ? total / count : 1.0;
}

namespace {

/// The power spectrum of the luminance of (a - b), zero-padded to powers of two: power[y][x] at
/// frequency (x / pw, y / ph), normalised so that white noise of variance s^2 gives s^2 per bin.
std::vector<std::vector<double>> errorSpectrum(const Image& a, const Image& b) {
    checkSizes(a, b);
    int w = a.width, h = a.height;
    size_t pw = nextPow2(size_t(w)), ph = nextPow2(size_t(h));
    std::vector<std::vector<std::complex<double>>> rows(ph, std::vector<std::complex<double>>(pw, 0.0));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            rows[size_t(y)][size_t(x)] = luminance(a.at(x, y)) - luminance(b.at(x, y));
    for (auto& row : rows)
        fft(row);
    std::vector<std::vector<double>> power(ph, std::vector<double>(pw));
    std::vector<std::complex<double>> col(ph);
    for (size_t x = 0; x < pw; ++x) {
        for (size_t y = 0; y < ph; ++y)
            col[y] = rows[y][x];
        fft(col);
        for (size_t y = 0; y < ph; ++y)
            power[y][x] = std::norm(col[y]) / double(w * h);
    }
    return power;
}

} // namespace

double lowFrequencyPower(const Image& a, const Image& b, double cutoff) {
    std::vector<std::vector<double>> power = errorSpectrum(a, b);
    size_t ph = power.size(), pw = power[0].size();
    double sum = 0;
    int bins = 0;
    for (size_t y = 0; y < ph; ++y) {
        double fy = double(y < ph / 2 ? y : ph - y) / double(ph);
        for (size_t x = 0; x < pw; ++x) {
            double fx = double(x < pw / 2 ? x : pw - x) / double(pw);
            double f = std::sqrt(fx * fx + fy * fy);
            if (f <= 0.0 || f >= cutoff) continue;
            sum += power[y][x];
            ++bins;
        }
    }
    return bins ? sum / bins : 0.0;
}

double spectralPeak(const Image& a, const Image& b, int radius) {
    std::vector<std::vector<double>> power = errorSpectrum(a, b);
    size_t ph = power.size(), pw = power[0].size();
    double peak = 0;
    std::vector<double> around;
    // Half the plane (the other half mirrors it), without the mean's bin.
    for (size_t y = 0; y <= ph / 2; ++y)
        for (size_t x = 0; x < pw; ++x) {
            if (x == 0 && y == 0) continue;
            around.clear();
            for (int dy = -radius; dy <= radius; ++dy)
                for (int dx = -radius; dx <= radius; ++dx)
                    if (dx != 0 || dy != 0)
                        around.push_back(
                            power[(y + ph + size_t(dy + int(ph))) % ph][(x + size_t(dx + int(pw))) % pw]);
            auto mid = around.begin() + std::ptrdiff_t(around.size() / 2);
            std::nth_element(around.begin(), mid, around.end());
            if (*mid > 0.0) peak = std::max(peak, power[y][x] / *mid);
        }
    return peak;
}

double tilePeriodicity(const Image& a, const Image& b, int period) {
    checkSizes(a, b);
    std::vector<double> sum(size_t(period * period), 0.0);
    std::vector<int> count(sum.size(), 0);
    double total = 0, total2 = 0;
    int n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            double e = luminance(a.at(x, y)) - luminance(b.at(x, y));
            size_t phase = size_t((y % period) * period + x % period);
            sum[phase] += e;
            count[phase] += 1;
            total += e, total2 += e * e, ++n;
        }
    double mean = total / n, variance = total2 / n - mean * mean;
    if (!(variance > 0.0)) return 0.0;
    // Each phase's mean about the overall mean (the error's bias is not a lattice).
    double z = 0;
    for (size_t p = 0; p < sum.size(); ++p)
        if (count[p] > 0) {
            double m = sum[p] / count[p] - mean;
            z += m * m * count[p] / variance;
        }
    return z;
}

ImageError compareImages(const Image& img, const Image& ref) {
    checkSizes(img, ref);
    ImageError e;
    // OpenImageIO's own comparison for the RMS error.
    OIIO::ImageBuf a = toBuf(img), b = toBuf(ref);
    OIIO::ImageBufAlgo::CompareResults cr = OIIO::ImageBufAlgo::compare(a, b, 1e30f, 1e30f);
    e.rmse = cr.rms_error;
    double rel = 0;
    for (size_t i = 0; i < img.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            double d = double(img.pixels[i][c]) - double(ref.pixels[i][c]), r = ref.pixels[i][c];
            rel += d * d / (r * r + 0.01);
        }
    e.relmse = rel / double(img.pixels.size() * 3);
    e.ssim = ssim(img, ref);
    e.lowfreqPower = lowFrequencyPower(img, ref);
    e.tilePeriodicity = tilePeriodicity(img, ref, 16);
    e.spectralPeak = spectralPeak(img, ref);
    return e;
}

} // namespace drt
