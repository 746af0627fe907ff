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

// log2(1 - t) for t in [0, 1], accurate to a few ulp of the result, vectorized. PoCL's log2
// built-in cost 0.86 ns per pixel-light here, two thirds of a whole light (measured with 64 point
// lights at 1920x1080); this costs one division and a dozen fused multiply-adds.
// With u = 1 - t = m 2^e, m in [1/sqrt2, sqrt2): ln m = 2 atanh(z), z = (m - 1) / (m + 1),
// |z| <= 0.1716, = 2 (z + z^3/3 + ... + z^9/9) with a truncation error below z^10 / 11 = 2e-9
// relative. Where u >= 1/sqrt2 (e = 0, the highlights that matter) z is formed from t itself,
// z = -t / (2 - t): no cancellation in 1 - t, so a highlight near its peak keeps full relative
// accuracy in t, which s then multiplies (pow_one_minus). u = 0 gives -inf.
inline floatN log2_one_minus(floatN t) {
  const floatN u = 1.0f - t;
  const intN near_one = t <= 0.29289322f;  // u >= 1 / sqrt(2)
  // Elsewhere split u into m 2^e by its bits (u is 0 or at least 2^-24: no subnormals).
  const intN bits = CLS_CAT(as_int, LANES_SUFFIX)(u);
  intN e = ((bits >> 23) & 0xff) - 127;
  floatN m = CLS_CAT(as_float, LANES_SUFFIX)((bits & 0x007fffff) | 0x3f800000);  // [1, 2)
  const intN big = m > 1.41421356f;
  m = select(m, 0.5f * m, big);
  e = select(e, e + 1, big);
  const floatN num = select(m - 1.0f, -t, near_one);
  const floatN den = select(m + 1.0f, 2.0f - t, near_one);
  e = select(e, (intN)(0), near_one);
  const floatN z = num / den, z2 = z * z;
  const floatN p = z2 * fma(z2, fma(z2, fma(z2, 2.0f / 9.0f, 2.0f / 7.0f), 2.0f / 5.0f), 2.0f / 3.0f);
  const floatN ln_m = fma(z, p, 2.0f * z);
  const floatN l = fma(ln_m, M_LOG2E_F, TO_FLOATN(e));
  return select(l, (floatN)(-INFINITY), u == 0.0f);
}

// (1 - t)^s for t in [0, 1], s >= 0, as exp2(s log2(1 - t)). Phong's and Blinn-Phong's
// max(cos, 0)^s near the highlight has cos close to 1, where cos itself cannot be stored well:
// float's spacing near 1 is 6e-8, and that absolute error becomes a relative error of s * 6e-8
// in cos^s (6% at s = 1e6). So callers pass t = 1 - cos computed without cancellation
// (t = |R - V|^2 / 2 for unit R, V), and log2_one_minus never forms 1 - t where it matters. The
// result's error then grows like |log2 of it|, not like s. SPEC: 0^0 = 1, 0^s = 0 for s > 0.
inline floatN pow_one_minus(floatN t, floatN s) {
  return select(exp2(s * log2_one_minus(t)), (floatN)(1.0f), s == 0.0f);
}

// SPEC's attenuation min(1 / (c1 + c2 d + c3 d^2), 1), in Horner form so that c3 = 0 with a huge
// d gives 0, not 0 * inf. A zero denominator gives 1 / 0 = inf and then 1, as SPEC asks.
inline floatN attenuation(floatN d, float c1, float c2, float c3) {
  return fmin(1.0f / fma(d, fma(d, c3, c2), c1), 1.0f);
}
