// texture.cl: SPEC s.3 texture sampling from a buffer of float4 texels (PoCL emulates image
// sampling in software on CPUs; a gather from a buffer is simpler and as fast). All textures of a
// scene live in one buffer; texture k is described by tex_info[k] = (width, height, offset of
// its first texel, flags). Texels are linear RGBA, row 0 the image's top row, already decoded.
// Which filters and wrap modes are compiled in is decided by the host (HAS_LINEAR, ...).

#include "layout.h"  // the texture records' flags, TEX_
#include "packet.cl"

#ifndef HAS_LINEAR
#define HAS_LINEAR 1
#endif
#ifndef HAS_CLAMP
#define HAS_CLAMP 1
#endif
#ifndef HAS_MIRROR
#define HAS_MIRROR 1
#endif

// The coordinate wrapped into [0, 1], in float32 exactly as SPEC s.3 writes it, so that the
// reference (which does the same in float32) picks the same nearest texel at texel edges.
inline floatN wrap_coordinate(floatN u, intN wrap) {
  floatN x = u - FLOORN(u);  // repeat
#if HAS_CLAMP
  x = select(x, fmin(fmax(u, 0.0f), 1.0f), wrap == TEX_CLAMP);
#endif
#if HAS_MIRROR
  const floatN w = u - 2.0f * FLOORN(u / 2.0f);
  x = select(x, select(2.0f - w, w, w < 1.0f), wrap == TEX_MIRROR);
#endif
  return x;
}

// The rounding error of wrap_coordinate: x + wrap_error(u, wrap) is the wrapped coordinate
// exactly (x = wrap_coordinate(u, wrap)). u - floor(u) rounds for negative u (-0.26 + 1), and so does mirror's u - 2 floor(u/2):
// up to 6e-8, which bilinear filtering multiplies by the texture's size (7.6e-6 of a weight on a
// 128-texel texture, 2.4e-4 on 4096). The nearest filter does not want it: SPEC fixes its float32
// arithmetic. Each error is that of one addition, u + k with k = -floor(u) or -2 floor(u / 2),
// recovered exactly by Knuth's TwoSum.
inline floatN two_sum_error(floatN a, floatN b, floatN s) {
  const floatN bb = s - a;
  return (a - (s - bb)) + (b - bb);
}
inline floatN wrap_error(floatN u, intN wrap) {
  floatN lo = two_sum_error(u, -FLOORN(u), u - FLOORN(u));  // repeat
#if HAS_CLAMP
  lo = select(lo, (floatN)(0.0f), wrap == TEX_CLAMP);  // clamping is exact
#endif
#if HAS_MIRROR
  const floatN k = -2.0f * FLOORN(u / 2.0f);
  const floatN w = u + k;
  const floatN w_lo = two_sum_error(u, k, w);
  lo = select(lo, select(-w_lo, w_lo, w < 1.0f), wrap == TEX_MIRROR);  // 2 - w is exact for w in [1, 2]
#endif
  return lo;
}

// A texel index one step outside [0, size - 1] (bilinear's neighbours of a wrapped coordinate
// reach -1 and size) wrapped again by the mode: repeat goes round, clamp stays at the edge,
// mirror (period 2 size, the second copy reversed) reflects -1 to 0 and size to size - 1.
inline intN wrap_index(intN i, intN size, intN wrap) {
  intN repeat = select(select(i, i - size, i >= size), i + size, i < 0);
  intN edge = clamp(i, 0, size - 1);
  return select(repeat, edge, wrap != TEX_REPEAT);
}

// Bilinear's t = (x + x_lo) W - 0.5 (x_lo from wrap_error): returns floor(t) and sets *f to
// t - floor(t), the weight. Rounding x W costs up to W * 6e-8 of the weight as well; the
// product's exact error fma(x, W, -fl(x W)) is added back with x_lo W, and p - 0.5 is exact for
// p in [0.5, 2^23], so the weight is as accurate as float allows. The small terms can carry t
// across an integer: the fix-ups.
inline intN bilinear_base(floatN x, floatN x_lo, floatN size, floatN* f) {
  const floatN p = x * size;
  const floatN e = fma(x, size, -p) + x_lo * size;
  const floatN th = p - 0.5f;
  floatN b = FLOORN(th);
  floatN w = (th - b) + e;
  const intN under = w < 0.0f, over = w >= 1.0f;
  b = select(select(b, b - 1.0f, under), b + 1.0f, over);
  w = select(select(w, w + 1.0f, under), w - 1.0f, over);
  *f = w;
  return TO_INTN(b);
}

// The texels at indices e (one per lane, into `texels`) as three packets R, G, B. With 16 lanes
// the float4 texels are loaded straight into four float16 registers, lane q of register j
// holding texel 4q + j, and transposed in registers by two rounds of shuffles (unpack of
// floats, then of float pairs): no lane loop storing each channel to a private array and
// reading the packets back (that loop's stores and loads per lane would be most of a frame
// without lights). The values are the texels' own, moved, not computed.
// -DNO_SHUFFLE_TRANSPOSE=1 takes the lane loop at 16 lanes too: oclgrind 21.10's
// --uninitialized check crashes on the register transpose (docs/ROBUSTNESS-CHECKS.md); the same
// texels are read either way.
inline ALWAYS_INLINE vec3N gather_texels(__global const float4* restrict texels, intN e) {
#if LANES == 16 && !(defined(NO_SHUFFLE_TRANSPOSE) && NO_SHUFFLE_TRANSPOSE)
  int k[16];
  VSTOREI(e, 0, k);
  float16 z0 = (float16)(texels[k[0]], texels[k[4]], texels[k[8]], texels[k[12]]);
  float16 z1 = (float16)(texels[k[1]], texels[k[5]], texels[k[9]], texels[k[13]]);
  float16 z2 = (float16)(texels[k[2]], texels[k[6]], texels[k[10]], texels[k[14]]);
  float16 z3 = (float16)(texels[k[3]], texels[k[7]], texels[k[11]], texels[k[15]]);
  KEEP(z0); KEEP(z1); KEEP(z2); KEEP(z3);
  // Within each 128-bit quarter q: t0 = r(4q) r(4q+1) g(4q) g(4q+1), t1 = b(4q) b(4q+1) a a,
  // t2 and t3 the same for texels 4q+2 and 4q+3.
  const uint16 lo = (uint16)(0, 16, 1, 17, 4, 20, 5, 21, 8, 24, 9, 25, 12, 28, 13, 29);
  const uint16 hi = lo + 2u;
  float16 t0 = shuffle2(z0, z1, lo), t1 = shuffle2(z0, z1, hi);
  float16 t2 = shuffle2(z2, z3, lo), t3 = shuffle2(z2, z3, hi);
  KEEP(t0); KEEP(t1); KEEP(t2); KEEP(t3);
  const uint16 pair_lo = (uint16)(0, 1, 16, 17, 4, 5, 20, 21, 8, 9, 24, 25, 12, 13, 28, 29);
  const uint16 pair_hi = pair_lo + 2u;
  return v3(shuffle2(t0, t2, pair_lo), shuffle2(t0, t2, pair_hi), shuffle2(t1, t3, pair_lo));
#else
  int k[LANES];
  float cr[LANES], cg[LANES], cb[LANES];
  VSTOREI(e, 0, k);
  for (int j = 0; j < LANES; ++j) {
    const float4 c = texels[k[j]];
    cr[j] = c.x;
    cg[j] = c.y;
    cb[j] = c.z;
  }
  return v3(VLOADF(0, cr), VLOADF(0, cg), VLOADF(0, cb));
#endif
}

// One texture per lane (`tex` < 0: that lane has none and gets 1). Returns linear RGB.
// Packets whose lanes all sample one texture (most of an image) read its description once and
// branch on its filter; mixed packets gather the descriptions lane by lane.
// The textures' records (width, height, texel offset, flags) of a packet's lanes: one load where
// every lane names the same texture (most packets), else one per lane (a lane without a texture,
// -1, reads record 0, which its caller masks). `none`: every lane names no texture.
typedef struct {
  intN W, H, flags, offset;
  bool none;
} TexRecord;

inline ALWAYS_INLINE TexRecord texture_record(intN tex, __global const int4* restrict tex_info) {
  int id[LANES];
  VSTOREI(tex, 0, id);
  TexRecord r;
  r.none = false;
  if (ALL(tex == id[0])) {
    r.none = id[0] < 0;
    const int4 t = tex_info[max(id[0], 0)];
    r.W = (intN)(t.x);
    r.H = (intN)(t.y);
    r.flags = (intN)(t.w);
    r.offset = (intN)(t.z);
  } else {
    int w[LANES], h[LANES], off[LANES], fl[LANES];
    for (int k = 0; k < LANES; ++k) {
      const int4 t = tex_info[max(id[k], 0)];
      w[k] = t.x;
      h[k] = t.y;
      off[k] = t.z;
      fl[k] = t.w;
    }
    r.W = VLOADI(0, w);
    r.H = VLOADI(0, h);
    r.flags = VLOADI(0, fl);
    r.offset = VLOADI(0, off);
  }
  return r;
}

// The coordinates are read from their planes here, after the test for a packet without the
// texture: most pixels of a scene sample one texture, and their second slot's two planes are
// then never read.
inline ALWAYS_INLINE vec3N sample_texture(intN tex, __global const gplane* restrict u_plane,
                                          __global const gplane* restrict v_plane, int packet, int n_pixels,
                                          __global const int4* restrict tex_info,
                                          __global const float4* restrict texels) {
  const TexRecord r = texture_record(tex, tex_info);
  if (r.none) return v3s(1.0f, 1.0f, 1.0f);
  const intN W = r.W, H = r.H, flags = r.flags, offset = r.offset;
  floatN u = load_plane(u_plane, packet, n_pixels), v = load_plane(v_plane, packet, n_pixels);
  const intN wrap = (flags >> TEX_WRAP_SHIFT) & TEX_WRAP_MASK;
  const intN flip = (flags & TEX_FLIP_Y) != 0;
  const floatN Wf = TO_FLOATN(W), Hf = TO_FLOATN(H);

  // SPEC: non-finite texture coordinates sample as if they were 0.
  u = select(u, (floatN)(0.0f), FINITE(u) == 0);
  v = select(v, (floatN)(0.0f), FINITE(v) == 0);
  const floatN x = wrap_coordinate(u, wrap);
  const floatN y = wrap_coordinate(v, wrap);

  // Nearest: i = min(floor(x W), W - 1). Bilinear: texel centres at half-integers.
  // The max(., 0) is not in SPEC's formula, which assumes x >= 0: mirror's u - 2 floor(u / 2)
  // is u itself for negative u of magnitude below 2^-148 (u / 2 rounds to -0), and the texel
  // there is texel 0. The reference does the same.
  intN i0 = TO_INTN(fmax(fmin(FLOORN(x * Wf), Wf - 1.0f), 0.0f));
  intN j0 = TO_INTN(fmax(fmin(FLOORN(y * Hf), Hf - 1.0f), 0.0f));
  intN i1 = i0, j1 = j0;
  floatN fx = 0.0f, fy = 0.0f;
  bool any_linear = false;
#if HAS_LINEAR
  const intN linear = (flags & TEX_LINEAR) != 0;
  any_linear = ANY(linear);
  if (any_linear) {
    floatN fx_lin, fy_lin;
    const intN li = bilinear_base(x, wrap_error(u, wrap), Wf, &fx_lin);
    const intN lj = bilinear_base(y, wrap_error(v, wrap), Hf, &fy_lin);
    i0 = select(i0, wrap_index(li, W, wrap), linear);
    i1 = select(i1, wrap_index(li + 1, W, wrap), linear);
    j0 = select(j0, wrap_index(lj, H, wrap), linear);
    j1 = select(j1, wrap_index(lj + 1, H, wrap), linear);
    fx = select(fx, fx_lin, linear);
    fy = select(fy, fy_lin, linear);
  }
#endif
  // flip_y: v = 0 is the image's bottom row.
  // Lanes without a texture read texel 0 of the buffer (there is one: this packet has a
  // texture) and are given 1 at the end.
  const intN none = tex < 0;
  const intN base = offset;
  const intN r0 = select(j0, H - 1 - j0, flip);
  vec3N c = gather_texels(texels, select(base + r0 * W + i0, (intN)(0), none));
#if HAS_LINEAR
  if (any_linear) {
    // Nearest lanes of a mixed packet have i1 = i0, j1 = j0 and weights 0: mix(c, c, 0) = c.
    const intN r1 = select(j1, H - 1 - j1, flip);
    const vec3N c01 = gather_texels(texels, select(base + r0 * W + i1, (intN)(0), none));
    const vec3N c10 = gather_texels(texels, select(base + r1 * W + i0, (intN)(0), none));
    const vec3N c11 = gather_texels(texels, select(base + r1 * W + i1, (intN)(0), none));
    const vec3N top = v3(mix(c.x, c01.x, fx), mix(c.y, c01.y, fx), mix(c.z, c01.z, fx));
    const vec3N bottom = v3(mix(c10.x, c11.x, fx), mix(c10.y, c11.y, fx), mix(c10.z, c11.z, fx));
    c = v3(mix(top.x, bottom.x, fy), mix(top.y, bottom.y, fy), mix(top.z, bottom.z, fy));
  }
#endif
  return v3_select(c, v3s(1.0f, 1.0f, 1.0f), none);
}
