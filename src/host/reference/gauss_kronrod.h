// The Gauss-Kronrod 7/15 rule on one panel, shared by the double-precision references: the 15-point
// Kronrod estimate and |K15 - G7| as its error estimate (every odd Kronrod node and the centre are
// the 7 Gauss nodes). Each reference keeps its own adaptive driver.
#pragma once

#include <cmath>

namespace kettle::reference {

struct GkPanel {
    double a, b, value, error;
    bool operator<(const GkPanel& o) const { return error < o.error; }  // max-heap on error
};

namespace gk15_detail {
constexpr double kNodes[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                              0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                              0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                              0.207784955007898467600689403773245, 0.0};
constexpr double kKronrod[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                                0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                                0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                                0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kGauss[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                              0.381830050505118944950369775488975, 0.417959183673469387755102040816327};
}  // namespace gk15_detail

template <class F>
GkPanel gk15(F& f, double a, double b) {
    using namespace gk15_detail;
    const double c = 0.5 * (a + b), h = 0.5 * (b - a);
    const double fc = f(c);
    double rk = kKronrod[7] * fc, rg = kGauss[3] * fc;
    for (int j = 0; j < 7; ++j) {
        const double x = h * kNodes[j];
        const double pair = f(c - x) + f(c + x);
        rk += kKronrod[j] * pair;
        if (j & 1) rg += kGauss[j / 2] * pair;
    }
    return {a, b, rk * h, std::fabs((rk - rg) * h)};
}

}  // namespace kettle::reference
