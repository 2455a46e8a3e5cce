#pragma once
#include <string>
#include <vector>

namespace drt {

/// The reconstruction filters (pbrt-v4's parameterisations): the box over the pixel; a Gaussian of
/// sigma 0.5 px, radius 1.5 px, its value at the radius subtracted; Mitchell-Netravali with
/// B = C = 1/3, radius 2 px; Blackman-Harris of radius 2 px (the four-term window over [-2, 2]).
enum class FilterKind { Box, Gaussian, Mitchell, BlackmanHarris };

/// "box", "gaussian", "mitchell" or "blackman-harris" (drt::Error naming `what` otherwise).
FilterKind parseFilter(const std::string& name, const std::string& what);
const char* filterName(FilterKind kind);

/// A separable reconstruction filter f(x) f(y) and its filter importance sampling (Ernst et al.
/// 2006, pbrt-v4's FilterSampler): each sample of a pixel is placed at the pixel's centre plus an
/// offset drawn per axis from |f| (its inverse cdf tabulated at 4096 values of u and interpolated:
/// one lookup a sample) and weighted by the sign of f
/// there times the integral of |f| over that of f (1 for the positive filters), so a pixel is the
/// plain mean of its samples' weighted values: no splatting, the same for any thread count, and a
/// sample pattern's stratification within the pixel kept through the warp.
class Filter {
  public:
    explicit Filter(FilterKind kind = FilterKind::Box);
    FilterKind kind() const { return kind_; }
    /// Half-width in pixels (the box's is 0.5).
    float radius() const { return radius_; }
    /// f at offset x (pixels) from the centre, 0 beyond the radius.
    float evaluate(float x) const;
    /// True when f is negative somewhere (samples then carry weights of either sign).
    bool signedLobes() const { return signed_; }
    /// The offset (pixels, in [-radius, radius]) that u in [0,1) maps to, and its weight.
    float sample(float u, float& weight) const;
    /// Density of sample()'s offsets (piecewise constant between the inverse table's entries).
    float pdf(float x) const;
    /// Inverse of sample's offset: the u that maps to x.
    float invert(float x) const;

  private:
    FilterKind kind_;
    float radius_;
    bool signed_ = false;
    float weightScale_ = 1.0f;    // integral of |f| over the integral of f
    std::vector<float> inverse_;  // inverse_[j]: the offset where |f|'s cdf reaches j / (size - 1)
    std::vector<float> negative_; // per inverse_ cell: 1 where f < 0 at its middle (signed filters)
};

} // namespace drt
