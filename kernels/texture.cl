// texture.cl: SPEC s.3 texture sampling from a buffer of float4 texels (PoCL emulates image
// sampling in software on CPUs; a gather from a buffer is simpler and as fast). All textures of a
// scene live in one buffer; texture k is described by tex_info[k] = (width, height, offset of
// its first texel, flags). Texels are linear RGBA, row 0 the image's top row, already decoded.
// Which filters and wrap modes are compiled in is decided by the host (HAS_LINEAR, ...).

#define TEX_LINEAR 1
#define TEX_WRAP_SHIFT 1
#define TEX_WRAP_MASK 3
#define TEX_REPEAT 0
#define TEX_CLAMP 1
#define TEX_MIRROR 2
#define TEX_FLIP_Y 8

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
  floatN x = u - floor(u);  // repeat
#if HAS_CLAMP
  x = select(x, fmin(fmax(u, 0.0f), 1.0f), wrap == TEX_CLAMP);
#endif
#if HAS_MIRROR
  const floatN w = u - 2.0f * floor(u / 2.0f);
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
  floatN lo = two_sum_error(u, -floor(u), u - floor(u));  // repeat
#if HAS_CLAMP
  lo = select(lo, (floatN)(0.0f), wrap == TEX_CLAMP);  // clamping is exact
#endif
#if HAS_MIRROR
  const floatN k = -2.0f * floor(u / 2.0f);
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
  floatN b = floor(th);
  floatN w = (th - b) + e;
  const intN under = w < 0.0f, over = w >= 1.0f;
  b = select(select(b, b - 1.0f, under), b + 1.0f, over);
  w = select(select(w, w + 1.0f, under), w - 1.0f, over);
  *f = w;
  return TO_INTN(b);
}

// One texture per lane (`tex` < 0: that lane has none and gets 1). Returns linear RGB.
// Packets whose lanes all sample one texture (most of an image) read its description once and
// branch on its filter; mixed packets gather the descriptions lane by lane.
// The coordinates are read from their planes here, after the test for a packet without the
// texture: most pixels of a scene sample one texture, and their second slot's two planes are
// then never read.
inline ALWAYS_INLINE vec3N sample_texture(intN tex, __global const gplane* restrict u_plane,
                                          __global const gplane* restrict v_plane, int packet, int n_pixels,
                                          __global const int4* restrict tex_info,
                                          __global const float4* restrict texels) {
  int id[LANES], off[LANES], fl[LANES];
  VSTOREI(tex, 0, id);
  const bool uniform = ALL(tex == id[0]);
  intN W, H, flags;
  if (uniform) {
    if (id[0] < 0) return v3s(1.0f, 1.0f, 1.0f);
    const int4 t = tex_info[id[0]];
    W = (intN)(t.x);
    H = (intN)(t.y);
    flags = (intN)(t.w);
    for (int k = 0; k < LANES; ++k) {
      off[k] = t.z;
      fl[k] = t.w;
    }
  } else {
    int w[LANES], h[LANES];
    for (int k = 0; k < LANES; ++k) {
      const int4 t = tex_info[max(id[k], 0)];
      w[k] = t.x;
      h[k] = t.y;
      off[k] = t.z;
      fl[k] = t.w;
    }
    W = VLOADI(0, w);
    H = VLOADI(0, h);
    flags = VLOADI(0, fl);
  }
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
  intN i0 = TO_INTN(fmax(fmin(floor(x * Wf), Wf - 1.0f), 0.0f));
  intN j0 = TO_INTN(fmax(fmin(floor(y * Hf), Hf - 1.0f), 0.0f));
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
  const intN r0 = select(j0, H - 1 - j0, flip);
  int e00[LANES];
  float cr[LANES], cg[LANES], cb[LANES];
  VSTOREI(r0 * W + i0, 0, e00);
  if (!any_linear) {
    for (int k = 0; k < LANES; ++k) {
      const float4 c = id[k] < 0 ? (float4)(1.0f) : texels[off[k] + e00[k]];
      cr[k] = c.x;
      cg[k] = c.y;
      cb[k] = c.z;
    }
  } else {
    const intN r1 = select(j1, H - 1 - j1, flip);
    int e01[LANES], e10[LANES], e11[LANES];
    float wx[LANES], wy[LANES];
    VSTOREI(r0 * W + i1, 0, e01);
    VSTOREI(r1 * W + i0, 0, e10);
    VSTOREI(r1 * W + i1, 0, e11);
    VSTOREF(fx, 0, wx);
    VSTOREF(fy, 0, wy);
    for (int k = 0; k < LANES; ++k) {
      float4 c = (float4)(1.0f);
      if (id[k] >= 0) {
        __global const float4* t = texels + off[k];
        c = t[e00[k]];
        if (fl[k] & TEX_LINEAR) {
          const float4 top = mix(c, t[e01[k]], wx[k]);
          const float4 bottom = mix(t[e10[k]], t[e11[k]], wx[k]);
          c = mix(top, bottom, wy[k]);
        }
      }
      cr[k] = c.x;
      cg[k] = c.y;
      cb[k] = c.z;
    }
  }
  return v3(VLOADF(0, cr), VLOADF(0, cg), VLOADF(0, cb));
}
