#pragma once
#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

namespace drt {

/// A piecewise-constant density on [0,1) from n non-negative cell weights (after pbrt-v4's
/// PiecewiseConstant1D): cell i has probability w_i / sum and a constant density inside it. All
/// weights zero gives the uniform density (an estimate it feeds is zero anyway).
class PiecewiseConstant1D {
  public:
    PiecewiseConstant1D() = default;
    explicit PiecewiseConstant1D(const std::vector<float>& weights);
    /// The point u in [0,1) maps to, with its density, and the cell it fell in.
    float sample(float u, float* pdf, int* cell) const;
    /// Density at x in [0,1).
    float pdf(float x) const;
    /// Inverse of sample: the u that maps to x.
    float invert(float x) const;
    int size() const { return int(weight_.size()); }
    /// Sum of the weights over the cell count (the density's normaliser; 0 when all are zero).
    double integral() const { return integral_; }
    float cellProbability(int i) const { return float(cdf_[size_t(i) + 1] - cdf_[size_t(i)]); }

  private:
    std::vector<float> weight_;
    std::vector<double> cdf_; // cdf_[i] = P(cell < i), n + 1 entries, last 1
    double integral_ = 0.0;
};

/// A piecewise-constant density on [0,1)^2 from a width x height grid of weights, row-major (row y
/// covers v in [y/h, (y+1)/h)): a marginal density over rows, then each row's conditional density.
class PiecewiseConstant2D {
  public:
    PiecewiseConstant2D() = default;
    PiecewiseConstant2D(const std::vector<float>& weights, int width, int height);
    /// The point u in [0,1)^2 maps to, with its density (with respect to area on the unit square).
    glm::vec2 sample(glm::vec2 u, float* pdf) const;
    /// Density at p in [0,1)^2.
    float pdf(glm::vec2 p) const;
    /// Inverse of sample: the u that maps to p.
    glm::vec2 invert(glm::vec2 p) const;
    int width() const { return width_; }
    int height() const { return height_; }

  private:
    int width_ = 0, height_ = 0;
    std::vector<PiecewiseConstant1D> rows_;
    PiecewiseConstant1D marginal_;
};

} // namespace drt
