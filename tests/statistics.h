// Statistics for tests: the chi-square goodness-of-fit test as Mitsuba and pbrt use it for
// samplers (cells with small expected counts pooled, p-value from the chi-square distribution),
// and the Sidak correction for running several such tests at one overall significance.
#pragma once

#include <vector>

namespace kettle::test {

// Regularized lower incomplete gamma P(a, x).
double regularizedGammaP(double a, double x);

struct Chi2Result {
    double statistic = 0.0;
    int dof = 0;
    double pValue = 1.0;
    int pooledCells = 0;
};

// observed and expected counts per cell. Cells whose expected count is below minExpected are
// pooled into one cell (as Mitsuba does) so the chi-square approximation holds.
Chi2Result chi2Test(const std::vector<double>& observed, const std::vector<double>& expected,
                    double minExpected = 5.0);

// Per-test significance so that `tests` independent tests together reject with `alpha`.
double sidak(double alpha, int tests);

}  // namespace kettle::test
