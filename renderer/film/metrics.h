#pragma once
#include "renderer/film/image.h"

namespace drt {

/// Cut-off of lowFrequencyPower, in cycles per pixel.
constexpr double kLowFrequencyCutoff = 0.125;

/// How far an image is from a reference.
struct ImageError {
    double rmse = 0;            // root-mean-square error over pixels and channels (OpenImageIO's compare)
    double relmse = 0;          // mean of (a - r)^2 / (r^2 + 0.01) over pixels and channels
    double ssim = 0;            // structural similarity of luminance (11x11 Gaussian window, sigma 1.5)
    double lowfreqPower = 0;    // mean power spectrum of the luminance error below kLowFrequencyCutoff
    double tilePeriodicity = 0; // tilePeriodicity(img, ref, 16): about 256 without a 16-pixel lattice
    double spectralPeak = 0;    // spectralPeak(img, ref): about 15-20 for white noise at 128-512 px
};

/// Compares `img` with `ref` (same size; throws drt::Error otherwise).
ImageError compareImages(const Image& img, const Image& ref);

/// Structural similarity (Wang et al. 2004) of the luminance of two images clamped to [0, 1].
double ssim(const Image& a, const Image& b);
/// Radially averaged power spectrum of the luminance of (a - b) over frequencies 0 < |f| < cutoff
/// (cycles/pixel), normalised so that white noise of variance s^2 gives s^2. Lower means the error
/// is less blotchy (more blue-noise-like) at the same RMSE.
double lowFrequencyPower(const Image& a, const Image& b, double cutoff = kLowFrequencyCutoff);

/// The highest peak of the power spectrum of the luminance of (a - b) above its neighbourhood: the
/// largest ratio of a frequency's power to the median power of the (2 radius + 1)^2 - 1 frequencies
/// around it. A structured error (a lattice, a pattern's period) puts its power in a few frequencies
/// and shows as a ratio of hundreds; noise of any smooth spectrum gives the maximum of exponentially
/// distributed ratios, ln(bins) / ln 2: about 15-20 from 128x128 to 512x512.
double spectralPeak(const Image& a, const Image& b, int radius = 3);

/// How much of the luminance error of a against b repeats with a tile of `period` pixels (a sample
/// pattern's tiling shows as such a lattice): the error's mean at each of the period^2 pixel phases,
/// squared, times the pixels of that phase, over the error's variance, summed. Error without that
/// structure gives a chi-square of period^2 degrees of freedom (mean period^2, deviation
/// period sqrt(2)); a visible lattice gives many times more.
double tilePeriodicity(const Image& a, const Image& b, int period = 16);

} // namespace drt
