// roles.cl: SPEC s.3's further roles of a texture, for the float kernel (shade.cl): the light
// map added to the ambient light, and the normal and bump maps that perturb the normal in the
// G-buffer tangent's frame. Compiled only where the scene uses them (HAS_LIGHT_MAP,
// HAS_NORMAL_MAP, HAS_BUMP_MAP, kernel_config.cpp); a scene without them compiles none of this.

#include "layout.h"  // M_LM_*, M_NM_*, ROLE_*, TEX_*
#include "packet.cl"
#include "numerics.cl"
#include "texture.cl"

#ifndef HAS_LIGHT_MAP
#define HAS_LIGHT_MAP 0
#endif
#ifndef HAS_NORMAL_MAP
#define HAS_NORMAL_MAP 0
#endif
#ifndef HAS_BUMP_MAP
#define HAS_BUMP_MAP 0
#endif
#define HAS_TANGENT_MAPS (HAS_NORMAL_MAP || HAS_BUMP_MAP)

#if HAS_LIGHT_MAP || HAS_TANGENT_MAPS
// A per-lane material parameter (shade.cl's material_param, which this file precedes).
inline floatN role_param(__global const float* restrict materials, const int* idx, bool uniform, int p) {
  if (uniform) return (floatN)(materials[idx[0] * MAT_STRIDE + p]);
  float a[LANES];
  for (int k = 0; k < LANES; ++k) a[k] = materials[idx[k] * MAT_STRIDE + p];
  return VLOADF(0, a);
}
#endif

#if HAS_LIGHT_MAP
// LM = strength * texel colour at the map's uv set (0 where the material has none). A packet
// whose lanes take one uv set samples once; a packet mixing the sets samples each set for its
// own lanes (the others given no texture there) and selects.
inline ALWAYS_INLINE vec3N light_map(__global const float* restrict materials, const int* idx, bool uniform,
                                     __global const gplane* restrict u0, __global const gplane* restrict v0,
                                     __global const gplane* restrict u1, __global const gplane* restrict v1,
                                     int packet, int n_pixels, __global const int4* restrict tex_info,
                                     __global const float4* restrict texels) {
  const intN tex = TO_INTN(role_param(materials, idx, uniform, M_LM_TEX));
  if (!ANY(tex >= 0)) return v3s(0.0f, 0.0f, 0.0f);
  const intN on_uv1 = role_param(materials, idx, uniform, M_LM_UV) != 0.0f;
  vec3N c;
  if (ALL(on_uv1 | (tex < 0))) {
    c = sample_texture(tex, u1, v1, packet, n_pixels, tex_info, texels);
  } else if (!ANY(on_uv1 & (tex >= 0))) {
    c = sample_texture(tex, u0, v0, packet, n_pixels, tex_info, texels);
  } else {
    const vec3N a = sample_texture(select(tex, (intN)(-1), on_uv1), u0, v0, packet, n_pixels, tex_info, texels);
    const vec3N b = sample_texture(select((intN)(-1), tex, on_uv1), u1, v1, packet, n_pixels, tex_info, texels);
    c = v3_select(a, b, on_uv1);
  }
  const vec3N lm = v3_scale(c, role_param(materials, idx, uniform, M_LM_STRENGTH));
  return v3_select(lm, v3s(0.0f, 0.0f, 0.0f), tex < 0);
}
#endif

#if HAS_TANGENT_MAPS
// a b - c d to within an ulp or so of the result, however much the two products cancel (Kahan's
// difference of products: the rounding error of c d is recovered by an fma and added back).
inline floatN diff_of_products(floatN a, floatN b, floatN c, floatN d) {
  const floatN w = c * d;
  const floatN e = fma(-c, d, w);
  const floatN f = fma(a, b, -w);
  return f + e;
}
inline vec3N cross_accurate(vec3N a, vec3N b) {
  return v3(diff_of_products(a.y, b.z, a.z, b.y), diff_of_products(a.z, b.x, a.x, b.z),
            diff_of_products(a.x, b.y, a.y, b.x));
}
// 2^-k for the power of two 2^k at or below m > 0 (k capped so that the factor stays a normal
// float): scaling by it is exact, and brings m into [1, 4).
inline floatN pow2_inverse(floatN m) {
  const intN e = min((AS_INTN(m) >> 23) & 0xff, 253);
  return CLS_CAT(as_float, LANES_SUFFIX)((254 - e) << 23);
}

// SPEC s.3's tangent frame at the lanes: T' = T made perpendicular to n0 and unit, B' =
// sgn (n0 x T'). Returns the lanes where the frame exists: T finite and
// |T - (T.n0) n0| > 1e-4 |T|.
// T - (T.n0) n0 loses the digits T and n0 share where T is nearly along n0, and n0's own
// rounding (a few u of its direction) would turn it by u |T| / |T - (T.n0) n0|: 6e-4 radians at
// the threshold. So the perpendicular part is formed from the G-buffer's N itself, exactly as
// given: C = N x T by differences of products (accurate to its own size, not |N| |T|), then
// C x N = |N|^2 (T - (T.n) n), a product of perpendicular vectors that does not cancel. N and T
// are first scaled by powers of two (exact) so that neither overflows nor underflows.
inline ALWAYS_INLINE intN tangent_frame(vec3N N, vec3N n0, vec3N T, floatN tw, vec3N* Tp, vec3N* Bp) {
  const intN finite = FINITE(T.x) & FINITE(T.y) & FINITE(T.z);
  const floatN mt = v3_maxabs(T), mn = v3_maxabs(N);
  const intN usable = finite & (mt > 0.0f);
  const vec3N Ts = v3_scale(T, select((floatN)(1.0f), pow2_inverse(mt), usable));
  const vec3N Ns = v3_scale(N, pow2_inverse(mn));
  const vec3N C = cross_accurate(Ns, Ts);
  const vec3N perp = cross_accurate(C, Ns);
  // |C| = |N| |T| sin: the test |perp| > 1e-4 |T| is |C|^2 > 1e-8 |N|^2 |T|^2 (all in [1, 48]
  // or so after the scaling, no overflow).
  const intN ok = usable & (v3_dot(C, C) > 1e-8f * (v3_dot(Ns, Ns) * v3_dot(Ts, Ts)));
  floatN len;
  *Tp = direction_to(v3_select(v3s(1.0f, 0.0f, 0.0f), perp, ok), v3s(1.0f, 0.0f, 0.0f), &len);
  const vec3N B = v3(n0.y * Tp->z - n0.z * Tp->y, n0.z * Tp->x - n0.x * Tp->z, n0.x * Tp->y - n0.y * Tp->x);
  *Bp = v3_scale(B, select((floatN)(1.0f), (floatN)(-1.0f), tw < 0.0f));
  return ok;
}

#if HAS_BUMP_MAP
// The wrap's slope x'(u) of SPEC s.3: 1 for repeat, 1 inside [0, 1] and 0 outside for clamp,
// 1 or -1 for mirror (w < 1 or not), 0 where u is not finite.
inline floatN wrap_slope(floatN u, intN wrap) {
  floatN s = (floatN)(1.0f);
#if HAS_CLAMP
  s = select(s, select((floatN)(0.0f), (floatN)(1.0f), (u >= 0.0f) & (u <= 1.0f)), wrap == TEX_CLAMP);
#endif
#if HAS_MIRROR
  const floatN w = u - 2.0f * FLOORN(u / 2.0f);
  s = select(s, select((floatN)(-1.0f), (floatN)(1.0f), w < 1.0f), wrap == TEX_MIRROR);
#endif
  return select((floatN)(0.0f), s, FINITE(u));
}

// The bilinear cell of one axis as SPEC s.3 writes it, in float32 (the reference computes the
// same cell the same way): t = x W - 0.5, i0 = floor(t). The weight t - i0 is taken from the
// exact t, as bilinear_base takes it (texture.cl): x W's rounding error (by an fma) and the
// wrap's (wrap_error) added back, so that a 4096-texel map's weight is not 2.4e-4 off; unlike
// there the cell is not moved where those small terms carry t across an integer (the weight is
// then a hair outside [0, 1], the interpolant's continuation). *slope: W x'(u).
inline intN bump_cell(floatN u, intN wrap, floatN size, floatN* weight, floatN* slope) {
  const floatN uf = select(u, (floatN)(0.0f), FINITE(u) == 0);
  const floatN x = wrap_coordinate(uf, wrap);
  const floatN p = x * size;
  const floatN t = p - 0.5f;
  const floatN c = FLOORN(t);
  const floatN e = fma(x, size, -p) + wrap_error(uf, wrap) * size;
  *weight = (t - c) + e;
  *slope = size * wrap_slope(u, wrap);
  return TO_INTN(c);
}

// The height derivatives (h_u, h_v) of the bilinear interpolant of texture `tex`'s first
// channel at (u0, v0), whatever its filter.
inline ALWAYS_INLINE void bump_gradient(intN tex, floatN u, floatN v, __global const int4* restrict tex_info,
                                        __global const float4* restrict texels, floatN* hu, floatN* hv) {
  const TexRecord r = texture_record(tex, tex_info);
  const intN W = r.W, H = r.H, flags = r.flags, offset = r.offset;
  const intN wrap = (flags >> TEX_WRAP_SHIFT) & TEX_WRAP_MASK;
  const intN flip = (flags & TEX_FLIP_Y) != 0;
  floatN a, b, su, sv;
  const intN i0 = bump_cell(u, wrap, TO_FLOATN(W), &a, &su);
  const intN j0 = bump_cell(v, wrap, TO_FLOATN(H), &b, &sv);
  const intN ia = wrap_index(i0, W, wrap), ib = wrap_index(i0 + 1, W, wrap);
  const intN ja = wrap_index(j0, H, wrap), jb = wrap_index(j0 + 1, H, wrap);
  const intN ra = select(ja, H - 1 - ja, flip), rb = select(jb, H - 1 - jb, flip);
  const intN none = tex < 0;
  const floatN h00 = gather_texels(texels, select(offset + ra * W + ia, (intN)(0), none)).x;
  const floatN h10 = gather_texels(texels, select(offset + ra * W + ib, (intN)(0), none)).x;
  const floatN h01 = gather_texels(texels, select(offset + rb * W + ia, (intN)(0), none)).x;
  const floatN h11 = gather_texels(texels, select(offset + rb * W + ib, (intN)(0), none)).x;
  *hu = su * fma(b, h11 - h01, (1.0f - b) * (h10 - h00));
  *hv = sv * fma(a, h11 - h10, (1.0f - a) * (h01 - h00));
}
#endif

// The bumped normal of SPEC s.3 at the lanes of N whose material has a normal or bump map and a
// tangent frame; other lanes keep N as it is (so that their shading is that of a scene without
// maps, bit for bit). N is not necessarily unit; the result is unit where a map applies.
inline ALWAYS_INLINE vec3N mapped_normal(vec3N N, __global const float* restrict materials, const int* idx,
                                         bool uniform, __global const gplane* restrict u0,
                                         __global const gplane* restrict v0, __global const gplane* restrict tx,
                                         __global const gplane* restrict ty, __global const gplane* restrict tz,
                                         __global const gplane* restrict tw, int packet, int n_pixels,
                                         __global const int4* restrict tex_info,
                                         __global const float4* restrict texels) {
  const intN tex = TO_INTN(role_param(materials, idx, uniform, M_NM_TEX));
  if (!ANY(tex >= 0)) return N;
  floatN len;
  const vec3N n0 = direction_to(N, v3s(0.0f, 0.0f, 1.0f), &len);
  const vec3N T = v3(load_plane(tx, packet, n_pixels), load_plane(ty, packet, n_pixels), load_plane(tz, packet, n_pixels));
  vec3N Tp, Bp;
  const intN framed = tangent_frame(N, n0, T, load_plane(tw, packet, n_pixels), &Tp, &Bp) & (tex >= 0);
  if (!ANY(framed)) return N;
  const floatN scale = role_param(materials, idx, uniform, M_NM_SCALE);
  const intN kind = TO_INTN(role_param(materials, idx, uniform, M_NM_KIND));
  vec3N n = n0;
#if HAS_NORMAL_MAP
  {
    const intN on = framed & (kind == ROLE_NORMAL);
    if (ANY(on)) {
      const vec3N c = sample_texture(select((intN)(-1), tex, on), u0, v0, packet, n_pixels, tex_info, texels);
      const floatN green = role_param(materials, idx, uniform, M_NM_GREEN);
      const floatN x = (2.0f * c.x - 1.0f) * scale, y = (2.0f * c.y - 1.0f) * (scale * green), z = 2.0f * c.z - 1.0f;
      const vec3N sum = v3_fma(Tp, x, v3_fma(Bp, y, v3_scale(n0, z)));
      // A sum of length 0 keeps n0 (SPEC), as direction_to's fallback does.
      n = v3_select(n, direction_to(sum, n0, &len), on);
    }
  }
#endif
#if HAS_BUMP_MAP
  {
    const intN on = framed & (kind == ROLE_BUMP);
    if (ANY(on)) {
      floatN hu, hv;
      bump_gradient(select((intN)(-1), tex, on), load_plane(u0, packet, n_pixels), load_plane(v0, packet, n_pixels),
                    tex_info, texels, &hu, &hv);
      const vec3N g = v3_fma(Tp, hu, v3_scale(Bp, hv));
      const vec3N bumped = v3_fma(g, -scale, n0);
      n = v3_select(n, direction_to(bumped, n0, &len), on);
    }
  }
#endif
  return v3_select(N, n, framed);
}
#endif
