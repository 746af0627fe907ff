// output.cl: a packet's pixels written in the frame's output format (layout.h's OUT_): float
// RGBA (store_rgba, packet.cl), half RGBA, or 8-bit RGBA with sRGB-encoded colour. How the image
// is stored, not what is computed: the colour is the same float32 value in every format.

#include "layout.h"
#include "packet.cl"
#include "numerics.cl"  // log2_normal, exp2_neg

// Half RGBA: each channel rounded to the nearest binary16, ties to even (vstore_half_rte), as
// the host's float_to_half does. Values above 65504, the largest finite half, are written as
// 65504 rather than rounded up to infinity (a lit pixel can pass it: intensities are not
// bounded); a NaN stays NaN (the comparison is false), which SPEC's rules never produce.
inline floatN half_clamped(floatN x) { return select(x, (floatN)(65504.0f), x > 65504.0f); }

inline void store_half4(__global ushort* restrict out, int base, int count, floatN r, floatN g, floatN b, floatN a) {
  ushort hr[LANES], hg[LANES], hb[LANES], ha[LANES];
#if LANES == 1
  vstore_half_rte(half_clamped(r), 0, (__private half*)hr);
  vstore_half_rte(half_clamped(g), 0, (__private half*)hg);
  vstore_half_rte(half_clamped(b), 0, (__private half*)hb);
  vstore_half_rte(half_clamped(a), 0, (__private half*)ha);
#else
  CLS_CAT(CLS_CAT(vstore_half, LANES), _rte)(half_clamped(r), 0, (__private half*)hr);
  CLS_CAT(CLS_CAT(vstore_half, LANES), _rte)(half_clamped(g), 0, (__private half*)hg);
  CLS_CAT(CLS_CAT(vstore_half, LANES), _rte)(half_clamped(b), 0, (__private half*)hb);
  CLS_CAT(CLS_CAT(vstore_half, LANES), _rte)(half_clamped(a), 0, (__private half*)ha);
#endif
#if LANES == 16 && defined(__ENDIAN_LITTLE__)
  // A whole packet: each pixel's R, G and B, A halves as two little-endian words, interleaved by
  // two shuffles and written as two 64-byte stores, where the lane loop below makes a store per
  // pixel (docs/PERFORMANCE.md, the output formats' cost).
  if (count == 16) {
    const uint16 rg = convert_uint16(vload16(0, hr)) | (convert_uint16(vload16(0, hg)) << 16);
    const uint16 ba = convert_uint16(vload16(0, hb)) | (convert_uint16(vload16(0, ha)) << 16);
    const uint16 first = (uint16)(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
    __global intN_u* u = (__global intN_u*)(out + 4 * (size_t)base);
    u[0] = as_int16(shuffle2(rg, ba, first));
    u[1] = as_int16(shuffle2(rg, ba, first + 8u));
    return;
  }
#endif
  for (int k = 0; k < count; ++k) vstore4((ushort4)(hr[k], hg[k], hb[k], ha[k]), base + k, out);
}

// 8-bit sRGB, bit for bit what the host's PNG writer (encode_srgb8, image.cpp) writes for the
// same float: lround(255 srgb(x)) with srgb in double, 0 for x <= 0 or NaN, 255 from 1 up.
// The code is float's own curve, v = 255 s + 1/2 truncated, wherever that cannot differ from the
// host's. The curve's error is under 1e-6 of s: log2_normal's about an ulp of |log2 c| <= 8.4,
// divided by 2.4, and exp2_neg's few ulp. That is 2.6e-4 of a code, and a lane whose v lies
// further than 2^-8 of a code (15 times that) from an integer has the host's code; the band is
// wide enough to keep test_output's colours, within 4 ulp of every code boundary, at the host's
// codes with a margin. A channel where some lane lies nearer than 2^-8 (about one in eight)
// takes the exact count; the others skip its table reads, which are most of the exact count's
// cost (docs/PERFORMANCE.md, sRGB8 output).
// The exact count: the number of thresholds table[1..255] at or below x, where table[k] is the
// least float the host's encoder takes to k or more (renderer.cpp finds each by bisection over
// the floats, once). The host's encoder is monotone, so this count is its code for every float,
// NaN (no threshold is at or below it: 0) and infinities included. Float's curve gives a code
// within one of it, and the two thresholds around that code correct it. table[0] is -infinity
// and table[256] +infinity.
inline intN srgb8_code(floatN x, __global const float* restrict table) {
  const floatN c = fmin(fmax(x, 0.0f), 1.0f);
  // Above the linear part c is a normal float: log2_normal and exp2_neg (numerics.cl, within a few
  // ulp each, like the OpenCL bounds of PoCL's log2 and exp2, and several times cheaper).
  const floatN curve = 1.055f * exp2_neg(log2_normal(fmax(c, 0.0031308f)) * (1.0f / 2.4f)) - 0.055f;
  const floatN s = select(curve, 12.92f * c, c <= 0.0031308f);
  // Clamped as a float before the conversion (a float beyond int's range converts to anything),
  // and each index clamped again where it is used, so the table is read inside its 257 floats
  // whatever the arithmetic gives. The integer clamp alone does not satisfy oclgrind 21.10
  // (-cl-opt-disable), which reports reads far outside the table with it, for a cause not known
  // (PoCL's images are right, and where the arithmetic is right both clamps give the same code).
  const floatN v = fmin(fmax(s * 255.0f + 0.5f, 0.0f), 255.0f);
  intN q = TO_INTN(v);
  const floatN frac = v - TO_FLOATN(q);
  if (!ANY((frac < 0x1p-8f) | (frac > 1.0f - 0x1p-8f))) return q;
  int qq[LANES];
  float below[LANES], above[LANES];
  VSTOREI(q, 0, qq);
  for (int k = 0; k < LANES; ++k) {
    const int j = min(max(qq[k], 0), 255);
    qq[k] = j;
    below[k] = table[j];
    above[k] = table[j + 1];
  }
  q = VLOADI(0, qq);
  const floatN lo = VLOADF(0, below), hi = VLOADF(0, above);
  q = select(q, q + 1, (x >= hi) & (q < 255));
  q = select(q, q - 1, x < lo);
  return q;
}

// Alpha is linear (never sRGB), as the host writes it: 0 where it is 0 or NaN, 255 from 1 up,
// else round(a 255). The kernels' alpha is 0 or 1, where this is exact.
inline intN alpha8_code(floatN a) {
  const intN mid = TO_INTN(a * 255.0f + 0.5f);
  return select(select((intN)(0), mid, a > 0.0f), (intN)(255), a >= 1.0f);
}

inline void store_srgb8(__global uchar* restrict out, int base, int count, floatN r, floatN g, floatN b, floatN a,
                        __global const float* restrict table) {
  const intN qr = srgb8_code(r, table), qg = srgb8_code(g, table), qb = srgb8_code(b, table);
  const intN qa = alpha8_code(a);
#if LANES > 1 && defined(__ENDIAN_LITTLE__)
  // Bytes R, G, B, A of each pixel as one little-endian word: a whole packet in one store.
  if (count == LANES) {
    const uintN word = AS_UINTN(qr) | (AS_UINTN(qg) << 8) | (AS_UINTN(qb) << 16) | (AS_UINTN(qa) << 24);
    ((__global intN_u*)(out + 4 * (size_t)base))[0] = AS_INTN(word);
    return;
  }
#endif
  int ir[LANES], ig[LANES], ib[LANES], ia[LANES];
  VSTOREI(qr, 0, ir);
  VSTOREI(qg, 0, ig);
  VSTOREI(qb, 0, ib);
  VSTOREI(qa, 0, ia);
  for (int k = 0; k < count; ++k) vstore4((uchar4)((uchar)ir[k], (uchar)ig[k], (uchar)ib[k], (uchar)ia[k]), base + k, out);
}

// A packet's pixels in `format`: out is the image's first byte.
inline ALWAYS_INLINE void store_pixels(__global uchar* restrict out, int format, __global const float* restrict srgb_table,
                                       int base, int count, floatN r, floatN g, floatN b, floatN a) {
  if (format == OUT_SRGB8)
    store_srgb8(out, base, count, r, g, b, a, srgb_table);
  else if (format == OUT_HALF4)
    store_half4((__global ushort*)out, base, count, r, g, b, a);
  else
    store_rgba((__global float4*)out, base, count, r, g, b, a);
}
