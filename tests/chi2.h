#pragma once
// Pearson chi-square goodness-of-fit for warps, after pbrt-v4's and Mitsuba's chi2 tests:
// histogram many warped samples, integrate the pdf over the same cells, pool sparse cells,
// and compare the statistic with the chi-square distribution.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace drt::test {

/// Upper-tail p-value of the chi-square distribution with `dof` degrees of freedom
/// (regularised upper incomplete gamma via series / continued fraction).
inline double chi2PValue(double x, int dof) {
    double a = 0.5 * dof, xx = 0.5 * x;
    if (xx <= 0.0) return 1.0;
    double gln = std::lgamma(a);
    if (xx < a + 1.0) {
        double sum = 1.0 / a, del = sum, ap = a;
        for (int n = 0; n < 1000; ++n) {
            ap += 1.0;
            del *= xx / ap;
            sum += del;
            if (std::abs(del) < std::abs(sum) * 1e-14) break;
        }
        return 1.0 - sum * std::exp(-xx + a * std::log(xx) - gln);
    }
    double b = xx + 1.0 - a, c = 1e300, d = 1.0 / b, h = d;
    for (int i = 1; i < 1000; ++i) {
        double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < 1e-300) d = 1e-300;
        c = b + an / c;
        if (std::abs(c) < 1e-300) c = 1e-300;
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (std::abs(del - 1.0) < 1e-14) break;
    }
    return std::exp(-xx + a * std::log(xx) - gln) * h;
}

/// Chi-square test of observed counts against expected counts; cells with expected < 5 are pooled.
/// Returns the p-value.
inline double chi2Test(const std::vector<double>& observed, const std::vector<double>& expected) {
    std::vector<size_t> order(observed.size());
    for (size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return expected[a] < expected[b]; });
    double pooledObs = 0, pooledExp = 0, chi2 = 0;
    int dof = 0;
    for (size_t i : order) {
        if (expected[i] == 0.0) {
            if (observed[i] > 0) return 0.0; // samples where the pdf says none can be
            continue;
        }
        if (expected[i] < 5.0) {
            pooledObs += observed[i];
            pooledExp += expected[i];
            continue;
        }
        double d = observed[i] - expected[i];
        chi2 += d * d / expected[i];
        ++dof;
    }
    if (pooledExp > 0) {
        double d = pooledObs - pooledExp;
        chi2 += d * d / pooledExp;
        ++dof;
    }
    return chi2PValue(chi2, dof - 1);
}

} // namespace drt::test
