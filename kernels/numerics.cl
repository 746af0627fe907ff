// numerics.cl: the few places where float32 needs care to stay finite and close to the double
// reference over SPEC s.2's extreme inputs. Each function says what it guards against.

#include "packet.cl"

// The precision mode's switches (kernel_config.cpp sets them): POW_MODE 0 precise, 1 poly-pow,
// 2 schlick-pow; FAST_MATH 1 with -cl-fast-relaxed-math.
#ifndef POW_MODE
#define POW_MODE 0
#endif
#ifndef FAST_MATH
#define FAST_MATH 0
#endif
#if FAST_MATH
#define LOG2_OF_ZERO -1e4f
#else
#define LOG2_OF_ZERO -INFINITY
#endif

// x / |x| for vectors whose squared length would overflow or underflow float (normals of length
// 1e30 or 1e-30, points 1e30 away): scale by the largest component first, so the sum of
// squares lies in [1, 3]. Where x is zero, `fallback`. Costs three divisions: used per pixel, and
// per light only on the rare packets that need it.
inline vec3N normalize_scaled(vec3N a, vec3N fallback, floatN* length) {
  const floatN m = v3_maxabs(a);
  const intN zero = m == 0.0f;
  const floatN safe_m = select(m, (floatN)(1.0f), zero);
  const vec3N s = v3_div(a, safe_m);
  const floatN l = sqrt(v3_dot(s, s));
  *length = m * l;
  return v3_select(v3_div(s, l), fallback, zero);
}

// 1 / sqrt(x) for x in [2^-100, 2^100] without vsqrtps: PoCL lowers rsqrt() to a square root
// and a division, and the square root is the most expensive operation of a light (this is the
// cheaper of the two per lane: docs/PERFORMANCE.md, rsqrt_fast). The exponent-halving
// bit trick (0x5f375a86, max relative error 3.4e-2) and three Newton-Raphson steps
// y' = y (3/2 - x y^2 / 2), each of which squares the relative error: 3.4e-2 -> 1.8e-3 -> 4.7e-6
// -> 3e-11. The last step is written as y + y r with the small residual r = 1/2 - (x/2 y) y
// formed by one fma, so its rounding is not carried into y: measured 1.25 ulp at most and no
// bias over 2e7 random inputs (the plain form y (3/2 - x y^2 / 2) measured 2.4 ulp, always low,
// which doubled the worst error of the random kernel tests).
// The last step, y + y (1/2 - hx y^2) for hx = x / 2, shared with rsqrt_estimate below.
inline floatN rsqrt_last_step(floatN y, floatN hx) { return fma(y, fma(-(hx * y), y, 0.5f), y); }
inline floatN rsqrt_fast(floatN x) {
  floatN y = CLS_CAT(as_float, LANES_SUFFIX)(0x5f375a86 - (CLS_CAT(as_int, LANES_SUFFIX)(x) >> 1));
  const floatN hx = 0.5f * x;
  y = y * fma(-hx, y * y, 1.5f);
  y = y * fma(-hx, y * y, 1.5f);
  return rsqrt_last_step(y, hx);
}

// The same from the AVX-512 estimate vrsqrt14ps (relative error below 2^-14, one instruction on
// the FMA pipes' side) and the last step above alone: the step squares the estimate's error to
// 3/2 2^-28, a tenth of an ulp, and rounds once. Where the target lacks AVX-512 (or packets are
// not 16 wide) HAVE_RSQRT_ESTIMATE is 0 and length_and_inverse takes the divider instead.
#if LANES == 16 && defined(__x86_64__) && defined(__AVX512F__)
#define HAVE_RSQRT_ESTIMATE 1
inline floatN rsqrt_estimate(floatN x) {
  return rsqrt_last_step(__builtin_ia32_rsqrt14ps512_mask(x, (floatN)(0.0f), (ushort)0xffff), 0.5f * x);
}
#else
#define HAVE_RSQRT_ESTIMATE 0
#endif

// The length sqrt(d2) (returned) and its reciprocal (*inv) of a squared length d2 in
// [2^-100, 2^100], exact to float rounding; the light loop keeps d2 in that range or takes the
// exact path (shade.cl's toward_light), direction_to below tests it.
//
// How is a schedule choice (RSQRT_METHOD, KernelConfig::rsqrt; CLSHADE_RSQRT overrides it):
//  0 (divider, the default): a square root and a division, correctly rounded each;
//  1 (newton): rsqrt_fast's twelve FMA-pipe operations;
//  2 (estimate): rsqrt_estimate's four operations where the target has AVX-512, else the divider.
// All are within float rounding (1.25 ulp at most for 1 and 2). The divider is the default
// because it is the fastest on the AMD EPYC of docs/PERFORMANCE.md: the light loop's other work
// keeps the FMA pipes busy, and Zen 5's divider keeps up beside them. A CPU whose 16-wide square
// root and division share a slow port (Skylake-class Xeons, by Intel's published throughputs)
// may prefer 2.
#ifndef RSQRT_METHOD
#define RSQRT_METHOD 0
#endif
inline floatN length_and_inverse(floatN d2, floatN* inv) {
#if FAST_MATH
  // The fast mode: the device's approximate reciprocal square root (PoCL on x86: vrsqrt14ps
  // and a Newton step, or what -cl-fast-relaxed-math makes of it).
  *inv = native_rsqrt(d2);
  return d2 * *inv;
#elif RSQRT_METHOD == 1
  *inv = rsqrt_fast(d2);
  return d2 * *inv;
#elif RSQRT_METHOD == 2 && HAVE_RSQRT_ESTIMATE
  *inv = rsqrt_estimate(d2);
  return d2 * *inv;
#else
  const floatN d = sqrt(d2);
  *inv = 1.0f / d;
  return d;
#endif
}
inline vec3N scale_by_rsqrt(vec3N d, floatN d2, floatN* length) {
  floatN inv;
  *length = length_and_inverse(d2, &inv);
  return v3_scale(d, inv);
}

// The same, exact for every finite d: packets where some lane is outside the fast range take
// normalize_scaled; a zero d gives `fallback`.
inline vec3N direction_to(vec3N d, vec3N fallback, floatN* length) {
  const floatN d2 = v3_dot(d, d);
  if (ANY((d2 < 0x1p-100f) | (d2 > 0x1p100f))) return normalize_scaled(d, fallback, length);
  return scale_by_rsqrt(d, d2, length);
}

// ln(1 + x) for x in [1/sqrt2 - 1, sqrt2 - 1] as x - x^2/2 + x^3 P(x), with Cephes' logf
// polynomial P of degree 8 (relative error about 1e-7 on that interval).
inline floatN ln1p_reduced(floatN x) {
  floatN p = fma(x, 7.0376836292e-2f, -1.1514610310e-1f);
  p = fma(p, x, 1.1676998740e-1f);
  p = fma(p, x, -1.2420140846e-1f);
  p = fma(p, x, 1.4249322787e-1f);
  p = fma(p, x, -1.6668057665e-1f);
  p = fma(p, x, 2.0000714765e-1f);
  p = fma(p, x, -2.4999993993e-1f);
  p = fma(p, x, 3.3333331174e-1f);
  const floatN z = x * x;
  return x + fma(x * z, p, -0.5f * z);
}

// u = m 2^e by u's bits, m in [1/sqrt2, sqrt2), for a normal float u > 0 (*e the exponent; the
// result m - 1, exact).
inline floatN split_reduced(floatN u, intN* e_out) {
  const intN bits = CLS_CAT(as_int, LANES_SUFFIX)(u);
  intN e = ((bits >> 23) & 0xff) - 127;
  floatN m = CLS_CAT(as_float, LANES_SUFFIX)((bits & 0x007fffff) | 0x3f800000);  // [1, 2)
  const intN big = m > 1.41421356f;
  m = select(m, 0.5f * m, big);
  *e_out = select(e, e + 1, big);
  return m - 1.0f;
}

// log2(u) for a normal float u > 0, vectorized (PoCL's log2 built-in is several times dearer):
// e + ln(1 + x) log2(e), within about an ulp of the result.
inline floatN log2_normal(floatN u) {
  intN e;
  const floatN x = split_reduced(u, &e);
  return fma(ln1p_reduced(x), M_LOG2E_F, TO_FLOATN(e));
}

// log2(1 - t) for t in [0, 1], a few ulp of the result, vectorized and without a division
// (PoCL's log2 built-in cost two thirds of a light). With u = 1 - t = m 2^e and x = m - 1 as
// above. Where u >= 1/sqrt2 (e = 0: the highlights that matter) x is -t itself: no cancellation
// in 1 - t, so a highlight near its peak keeps full relative accuracy in t, which s then
// multiplies (pow_one_minus). u = 0 gives -inf.
// `u` is 1 - t as the caller has it: fl(1 - t) (log2_one_minus), or a value the caller forms
// directly where t is close to 1 and fl(1 - t) keeps only its absolute accuracy, 6e-8 (Blinn-Phong's
// c^2 for small c: brdf.cl). It is read only where t > 1 - 1/sqrt2, and must be 0 or normal.
inline floatN log2_of_either(floatN t, floatN u) {
  const intN near_one = t <= 0.29289322f;  // u >= 1 / sqrt(2)
  // Elsewhere split u by its bits (u is 0 or at least 2^-24: no subnormals).
  intN e;
  const floatN x = select(split_reduced(u, &e), -t, near_one);
  e = select(e, (intN)(0), near_one);
#if POW_MODE == 1
  // poly-pow: P of degree 3 (weighted least squares on the same interval, relative error of
  // ln(1 + x) at most 1.3e-5, against 1e-7 for Cephes' degree 8): five fewer FMAs.
  floatN p = fma(x, -0.14589349f, 0.21773141f);
  p = fma(p, x, -0.25244798f);
  p = fma(p, x, 0.33285658f);
  const floatN z = x * x;
  const floatN ln_m = x + fma(x * z, p, -0.5f * z);
#else
  const floatN ln_m = ln1p_reduced(x);
#endif
  const floatN l = fma(ln_m, M_LOG2E_F, TO_FLOATN(e));
  // u = 0: -inf, or in the fast mode (finite-math-only: no infinities) a finite stand-in that
  // any s >= 2.4e-38 (exponent_to_float's least) still takes below 2^-150.
  return select(l, (floatN)(LOG2_OF_ZERO), u == 0.0f);
}
inline floatN log2_one_minus(floatN t) { return log2_of_either(t, 1.0f - t); }

// 2^x for x <= 0 (-inf included), vectorized: PoCL's exp2 built-in works on half vectors and
// cost 0.19 ns per lane here, more than a whole light without it. x = k + f, k = round(x),
// f in [-1/2, 1/2] (exact), 2^f by its Taylor series to degree 7 (truncation 5e-9 relative),
// times 2^k from the bits. Results below 2^-126 are flushed to 0: they are below any value the
// stated bound can see (its absolute floor is 1e-6).
inline floatN exp2_neg(floatN x) {
  x = fmax(x, -150.0f);
  // Round to the nearest integer by adding 1.5 * 2^23, whose last bit is the ones: two additions
  // and an integer subtraction (PoCL's convert_int_rte expands to a longer sequence). FP_CONTRACT is
  // off and the math is not relaxed, so the compiler keeps (x + C) - C as written.
  const floatN r = x + 0x1.8p23f;
  const intN k = CLS_CAT(as_int, LANES_SUFFIX)(r) - 0x4b400000;
#if FAST_MATH
  // Reassociation (-cl-fast-relaxed-math) would fold (x + C) - C to x and f to 0: take k back
  // from the integer instead (exact, |k| <= 150).
  const floatN f = (x - TO_FLOATN(k)) * M_LN2_F;
#else
  const floatN f = (x - (r - 0x1.8p23f)) * M_LN2_F;
#endif
#if POW_MODE == 1
  // poly-pow: degree 4 (weighted least squares, relative error 2.6e-6 on [-ln2 / 2, ln2 / 2]).
  floatN p = fma(f, 0.041457587f, 0.16790713f);
  p = fma(p, f, 0.50004358f);
  p = fma(p, f, 0.99996353f);
  p = fma(p, f, 0.99999926f);
#else
  floatN p = fma(f, 1.0f / 5040.0f, 1.0f / 720.0f);
  p = fma(p, f, 1.0f / 120.0f);
  p = fma(p, f, 1.0f / 24.0f);
  p = fma(p, f, 1.0f / 6.0f);
  p = fma(p, f, 0.5f);
  p = fma(p, f, 1.0f);
  p = fma(p, f, 1.0f);
#endif
  const floatN scale = CLS_CAT(as_float, LANES_SUFFIX)((k + 127) << 23);
  return select(p * scale, (floatN)(0.0f), k < -126);
}

// (1 - t)^s for t in [0, 1], s >= 0, as 2^(s log2(1 - t)). Phong's and Blinn-Phong's
// max(cos, 0)^s near the highlight has cos close to 1, where cos itself cannot be stored well:
// float's spacing near 1 is 6e-8, and that absolute error becomes a relative error of s * 6e-8
// in cos^s (6% at s = 1e6). So callers pass t = 1 - cos computed without cancellation
// (t = |R - V|^2 / 2 for unit R, V), and log2_one_minus never forms 1 - t where it matters. The
// result's error then grows like |log2 of it|, not like s. SPEC: 0^0 = 1, 0^s = 0 for s > 0.
//
// The precision modes (kernel_config.hpp, Precision) change this power, and only this:
//  - poly-pow (POW_MODE 1): lower-degree polynomials in log2_one_minus and exp2_neg; relative
//    error about 1.3e-5 |ln x^s| + 2.6e-6.
//  - schlick-pow (POW_MODE 2): Schlick's rational x^s ~ x / (s - s x + x) (Schlick 1994),
//    with x = 1 - t: c / (s t + c). Exact at s = 1, x = 0 and x = 1; elsewhere far from x^s
//    (its bound is absolute, host/core/test_precision.cpp). One division, no log or exp.
// Both apply to the constant integer powers as well (pow_one_minus_int), so that a mode's
// figures show the approximation and not the squaring.
// pow_of_either takes x both ways, t = 1 - x and u = x (log2_of_either): each is read where it
// is the accurate one.
inline floatN pow_of_either(floatN t, floatN u, floatN s) {
#if POW_MODE == 2
  return select(u / fma(s, t, u), (floatN)(1.0f), s == 0.0f);
#elif FAST_MATH
  // No infinities here (finite-math-only): s capped at 1e30 keeps the product finite; 0^s = 0
  // for s > 0 and 1^s = 1 follow as in the precise mode.
  return select(exp2_neg(fmin(s, 1e30f) * log2_of_either(t, u)), (floatN)(1.0f), s == 0.0f);
#else
  return select(exp2_neg(s * log2_of_either(t, u)), (floatN)(1.0f), s == 0.0f);
#endif
}
inline floatN pow_one_minus(floatN t, floatN s) { return pow_of_either(t, 1.0f - t, s); }

// (1 - t)^S for an integer S >= 0, a compile-time constant (a material's shininess in a
// specialised kernel) or a per-packet value (below):
// repeated squaring, about log2(S) multiplies. Two errors need care.
//  - 1 - t rounds: c = fl(1 - t) is off by up to 2^-25 relative, which S multiplies. Its error
//    c_lo = (1 - c) - t is exact (Fast2Sum: 1 >= t), and the power is formed of c + c_lo.
//  - Each squaring's rounding is doubled by every squaring after it: plain squaring loses up to
//    S * 2^-24 (7.6e-6 at S = 128). So the product is carried as hi + lo (the error of hi * hi
//    is fma(hi, hi, -hi * hi) exactly) through all but the last three squarings, whose rounding
//    is amplified at most 4x. The bound: at most about 12 * 2^-24 (7e-7) relative, whatever S.
// S may also be a value known only at run time but the same for every lane (a packet's
// material): the loop then runs over S's bits with branches that take the same way for every
// light, and costs a few scalar instructions per squaring.
// One step of the power at exponent bit b: squaring (compensated while b > first_plain), then one
// more factor c where S's bit b is set.
#define POW_STEP(b)                                                    \
  if ((b) < top) {                                                     \
    if ((b) > first_plain) {                                           \
      floatN p = h * h;                                                \
      l = fma(h, l + l, fma(h, h, -p));                                \
      h = p;                                                           \
      if ((S >> (b)) & 1) {                                            \
        p = h * c;                                                     \
        l = fma(h, c_lo, fma(l, c, fma(h, c, -p)));                    \
        h = p;                                                         \
      }                                                                \
    } else {                                                           \
      if ((b) == first_plain && top > 2) h = h + l;                    \
      h = h * h;                                                       \
      if ((S >> (b)) & 1) h = h * c;                                   \
    }                                                                  \
  }
inline ALWAYS_INLINE floatN pow_one_minus_int(floatN t, const int S) {
#if POW_MODE != 0
  return pow_one_minus(t, (floatN)((float)S));  // the mode's power for constants too
#endif
  if (S == 0) return (floatN)(1.0f);  // SPEC: 0^0 = 1
  const floatN c = 1.0f - t;
  const floatN c_lo = (1.0f - c) - t;
  const int top = 31 - clz(S);  // the highest set bit
  const int first_plain = min(top - 1, 2);
  floatN h = c, l = c_lo;
  if (IS_CONSTANT(S)) {
    // A compile-time S: written out (S <= 4096, bit 12), so that every test folds away. LLVM
    // did not unroll the loop below for a constant S, and its counter cost a tenth of a frame.
    POW_STEP(11) POW_STEP(10) POW_STEP(9) POW_STEP(8) POW_STEP(7) POW_STEP(6)
    POW_STEP(5) POW_STEP(4) POW_STEP(3) POW_STEP(2) POW_STEP(1) POW_STEP(0)
  } else {
    for (int b = top - 1; b >= 0; --b) {
      POW_STEP(b)
    }
  }
  return h;
}
#undef POW_STEP

// SPEC's attenuation min(1 / (c1 + c2 d + c3 d^2), 1) in a record's scale: coefficients divided
// by 2^e and the bound 1 multiplied by it (`bound` = 2^e; layout.h), which is exact, so the
// result is 2^e f_att. In Horner form so that c3 = 0 with a huge d gives 0, not 0 * inf. A zero
// denominator gives 1 / 0 = inf and then the bound, as SPEC asks.
inline floatN attenuation(floatN d, float c1, float c2, float c3, float bound) {
  return fmin(1.0f / fma(d, fma(d, c3, c2), c1), bound);
}
