// Gauss-Legendre rules on [0, 1] (nodes by Newton on P_n), shared by the double-precision
// references (the interpolant's leaf patches) and the tests' expected counts of binned samples.
#pragma once

#include <cmath>
#include <vector>

namespace kettle::reference {

struct GaussRule {
    std::vector<double> x, w;
};

inline GaussRule gaussLegendre01(int n) {
    constexpr double kPi = 3.14159265358979323846;
    GaussRule r;
    r.x.resize(n);
    r.w.resize(n);
    for (int i = 0; i < n; ++i) {
        double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
        double dp = 0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            if (n == 1) p0 = 1;  // P_0
            dp = n * (x * p1 - p0) / (x * x - 1);
            const double dx = p1 / dp;
            x -= dx;
            if (std::fabs(dx) < 1e-16) break;
        }
        // recompute the derivative at the converged node for the weight
        double p0 = 1, p1 = x;
        for (int k = 2; k <= n; ++k) {
            const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
            p0 = p1;
            p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1);
        r.x[i] = 0.5 * (1 - x);
        r.w[i] = 1.0 / ((1 - x * x) * dp * dp);  // 2/((1-x²)P'²) on [-1,1], halved for [0,1]
    }
    return r;
}

}  // namespace kettle::reference
