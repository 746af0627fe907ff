// shade_fp64.cl: the fp64 precision mode (-DFP64=1, kernel_config.cpp): SPEC s.1 in double,
// written as host/tools/reference.cpp evaluates it, for devices with cl_khr_fp64. It is there to
// measure what float32 costs in accuracy, not to be fast: scalar code, one pixel at a time, no
// packets of vectors, no specialisation (every feature is read at run time, so one build serves
// every scene), no light culling (the host does not cull in this mode, and the tile lists are
// not read: every light is evaluated at every pixel).
//
// What it cannot undo is the rounding of its inputs: the G-buffer's float planes (which the
// reference takes as they are too), and the scene's parameters as the host's float arrays carry
// them (renderer.cpp): colours, intensities, ambient, texels, attenuation, 1 / range, shininess,
// spot exponents and axes, 1 - cos(cutoff), directional directions, 1 / roughness^2, f0, mix,
// each within 2^-24 of the scene's double. Light and eye positions come as hi + lo float pairs
// and are taken as (double)hi + (double)lo: within 2^-48 of the double position. Everything
// after that is double, and the result is rounded to float once, when it is stored.
// host/core/test_precision.cpp holds this kernel to the reference on a scene made of exactly those
// float values (a few 2^-53 plus the final rounding), and to the reference on the scene itself
// within precision_bound(Precision::Fp64) (host/tools/stability.cpp argues it).
//
// The kernel has shade.cl's name and arguments, so the host launches it unchanged: one work-item
// per packet of LANES consecutive pixels, looping over the packet's pixels. shade.cl's kernel is
// compiled out in this mode (#if !FP64); the record layouts are layout.h's, the output formats
// output.cl's.

#include "layout.h"
#include "packet.cl"
#include "model.cl"  // a user's shading models (N_CUSTOM), in double here
#include "output.cl"
#include "entry.cl"  // SHADE_PARAMS, SHADE_KERNEL

#ifndef HAS_GLTF  // some point or spot light falls off as glTF's (kernel_config.cpp)
#define HAS_GLTF 0
#endif

#if FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable

#if HALF_GBUFFER
#error "the fp64 mode reads float G-buffer planes"
#endif

// ---------------------------------------------------------------------------------------------
// A small double vector, as in the reference. Dot products are written out in the reference's
// order, ((x x' + y y') + z z'), unfused (packet.cl: FP_CONTRACT OFF), so that most pixels come
// out as the reference's double, and not merely close to it.

typedef struct {
  double x, y, z;
} d3;

inline d3 d3_make(double x, double y, double z) {
  d3 r;
  r.x = x;
  r.y = y;
  r.z = z;
  return r;
}
inline d3 d3_add(d3 a, d3 b) { return d3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
inline d3 d3_sub(d3 a, d3 b) { return d3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
inline d3 d3_neg(d3 a) { return d3_make(-a.x, -a.y, -a.z); }
inline d3 d3_scale(double s, d3 a) { return d3_make(s * a.x, s * a.y, s * a.z); }
inline d3 d3_mul(d3 a, d3 b) { return d3_make(a.x * b.x, a.y * b.y, a.z * b.z); }  // colours
inline double d3_dot(d3 a, d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
// std::max and std::min as the reference's C++ has them ((a < b) ? b : a): the same result as
// fmax and fmin for the numbers met here, written so that nothing depends on it.
inline double dmax(double a, double b) { return a < b ? b : a; }
inline double dmin(double a, double b) { return b < a ? b : a; }
inline double d3_max_abs(d3 a) { return dmax(dmax(fabs(a.x), fabs(a.y)), fabs(a.z)); }
inline bool d3_finite(d3 a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }

// |a| without overflow or underflow of the squares: scaled by the largest component first.
inline double d3_length(d3 a) {
  const double m = d3_max_abs(a);
  if (m == 0.0 || !isfinite(m)) return m;
  const d3 s = d3_scale(1.0 / m, a);
  return m * sqrt(d3_dot(s, s));
}

// a / |a|, or `fallback` where a is zero (SPEC s.1's degenerate directions: L = n for a light
// at the point, V = n for an eye there).
inline d3 d3_normalize_or(d3 a, d3 fallback) {
  const double m = d3_max_abs(a);
  if (m == 0.0 || !isfinite(m)) return fallback;
  const d3 s = d3_scale(1.0 / m, a);
  return d3_scale(1.0 / sqrt(d3_dot(s, s)), s);
}

// A cosine of unit vectors that rounding pushed just outside [-1, 1].
inline double clamp_cos(double c) { return dmin(dmax(c, -1.0), 1.0); }

// x^s with SPEC's 0^0 = 1 and 0^s = 0 for s > 0.
inline double power(double x, double s) {
  if (s == 0.0) return 1.0;
  if (x == 0.0) return 0.0;
  return pow(x, s);
}

// ---------------------------------------------------------------------------------------------
// SPEC s.3, textures, as the reference samples them. tex_info[k] = (width, height, offset of its
// first texel, flags), flags as texture.cl's TEX_ bits.

// The nearest filter's wrap and index in float32, each operation its own float expression
// exactly as SPEC s.3 writes it (and the reference and texture.cl compute it), so that all three
// pick the same texel where a coordinate lies on a texel edge.
inline float wrap_coordinate_f(float u, int wrap) {
  if (!FINITE1(u)) u = 0.0f;
  if (wrap == TEX_CLAMP) return fmin(fmax(u, 0.0f), 1.0f);
  if (wrap == TEX_MIRROR) {
    const float half_u = u / 2.0f;
    const float fl = floor(half_u);
    const float twice = 2.0f * fl;
    const float w = u - twice;
    return w < 1.0f ? w : 2.0f - w;
  }
  const float fl = floor(u);
  return u - fl;
}
inline int nearest_index_f(float x, int size) {
  const float scaled = x * (float)size;
  const float fl = floor(scaled);
  const float last = (float)(size - 1);
  const float i = fl < last ? fl : last;
  return max(0, (int)i);  // x >= 0: the max guards mirror's tiny negative u (SPEC s.3)
}

// The bilinear filter's wrap in double (its weights are continuous at texel edges).
inline double wrap_coordinate_d(double u, int wrap) {
  if (!isfinite(u)) u = 0.0;
  if (wrap == TEX_CLAMP) return dmin(dmax(u, 0.0), 1.0);
  if (wrap == TEX_MIRROR) {
    const double w = u - 2.0 * floor(u / 2.0);
    return w < 1.0 ? w : 2.0 - w;
  }
  return u - floor(u);
}

// A texel index of the bilinear footprint wrapped again by the same mode.
inline long wrap_index_l(long i, long size, int wrap) {
  if (wrap == TEX_CLAMP) return min(max(i, 0L), size - 1);
  if (wrap == TEX_MIRROR) {
    const long period = 2 * size;
    long k = i % period;
    if (k < 0) k += period;
    return k < size ? k : period - 1 - k;
  }
  const long k = i % size;
  return k < 0 ? k + size : k;
}

// The texel at column i and "row j counted from v = 0" (under flip_y, v = 0 is the bottom row).
inline d3 texel_at(__global const float4* restrict texels, int4 t, long i, long j) {
  const long row = (t.w & TEX_FLIP_Y) ? (long)t.y - 1 - j : j;
  const float4 c = texels[(long)t.z + row * (long)t.x + i];
  return d3_make(c.x, c.y, c.z);
}

inline d3 sample_texture_d(__global const int4* restrict tex_info, __global const float4* restrict texels, int k,
                           float u, float v) {
  const int4 t = tex_info[k];
  const int wrap = (t.w >> TEX_WRAP_SHIFT) & TEX_WRAP_MASK;
  if (!(t.w & TEX_LINEAR)) {
    const int i = nearest_index_f(wrap_coordinate_f(u, wrap), t.x);
    const int j = nearest_index_f(wrap_coordinate_f(v, wrap), t.y);
    return texel_at(texels, t, i, j);
  }
  // OpenGL's texel centres at half-integers: t = x W - 0.5.
  const double tx = wrap_coordinate_d((double)u, wrap) * (double)t.x - 0.5;
  const double ty = wrap_coordinate_d((double)v, wrap) * (double)t.y - 0.5;
  const double fx = floor(tx), fy = floor(ty);
  const double wx = tx - fx, wy = ty - fy;
  const long i0 = wrap_index_l((long)fx, t.x, wrap), i1 = wrap_index_l((long)fx + 1, t.x, wrap);
  const long j0 = wrap_index_l((long)fy, t.y, wrap), j1 = wrap_index_l((long)fy + 1, t.y, wrap);
  const d3 a = texel_at(texels, t, i0, j0), b = texel_at(texels, t, i1, j0);
  const d3 c = texel_at(texels, t, i0, j1), d = texel_at(texels, t, i1, j1);
  const d3 bottom = d3_add(d3_scale(1.0 - wx, a), d3_scale(wx, b));
  const d3 top = d3_add(d3_scale(1.0 - wx, c), d3_scale(wx, d));
  return d3_add(d3_scale(1.0 - wy, bottom), d3_scale(wy, top));
}

// T of SPEC s.3 from the material record: both textures mixed by M_MIX, one alone (texture1
// alone sampled at uv1), or white.
inline d3 texture_colour_d(__global const float* restrict mat, __global const int4* restrict tex_info,
                           __global const float4* restrict texels, float u0, float v0, float u1, float v1) {
  const int t0 = (int)mat[M_TEX0], t1 = (int)mat[M_TEX1];
  if (t0 >= 0 && t1 >= 0) {
    const double w = mat[M_MIX];
    const d3 a = sample_texture_d(tex_info, texels, t0, u0, v0);
    const d3 b = sample_texture_d(tex_info, texels, t1, u1, v1);
    return d3_add(d3_scale(1.0 - w, a), d3_scale(w, b));
  }
  if (t0 >= 0) return sample_texture_d(tex_info, texels, t0, u0, v0);
  if (t1 >= 0) return sample_texture_d(tex_info, texels, t1, u1, v1);
  return d3_make(1.0, 1.0, 1.0);
}

// ---------------------------------------------------------------------------------------------
// SPEC s.3's roles, as the reference computes them: the light map, and the normal and bump
// maps' perturbed normal (the bump map's cell in float32 as SPEC s.2 asks).

inline d3 d3_cross(d3 a, d3 b) { return d3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }

// LM = strength * texel colour at the map's uv set; 0 without a light map.
inline d3 light_map_d(__global const float* restrict mat, __global const int4* restrict tex_info,
                      __global const float4* restrict texels, float u0, float v0, float u1, float v1) {
  const int t = (int)mat[M_LM_TEX];
  if (t < 0) return d3_make(0.0, 0.0, 0.0);
  const bool on_uv1 = mat[M_LM_UV] != 0.0f;
  return d3_scale(mat[M_LM_STRENGTH], sample_texture_d(tex_info, texels, t, on_uv1 ? u1 : u0, on_uv1 ? v1 : v0));
}

// One axis of the bump map's cell: i0 from t = x W - 0.5 in float32, the weight from t in double,
// *slope = W x'(u).
inline long bump_axis_d(float u, int wrap, int size, double* weight, double* slope) {
  const float xf = wrap_coordinate_f(u, wrap);
  const float pf = xf * (float)size;
  const float tf = pf - 0.5f;
  const long i0 = (long)floor(tf);
  *weight = (wrap_coordinate_d((double)u, wrap) * (double)size - 0.5) - (double)i0;
  double dx = 1.0;
  if (!FINITE1(u)) {
    dx = 0.0;
  } else if (wrap == TEX_CLAMP) {
    dx = u >= 0.0f && u <= 1.0f ? 1.0 : 0.0;
  } else if (wrap == TEX_MIRROR) {
    const double w = (double)u - 2.0 * floor((double)u / 2.0);
    dx = w < 1.0 ? 1.0 : -1.0;
  }
  *slope = (double)size * dx;
  return i0;
}

inline d3 mapped_normal_d(__global const float* restrict mat, __global const int4* restrict tex_info,
                          __global const float4* restrict texels, d3 n0, d3 T, float tw, float u0, float v0) {
  const int k = (int)mat[M_NM_TEX];
  if (k < 0 || !d3_finite(T) || d3_max_abs(T) == 0.0) return n0;
  const d3 Ts = d3_scale(1.0 / d3_max_abs(T), T);
  const d3 perp = d3_sub(Ts, d3_scale(d3_dot(Ts, n0), n0));
  if (!(d3_length(perp) / d3_length(Ts) > 1e-4)) return n0;
  const d3 Tp = d3_normalize_or(perp, d3_make(0.0, 0.0, 0.0));
  const d3 Bp = d3_scale(tw < 0.0f ? -1.0 : 1.0, d3_cross(n0, Tp));
  const double scale = mat[M_NM_SCALE];
  if ((int)mat[M_NM_KIND] == ROLE_NORMAL) {
    const d3 c = sample_texture_d(tex_info, texels, k, u0, v0);
    const double x = (2.0 * c.x - 1.0) * scale, y = (2.0 * c.y - 1.0) * scale * (double)mat[M_NM_GREEN];
    const double z = 2.0 * c.z - 1.0;
    return d3_normalize_or(d3_add(d3_add(d3_scale(x, Tp), d3_scale(y, Bp)), d3_scale(z, n0)), n0);
  }
  const int4 t = tex_info[k];
  const int wrap = (t.w >> TEX_WRAP_SHIFT) & TEX_WRAP_MASK;
  double a, b, su, sv;
  const long ci = bump_axis_d(u0, wrap, t.x, &a, &su), cj = bump_axis_d(v0, wrap, t.y, &b, &sv);
  const long i0 = wrap_index_l(ci, t.x, wrap), i1 = wrap_index_l(ci + 1, t.x, wrap);
  const long j0 = wrap_index_l(cj, t.y, wrap), j1 = wrap_index_l(cj + 1, t.y, wrap);
  const double h00 = texel_at(texels, t, i0, j0).x, h10 = texel_at(texels, t, i1, j0).x;
  const double h01 = texel_at(texels, t, i0, j1).x, h11 = texel_at(texels, t, i1, j1).x;
  const double hu = su * ((1.0 - b) * (h10 - h00) + b * (h11 - h01));
  const double hv = sv * ((1.0 - a) * (h01 - h00) + a * (h11 - h10));
  return d3_normalize_or(d3_sub(n0, d3_scale(scale, d3_add(d3_scale(hu, Tp), d3_scale(hv, Bp)))), n0);
}

// ---------------------------------------------------------------------------------------------
// SPEC s.1, the lighting model, function for function as in the reference.

// f_att = min(1 / (c1 + c2 d + c3 d^2), 1), 1 for a zero denominator; terms with a zero
// coefficient are left out (0 * inf would be NaN), an infinite denominator gives 0. The
// coefficients are the record's floats in its scale (layout.h: divided by 2^e, the bound 1
// becoming `bound` = 2^e, so the result is 2^e f_att); its precomputed constant attenuation is
// not used.
inline double attenuation_d(double c1, double c2, double c3, double d, double bound) {
  double denom = c1;
  if (c2 != 0.0) denom += c2 * d;
  if (c3 != 0.0) denom += (c3 * d) * d;
  if (denom == 0.0) return bound;
  return dmin(1.0 / denom, bound);
}

// The range window max(0, 1 - (d/r)^4)^2 from the record's 1/r (0: no range, window 1): exactly
// 0 from d = r on. d / r is taken as d * (1/r); the reference divides by its double r.
inline double range_window_d(double d, double inv_r) {
  if (inv_r == 0.0) return 1.0;
  const double x = d * inv_r;
  if (!(x < 1.0)) return 0.0;
  const double q = x * x;
  const double t = 1.0 - q * q;
  return t * t;
}

// Phong: R = 2 (n.L) n - L, S = max(R.V, 0)^s.
inline double phong_d(d3 n, d3 L, d3 V, double s) {
  const d3 R = d3_sub(d3_scale(2.0 * d3_dot(n, L), n), L);
  return power(dmax(clamp_cos(d3_dot(R, V)), 0.0), s);
}

// The half vector H = (L + V) / |L + V|; false where L + V = 0.
inline bool half_vector_d(d3 L, d3 V, d3* H) {
  const d3 sum = d3_add(L, V);
  if (d3_max_abs(sum) == 0.0) return false;
  *H = d3_normalize_or(sum, d3_make(0.0, 0.0, 0.0));
  return true;
}

// Blinn-Phong: S = max(n.H, 0)^s; 0 where L + V = 0.
inline double blinn_phong_d(d3 n, d3 L, d3 V, double s) {
  d3 H;
  if (!half_vector_d(L, V, &H)) return 0.0;
  return power(dmax(clamp_cos(d3_dot(n, H)), 0.0), s);
}

// Cook-Torrance S = D F G / (4 n.V), Beckmann D, Schlick F, the V-cavity G; 0 where n.V <= 0 or
// n.H <= 0. m2 = roughness^2 is 1 / the record's 1/m^2 (the reference keeps m^2 at least
// DBL_MIN; 1/m^2 is at most FLT_MAX here, so m2 is at least 2.9e-39).
inline d3 cook_torrance_d(d3 n, d3 L, d3 V, double m2, d3 f0) {
  const d3 zero = d3_make(0.0, 0.0, 0.0);
  const double NdotV = clamp_cos(d3_dot(n, V));
  if (NdotV <= 0.0) return zero;
  d3 H;
  if (!half_vector_d(L, V, &H)) return zero;
  const double c = clamp_cos(d3_dot(n, H));
  if (c <= 0.0) return zero;
  const double VdotH = clamp_cos(d3_dot(V, H));
  if (VdotH <= 0.0) return zero;
  const double NdotL = clamp_cos(d3_dot(n, L));
  // Beckmann D = exp(-(1 - c^2) / (c^2 m^2)) / (pi m^2 c^4); 0 where the exponential underflows.
  const double c2 = c * c;
  const double tan2 = dmax(1.0 - c2, 0.0) / c2;
  const double e = exp(-tan2 / m2);
  const double D = e == 0.0 ? 0.0 : e / (M_PI * m2 * c2 * c2);
  // Schlick F = f0 + (1 - f0) (1 - V.H)^5.
  const double k = power(dmax(1.0 - VdotH, 0.0), 5.0);
  const d3 F = d3_make(f0.x + (1.0 - f0.x) * k, f0.y + (1.0 - f0.y) * k, f0.z + (1.0 - f0.z) * k);
  // G = min(1, 2 c (n.V) / (V.H), 2 c (n.L) / (V.H)).
  const double G = dmin(dmin(1.0, 2.0 * c * NdotV / VdotH), 2.0 * c * NdotL / VdotH);
  return d3_scale(D * (G / (4.0 * NdotV)), F);
}

// What a pixel's lights need of its surface and material.
typedef struct {
  d3 n, V, kdT, ks, f0;
  double s, m2;
  int model;  // brdf.cl's SPEC_ ids: 0 none (also where ks = 0: renderer.cpp), 1, 2, 3; custom from 4
#if N_CUSTOM
  double p[8];  // a custom model's parameters
#endif
} SurfaceD;

// S_i for the material's model, before the n.L <= 0 cut (the caller applies it).
inline d3 specular_d(const SurfaceD* sf, d3 L) {
  if (sf->model == SPEC_PHONG) {
    const double s = phong_d(sf->n, L, sf->V, sf->s);
    return d3_make(s, s, s);
  }
  if (sf->model == SPEC_BLINN_PHONG) {
    const double s = blinn_phong_d(sf->n, L, sf->V, sf->s);
    return d3_make(s, s, s);
  }
  if (sf->model == SPEC_COOK_TORRANCE) return cook_torrance_d(sf->n, L, sf->V, sf->m2, sf->f0);
  return d3_make(0.0, 0.0, 0.0);
}

// One light's term factor Ip (max(n.L, 0) kd T + ks S), added to I; `factor` is f_att times the
// window and the cone. A light with factor 0 adds nothing (the reference skips it too).
inline d3 add_light_d(d3 I, const SurfaceD* sf, d3 L, double factor, d3 Ip) {
  if (factor == 0.0) return I;
  const double NdotL = d3_dot(sf->n, L);
#if N_CUSTOM
  // A custom model (model.cl), the same source as the float kernel's, compiled in double: the
  // light's whole colour where n.L > 0, nothing elsewhere (SPEC s.1).
  if (sf->model >= SPEC_CUSTOM) {
    if (!(NdotL > 0.0)) return I;
    ModelInput in;
    in.n = make3(sf->n.x, sf->n.y, sf->n.z);
    in.L = make3(L.x, L.y, L.z);
    in.V = make3(sf->V.x, sf->V.y, sf->V.z);
    in.nL = NdotL;
    in.nV = d3_dot(sf->n, sf->V);
    in.kdT = make3(sf->kdT.x, sf->kdT.y, sf->kdT.z);
    in.ks = make3(sf->ks.x, sf->ks.y, sf->ks.z);
    for (int j = 0; j < 8; ++j) in.p[j] = sf->p[j];
    const real3 c = custom_model(sf->model - SPEC_CUSTOM, in);
    return d3_add(I, d3_scale(factor, d3_mul(Ip, d3_make(c.x, c.y, c.z))));
  }
#endif
  const d3 S = NdotL > 0.0 ? specular_d(sf, L) : d3_make(0.0, 0.0, 0.0);  // no highlight from behind
  const d3 term = d3_add(d3_scale(dmax(NdotL, 0.0), sf->kdT), d3_mul(sf->ks, S));
  return d3_add(I, d3_scale(factor, d3_mul(Ip, term)));
}

// A point or spot light's L and f_att times its window, from the first 16 floats of its record:
// Q = hi + lo in double.
inline double toward_light_d(__global const float* l, d3 P, d3 n, d3* L) {
  const d3 Q = d3_make((double)l[LP_POS_HI] + (double)l[LP_POS_LO], (double)l[LP_POS_HI + 1] + (double)l[LP_POS_LO + 1],
                       (double)l[LP_POS_HI + 2] + (double)l[LP_POS_LO + 2]);
  const d3 toward = d3_sub(Q, P);
  const double d = d3_length(toward);
  *L = d3_normalize_or(toward, n);  // d = 0: L = n
#if HAS_GLTF
  // A gltf light (LP_F_CONST < 0, layout.h): its window max(1 - (d/r)^4, 0), not squared.
  if (l[LP_F_CONST] < 0.0f) {
    const double f = attenuation_d(l[LP_ATT], l[LP_ATT + 1], l[LP_ATT + 2], d, fabs((double)l[LP_IS_CONST]));
    if (l[LP_INV_RANGE] == 0.0f) return f;
    const double x = d * l[LP_INV_RANGE];
    return x < 1.0 ? f * (1.0 - (x * x) * (x * x)) : 0.0;
  }
#endif
  return attenuation_d(l[LP_ATT], l[LP_ATT + 1], l[LP_ATT + 2], d, fabs((double)l[LP_IS_CONST])) *
         range_window_d(d, l[LP_INV_RANGE]);
}

inline void shade_packet_fp64(const size_t index, PacketCounts* counts, SHADE_PARAMS) {
  // The packets as shade.cl maps them: packet `index` has pixels [index LANES, index LANES +
  // LANES) of the n_pixels, the last packet cut short. Tested before anything is multiplied (the
  // global size is padded).
  if (n_pixels <= 0 || index >= (size_t)((n_pixels - 1) / LANES + 1)) return;
  const int base = (int)index * LANES;
  const int count = min(LANES, n_pixels - base);
  // Culling is off in this mode (Renderer::will_cull): every light is taken.
  (void)width, (void)culled, (void)tile_heads, (void)tile_lists;
  // Position planes only (Renderer::check_layout refuses the other layouts in this mode).
  (void)recon_hi, (void)recon_lo, (void)row0, (void)frame_height;
  // One pixel in the frame's output format (output.cl), from the double result rounded to float.
#define STORE(i, r, g, b, a) \
  store_pixels(out, out_format, srgb_table, (i), 1, (floatN)(r), (floatN)(g), (floatN)(b), (floatN)(a))

  const d3 E = d3_make((double)eye_hi.x + (double)eye_lo.x, (double)eye_hi.y + (double)eye_lo.y,
                       (double)eye_hi.z + (double)eye_lo.z);
  const d3 Ia = d3_make(ambient.x, ambient.y, ambient.z);
  int count_bg = 0, count_bad = 0;

  for (int k = 0; k < count; ++k) {
    const int i = base + k;
    const d3 P = d3_make(px[i], py[i], pz[i]);
    const d3 N = d3_make(nx[i], ny[i], nz[i]);
    // SPEC s.1: background where N is zero or P or N is not finite.
    if (!d3_finite(P) || !d3_finite(N) || (N.x == 0.0 && N.y == 0.0 && N.z == 0.0)) {
      STORE(i, background.x, background.y, background.z, background.w);  // w: the background's alpha
      ++count_bg;
      continue;
    }
    // A material index out of range is counted for the host, which raises the error; the pixel
    // is shaded with material 0 meanwhile.
    int mi = mat[i];
    if (mi < 0 || mi >= n_materials) {
      ++count_bad;
      mi = 0;
    }
    __global const float* m = materials + mi * MAT_STRIDE;
    const d3 T = texture_colour_d(m, tex_info, texels, u0[i], v0[i], u1[i], v1[i]);
    if (m[M_LIT] == 0.0f) {  // SPEC: a material with "lit": false outputs T alone
      STORE(i, (float)T.x, (float)T.y, (float)T.z, 1.0f);
      continue;
    }

    SurfaceD sf;
    sf.n = d3_normalize_or(N, N);              // N is non-zero and finite here
    // SPEC s.3: the normal or bump map's n (M_NM_TEX is -1 without one: the tangent planes are
    // then stand-ins, never read).
    if ((int)m[M_NM_TEX] >= 0)
      sf.n = mapped_normal_d(m, tex_info, texels, sf.n, d3_make(tx[i], ty[i], tz[i]), tw[i], u0[i], v0[i]);
    sf.V = d3_normalize_or(d3_sub(E, P), sf.n);  // an eye at the point: V = n
    const d3 ka = d3_make(m[M_KA], m[M_KA + 1], m[M_KA + 2]);
    const d3 kd = d3_make(m[M_KD], m[M_KD + 1], m[M_KD + 2]);
    sf.kdT = d3_mul(kd, T);
    sf.ks = d3_make(m[M_KS], m[M_KS + 1], m[M_KS + 2]);
    sf.s = m[M_S];
    sf.model = (int)m[M_MODEL];
    sf.m2 = 1.0 / (double)m[M_INV_M2];
    sf.f0 = d3_make(m[M_F0], m[M_F0 + 1], m[M_F0 + 2]);
#if N_CUSTOM
    for (int j = 0; j < 8; ++j) sf.p[j] = m[M_PARAMS + j];
#endif

    // SPEC s.1: ka T (Ia + LM).
    d3 I = d3_mul(d3_mul(d3_add(Ia, light_map_d(m, tex_info, texels, u0[i], v0[i], u1[i], v1[i])), ka), T);
    for (int j = 0; j < n_point_all; ++j) {
      __global const float* l = point_lights + (size_t)j * POINT_STRIDE;
      d3 L;
      const double f = toward_light_d(l, P, sf.n, &L);
      I = add_light_d(I, &sf, L, f, d3_make(l[LP_IP], l[LP_IP + 1], l[LP_IP + 2]));
    }
    for (int j = 0; j < n_directional; ++j) {
      __global const float* l = directional_lights + (size_t)j * DIRECTIONAL_STRIDE;
      // The record holds L = -D / |D| rounded to float: made unit again in double.
      const d3 L = d3_normalize_or(d3_make(l[LD_L], l[LD_L + 1], l[LD_L + 2]), sf.n);
      I = add_light_d(I, &sf, L, 1.0, d3_make(l[LD_IP], l[LD_IP + 1], l[LD_IP + 2]));
    }
    for (int j = 0; j < n_spot_all; ++j) {
      __global const float* l = spot_lights + (size_t)j * SPOT_STRIDE;
      d3 L;
      double f = toward_light_d(l, P, sf.n, &L);
      // The cone: cos_a = (-L).D, inside where cos_a >= cos(cutoff) = 1 - t_cut (the record's
      // t_cut = 1 - cos(cutoff), computed on the host in double: exactly 1 at 90 degrees, so a
      // 90-degree spot includes the points at right angles to its axis), then max(cos_a, 0)^e.
      // Spots with cutoff 180 are in the point lights' array.
      const d3 D = d3_normalize_or(d3_make(l[LS_DIR], l[LS_DIR + 1], l[LS_DIR + 2]), d3_make(0.0, 0.0, 0.0));
      const double cos_a = clamp_cos(d3_dot(d3_neg(L), D));
#if HAS_GLTF
      if (l[LS_SLOPE] > 0.0f) {
        // A gltf spot: min(max(cos_a s + o, 0), 1)^2 with o = -cos(outer) s = -(1 - t_cut) s.
        const double a = dmin(dmax((cos_a - (1.0 - (double)l[LS_T_CUT])) * (double)l[LS_SLOPE], 0.0), 1.0);
        f = f * a * a;
      } else
#endif
      f = cos_a < 1.0 - (double)l[LS_T_CUT] ? 0.0 : f * power(dmax(cos_a, 0.0), l[LS_EXPONENT]);
      I = add_light_d(I, &sf, L, f, d3_make(l[LP_IP], l[LP_IP + 1], l[LP_IP + 2]));
    }
    STORE(i, (float)I.x, (float)I.y, (float)I.z, 1.0f);
  }
#undef STORE

  counts->background += count_bg;
  counts->bad_material += count_bad;
}

SHADE_KERNEL(shade_packet_fp64)

#endif  // FP64
