// gbuffer.cl: the G-buffer's input layouts besides float planes (kernel_config.cpp sets the
// switches from KernelConfig::layout; clshade/kernel_config.hpp, GBufferLayout, says what the host
// passes). How the surface is stored, not what is computed: every layout gives the kernels the
// same P, N and uvs.
//  - OCT_NORMALS: normals in two channels, octahedral encoding. The nx and ny planes hold the
//    pair (u, v) in [-1, 1]^2; nz is not read. There is no zero normal in this encoding:
//    background is a non-finite position or a non-finite pair (SPEC s.1's rule on P and N).
//  - INTERLEAVED_HALF (GSTRIDE 4, with HALF_GBUFFER): three half RGBA render targets, the
//    position (x, y, z; a unused), the normal (x, y, z, or the octahedral pair in x, y) and the
//    uvs (u0, v0, u1, v1). The host passes each target for each of its planes; CHANNELS_OF
//    points each plane at its channel.

#include "packet.cl"

#ifndef OCT_NORMALS
#define OCT_NORMALS 0
#endif

#if GSTRIDE == 4
#define CHANNELS_OF(b, c) \
  do {                    \
    b += 1;               \
    c += 2;               \
  } while (0)
#else
#define CHANNELS_OF(b, c) ((void)0)
#endif

// The octahedral decoding: (u, v, 1 - |u| - |v|) on the octahedron's upper half, folded back
// across its edges where that z is negative (the lower half: x moves toward the edge by -z,
// away from it in sign). Not normalised (the kernels normalise N). Exact in float up to the
// final additions; a non-finite pair gives a non-finite normal (background).
inline vec3N octahedral_decode(floatN u, floatN v) {
  const floatN z = 1.0f - fabs(u) - fabs(v);
  const floatN t = fmax(-z, 0.0f);
  return v3(u + select(t, -t, u >= 0.0f), v + select(t, -t, v >= 0.0f), z);
}

// --- Position from depth (POSITION_FROM) -------------------------------------------------------
// 0: position planes. 1: the px plane holds SPEC s.5's depth Z (distance from the eye along the
// camera's forward axis) and P = E + Z r, r the ray through the pixel's centre scaled to r.f = 1.
// 2: the px plane holds the depth buffer's value d, and P is the inverse view-projection matrix M
// applied to (ndc_x, ndc_y, d, 1), divided by its w, with ndc_x = 2 (x + 0.5) / W - 1 and
// ndc_y = 1 - 2 (y + 0.5) / H (row 0 the top). Either way py and pz are not read.
// The host passes `recon_hi` and `recon_lo` (float16, renderer.cpp): for 1, the ray as
// r = C + x A + y B in recon_hi.s012, .s456, .s89a (C holding the pixel centre's half step and
// the slice's first row); for 2, M row by row as float pairs hi + lo of its doubles.
#ifndef POSITION_FROM
#define POSITION_FROM 0
#endif

// SPEC s.5's background depth: not finite, or at least 1e10 (Blender's sky). For the depth
// buffer's d: not finite (the position's own finiteness test catches a w of 0).
#if POSITION_FROM == 1
#define DEPTH_BACKGROUND(T, z) ((FINITE_T(T, z) == 0) | ((z) >= 1e10f))
#else
#define DEPTH_BACKGROUND(T, z) (FINITE_T(T, z) == 0)
#endif
#define FINITE_T(T, x) ((CLS_CAT(as_int, T##_SUFFIX)(x) & 0x7f800000) != 0x7f800000)
#define floatN_SUFFIX LANES_SUFFIX
#define float_SUFFIX

// Knuth's TwoSum and the exact product by FMA: s + e = a + b, p + e = a b, exactly.
#define TWO_SUM(T, a, b, s, e)          \
  do {                                  \
    s = (a) + (b);                      \
    const T bb_ = s - (a);              \
    e = ((a) - (s - bb_)) + ((b) - bb_); \
  } while (0)

// Row `r` of M (hi + lo) times (x, y, z, 1), each coordinate itself a pair v + v_lo (the depth's
// lo is 0), as a pair: the products exact (fma), summed by TwoSum, the small parts added last.
// Accurate to about u of the largest term's error-free sum: where w = 1 / z_view nearly cancels
// (far from the camera, M's last row against a depth near 1), the float sum alone would lose a
// thousand times that.
#define ROW_PAIR(T, hi, lo, r, vx, vxl, vy, vyl, vz, out, out_lo)                                             \
  do {                                                                                                   \
    const T p0_ = (T)(hi[4 * r]) * (vx), p1_ = (T)(hi[4 * r + 1]) * (vy), p2_ = (T)(hi[4 * r + 2]) * (vz);   \
    T e_ = fma((T)(hi[4 * r]), (vx), -p0_) + fma((T)(hi[4 * r + 1]), (vy), -p1_) +                          \
           fma((T)(hi[4 * r + 2]), (vz), -p2_);                                                           \
    e_ += (T)(hi[4 * r]) * (vxl) + (T)(hi[4 * r + 1]) * (vyl);                                             \
    e_ += (T)(lo[4 * r]) * (vx) + (T)(lo[4 * r + 1]) * (vy) + (T)(lo[4 * r + 2]) * (vz) + (T)(lo[4 * r + 3]); \
    T s_, t_, f_;                                                                                        \
    TWO_SUM(T, p0_, p1_, s_, f_);                                                                        \
    e_ += f_;                                                                                            \
    TWO_SUM(T, s_, p2_, t_, f_);                                                                         \
    e_ += f_;                                                                                            \
    TWO_SUM(T, t_, (T)(hi[4 * r + 3]), s_, f_);                                                          \
    out = s_;                                                                                            \
    out_lo = e_ + f_;                                                                                    \
  } while (0)

// (a + a_lo) / (b + b_lo) to about u: a quotient and one correction by its exact remainder.
#define PAIR_DIVIDE(T, a, al, b, bl, q)                       \
  do {                                                        \
    q = (a) / (b);                                            \
    const T rem_ = fma(-q, (b), (a)) + ((al) - q * (bl));    \
    q = q + rem_ / (b);                                       \
  } while (0)

// 2 (k + 0.5) / size - 1 = (2 k + 1 - size) / size as a pair: the numerator is an exact
// integer in float below 2^24, the quotient's error recovered from its exact remainder.
#define NDC_PAIR(T, k, size, v, v_lo)                 \
  do {                                                \
    const T num_ = 2.0f * (k) + (1.0f - (size));      \
    v = num_ / (size);                                \
    v_lo = fma(-v, (size), num_) / (size);            \
  } while (0)

// P from a depth value z at pixel (x, y) (floats holding integers): the same operations for a
// packet (T = floatN, shade.cl) and a pixel (T = float, cull.cl), so that the culling boxes hold
// exactly the positions shaded. E is eye_hi + eye_lo.
#if POSITION_FROM == 1
#define DEPTH_POSITION(T, ZD, XP, YP, WD, HD, hi, lo, EH, EL, PX, PY, PZ)               \
  do {                                                                                     \
    const T rx_ = fma((YP), (T)(hi[8]), fma((XP), (T)(hi[4]), (T)(hi[0])));                  \
    const T ry_ = fma((YP), (T)(hi[9]), fma((XP), (T)(hi[5]), (T)(hi[1])));                  \
    const T rz_ = fma((YP), (T)(hi[10]), fma((XP), (T)(hi[6]), (T)(hi[2])));                 \
    PX = (T)(EH.x) + ((T)(EL.x) + (ZD) * rx_);                                      \
    PY = (T)(EH.y) + ((T)(EL.y) + (ZD) * ry_);                                      \
    PZ = (T)(EH.z) + ((T)(EL.z) + (ZD) * rz_);                                      \
  } while (0)
#elif POSITION_FROM == 2
#define DEPTH_POSITION(T, ZD, XP, YP, WD, HD, hi, lo, EH, EL, PX, PY, PZ)               \
  do {                                                                                     \
    T nx_, nxl_, ny_, nyl_;                                                                \
    NDC_PAIR(T, XP, (T)(WD), nx_, nxl_);                                                     \
    NDC_PAIR(T, YP, (T)(HD), ny_, nyl_);                                                     \
    ny_ = -ny_; /* 1 - 2 (y + 0.5) / H: the row's NDC negated */                           \
    nyl_ = -nyl_;                                                                          \
    T X_, Xl_, Y_, Yl_, Z_, Zl_, Wh_, Wl_;                                                 \
    ROW_PAIR(T, hi, lo, 0, nx_, nxl_, ny_, nyl_, (ZD), X_, Xl_);                            \
    ROW_PAIR(T, hi, lo, 1, nx_, nxl_, ny_, nyl_, (ZD), Y_, Yl_);                            \
    ROW_PAIR(T, hi, lo, 2, nx_, nxl_, ny_, nyl_, (ZD), Z_, Zl_);                            \
    ROW_PAIR(T, hi, lo, 3, nx_, nxl_, ny_, nyl_, (ZD), Wh_, Wl_);                           \
    PAIR_DIVIDE(T, X_, Xl_, Wh_, Wl_, PX);                                                 \
    PAIR_DIVIDE(T, Y_, Yl_, Wh_, Wl_, PY);                                                 \
    PAIR_DIVIDE(T, Z_, Zl_, Wh_, Wl_, PZ);                                                 \
  } while (0)
#endif

#if POSITION_FROM != 0
// The packet's pixel coordinates (as floats) from its first pixel's index in the slice: lanes
// past the row's end wrap to the next row (a packet spans at most two rows where the width is at
// least LANES; narrower frames go lane by lane).
inline void packet_pixels(int base, int width, int row0, floatN* x, floatN* y) {
  const int y0 = base / width, x0 = base - y0 * width;
#if LANES > 1
  if (width >= LANES) {
    const intN xs = (intN)(x0) + LANE_IDS;
    const intN wrap = xs >= width;
    *x = TO_FLOATN(select(xs, xs - width, wrap));
    *y = TO_FLOATN(select((intN)(y0 + row0), (intN)(y0 + row0 + 1), wrap));
    return;
  }
#endif
  float xa[LANES], ya[LANES];
  for (int k = 0; k < LANES; ++k) {
    const int i = base + k;
    xa[k] = (float)(i % width);
    ya[k] = (float)(i / width + row0);
  }
  *x = VLOADF(0, xa);
  *y = VLOADF(0, ya);
}
#endif
