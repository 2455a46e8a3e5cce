#include "sampling/distribution.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace drt {

namespace {
constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;
}

PiecewiseConstant1D::PiecewiseConstant1D(const std::vector<float>& weights) : weight_(weights) {
    assert(!weights.empty());
    // Negative or non-finite weights count as zero; all zero: every cell alike.
    double sum = 0.0;
    for (float& w : weight_) {
        w = std::isfinite(w) && w > 0.0f ? w : 0.0f;
        sum += double(w);
    }
    size_t n = weight_.size();
    integral_ = sum / double(n);
    cdf_.assign(n + 1, 0.0);
    for (size_t i = 0; i < n; ++i)
        cdf_[i + 1] = cdf_[i] + (sum > 0.0 ? double(weight_[i]) / sum : 1.0 / double(n));
    cdf_[n] = 1.0;
}

float PiecewiseConstant1D::sample(float u, float* pdf, int* cell) const {
    // The cell whose cdf interval holds u (the last one with cdf <= u, skipping empty cells).
    size_t n = weight_.size();
    size_t i = size_t(std::upper_bound(cdf_.begin(), cdf_.end(), double(u)) - cdf_.begin());
    i = std::clamp<size_t>(i, 1, n) - 1;
    double width = cdf_[i + 1] - cdf_[i];
    double du = width > 0.0 ? (double(u) - cdf_[i]) / width : 0.5;
    if (pdf) *pdf = float(width * double(n));
    if (cell) *cell = int(i);
    return std::min(float((double(i) + std::clamp(du, 0.0, 1.0)) / double(n)), kOneMinusEpsilon);
}

float PiecewiseConstant1D::pdf(float x) const {
    size_t n = weight_.size();
    size_t i = std::min(size_t(std::max(0.0f, x) * float(n)), n - 1);
    return float((cdf_[i + 1] - cdf_[i]) * double(n));
}

float PiecewiseConstant1D::invert(float x) const {
    size_t n = weight_.size();
    double cx = double(std::clamp(x, 0.0f, 1.0f)) * double(n);
    size_t i = std::min(size_t(cx), n - 1);
    return float(cdf_[i] + (cdf_[i + 1] - cdf_[i]) * (cx - double(i)));
}

PiecewiseConstant2D::PiecewiseConstant2D(const std::vector<float>& weights, int width, int height)
    : width_(width), height_(height) {
    assert(width > 0 && height > 0 && weights.size() == size_t(width) * size_t(height));
    std::vector<float> rowSums(static_cast<size_t>(height));
    rows_.reserve(size_t(height));
    for (int y = 0; y < height; ++y) {
        auto first = weights.begin() + ptrdiff_t(y) * width;
        rows_.emplace_back(std::vector<float>(first, first + width));
        rowSums[size_t(y)] = float(rows_.back().integral());
    }
    marginal_ = PiecewiseConstant1D(rowSums);
}

glm::vec2 PiecewiseConstant2D::sample(glm::vec2 u, float* pdf) const {
    // The row from the marginal, then the column from that row's conditional.
    float pv = 0.0f, pu = 0.0f;
    int row = 0;
    float v = marginal_.sample(u.y, &pv, &row);
    float x = rows_[size_t(row)].sample(u.x, &pu, nullptr);
    if (pdf) *pdf = pv * pu;
    return {x, v};
}

float PiecewiseConstant2D::pdf(glm::vec2 p) const {
    int row = std::min(int(std::max(0.0f, p.y) * float(height_)), height_ - 1);
    return marginal_.pdf(p.y) * rows_[size_t(row)].pdf(p.x);
}

glm::vec2 PiecewiseConstant2D::invert(glm::vec2 p) const {
    int row = std::min(int(std::max(0.0f, p.y) * float(height_)), height_ - 1);
    return {rows_[size_t(row)].invert(p.x), marginal_.invert(p.y)};
}

} // namespace drt
