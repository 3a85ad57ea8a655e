// Small device helpers shared by every topic.
#ifndef KETTLE_COMMON_MATH_CL
#define KETTLE_COMMON_MATH_CL

#define PI_F 3.14159265358979323846f
#define INV_PI_F 0.31830988618379067154f
#define INV_4PI_F 0.07957747154594766788f

static inline float luminance(float3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }
static inline float max_component(float3 c) { return fmax(c.x, fmax(c.y, c.z)); }
static inline float sqr(float x) { return x * x; }
static inline float safe_sqrt(float x) { return sqrt(fmax(x, 0.0f)); }
// (cos 2 pi u, sin 2 pi u), a point on the unit circle at the fraction u of a turn. cospi and
// sinpi reduce their argument exactly by a cheap modulo, where cos and sin of 2 pi u each pay a
// general argument reduction (a library call on PoCL: 5.6% of a diffuse room's render time).
static inline float2 unit_circle(float u) { return (float2)(cospi(2.0f * u), sinpi(2.0f * u)); }
// atan(t) for t in [0, 1] to 1.3e-7 rad (measured in float over 2e5 points): t P(t^2), P of
// degree 7 fitted by weighted least squares on Chebyshev nodes. For map lookups, where PoCL's
// atan2 (SLEEF's 1-ulp one) took 7% of an environment-lit render; not for sampling formulas
// that need relative accuracy near 0 (equi-angular keeps atan2).
static inline float atan_unit_fast(float t) {
    float s = t * t;
    float p = -0.003962627612054348f;
    p = fma(p, s, 0.021518580615520477f);
    p = fma(p, s, -0.055396538227796555f);
    p = fma(p, s, 0.09602877497673035f);
    p = fma(p, s, -0.13892590999603271f);
    p = fma(p, s, 0.1994321346282959f);
    p = fma(p, s, -0.3332955241203308f);
    p = fma(p, s, 0.9999992251396179f);
    return t * p;
}

// atan2(y, x) in [-pi, pi] from atan_unit_fast by the octant's reflections (3.2e-7 rad); 0 at
// (0, 0) and when both are NaN, a finite angle (not NaN) when one is.
static inline float atan2_fast(float y, float x) {
    float ax = fabs(x), ay = fabs(y);
    float hi = fmax(ax, ay), lo = fmin(ax, ay);
    float r = atan_unit_fast(hi > 0.0f ? lo / hi : 0.0f);
    if (ay > ax) r = 0.5f * PI_F - r;
    if (x < 0.0f) r = PI_F - r;
    return copysign(r, y);
}

// log(x) for normal x > 0 to 1.5e-7 relative (every positive normal float checked), for
// free-flight distances -log(1 - u): the exponent, then log(m) for m in [sqrt(1/2), sqrt(2)) as
// t P(t), t = m - 1, P of degree 8 with P(0) = 1 (least squares in relative error on Chebyshev
// nodes). PoCL's log (SLEEF's 1-ulp, not inlined) was 10-12% of a render in a density grid.
// Zero, subnormal, negative or non-finite input is not handled (1 - u, u in [0, 1), is none of
// them).
static inline float log_fast(float x) {
    int bits = as_int(x);
    int e = (bits >> 23) - 127;
    float m = as_float((bits & 0x007fffff) | 0x3f800000);  // [1, 2)
    if (m > 1.41421356f) {
        m *= 0.5f;
        ++e;
    }
    float t = m - 1.0f;
    float p = 0.08518540859222412f;
    p = fma(p, t, -0.1420377492904663f);
    p = fma(p, t, 0.1494932919740677f);
    p = fma(p, t, -0.16586831212043762f);
    p = fma(p, t, 0.19960661232471466f);
    p = fma(p, t, -0.25001031160354614f);
    p = fma(p, t, 0.33333972096443176f);
    p = fma(p, t, -0.5f);
    p = fma(p, t, 1.0f);
    return fma((float)e, 0.693147182f, t * p);
}

static inline bool all_finite3(float3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }
// Zero in every channel (NaN is not zero). For signed estimates, where max_component > 0 is wrong.
static inline bool all_zero3(float3 v) { return v.x == 0.0f && v.y == 0.0f && v.z == 0.0f; }

// Orthonormal frame around a unit normal (Duff et al. 2017, branchless).
typedef struct {
    float3 t, b, n;
} Frame;

static inline Frame frame_from_normal(float3 n) {
    float sign = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    Frame f;
    f.t = (float3)(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    f.b = (float3)(b, sign + n.y * n.y * a, -n.y);
    f.n = n;
    return f;
}

// Frame whose first axis follows `tangent` projected onto the plane of `n` (the dp/du axis that
// anisotropic roughness and normal maps are defined along); falls back when it is degenerate.
static inline Frame frame_from_normal_tangent(float3 n, float3 tangent) {
    float3 t = tangent - n * dot(n, tangent);
    float len2 = dot(t, t);
    if (!(len2 > 1e-12f)) return frame_from_normal(n);
    Frame f;
    f.t = t * rsqrt(len2);
    f.b = cross(n, f.t);
    f.n = n;
    return f;
}

static inline float3 frame_to_local(Frame f, float3 v) { return (float3)(dot(v, f.t), dot(v, f.b), dot(v, f.n)); }
static inline float3 frame_to_world(Frame f, float3 v) { return f.t * v.x + f.b * v.y + f.n * v.z; }

// a^2 / (a^2 + b^2), written as 1 / (1 + (b/a)^2) so pdfs beyond 1e19 (tiny emitters seen at
// grazing angles) do not overflow to inf / inf.
static inline float power_heuristic(float pdf_a, float pdf_b) {
    if (!(pdf_a > 0.0f)) return 0.0f;
    if (!(pdf_b > 0.0f)) return 1.0f;
    if (isinf(pdf_a)) return isinf(pdf_b) ? 0.5f : 1.0f;
    float r = pdf_b / pdf_a;
    return 1.0f / (1.0f + r * r);
}

#endif
