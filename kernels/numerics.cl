// numerics.cl: the few places where float32 needs care to stay finite and close to the double
// reference over SPEC s.2's extreme inputs. Each function says what it guards against.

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

// The direction and length of d, fast: rsqrt of the squared length. Packets where some lane's
// squared length leaves the range where that is accurate (below 2^-100 or above 2^100, i.e.
// lengths outside about [1e-15, 1e15]) take normalize_scaled; a zero d gives `fallback`.
inline vec3N direction_to(vec3N d, vec3N fallback, floatN* length) {
  const floatN d2 = v3_dot(d, d);
  if (ANY((d2 < 0x1p-100f) | (d2 > 0x1p100f))) return normalize_scaled(d, fallback, length);
  const floatN inv = rsqrt(d2);
  *length = d2 * inv;
  return v3_scale(d, inv);
}

// (1 - t)^s for t in [0, 1], s >= 0, as exp2(s log2(1 - t)). Phong's and Blinn-Phong's
// max(cos, 0)^s near the highlight has cos close to 1, where cos itself cannot be stored well:
// float's spacing near 1 is 6e-8, and that absolute error becomes a relative error of s * 6e-8
// in cos^s (6% at s = 1e6). So callers pass t = 1 - cos computed without cancellation
// (t = |R - V|^2 / 2 for unit R, V), and here the rounding error of u = fl(1 - t) is put back:
// err = (1 - u) - t is exact (Fast2Sum; 1 - u is exact by Sterbenz's lemma for u in [0.5, 1]),
// log2(1 - t) = log2(u + err) ~ log2(u) + err / u, and err / u ~ err (2 - u) to a relative
// (1 - u)^2, which only matters where (1 - t)^s is already negligible. The result's error then
// grows like |log2 of it|, not like s. SPEC: 0^0 = 1, 0^s = 0 for s > 0.
inline floatN pow_one_minus(floatN t, floatN s) {
  const floatN u = 1.0f - t;
  const floatN err = (1.0f - u) - t;
  const floatN l = log2(u) + (err * (2.0f - u)) * M_LOG2E_F;
  return select(exp2(s * l), (floatN)(1.0f), s == 0.0f);
}

// SPEC's attenuation min(1 / (c1 + c2 d + c3 d^2), 1), in Horner form so that c3 = 0 with a huge
// d gives 0, not 0 * inf. A zero denominator gives 1 / 0 = inf and then 1, as SPEC asks.
inline floatN attenuation(floatN d, float c1, float c2, float c3) {
  return fmin(1.0f / fma(d, fma(d, c3, c2), c1), 1.0f);
}
