// brdf.cl: SPEC s.1's specular terms S for one light, given unit n, L, V (and H = (L + V) / |L + V|
// where used). Each returns S before the "zero where n.L <= 0" rule, which the caller applies.

#include "layout.h"  // the model ids, SPEC_
#include "packet.cl"
#include "numerics.cl"

// 1 - a.b for unit a, b, as |a - b|^2 / 2: no cancellation where a.b is close to 1, which is
// where a highlight's x^s is decided (see pow_one_minus). Clamped to [0, 1]: a.b <= 0 gives 1.
inline floatN one_minus_cos(vec3N a, vec3N b) {
  const vec3N d = v3_sub(a, b);
  return fmin(0.5f * v3_dot(d, d), 1.0f);
}

// Cook-Torrance with Beckmann D, Schlick F and the V-cavity G, S = D F G / (4 n.V); RGB because
// F is. inv_m2 = 1 / m^2 and norm = 1 / (pi m^2) come from the host in double.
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
