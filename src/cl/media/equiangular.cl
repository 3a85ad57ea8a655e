// Equi-angular sampling (Kulla & Fajardo 2012) of a distance t in [a, b] along the ray o + t d
// toward a light point c: pdf(t) = D / (theta_d (D^2 + (t - delta)^2)), proportional to the
// 1 / r^2 falloff. In the robust float form of shared/design/volumes.md: theta_d by the
// difference identity of atan (the naive atan difference cancels to 0 for a far light over a
// short segment), t measured from a, so it cannot leave [a, b].
#ifndef KETTLE_MEDIA_EQUIANGULAR_CL
#define KETTLE_MEDIA_EQUIANGULAR_CL

typedef struct {
    float delta;    // (c - o) . d: the foot point of c on the ray
    float D;        // distance from c to the ray's line
    float theta_d;  // the angle [a, b] subtends at c
    float a, b;
} EquiAngular;

// false: no sample (an empty segment, a light on the ray's line, a non-finite setup).
static inline bool equiangular_setup(float3 o, float3 d, float a, float b, float3 c, EquiAngular* e) {
    float3 oc = c - o;
    e->delta = dot(oc, d);
    e->D = length(oc - e->delta * d);
    e->a = a;
    e->b = b;
    float xa = a - e->delta;
    if (isfinite(b)) {
        float xb = b - e->delta;
        e->theta_d = atan2(e->D * (b - a), e->D * e->D + xa * xb);
    } else {
        e->theta_d = atan2(e->D, xa);  // pi/2 - atan(xa / D): the ray leaves to infinity
    }
    return e->D > 0.0f && e->theta_d > 0.0f && isfinite(e->theta_d) && isfinite(e->D) && b > a;
}

static inline float equiangular_pdf(const EquiAngular* e, float t) {
    if (!(t >= e->a && t <= e->b)) return 0.0f;
    float x = t - e->delta;
    return e->D / (e->theta_d * (e->D * e->D + x * x));
}

static inline float equiangular_sample(const EquiAngular* e, float u, float* pdf) {
    float tau = tan(u * e->theta_d);
    float xa = e->a - e->delta;
    // t = a + D tan(theta_a + u theta_d) - D tan(theta_a), by the tangent addition formula.
    float t = e->a + tau * (e->D * e->D + xa * xa) / (e->D - xa * tau);
    if (!(t >= e->a)) t = e->a;  // rounding (or tau past its pole): clamp into the segment
    if (!(t <= e->b)) t = e->b;
    *pdf = equiangular_pdf(e, t);
    return t;
}

// L int g^2 / (int g)^2 over e's segment [a, b] (finite, of length L) for the 1 / r^2 falloff
// g = 1 / (D^2 + (t - delta)^2): 1 where g is flat (a far light), large where it peaks (a light
// near the ray). With x = D tan(phi): int g = theta / D and int g^2 = [phi / 2 + sin(2 phi) / 4] / D^3,
// so peak = L (theta + sin(theta) cos(phi_a + phi_b)) / (2 D theta^2). For a far light, or one
// near the ray's line but beyond the segment, theta + sin(theta) cos(...) is a small difference of
// terms near +-theta: it is summed as (theta - sin theta) + sin(theta) (1 + cos(phi_a + phi_b)),
// each part without cancellation (1 + cos = (r_a r_b + D^2 - x_a x_b) / (r_a r_b), with
// r_a r_b - x_a x_b = D^2 (D^2 + x_a^2 + x_b^2) / (r_a r_b + x_a x_b) where x_a x_b > 0). At least 1
// (Cauchy-Schwarz) up to rounding, and 1 where anything overflows.
static inline float equiangular_peak(const EquiAngular* e) {
    float len = e->b - e->a, xa = e->a - e->delta, xb = e->b - e->delta, D2 = e->D * e->D;
    float th = e->theta_d;
    float rab = sqrt(D2 + xa * xa) * sqrt(D2 + xb * xb);
    float p = xa * xb;
    float gap = p > 0.0f ? D2 * (D2 + xa * xa + xb * xb) / (rab + p) : rab - p;  // r_a r_b - x_a x_b
    float one_plus_cos = (D2 + gap) / rab;
    float th2 = th * th;
    float th_minus_sin = th < 0.1f ? th * th2 * (1.0f / 6.0f) * (1.0f - th2 * (1.0f / 20.0f) * (1.0f - th2 * (1.0f / 42.0f)))
                                   : th - sin(th);
    float rho = len * (th_minus_sin + sin(th) * one_plus_cos) / (2.0f * e->D * th2);
    return isfinite(rho) ? fmax(rho, 1.0f) : 1.0f;
}

#endif
