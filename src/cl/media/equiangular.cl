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

#endif
