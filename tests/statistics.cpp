#include "statistics.h"

#include <cmath>
#include <stdexcept>

namespace kettle::test {

double regularizedGammaP(double a, double x) {
    if (x <= 0.0) return 0.0;
    double lnPrefix = a * std::log(x) - x - std::lgamma(a);
    if (x < a + 1.0) {  // series
        double term = 1.0 / a, sum = term;
        for (int n = 1; n < 10000; ++n) {
            term *= x / (a + n);
            sum += term;
            if (std::abs(term) < std::abs(sum) * 1e-15) break;
        }
        return sum * std::exp(lnPrefix);
    }
    // Continued fraction for Q = 1 - P (modified Lentz).
    double b = x + 1.0 - a, c = 1e300, d = 1.0 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < 1e-300) d = 1e-300;
        c = b + an / c;
        if (std::abs(c) < 1e-300) c = 1e-300;
        d = 1.0 / d;
        double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) < 1e-15) break;
    }
    return 1.0 - std::exp(lnPrefix) * h;
}

Chi2Result chi2Test(const std::vector<double>& observed, const std::vector<double>& expected, double minExpected) {
    if (observed.size() != expected.size()) throw std::invalid_argument("chi2Test: size mismatch");
    Chi2Result r;
    double pooledObs = 0.0, pooledExp = 0.0;
    int cells = 0;
    for (size_t i = 0; i < observed.size(); ++i) {
        if (expected[i] < minExpected) {
            pooledObs += observed[i];
            pooledExp += expected[i];
            if (expected[i] > 0.0 || observed[i] > 0.0) r.pooledCells++;
            continue;
        }
        double d = observed[i] - expected[i];
        r.statistic += d * d / expected[i];
        ++cells;
    }
    if (pooledExp > 0.0) {
        double d = pooledObs - pooledExp;
        r.statistic += d * d / pooledExp;
        ++cells;
    } else if (pooledObs > 0.0) {
        // Samples where the pdf says none can be: an outright failure.
        r.statistic = INFINITY;
    }
    r.dof = cells - 1;
    r.pValue = r.dof > 0 ? 1.0 - regularizedGammaP(0.5 * r.dof, 0.5 * r.statistic) : 1.0;
    if (std::isinf(r.statistic)) r.pValue = 0.0;
    return r;
}

double sidak(double alpha, int tests) { return 1.0 - std::pow(1.0 - alpha, 1.0 / tests); }

}  // namespace kettle::test
