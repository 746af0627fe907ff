// shade.cl: the deferred lighting pass of SPEC s.1, a packet of LANES pixels at a time (entry.cl
// gives a work-item one or several packets).
//
// I = Ia ka T + sum_i f_att,i Ip_i (kd T max(n.L_i, 0) + ks S_i)
//   = Ia ka T + kd T * sum_i f_att,i Ip_i max(n.L_i, 0) + ks * sum_i f_att,i Ip_i S_i
// The two sums are accumulated per pixel; the material's colours multiply them once at the end.
//
// Lights come sorted by type, in three arrays, so the loops hold no branch on the type. Light
// positions (and the eye) come as float pairs hi + lo of their double values: Q - P is computed
// as (hi - P) + lo, which keeps the direction accurate when P and Q are close together far from
// the origin (positions 1e7 from the origin, SPEC s.2), where fl(Q) - P alone would lose it all.

#include "layout.h"  // the scene arrays' records: POINT_STRIDE, LP_POS_HI, M_KA, ...; SUM_BLOCK
#include "packet.cl"
#include "numerics.cl"
#include "gbuffer.cl"
#include "texture.cl"
#include "roles.cl"  // light, normal and bump maps: compiled only where the scene has them
#include "brdf.cl"
#include "model.cl"  // a user's shading models (N_CUSTOM)
#include "output.cl"
#include "entry.cl"  // SHADE_PARAMS, SHADE_KERNEL

// Software prefetch of the G-buffer planes (see prefetch_packet): on for x86 CPUs with packets.
#ifndef PREFETCH
#if defined(__x86_64__) && LANES > 1
#define PREFETCH 1
#else
#define PREFETCH 0
#endif
#endif
#ifndef PF_AHEAD
#define PF_AHEAD 16
#endif
// Feature switches, set by the host from what the scene uses (kernel_config.cpp).
#ifndef HAS_PHONG
#define HAS_PHONG 1
#endif
#ifndef HAS_BLINN_PHONG
#define HAS_BLINN_PHONG 1
#endif
#ifndef HAS_COOK_TORRANCE
#define HAS_COOK_TORRANCE 1
#endif
#ifndef HAS_TEXTURES
#define HAS_TEXTURES 1
#endif
#ifndef HAS_TWO_TEXTURES
#define HAS_TWO_TEXTURES 1
#endif
#ifndef HAS_UNLIT
#define HAS_UNLIT 1
#endif
#ifndef HAS_POINT
#define HAS_POINT 1
#endif
#ifndef HAS_DIRECTIONAL
#define HAS_DIRECTIONAL 1
#endif
#ifndef HAS_SPOT
#define HAS_SPOT 1
#endif
#ifndef CONST_ATTENUATION  // every point and spot light has c2 = c3 = 0: f_att is one number
#define CONST_ATTENUATION 0
#endif
#ifndef HAS_RANGE  // some point or spot light has a range (SPEC s.1's window)
#define HAS_RANGE 1
#endif
#ifndef HAS_GLTF  // some point or spot light falls off as glTF's (SPEC s.1's falloff "gltf")
#define HAS_GLTF 0
#endif
#ifndef ONE_MATERIAL  // the scene has one material: every lane reads the same record
#define ONE_MATERIAL 0
#endif
#ifndef N_CASES  // (model, shininess) pairs compiled with a constant shininess: CASE<i>_MODEL, CASE<i>_S
#define N_CASES 0
#endif
#ifndef RUNTIME_LOOPS  // some lit material has no case: the loops reading the shininess at run time are needed
#define RUNTIME_LOOPS 1
#endif
#if !RUNTIME_LOOPS && N_CASES < 1
#error "RUNTIME_LOOPS=0 needs N_CASES >= 1"
#endif

// The light loop is compiled once per way a packet can be shaded (shade_lights' MODEL and S):
// with one specular model or several (SPEC_MIXED: per-lane selects), with the shininess read at
// run time (S_RUNTIME) or a compile-time constant.
#define SPEC_MIXED (-1)
#define S_RUNTIME (-1)

// What the light loops need to know of the surface at each lane.
typedef struct {
  vec3N n, V;
  vec3N R_V;  // V mirrored about n, 2 (n.V) n - V: Phong's R.V is L.R_V
  floatN nV, rcp_nV;
  floatN s;  // shininess
  int s_int;  // the shininess where it is an integer in [0, 4096] (the same for every lane), else -1
  intN model;
  floatN inv_m2, ct_norm;
  vec3N f0;
  bool any_phong, any_blinn, any_ct;  // does any lane use the model
#if N_CUSTOM
  vec3N kdT, ks;  // a custom model's inputs (kd T per lane, ks), and its material's parameters
  float p[8];
#endif
} Surface;

// Per-lane material parameter p: one broadcast load where the packet has one material (the
// common case), a gather otherwise.
inline floatN material_param(__global const float* restrict materials, const int* idx, bool uniform, int p) {
  if (uniform) return (floatN)(materials[idx[0] * MAT_STRIDE + p]);
  float a[LANES];
  for (int k = 0; k < LANES; ++k) a[k] = materials[idx[k] * MAT_STRIDE + p];
  return VLOADF(0, a);
}
inline vec3N material_rgb(__global const float* restrict materials, const int* idx, bool uniform, int p) {
  return v3(material_param(materials, idx, uniform, p), material_param(materials, idx, uniform, p + 1),
            material_param(materials, idx, uniform, p + 2));
}

// The way to a light from the lanes' points: D = Q - P, not normalised, its length d and 1 / d.
// The terms below take what they need of these: the diffuse term n.D / d, Phong and Blinn-Phong
// scale-free forms of D (no unit L, so the division 1 / d runs beside them, not before them);
// only Cook-Torrance and a spot's cone form L = D / d. Directional lights and the exact path
// pass a unit D with d = 1.
typedef struct {
  vec3N D;
  floatN d, inv;
} Toward;

// A point or spot light's D and f_att (returned), from the first 14 floats of its record: Q - P
// as (hi - P) + lo; constant attenuation is one number the host computed.
// ROBUST (a compile-time constant) 0: the fast path, exact to float rounding where d^2 lies in
// [2^-100, 2^100]; the range of d^2 over the lights is kept in *lo and *hi, and a packet where
// it leaves that range is shaded again with 1: exact for every input (a light at the point has
// L = n, a light 1e30 away is scaled before its length is taken).
inline ALWAYS_INLINE floatN toward_light(__global const float* l, vec3N P, vec3N n, Toward* w, const int ROBUST,
                                         floatN* lo, floatN* hi) {
  const vec3N D = v3_add(v3_sub(v3s(l[LP_POS_HI], l[LP_POS_HI + 1], l[LP_POS_HI + 2]), P),
                               v3s(l[LP_POS_LO], l[LP_POS_LO + 1], l[LP_POS_LO + 2]));
  floatN d, d2 = 0.0f;
  if (ROBUST) {
    w->D = direction_to(D, n, &d);
    w->d = w->inv = (floatN)(1.0f);
  } else {
    d2 = v3_dot(D, D);
    // Selects, not fmin/fmax: those keep IEEE NaN rules that cost a compare and a blend each,
    // and d2 is never NaN here (finite P, finite lights).
    *lo = select(*lo, d2, d2 < *lo);
    *hi = select(*hi, d2, d2 > *hi);
    w->D = D;
    d = length_and_inverse(d2, &w->inv);
    w->d = d;
  }
#if CONST_ATTENUATION
  floatN f = (floatN)(l[LP_F_CONST]);
#else
  floatN f = l[LP_IS_CONST] > 0.0f ? (floatN)(l[LP_F_CONST])
                                   : attenuation(d, l[LP_ATT], l[LP_ATT + 1], l[LP_ATT + 2], -l[LP_IS_CONST]);
#endif
#if HAS_RANGE
  // SPEC s.1's window max(0, 1 - (d/r)^4)^2 with q = (d/r)^2; LP_INV_RANGE = 1/r and LP_INV_RANGE2 = 1/r^2 are 0
  // without a range, which gives q = 0 and a window of exactly 1. The exact path forms q from d
  // (d^2 may overflow there).
  // A light without a range (1/r = 0) skips it: a branch the same way for every lane, cheaper than the
  // window's five operations where (the general variant) most lights have none.
  if (l[LP_INV_RANGE] != 0.0f) {
    const floatN q = ROBUST ? (d * l[LP_INV_RANGE]) * (d * l[LP_INV_RANGE]) : d2 * l[LP_INV_RANGE2];
    const floatN t = fmax(fma(-q, q, 1.0f), 0.0f);
#if HAS_GLTF
    // A gltf light's window is t itself (LP_F_CONST < 0 marks it: layout.h).
    f = f * (l[LP_F_CONST] < 0.0f ? t : t * t);
#else
    f = f * (t * t);
#endif
  }
#endif
  return f;
}

// Adds one light's terms: `scale` is f_att (times the spot factor), w the way to the light.
// MODEL and S are compile-time constants (see SPEC_MIXED): the branches on them fold away.
inline ALWAYS_INLINE void add_light(const Surface* sf, const Toward* w, floatN scale, float ir, float ig, float ib,
                                    vec3N* diffuse, vec3N* specular, const int MODEL, const int S) {
  const floatN nD = v3_dot(sf->n, w->D);  // d n.L
  const intN front = nD > 0.0f;  // SPEC: no highlight from a light behind the surface
  const vec3N Ip = v3s(ir, ig, ib);
#if N_CUSTOM && !FP64
  // A custom model (model.cl) gives the light's whole colour from unit n, L, V. SPEC s.1: where
  // n.L <= 0 or f_att is 0 the light adds exactly 0, whatever the model returns (a select of
  // the model's value, not a product with 0, which would keep a NaN).
  if (MODEL >= SPEC_CUSTOM) {
    ModelInput in;
    in.n = sf->n;
    in.L = v3_scale(w->D, w->inv);
    in.V = sf->V;
    in.nL = nD * w->inv;
    in.nV = sf->nV;
    in.kdT = sf->kdT;
    in.ks = sf->ks;
    for (int j = 0; j < 8; ++j) in.p[j] = sf->p[j];
    const intN on = front & (scale != 0.0f);
    const vec3N c = v3_select(v3s(0.0f, 0.0f, 0.0f), custom_model(MODEL - SPEC_CUSTOM, in), on);
    *diffuse = v3(fma(c.x, ir * scale, diffuse->x), fma(c.y, ig * scale, diffuse->y), fma(c.z, ib * scale, diffuse->z));
    return;
  }
#endif
  *diffuse = v3_fma(Ip, fmax(nD, 0.0f) * (scale * w->inv), *diffuse);
  if (MODEL == SPEC_NONE) return;

  // Phong's and Blinn-Phong's S (brdf.cl), one of them or, mixed, each lane's.
  floatN spec = 0.0f;
#if HAS_PHONG
  if (MODEL == SPEC_PHONG || (MODEL == SPEC_MIXED && sf->any_phong)) {
    const floatN p = phong_specular(w->D, w->d, w->inv, sf->R_V, sf->s, sf->s_int, S);
    spec = MODEL == SPEC_MIXED ? select(spec, p, sf->model == SPEC_PHONG) : p;
  }
#endif
#if HAS_BLINN_PHONG
  if (MODEL == SPEC_BLINN_PHONG || (MODEL == SPEC_MIXED && sf->any_blinn)) {
    const floatN p = blinn_phong_specular(w->D, w->d, nD, sf->n, sf->V, sf->nV, sf->s, sf->s_int, S);
    spec = MODEL == SPEC_MIXED ? select(spec, p, sf->model == SPEC_BLINN_PHONG) : p;
  }
#endif
#if HAS_COOK_TORRANCE
  // Cook-Torrance's S is RGB (brdf.cl) and takes unit L and H.
  if (MODEL == SPEC_COOK_TORRANCE || (MODEL == SPEC_MIXED && sf->any_ct)) {
    const vec3N L = v3_scale(w->D, w->inv);
    const floatN nL = nD * w->inv;
    const vec3N Hv = v3_add(L, sf->V);
    const floatN h2 = v3_dot(Hv, Hv);
    const intN h_valid = h2 > 0.0f;  // L + V = 0: no halfway vector
    // |L + V| below 2^-50 gives H no meaningful direction in float; the clamp keeps rsqrt_fast
    // in its range (the reference marks such pixels as ill-conditioned).
    const floatN inv_h = rsqrt_fast(fmax(h2, 0x1p-100f));
    const vec3N H = v3_scale(Hv, inv_h);
    const vec3N F = cook_torrance(sf->n, H, 0.5f * h2 * inv_h, h_valid, nL, sf->nV, sf->rcp_nV, sf->inv_m2,
                                  sf->ct_norm, sf->f0);
    intN on = front;
    if (MODEL == SPEC_MIXED) on = on & (sf->model == SPEC_COOK_TORRANCE);
    *specular = v3_fma(v3_mul(Ip, F), select((floatN)(0.0f), scale, on), *specular);
  }
#endif
  if (MODEL == SPEC_COOK_TORRANCE) return;
  spec = select((floatN)(0.0f), spec, front);
  *specular = v3_fma(Ip, scale * spec, *specular);
}

// Blocked summation. Each light's terms go into a block's partial sums (d, s below), and a
// block's sums into the packet's totals when the next light's index in the scene's array (not
// in a tile's list) passes a multiple of SUM_BLOCK (layout.h). The plain sum of n non-negative
// terms can lose (n - 1) u of the total, 6e-4 at 10,000 lights where a bright light comes first
// (the stability catalogue's case 6b loses 6.3e-5 to it); blocked, at most (SUM_BLOCK - 1 + n /
// SUM_BLOCK) u: 1.3e-5 at 10,000. Up to SUM_BLOCK lights it is the plain sum, bit for bit. The
// blocks follow the scene's indices, so a culled tile's list, which leaves out lights whose
// terms are exactly 0, sums each block's lights as the unculled frame does: the same bits.
// Cost: a scalar compare per light, six additions per block.
//
// A block's sums d and s, added to the packet's totals and restarted.
inline ALWAYS_INLINE void sum_flush(vec3N* d, vec3N* s, vec3N* diffuse, vec3N* specular) {
  *diffuse = v3_add(*diffuse, *d);
  *specular = v3_add(*specular, *s);
  *d = *s = v3s(0.0f, 0.0f, 0.0f);
}

// The lights a packet takes (choose_lights): the scene's three arrays, sorted by type, and for
// the point lights and the spots either all of the array or, where `indexed` (`spot_indexed`),
// those of the n_point (n_spot) listed in point_index (spot_index), a tile's list (cull.cl) in
// the array's order, whose row mark (point_rows, spot_rows) has one of the packet's row_bits.
typedef struct {
  __global const float* point_lights;
  __global const float* directional_lights;
  __global const float* spot_lights;
  __global const int* point_index;
  __global const int* spot_index;
  __global const ushort* point_rows;
  __global const ushort* spot_rows;
  int n_point, n_directional, n_spot;
  bool indexed, spot_indexed;
  uint row_bits;
} Lights;

// The point lights' terms. Software-pipelined: each iteration takes the way to the next light
// (a square root and a division deep) beside this light's terms, so that the two chains overlap
// in the core's window (the loop is bound by their latency, not by its operation count:
// docs/PERFORMANCE.md). The last iteration recomputes its own light instead of branching. A
// tile's list skips, by a scalar scan, the lights whose row mark misses the packet's rows: they
// would add +0 (cull.cl), so the sums keep their bits.
inline ALWAYS_INLINE void add_point_lights(const Surface* sf, vec3N P, __global const float* restrict point_lights,
                                           int n_point, __global const int* restrict point_index,
                                           __global const ushort* restrict point_rows, uint row_bits, bool indexed,
                                           vec3N* diffuse, vec3N* specular, const int MODEL, const int S,
                                           const int ROBUST, floatN* lo, floatN* hi) {
#define POINT_INDEX(i) (indexed ? point_index[i] : (i))
#define NEXT_LISTED(j) \
  while (indexed && (j) < n_point && (point_rows[j] & row_bits) == 0) ++(j)
  int i = 0;
  NEXT_LISTED(i);
  if (i < n_point) {
    Toward w_next;
    floatN f_next = toward_light(point_lights + POINT_INDEX(i) * POINT_STRIDE, P, sf->n, &w_next, ROBUST, lo, hi);
    vec3N d = v3s(0.0f, 0.0f, 0.0f), s = d;
    // Blocks of the scene's indices: a block's sums go to the totals where the next light's
    // index passes a multiple of SUM_BLOCK (or at the end).
    int block = POINT_INDEX(i) / SUM_BLOCK;
    while (i < n_point) {
      int j = i + 1;
      NEXT_LISTED(j);
      __global const float* l = point_lights + POINT_INDEX(i) * POINT_STRIDE;
      const Toward w = w_next;
      const floatN f = f_next;
      f_next = toward_light(point_lights + POINT_INDEX(j < n_point ? j : i) * POINT_STRIDE, P, sf->n, &w_next,
                            ROBUST, lo, hi);
      add_light(sf, &w, f, l[LP_IP], l[LP_IP + 1], l[LP_IP + 2], &d, &s, MODEL, S);
      const int next_block = j < n_point ? POINT_INDEX(j) / SUM_BLOCK : -1;
      if (next_block != block) {
        sum_flush(&d, &s, diffuse, specular);
        block = next_block;
      }
      i = j;
    }
  }
#undef NEXT_LISTED
#undef POINT_INDEX
}

// The directional lights' terms: a unit D toward the light, d = 1 and no attenuation.
inline ALWAYS_INLINE void add_directional_lights(const Surface* sf, __global const float* restrict directional_lights,
                                                 int n_directional, vec3N* diffuse, vec3N* specular, const int MODEL,
                                                 const int S) {
  if (n_directional > 0) {
    vec3N d = v3s(0.0f, 0.0f, 0.0f), s = d;
    for (int i = 0; i < n_directional; ++i) {
      if (i > 0 && i % SUM_BLOCK == 0) sum_flush(&d, &s, diffuse, specular);
      __global const float* l = directional_lights + i * DIRECTIONAL_STRIDE;
      Toward w;
      w.D = v3s(l[LD_L], l[LD_L + 1], l[LD_L + 2]);
      w.d = w.inv = (floatN)(1.0f);
      add_light(sf, &w, (floatN)(1.0f), l[LD_IP], l[LD_IP + 1], l[LD_IP + 2], &d, &s, MODEL, S);
    }
    sum_flush(&d, &s, diffuse, specular);
  }
}

// A spot's cone factor at the lanes, given the way w to it: cos_a = (-L).D; 1 - cos_a =
// |L + D|^2 / 2 without cancellation; inside the cone where 1 - cos_a <= 1 - cos(cutoff), which
// the host computed in double.
inline ALWAYS_INLINE floatN spot_cone(__global const float* l, const Toward* w) {
  const vec3N L = v3_scale(w->D, w->inv);
  const vec3N LD = v3_add(L, v3s(l[LS_DIR], l[LS_DIR + 1], l[LS_DIR + 2]));
  const floatN t = 0.5f * v3_dot(LD, LD);
#if HAS_GLTF
  // A gltf spot's ramp, s (1 - cos(outer) - t): SPEC's cos_a s + o with 1 - cos_a as t above.
  if (l[LS_SLOPE] > 0.0f) {
    const floatN a = clamp(l[LS_SLOPE] * (l[LS_T_CUT] - t), 0.0f, 1.0f);
    return a * a;
  }
#endif
  return select((floatN)(0.0f), pow_one_minus(fmin(t, 1.0f), (floatN)(l[LS_EXPONENT])), t <= l[LS_T_CUT]);
}

// The spots' terms: a point light's, times the cone factor. A block ends where the scene's
// index passes a multiple of SUM_BLOCK, as for the point lights.
inline ALWAYS_INLINE void add_spot_lights(const Surface* sf, vec3N P, __global const float* restrict spot_lights,
                                          int n_spot, __global const int* restrict spot_index,
                                          __global const ushort* restrict spot_rows, uint row_bits,
                                          bool spot_indexed, vec3N* diffuse, vec3N* specular, const int MODEL,
                                          const int S, const int ROBUST, floatN* lo, floatN* hi) {
  vec3N d = v3s(0.0f, 0.0f, 0.0f), s = d;
  int block = n_spot > 0 ? (spot_indexed ? spot_index[0] : 0) / SUM_BLOCK : 0;
  for (int i = 0; i < n_spot; ++i) {
    if (spot_indexed && (spot_rows[i] & row_bits) == 0) continue;  // +0 at the packet's rows
    const int k = spot_indexed ? spot_index[i] : i;
    if (k / SUM_BLOCK != block) {
      sum_flush(&d, &s, diffuse, specular);
      block = k / SUM_BLOCK;
    }
    __global const float* l = spot_lights + k * SPOT_STRIDE;
    Toward w;
    const floatN f = toward_light(l, P, sf->n, &w, ROBUST, lo, hi);
    const floatN cone = spot_cone(l, &w);
    add_light(sf, &w, f * cone, l[LP_IP], l[LP_IP + 1], l[LP_IP + 2], &d, &s, MODEL, S);
  }
  if (n_spot > 0) sum_flush(&d, &s, diffuse, specular);
}

// Every light's terms at the packet, summed into diffuse and specular. Lights come sorted by
// type, so no loop branches on it; a type the scene lacks is compiled out. ROBUST, lo and hi
// are toward_light's.
inline ALWAYS_INLINE void shade_lights(const Surface* sf, vec3N P, const Lights* lights, vec3N* diffuse,
                                       vec3N* specular, const int MODEL, const int S, const int ROBUST, floatN* lo,
                                       floatN* hi) {
#if HAS_POINT
  add_point_lights(sf, P, lights->point_lights, lights->n_point, lights->point_index, lights->point_rows,
                   lights->row_bits, lights->indexed, diffuse, specular, MODEL, S, ROBUST, lo, hi);
#endif
#if HAS_DIRECTIONAL
  add_directional_lights(sf, lights->directional_lights, lights->n_directional, diffuse, specular, MODEL, S);
#endif
#if HAS_SPOT
  add_spot_lights(sf, P, lights->spot_lights, lights->n_spot, lights->spot_index, lights->spot_rows,
                  lights->row_bits, lights->spot_indexed, diffuse, specular, MODEL, S, ROBUST, lo, hi);
#endif
}

// The exact path's model: SPEC_MIXED (each lane's, read at run time), or the custom model itself.
#if N_CUSTOM
#define ROBUST_MODEL(M) ((M) >= SPEC_CUSTOM ? (M) : SPEC_MIXED)
#else
#define ROBUST_MODEL(M) SPEC_MIXED
#endif

// The lights with the fast light directions; a packet where some lane's light distance left
// their range (a light at the point or 1e30 away: rare) is shaded again, exactly.
inline ALWAYS_INLINE void shade_lights_checked(const Surface* sf, vec3N P, const Lights* lights, vec3N* diffuse,
                                               vec3N* specular, const int MODEL, const int S) {
  floatN lo = FLT_MAX, hi = 0.0f;
  shade_lights(sf, P, lights, diffuse, specular, MODEL, S, 0, &lo, &hi);
  if (ANY((lo < 0x1p-100f) | (hi > 0x1p100f))) {
    *diffuse = *specular = v3s(0.0f, 0.0f, 0.0f);
    shade_lights(sf, P, lights, diffuse, specular, ROBUST_MODEL(MODEL), S_RUNTIME, 1, &lo, &hi);
  }
}

// The fp64 precision mode has its own kernel of this name (shade_fp64.cl).
#ifndef FP64
#define FP64 0
#endif
#if !FP64
// The packet's point lights and spots: its tile's lists where the frame is culled (cull.cl)
// and the packet lies in one tile (always, where the width is a multiple of LANES), those of
// them whose row marks have one of the packet's rows; else all of them. Pixels [base, last]
// are the packet's. A packet that runs past a row's end into the next row lies in one tile
// only where the frame is one tile wide: elsewhere it crosses the row's last tiles and the next
// row's first ones, whatever tiles its first and last pixels are in (a packet from x = 8 of one
// row to x = 0 of the next, in a frame 23 wide, holds pixels of both tile columns).
inline ALWAYS_INLINE void choose_lights(int base, int last, int width, int culled,
                                        __global const int* restrict tile_heads,
                                        __global const int* restrict tile_lists, Lights* lights) {
  if (culled) {
    const int y0 = base / width, y1 = last / width;
    const int tx0 = (base - y0 * width) / CULL_TILE, tx1 = (last - y1 * width) / CULL_TILE;
    const bool one_column = width <= CULL_TILE;
    if (y0 / CULL_TILE == y1 / CULL_TILE && tx0 == tx1 && (y0 == y1 || one_column)) {
      const int tile = (y0 / CULL_TILE) * ((width - 1) / CULL_TILE + 1) + tx0;
      __global const int* head = tile_heads + CULL_HEAD_INTS * tile;
      lights->n_point = head[H_POINTS];
      lights->n_spot = head[H_SPOTS];
      lights->point_index = tile_lists + head[H_OFFSET];
      lights->spot_index = lights->point_index + lights->n_point;
      lights->point_rows = (__global const ushort*)(lights->spot_index + lights->n_spot);
      lights->spot_rows = lights->point_rows + lights->n_point;
      // Rows y0 % CULL_TILE to y1 % CULL_TILE of the tile (more than one in a frame narrower
      // than a packet).
      lights->row_bits = (2u << (y1 % CULL_TILE)) - (1u << (y0 % CULL_TILE));
      lights->indexed = lights->spot_indexed = true;
    }
  }
}

// Software prefetch of the planes PF_AHEAD packets ahead (1 KiB per plane at 16 lanes), for the
// x86 CPU devices (PoCL) whose global pointers are plain addresses: each packet reads 9 to 11
// streams, more than the hardware prefetcher keeps ahead of, and a frame with few lights
// otherwise waits on them (docs/PERFORMANCE.md). A prefetch past the end of a plane does not
// fault. The image's lines of that packet are fetched for writing (prefetchw): each of the
// packet's whole-line stores otherwise waits for its line's read from memory.
inline ALWAYS_INLINE void prefetch_packet(int packet, __global const gplane* px, __global const gplane* py,
                                          __global const gplane* pz, __global const gplane* nx,
                                          __global const gplane* ny, __global const gplane* nz,
                                          __global const int* mat, __global const gplane* u0,
                                          __global const gplane* v0, __global const uchar* out, int out_format) {
#if PREFETCH
#define PF(p) __builtin_prefetch((const void*)(size_t)((p) + GAT((size_t)(packet + PF_AHEAD) * LANES)))
  PF(px); PF(py); PF(pz); PF(nx); PF(ny); PF(nz); PF(mat);
  {
    const size_t bytes = (size_t)(out_format == OUT_SRGB8   ? OUT_SRGB8_BYTES
                                  : out_format == OUT_HALF4 ? OUT_HALF4_BYTES
                                                            : OUT_FLOAT4_BYTES) * LANES;
    __global const uchar* o = out + bytes * (size_t)(packet + PF_AHEAD);
    for (size_t k = 0; k < bytes; k += 64) __builtin_prefetch((const void*)(size_t)(o + k), 1);
  }
#if HAS_TEXTURES
  PF(u0); PF(v0);
#endif
#undef PF
#endif
}

// What the G-buffer gives a packet's lanes (load_surface).
typedef struct {
  vec3N P, N;  // position and normal; background lanes hold a harmless surface instead
  intN m;  // material index; background and bad-material lanes hold a surface lane's
  intN bg;  // SPEC s.1's background lanes
  intN bad_material;  // surface lanes whose material index is out of range
  bool any_skip;  // some lane is background or has a bad material
} GBufferLanes;

// The packet's position, normal and material index at each lane, from the planes (or the
// position from depth, gbuffer.cl), and its background and bad-material lanes.
inline ALWAYS_INLINE void load_surface(int packet, int base, int n_pixels, __global const gplane* restrict px,
                                       __global const gplane* restrict py, __global const gplane* restrict pz,
                                       __global const gplane* restrict nx, __global const gplane* restrict ny,
                                       __global const gplane* restrict nz, __global const int* restrict mat,
                                       int n_materials, int width, int row0, int frame_height, float16 recon_hi,
                                       float16 recon_lo, float4 eye_hi, float4 eye_lo, GBufferLanes* g) {
#if POSITION_FROM == 0
  vec3N P = v3(load_plane(px, packet, n_pixels), load_plane(py, packet, n_pixels), load_plane(pz, packet, n_pixels));
#else
  // Position from depth (gbuffer.cl): the px plane holds the depth.
  vec3N P;
  intN depth_bg;
  {
    float rh[16], rl[16];
    vstore16(recon_hi, 0, rh);
    vstore16(recon_lo, 0, rl);
    const floatN z = load_plane(px, packet, n_pixels);
    floatN xs, ys;
    packet_pixels(base, width, row0, &xs, &ys);
    DEPTH_POSITION(floatN, z, xs, ys, (float)width, (float)frame_height, rh, rl, eye_hi, eye_lo, P.x, P.y, P.z);
    depth_bg = DEPTH_BACKGROUND(floatN, z);
  }
#endif
#if OCT_NORMALS
  vec3N N = octahedral_decode(load_plane(nx, packet, n_pixels), load_plane(ny, packet, n_pixels));
#else
  vec3N N = v3(load_plane(nx, packet, n_pixels), load_plane(ny, packet, n_pixels), load_plane(nz, packet, n_pixels));
#endif
  intN m = load_plane_int(mat, packet, n_pixels);

  // SPEC s.1: background where N is zero or P or N is not finite. Those lanes are given a
  // harmless surface so that nothing below makes NaNs; their result is replaced at the end.
  const intN finite = FINITE(P.x) & FINITE(P.y) & FINITE(P.z) & FINITE(N.x) & FINITE(N.y) & FINITE(N.z);
#if POSITION_FROM == 0
  const intN bg = (finite == 0) | ((N.x == 0.0f) & (N.y == 0.0f) & (N.z == 0.0f));
#else
  const intN bg = (finite == 0) | ((N.x == 0.0f) & (N.y == 0.0f) & (N.z == 0.0f)) | depth_bg;
#endif
  P = v3_select(P, v3s(0.0f, 0.0f, 0.0f), bg);
  N = v3_select(N, v3s(0.0f, 0.0f, 1.0f), bg);
  const intN bad_material = ((m < 0) | (m >= n_materials)) & (bg == 0);
  // Background lanes (and the error lanes) take the material of one of the packet's surface
  // lanes, so that a packet at a silhouette against the sky still has one material: their result
  // is replaced at the end anyway.
  const intN skip = bg | bad_material;
  const bool any_skip = ANY(skip);
  if (any_skip) {
#if LANES > 1 && !(defined(NO_VECTOR_REDUCE) && NO_VECTOR_REDUCE) && defined(__clang__) && defined(__has_builtin) && \
    __has_builtin(__builtin_reduce_min)
    // The least material index of the surface lanes (0 where there are none): a reduction, not
    // a lane loop whose branches follow a silhouette's ragged edge.
    const int least = __builtin_reduce_min(select(m, (intN)(INT_MAX), skip));
    const int first = least == INT_MAX ? 0 : least;
#else
    int mm[LANES], sk[LANES];
    VSTOREI(m, 0, mm);
    VSTOREI(skip, 0, sk);
    int first = 0;
    for (int k = LANES - 1; k >= 0; --k)
      if (!sk[k]) first = mm[k];
#endif
    m = select(m, (intN)(first), skip);
  }
  g->P = P;
  g->N = N;
  g->m = m;
  g->bg = bg;
  g->bad_material = bad_material;
  g->any_skip = any_skip;
}

// T: SPEC s.3. The host stores w = mix where both textures are present, 0 for tex0 alone, 1
// for tex1 alone; a lane without a texture samples 1.
inline ALWAYS_INLINE vec3N texture_colour(__global const float* restrict materials, const int* idx, bool uniform,
                                          __global const gplane* restrict u0, __global const gplane* restrict v0,
                                          __global const gplane* restrict u1, __global const gplane* restrict v1,
                                          int packet, int n_pixels, __global const int4* restrict tex_info,
                                          __global const float4* restrict texels) {
  vec3N T = v3s(1.0f, 1.0f, 1.0f);
#if HAS_TEXTURES
  const intN tex0 = TO_INTN(material_param(materials, idx, uniform, M_TEX0));
  const floatN w = material_param(materials, idx, uniform, M_MIX);
  const vec3N A = sample_texture(tex0, u0, v0, packet, n_pixels, tex_info, texels);
#if HAS_TWO_TEXTURES
  const intN tex1 = TO_INTN(material_param(materials, idx, uniform, M_TEX1));
  const vec3N B = sample_texture(tex1, u1, v1, packet, n_pixels, tex_info, texels);
  const vec3N mixed = v3_add(v3_scale(A, 1.0f - w), v3_scale(B, w));
  T = v3_select(v3_select(mixed, A, w == 0.0f), B, w == 1.0f);
#else
  T = A;
#endif
#endif
  return T;
}

// The light loops' view of the surface: unit n and V, n.V and V mirrored about n.
inline ALWAYS_INLINE void surface_geometry(Surface* sf, vec3N N, vec3N P, float4 eye_hi, float4 eye_lo) {
  floatN length;  // not needed here
  sf->n = direction_to(N, v3s(0.0f, 0.0f, 1.0f), &length);
  // V = (E - P) / |E - P|; an eye at the point has V = n.
  const vec3N toE = v3_add(v3_sub(v3s(eye_hi.x, eye_hi.y, eye_hi.z), P), v3s(eye_lo.x, eye_lo.y, eye_lo.z));
  sf->V = direction_to(toE, sf->n, &length);
  sf->nV = v3_dot(sf->n, sf->V);
  sf->R_V = v3_fma(sf->n, 2.0f * sf->nV, v3_scale(sf->V, -1.0f));
#if HAS_COOK_TORRANCE
  sf->rcp_nV = 1.0f / sf->nV;
#endif
}

// The material record mat_k's part of the surface (the same at every lane); returns its model id.
inline ALWAYS_INLINE int surface_material(Surface* sf, __global const float* mat_k) {
  const float shininess = mat_k[M_S];
  sf->s = (floatN)(shininess);
  sf->s_int = shininess == floor(shininess) && shininess >= 0.0f && shininess <= 4096.0f ? (int)(shininess) : -1;
  const int model = (int)(mat_k[M_MODEL]);
  sf->model = (intN)(model);
  sf->any_phong = model == SPEC_PHONG;
  sf->any_blinn = model == SPEC_BLINN_PHONG;
  sf->any_ct = model == SPEC_COOK_TORRANCE;
#if N_CUSTOM
  for (int j = 0; j < 8; ++j) sf->p[j] = mat_k[M_PARAMS + j];
#endif
#if HAS_COOK_TORRANCE
  sf->inv_m2 = (floatN)(mat_k[M_INV_M2]);
  sf->ct_norm = (floatN)(mat_k[M_CT_NORM]);
  sf->f0 = v3s(mat_k[M_F0], mat_k[M_F0 + 1], mat_k[M_F0 + 2]);
#endif
  return model;
}

// One material's light sums, by the loop compiled for it: its case's (the host made its
// shininess a constant, kase >= 1), else its model's loop with the shininess read at run time.
// The loops have no branch on the model and no per-lane select between models.
inline ALWAYS_INLINE void shade_case(const Surface* sf, vec3N P, const Lights* lights, int kase, int model,
                                     vec3N* d, vec3N* sp) {
#define LIGHTS(MODEL, S) shade_lights_checked(sf, P, lights, d, sp, MODEL, S)
#if N_CUSTOM
  // A custom model's case has its material's parameters as constants too (CASE<i>_P0 ..
  // CASE<i>_P7, 0 for the other cases), which the inlined model folds like a constant shininess.
#define CASE_LIGHTS(i)                                                                                  \
  {                                                                                                     \
    Surface sc = *sf;                                                                                   \
    if (CASE##i##_MODEL >= SPEC_CUSTOM) {                                                               \
      sc.p[0] = CASE##i##_P0, sc.p[1] = CASE##i##_P1, sc.p[2] = CASE##i##_P2, sc.p[3] = CASE##i##_P3;   \
      sc.p[4] = CASE##i##_P4, sc.p[5] = CASE##i##_P5, sc.p[6] = CASE##i##_P6, sc.p[7] = CASE##i##_P7;   \
    }                                                                                                   \
    shade_lights_checked(&sc, P, lights, d, sp, CASE##i##_MODEL, CASE##i##_S);                          \
  }
#else
#define CASE_LIGHTS(i) LIGHTS(CASE##i##_MODEL, CASE##i##_S)
#endif
#if !RUNTIME_LOOPS
  // Every lit material of the scene has a case (the host's RUNTIME_LOOPS=0; unlit lanes are
  // never shaded here): the run-time loops below are compiled out, and the clamp tells the
  // compiler that no other value comes. Each loop is a whole inlined copy of shade_lights, and
  // the unused ones would still take their share of the kernel's code and its cache
  // (docs/PERFORMANCE.md, RUNTIME_LOOPS).
  kase = clamp(kase, 1, N_CASES);
#endif
  switch (kase) {
#if N_CASES >= 1
    case 1: CASE_LIGHTS(1); break;
#endif
#if N_CASES >= 2
    case 2: CASE_LIGHTS(2); break;
#endif
#if N_CASES >= 3
    case 3: CASE_LIGHTS(3); break;
#endif
#if N_CASES >= 4
    case 4: CASE_LIGHTS(4); break;
#endif
#if N_CASES >= 5
    case 5: CASE_LIGHTS(5); break;
#endif
#if N_CASES >= 6
    case 6: CASE_LIGHTS(6); break;
#endif
#if N_CASES >= 7
    case 7: CASE_LIGHTS(7); break;
#endif
#if N_CASES >= 8
    case 8: CASE_LIGHTS(8); break;
#endif
    default:
#if RUNTIME_LOOPS
      switch (model) {
#if HAS_PHONG
        case SPEC_PHONG: LIGHTS(SPEC_PHONG, S_RUNTIME); break;
#endif
#if HAS_BLINN_PHONG
        case SPEC_BLINN_PHONG: LIGHTS(SPEC_BLINN_PHONG, S_RUNTIME); break;
#endif
#if HAS_COOK_TORRANCE
        case SPEC_COOK_TORRANCE: LIGHTS(SPEC_COOK_TORRANCE, S_RUNTIME); break;
#endif
#if N_CUSTOM >= 1
        case SPEC_CUSTOM + 0: LIGHTS(SPEC_CUSTOM + 0, S_RUNTIME); break;
#endif
#if N_CUSTOM >= 2
        case SPEC_CUSTOM + 1: LIGHTS(SPEC_CUSTOM + 1, S_RUNTIME); break;
#endif
#if N_CUSTOM >= 3
        case SPEC_CUSTOM + 2: LIGHTS(SPEC_CUSTOM + 2, S_RUNTIME); break;
#endif
#if N_CUSTOM >= 4
        case SPEC_CUSTOM + 3: LIGHTS(SPEC_CUSTOM + 3, S_RUNTIME); break;
#endif
#if N_CUSTOM >= 5
        case SPEC_CUSTOM + 4: LIGHTS(SPEC_CUSTOM + 4, S_RUNTIME); break;
#endif
#if N_CUSTOM >= 6
        case SPEC_CUSTOM + 5: LIGHTS(SPEC_CUSTOM + 5, S_RUNTIME); break;
#endif
#if N_CUSTOM >= 7
        case SPEC_CUSTOM + 6: LIGHTS(SPEC_CUSTOM + 6, S_RUNTIME); break;
#endif
#if N_CUSTOM >= 8
        case SPEC_CUSTOM + 7: LIGHTS(SPEC_CUSTOM + 7, S_RUNTIME); break;
#endif
        default: LIGHTS(SPEC_NONE, S_RUNTIME); break;
      }
#endif
      break;
  }
#undef LIGHTS
#undef CASE_LIGHTS
}

// A custom model's extra parameters of shade_by_material: T (for kd T) and the direct sum.
#if N_CUSTOM
#define CUSTOM_PARAMS , vec3N T, vec3N* direct
#define CUSTOM_ARGS , T, &direct
#else
#define CUSTOM_PARAMS
#define CUSTOM_ARGS
#endif

// The light sums at the `shaded` lanes, once per material of the packet (most packets have
// one): lanes of material mk take the sums of mk's loop. idx holds m's lanes; `uniform`: they
// are all idx[0].
inline ALWAYS_INLINE void shade_by_material(vec3N N, vec3N P, float4 eye_hi, float4 eye_lo,
                                            __global const float* restrict materials, const int* idx, bool uniform,
                                            intN m, intN shaded, const Lights* lights, vec3N* diffuse,
                                            vec3N* specular CUSTOM_PARAMS) {
  Surface sf;
  surface_geometry(&sf, N, P, eye_hi, eye_lo);
  intN todo = shaded;
  for (;;) {
    int mk = idx[0];
    if (!uniform) {
      int t[LANES];
      VSTOREI(todo, 0, t);
      for (int k = LANES - 1; k >= 0; --k)
        if (t[k]) mk = idx[k];
    }
    __global const float* mat_k = materials + mk * MAT_STRIDE;
    const int model = surface_material(&sf, mat_k);
#if N_CUSTOM
    if (model >= SPEC_CUSTOM) {
      sf.kdT = v3_mul(v3s(mat_k[M_KD], mat_k[M_KD + 1], mat_k[M_KD + 2]), T);
      sf.ks = v3s(mat_k[M_KS], mat_k[M_KS + 1], mat_k[M_KS + 2]);
    }
#endif
    vec3N d = v3s(0.0f, 0.0f, 0.0f), sp = v3s(0.0f, 0.0f, 0.0f);
    shade_case(&sf, P, lights, (int)(mat_k[M_CASE]), model, &d, &sp);
#if N_CUSTOM
    // A custom model's sum is the lights' whole colour: it goes to `direct`, not through kd T.
    vec3N dd = v3s(0.0f, 0.0f, 0.0f);
    if (model >= SPEC_CUSTOM) {
      dd = d;
      d = v3s(0.0f, 0.0f, 0.0f);
    }
    if (uniform) *direct = dd;
    else *direct = v3_select(*direct, dd, m == mk);
#endif
    if (uniform) {
      *diffuse = d;
      *specular = sp;
      break;
    }
    const intN lanes = m == mk;
    *diffuse = v3_select(*diffuse, d, lanes);
    *specular = v3_select(*specular, sp, lanes);
    todo = todo & (lanes == 0);
    if (!ANY(todo)) break;
  }
}

// SPEC s.1's sum, I = Ia ka T + kd T diffuse + ks specular, at a packet with a lit lane; a
// material with "lit": false outputs T alone (SPEC).
inline ALWAYS_INLINE vec3N combine_terms(__global const float* restrict materials, const int* idx, bool uniform,
                                         vec3N T, intN lit, vec3N diffuse, vec3N specular, float4 ambient) {
  const vec3N ka = material_rgb(materials, idx, uniform, M_KA);
  const vec3N kd = material_rgb(materials, idx, uniform, M_KD);
  const vec3N ks = material_rgb(materials, idx, uniform, M_KS);
  const vec3N kaT = v3_mul(ka, T), kdT = v3_mul(kd, T);
  vec3N color = v3(fma(kaT.x, ambient.x, fma(kdT.x, diffuse.x, ks.x * specular.x)),
                   fma(kaT.y, ambient.y, fma(kdT.y, diffuse.y, ks.y * specular.y)),
                   fma(kaT.z, ambient.z, fma(kdT.z, diffuse.z, ks.z * specular.z)));
#if HAS_UNLIT
  color = v3_select(T, color, lit);
#endif
  return color;
}

// The packet's count pixels from base, the background colour at background lanes: its alpha is
// background.w, 0 unless the caller asked for an opaque background (SPEC s.6's 0 the default).
inline ALWAYS_INLINE void finish_packet(__global uchar* restrict out, int out_format,
                                        __global const float* restrict srgb_table, int base, int count, vec3N color,
                                        intN bg, float4 background) {
  color = v3_select(color, v3s(background.x, background.y, background.z), bg);
  const floatN alpha = select((floatN)(1.0f), (floatN)(background.w), bg);
  store_pixels(out, out_format, srgb_table, base, count, color.x, color.y, color.z, alpha);
}

// Packet `index` of the frame: pixels [index LANES, index LANES + LANES) of the n_pixels, the
// last packet cut short. Its statistics go to *counts (entry.cl adds them up).
inline ALWAYS_INLINE void shade_packet(const size_t index, PacketCounts* counts, SHADE_PARAMS) {
  // The index is tested against the packet count before anything is multiplied: the global size
  // is padded, and a padded packet's index * LANES could pass 2^31 on a frame near the host's
  // limit of 2^31 - 65 pixels. Past the test, base < n_pixels.
  if (n_pixels <= 0 || index >= (size_t)((n_pixels - 1) / LANES + 1)) return;
  const int packet = (int)index;
  const int base = packet * LANES;
  const int count = min(LANES, n_pixels - base);
  CHANNELS_OF(py, pz);  // interleaved targets: each plane at its channel (gbuffer.cl)
  CHANNELS_OF(ny, nz);
#if GSTRIDE == 4
  v0 += 1;
  u1 += 2;
  v1 += 3;
#endif

  Lights lights = {point_lights, directional_lights, spot_lights, tile_lists, tile_lists, 0, 0,
                   n_point_all,  n_directional,      n_spot_all,  false,      false,      0u};
  choose_lights(base, base + count - 1, width, culled, tile_heads, tile_lists, &lights);
  prefetch_packet(packet, px, py, pz, nx, ny, nz, mat, u0, v0, out, out_format);
  GBufferLanes g;
  load_surface(packet, base, n_pixels, px, py, pz, nx, ny, nz, mat, n_materials, width, row0, frame_height, recon_hi,
               recon_lo, eye_hi, eye_lo, &g);

  // Statistics the host reports: background pixels, and surface pixels whose material index is
  // out of range (an error the host raises; the pixel is shaded with material 0 meanwhile).
  if (g.any_skip) {
    const int count_bg = count_lanes(g.bg, count), count_bad = count_lanes(g.bad_material, count);
    counts->background += count_bg;
    counts->bad_material += count_bad;
  }

  // A packet of sky alone (a fifth to a third of a typical frame) is written now.
  if (ALL(g.bg)) {
    store_pixels(out, out_format, srgb_table, base, count, (floatN)(background.x), (floatN)(background.y),
                 (floatN)(background.z), (floatN)(background.w));
    return;
  }

  int idx[LANES];
  VSTOREI(g.m, 0, idx);
  const bool uniform = ONE_MATERIAL || ALL(g.m == idx[0]);
  const vec3N T = texture_colour(materials, idx, uniform, u0, v0, u1, v1, packet, n_pixels, tex_info, texels);

  const intN lit = material_param(materials, idx, uniform, M_LIT) != 0.0f;
  const intN shaded = lit & (g.bg == 0);
  vec3N color = T;  // a packet without a lit surface lane
  if (ANY(shaded)) {
#if HAS_TANGENT_MAPS
    // SPEC s.3: the bumped normal is the n of every rule of s.1 (lanes without a map keep N);
    // the ambient term alone (no lights) does not use n.
    if (lights.n_point + lights.n_directional + lights.n_spot > 0)
      g.N = mapped_normal(g.N, materials, idx, uniform, u0, v0, tx, ty, tz, tw, packet, n_pixels, tex_info, texels);
#endif
    // Without lights (a frame may have none: the light count is not part of the variant) the
    // result is the ambient term alone, and n, V and the loops are skipped.
    vec3N diffuse = v3s(0.0f, 0.0f, 0.0f), specular = v3s(0.0f, 0.0f, 0.0f);
#if N_CUSTOM
    vec3N direct = v3s(0.0f, 0.0f, 0.0f);
#endif
    if (lights.n_point + lights.n_directional + lights.n_spot > 0)
      shade_by_material(g.N, g.P, eye_hi, eye_lo, materials, idx, uniform, g.m, shaded, &lights, &diffuse,
                        &specular CUSTOM_ARGS);
    color = combine_terms(materials, idx, uniform, T, lit, diffuse, specular, ambient);
#if N_CUSTOM
    color = v3_add(color, direct);  // 0 at lanes of other materials and unlit lanes
#endif
#if HAS_LIGHT_MAP
    // SPEC s.1's ka T (Ia + LM): the light map's part added to the sum (zero where a material
    // has none; unlit lanes keep T).
    {
      const vec3N LM = light_map(materials, idx, uniform, u0, v0, u1, v1, packet, n_pixels, tex_info, texels);
      const vec3N kaT = v3_mul(material_rgb(materials, idx, uniform, M_KA), T);
      const vec3N lit_color = v3(fma(kaT.x, LM.x, color.x), fma(kaT.y, LM.y, color.y), fma(kaT.z, LM.z, color.z));
      color = v3_select(color, lit_color, lit);
    }
#endif
  }
  finish_packet(out, out_format, srgb_table, base, count, color, g.bg, background);
}

SHADE_KERNEL(shade_packet)
#endif  // !FP64
