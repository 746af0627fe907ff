// brdf.cl: SPEC s.1's specular terms S for one light. Phong and Blinn-Phong take the way to the
// light unnormalised, D = d L (shade.cl's Toward), and form S free of its scale; Cook-Torrance
// takes unit n, L, V and H = (L + V) / |L + V|. Each returns S before the "zero where n.L <= 0"
// rule, which the caller applies.

#include "layout.h"  // the model ids, SPEC_
#include "packet.cl"
#include "numerics.cl"

// 1 - a.b for unit a, b, as |a - b|^2 / 2: no cancellation where a.b is close to 1, which is
// where a highlight's x^s is decided (see pow_one_minus). Clamped to [0, 1]: a.b <= 0 gives 1.
inline floatN one_minus_cos(vec3N a, vec3N b) {
  const vec3N d = v3_sub(a, b);
  return fmin(0.5f * v3_dot(d, d), 1.0f);
}

// (1 - t)^s: a compile-time constant S (S >= 0), or the material's s at run time (S < 0).
// A shininess read at run time that is an integer (s_int >= 0) takes the same repeated squaring,
// its loop over the exponent's bits branching the same way for every lane and every light.
inline ALWAYS_INLINE floatN specular_power(floatN t, floatN s, int s_int, const int S) {
  if (S >= 0) return pow_one_minus_int(t, S);
  return s_int >= 0 ? pow_one_minus_int(t, s_int) : pow_one_minus(t, s);
}

// Phong (Phong 1975, "Illumination for computer generated pictures"): S = max(R.V, 0)^s with
// R = 2 (n.L) n - L, L mirrored about n. D is the way to the light, d its length and inv = 1 / d;
// R_V = 2 (n.V) n - V is V mirrored about n, the same for every light of a pixel.
//  - t = 1 - R.V = |R - V|^2 / 2 (as one_minus_cos): no cancellation near the highlight, where
//    R.V is close to 1 and x^s is decided (pow_one_minus).
//  - Mirroring about n keeps lengths, so |R - V| = |L - R_V| = |D - d R_V| / d: no per-light
//    reflection and no unit L, and the division 1 / d runs beside the dot product.
//  - t is clamped to 1: R.V <= 0 gives max(R.V, 0) = 0, and 0^s (0^0 = 1, SPEC).
inline ALWAYS_INLINE floatN phong_specular(vec3N D, floatN d, floatN inv, vec3N R_V, floatN s, int s_int,
                                           const int S) {
  const vec3N Y = v3_fma(R_V, -d, D);
  const floatN t = fmin(v3_dot(Y, Y) * (0.5f * inv * inv), 1.0f);
  return specular_power(t, s, s_int, S);
}

// Blinn-Phong (Blinn 1977, "Models of light reflection for computer synthesized pictures"):
// S = max(n.H, 0)^s with H = (L + V) / |L + V|. D is the way to the light, d its length and
// nD = n.D; V, nV = n.V and the shininess (s, s_int, S as specular_power's) are the pixel's.
//  - max(n.H, 0)^s = (c^2)^(s/2) with c = n.W / |W|, W = L + V: no square root.
//  - 1 - c^2 = |W_t|^2 / |W|^2, W_t = W - n (n.W) the part of W across n, is formed without
//    cancellation where the highlight peaks, so the power takes it in "one minus" form
//    (pow_one_minus_int, pow_one_minus). An odd integer s takes one more factor c.
//  - All of it is free of W's scale, so W is taken as d (L + V) = D + d V.
//  - 1 / |W|^2 is ready long before |W_t|^2: a multiply at the end of the chain, not a division
//    (one more rounding, 2^-24 of u2).
//  - SPEC: max(n.H, 0)^s is 0 where n.H <= 0, except 0^0 = 1; L + V = 0 has no halfway vector
//    (n.W = 0 there too), and S is 0 there.
inline ALWAYS_INLINE floatN blinn_phong_specular(vec3N D, floatN d, floatN nD, vec3N n, vec3N V, floatN nV,
                                                 floatN s, int s_int, const int S) {
  const vec3N Hv = v3_fma(V, d, D);
  const floatN h2 = v3_dot(Hv, Hv);
  const floatN nW = fma(nV, d, nD);
  const vec3N Wt = v3_fma(n, -nW, Hv);
  const floatN inv_h2 = 1.0f / h2;
  const floatN u2 = fmin(v3_dot(Wt, Wt) * inv_h2, 1.0f);
  floatN p;
  const int si = S >= 0 ? S : s_int;
  if (si >= 0) {
    p = pow_one_minus_int(u2, si >> 1);
    // The odd factor as n.W / |W|, accurate where c is small (sqrt(1 - u2) is not).
    if (si & 1) p = p * (nW * rsqrt_fast(fmax(h2, 0x1p-126f)));
  } else {
    // Where c is small, fl(1 - u2) knows c^2 only to 6e-8 (c to 2.4e-4: c < 1.7e-4 gave 0), and
    // a shininess below 2 turns that into an error of its own size ((c^2)^(s/2), s = 1e-39: 0
    // against 1). There c^2 is taken directly, nW^2 / |W|^2, as accurate as nW (about 1e-7 of
    // |W|); clamped to the least normal (log2_of_either's domain): a c below 1e-19, where
    // float's inputs cannot tell c from 0 in any case.
    const floatN c2 = fmax(nW * nW * inv_h2, 0x1p-126f);
    p = pow_of_either(u2, c2, 0.5f * s);
  }
  const intN zero_power = si == 0 || (si < 0 && s == 0.0f) ? (intN)(-1) : (intN)(0);
  return select((floatN)(0.0f), p, (h2 > 0.0f) & ((nW > 0.0f) | zero_power));
}

// Cook-Torrance (Cook and Torrance 1982, "A reflectance model for computer graphics") with
// Beckmann D, Schlick F and the V-cavity G, S = D F G / (4 n.V); RGB because F is.
// inv_m2 = 1 / m^2 and norm = 1 / (pi m^2) come from the host in double.
//  - c = n.H is taken as 1 - |n - H|^2 / 2 and 1 - c^2 as t (2 - t): the Beckmann exponent
//    -tan^2 / m^2 is then accurate near the peak for small roughness.
//  - D = exp(-tan^2 / m^2) / (pi m^2 c^4) is written with 1 / c^2; where c < 1e-8 the exponential
//    is 0 in float for any roughness below 1e7 while 1 / c^4 would overflow, so D = 0 there.
//  - G / (4 n.V) = min(1 / (4 n.V), c min(1, n.L / n.V) / (2 V.H)), so a grazing eye (n.V -> 0)
//    divides nothing by zero.
//  - V.H comes in as |L + V| / 2 (equal for unit L, V), not as a dot product: where L and V
//    nearly oppose, V.H is small and G divides by it, and the dot product's error would be
//    6e-8 / |L + V| of H's direction over V.H (3e-5 relative at |L + V| = 0.06, measured),
//    while the length of L + V keeps its relative accuracy.
inline vec3N cook_torrance(vec3N n, vec3N H, floatN VH, intN h_valid, floatN nL, floatN nV, floatN rcp_nV,
                           floatN inv_m2, floatN norm, vec3N f0) {
  const floatN t = one_minus_cos(n, H);
  const floatN c = 1.0f - t;
  const floatN inv_c2 = 1.0f / (c * c);
  const floatN tan2 = t * (2.0f - t) * inv_c2;
  const floatN D = exp(-tan2 * inv_m2) * norm * (inv_c2 * inv_c2);
  const floatN a = 1.0f - VH, a2 = a * a;
  const floatN schlick = a * a2 * a2;  // (1 - V.H)^5
  const floatN G_4nV = fmin(0.25f * rcp_nV, 0.5f * c * fmin(1.0f, nL * rcp_nV) / VH);
  const intN valid = h_valid & (c > 1e-8f) & (nV > 0.0f);
  const floatN k = select((floatN)(0.0f), D * G_4nV, valid);
  // F = f0 + (1 - f0) (1 - V.H)^5
  return v3(k * fma(1.0f - f0.x, schlick, f0.x), k * fma(1.0f - f0.y, schlick, f0.y),
            k * fma(1.0f - f0.z, schlick, f0.z));
}
