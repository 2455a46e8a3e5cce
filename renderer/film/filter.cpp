#include "renderer/film/filter.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace drt {

namespace {

constexpr int kCells = 4096;   // |f| table cells across [-radius, radius]
constexpr int kInverse = 4096; // inverse cdf table cells across u in [0, 1)

double gaussian(double x, double sigma) {
    return std::exp(-x * x / (2.0 * sigma * sigma));
}

/// Mitchell-Netravali's cubic of |x| in [0, 2] (x in units of half the radius).
double mitchell(double x, double b, double c) {
    x = std::abs(x);
    if (x < 1.0)
        return ((12 - 9 * b - 6 * c) * x * x * x + (-18 + 12 * b + 6 * c) * x * x + (6 - 2 * b)) / 6.0;
    if (x < 2.0)
        return ((-b - 6 * c) * x * x * x + (6 * b + 30 * c) * x * x + (-12 * b - 48 * c) * x +
                (8 * b + 24 * c)) /
               6.0;
    return 0.0;
}

/// The four-term Blackman-Harris window over [-r, r], 1 at the centre.
double blackmanHarris(double x, double r) {
    const double a0 = 0.35875, a1 = 0.48829, a2 = 0.14128, a3 = 0.01168, pi = 3.14159265358979323846;
    double t = (x + r) / (2.0 * r); // 0 .. 1 across the window
    return a0 - a1 * std::cos(2 * pi * t) + a2 * std::cos(4 * pi * t) - a3 * std::cos(6 * pi * t);
}

double value(FilterKind kind, double x, double r) {
    if (std::abs(x) > r) return 0.0;
    switch (kind) {
    case FilterKind::Box:
        return 1.0;
    case FilterKind::Gaussian:
        return std::max(0.0, gaussian(x, 0.5) - gaussian(r, 0.5));
    case FilterKind::Mitchell:
        return mitchell(2.0 * x / r, 1.0 / 3.0, 1.0 / 3.0);
    case FilterKind::BlackmanHarris:
        return blackmanHarris(x, r);
    }
    return 0.0;
}

float radiusOf(FilterKind kind) {
    switch (kind) {
    case FilterKind::Box:
        return 0.5f;
    case FilterKind::Gaussian:
        return 1.5f;
    case FilterKind::Mitchell:
    case FilterKind::BlackmanHarris:
        return 2.0f;
    }
    return 0.5f;
}

} // namespace

FilterKind parseFilter(const std::string& name, const std::string& what) {
    for (FilterKind k :
         {FilterKind::Box, FilterKind::Gaussian, FilterKind::Mitchell, FilterKind::BlackmanHarris})
        if (name == filterName(k)) return k;
    throw Error(what, "unknown filter \"" + name + "\" (box, gaussian, mitchell or blackman-harris)");
}

const char* filterName(FilterKind kind) {
    switch (kind) {
    case FilterKind::Box:
        return "box";
    case FilterKind::Gaussian:
        return "gaussian";
    case FilterKind::Mitchell:
        return "mitchell";
    case FilterKind::BlackmanHarris:
        return "blackman-harris";
    }
    return "box";
}

Filter::Filter(FilterKind kind) : kind_(kind), radius_(radiusOf(kind)) {
    // |f| per cell (its mean over the cell by a 16-point midpoint rule) and its cdf, the integrals of
    // f and |f| for the weights, then the cdf inverted at kInverse + 1 evenly spaced values.
    double r = radius_, dx = 2.0 * r / kCells, sumAbs = 0.0, sum = 0.0;
    std::vector<double> cell(kCells), cdf(kCells + 1, 0.0);
    for (int i = 0; i < kCells; ++i) {
        double a = 0.0, s = 0.0;
        for (int k = 0; k < 16; ++k) {
            double v = value(kind, -r + (i + (k + 0.5) / 16.0) * dx, r);
            a += std::abs(v) / 16.0;
            s += v / 16.0;
        }
        cell[size_t(i)] = a;
        sumAbs += a * dx;
        sum += s * dx;
        signed_ = signed_ || s < 0.0 || a > s + 1e-12;
        cdf[size_t(i) + 1] = sumAbs;
    }
    weightScale_ = float(sumAbs / sum);
    inverse_.assign(kInverse + 1, 0.0f);
    negative_.assign(kInverse, 0.0f);
    size_t i = 0;
    for (int j = 0; j <= kInverse; ++j) {
        double target = sumAbs * j / kInverse;
        while (i + 1 < size_t(kCells) && cdf[i + 1] < target)
            ++i;
        double within = cell[i] > 0.0 ? (target - cdf[i]) / (cell[i] * dx) : 0.5;
        inverse_[size_t(j)] = float(-r + (double(i) + std::clamp(within, 0.0, 1.0)) * dx);
    }
    inverse_.front() = -radius_;
    inverse_.back() = radius_;
    for (int j = 0; j < kInverse; ++j)
        negative_[size_t(j)] =
            value(kind, 0.5 * (double(inverse_[size_t(j)]) + inverse_[size_t(j) + 1]), r) < 0.0;
}

float Filter::evaluate(float x) const {
    return float(value(kind_, double(x), double(radius_)));
}

float Filter::sample(float u, float& weight) const {
    // The inverse cdf's cell of u, linearly within it.
    float c = u * float(kInverse);
    int j = std::min(int(c), kInverse - 1);
    float f = c - float(j);
    float x = inverse_[size_t(j)] + f * (inverse_[size_t(j) + 1] - inverse_[size_t(j)]);
    weight = negative_[size_t(j)] != 0.0f ? -weightScale_ : weightScale_;
    return x;
}

float Filter::pdf(float x) const {
    if (!(std::abs(x) <= radius_)) return 0.0f;
    // The inverse table's cell holding x: 1 / kInverse of the mass over its width.
    size_t j = size_t(std::upper_bound(inverse_.begin() + 1, inverse_.end() - 1, x) - inverse_.begin()) - 1;
    float width = inverse_[j + 1] - inverse_[j];
    return width > 0.0f ? 1.0f / (float(kInverse) * width) : 0.0f;
}

float Filter::invert(float x) const {
    size_t j = size_t(std::upper_bound(inverse_.begin() + 1, inverse_.end() - 1, x) - inverse_.begin()) - 1;
    float width = inverse_[j + 1] - inverse_[j];
    float f = width > 0.0f ? std::clamp((x - inverse_[j]) / width, 0.0f, 1.0f) : 0.0f;
    return (float(j) + f) / float(kInverse);
}

} // namespace drt
