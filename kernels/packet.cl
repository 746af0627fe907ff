// packet.cl: how the kernel runs, not what it computes. Each work-item shades a packet of LANES
// consecutive pixels held in OpenCL vector types (floatN): PoCL's implicit work-item loop does
// not vectorize a kernel with a light loop and math built-ins, explicit vectors do
// (docs/PERFORMANCE.md: 16-wide packets ran 50x faster than one pixel per work-item).
// LANES = 1 gives plain scalars for GPUs, where the hardware runs work-items in lockstep.
//
// Masks: comparisons return -1 per true lane for vectors but 1 for scalars, so masks are only
// combined with & and |, negated with `== 0`, and consumed by select() and ANY(); all of these
// read both conventions the same way.

// SPEC s.2 and s.3 ask some float32 expressions to be evaluated exactly as written (the nearest
// filter's texel index, the rounding error of 1 - t below): no silent a*b+c fusion. Where a
// fused multiply-add is wanted it is written as fma().
#pragma OPENCL FP_CONTRACT OFF

#ifndef LANES
#define LANES 16
#endif

// Functions whose compile-time arguments select their code (a light loop's model and
// shininess) must be inlined for those branches to fold; PoCL otherwise calls them.
// -DNO_ALWAYS_INLINE=1 leaves them to the compiler: always-inlining a function with restrict or
// struct-return parameters leaves llvm.experimental.noalias.scope.decl calls even in
// unoptimised code, which an IR interpreter may lack (oclgrind 21.10: docs/ROBUSTNESS-CHECKS.md).
#if defined(NO_ALWAYS_INLINE) && NO_ALWAYS_INLINE
#define ALWAYS_INLINE
#else
#define ALWAYS_INLINE __attribute__((always_inline))
#endif

// Whether x is a compile-time constant, to pick an unrolled form of code whose result is the
// same either way. -DNO_CONSTANT_P=1 answers no: unoptimised code keeps __builtin_constant_p as
// the llvm.is.constant intrinsic, which an IR interpreter may lack (oclgrind 21.10 with
// -cl-opt-disable: docs/ROBUSTNESS-CHECKS.md).
#if defined(NO_CONSTANT_P) && NO_CONSTANT_P
#define IS_CONSTANT(x) 0
#else
#define IS_CONSTANT(x) __builtin_constant_p(x)
#endif

#define CLS_CAT_(a, b) a##b
#define CLS_CAT(a, b) CLS_CAT_(a, b)

// Finiteness by the bits (exponent not all ones), for scalars (FINITE1) and packets (FINITE):
// the fast precision mode builds with -cl-fast-relaxed-math, which implies finite-math-only,
// under which the compiler may fold isfinite() to true and lose SPEC's background and
// texture-coordinate rules. Same result as isfinite() in every mode (0 or 1 for a scalar, 0 or
// -1 per lane for a vector).
#define FINITE1(x) ((as_int(x) & 0x7f800000) != 0x7f800000)
#define FINITE(x) ((CLS_CAT(as_int, LANES_SUFFIX)(x) & 0x7f800000) != 0x7f800000)
// Reinterpreting a packet's bits (for byte packing: shifts of unsigned words are defined).
#define AS_UINTN(x) CLS_CAT(as_uint, LANES_SUFFIX)(x)
#define AS_INTN(x) CLS_CAT(as_int, LANES_SUFFIX)(x)

#if LANES == 1
#define LANES_SUFFIX
typedef float floatN;
typedef int intN;
typedef uint uintN;
#define VLOADF(i, p) ((p)[i])
#define VLOADI(i, p) ((p)[i])
#define VSTOREF(v, i, p) ((p)[i] = (v))
#define VSTOREI(v, i, p) ((p)[i] = (v))
#define TO_INTN(x) convert_int(x)
#define TO_FLOATN(x) convert_float(x)
#define ANY(m) ((m) != 0)
#define ALL(m) ((m) != 0)
#else
#define LANES_SUFFIX LANES
typedef CLS_CAT(float, LANES) floatN;
typedef CLS_CAT(int, LANES) intN;
typedef CLS_CAT(uint, LANES) uintN;
#define VLOADF(i, p) CLS_CAT(vload, LANES)(i, p)
#define VLOADI(i, p) CLS_CAT(vload, LANES)(i, p)
#define VSTOREF(v, i, p) CLS_CAT(vstore, LANES)(v, i, p)
#define VSTOREI(v, i, p) CLS_CAT(vstore, LANES)(v, i, p)
#define TO_INTN(x) CLS_CAT(convert_int, LANES)(x)
#define TO_FLOATN(x) CLS_CAT(convert_float, LANES)(x)
// any() and all() test each lane's top bit. PoCL's any() on 16 lanes branched lane by lane
// (some 40 instructions, and ten tests per packet); clang's vector reductions of the same bits
// are a few branch-free instructions. The masks here are 0 or -1 per lane, so the top bit of
// the OR (AND) over the lanes is any (all). -DNO_VECTOR_REDUCE=1 keeps any() and all() (and
// count_lanes() sums lane by lane), for an implementation whose compiler has the builtins but
// which cannot run the llvm.vector.reduce intrinsics they become (oclgrind 21.10:
// docs/ROBUSTNESS-CHECKS.md).
#if !(defined(NO_VECTOR_REDUCE) && NO_VECTOR_REDUCE) && defined(__clang__) && defined(__has_builtin)
#if __has_builtin(__builtin_reduce_or) && __has_builtin(__builtin_reduce_and)
#define ANY(m) (__builtin_reduce_or(m) < 0)
#define ALL(m) (__builtin_reduce_and(m) < 0)
#endif
#endif
#ifndef ANY
#define ANY(m) any(m)
#define ALL(m) all(m)
#endif
#endif

// floor of a packet. PoCL 3.1's library floor() is a dozen instructions on AVX-512 (a round
// trip through int with fix-ups for large and negative values); clang's elementwise builtin is
// llvm.floor, one vrndscaleps. Both are exact, so the result is the same. -DNO_ELEMENTWISE=1
// keeps floor(): an IR interpreter may lack llvm.floor on vectors (oclgrind 21.10 does:
// docs/ROBUSTNESS-CHECKS.md).
#if defined(__has_builtin) && !(defined(NO_ELEMENTWISE) && NO_ELEMENTWISE)
#if __has_builtin(__builtin_elementwise_floor) && LANES > 1
#define FLOORN(x) __builtin_elementwise_floor(x)
#endif
#endif
#ifndef FLOORN
#define FLOORN(x) floor(x)
#endif

// KEEP(x): an empty asm statement that takes packet x in a vector register and gives it back,
// so that the compiler cannot merge the shuffles before it with those after it. LLVM 15 merges
// a transpose's rounds of one-instruction shuffles into fewer, costlier two-source permutes;
// with this each round stays as written. Only for x86 with AVX-512 (PoCL on this CPU), where
// "v" names the vector registers; elsewhere nothing.
#if LANES == 16 && defined(__x86_64__) && defined(__AVX512F__) && !(defined(NO_KEEP) && NO_KEEP)
#define KEEP(x) __asm__("" : "+v"(x))
#else
#define KEEP(x) ((void)0)
#endif

// Packets at 4-byte alignment, for whole-packet loads and stores in global memory where only
// float alignment is known: one unaligned access each. PoCL 3.1's vload16 and vstore16 are
// split into two or three narrower ones (seen in the disassembly).
#if LANES > 1
typedef float floatN_u __attribute__((ext_vector_type(LANES), aligned(4)));
typedef int intN_u __attribute__((ext_vector_type(LANES), aligned(4)));
#define GVLOADF(i, p) (((__global const floatN_u*)(p))[i])
#define GVLOADI(i, p) (((__global const intN_u*)(p))[i])
#else
#define GVLOADF(i, p) ((p)[i])
#define GVLOADI(i, p) ((p)[i])
#endif

// A 3-vector of packets: x, y and z of LANES pixels.
typedef struct {
  floatN x, y, z;
} vec3N;

inline vec3N v3(floatN x, floatN y, floatN z) {
  vec3N r;
  r.x = x;
  r.y = y;
  r.z = z;
  return r;
}
inline vec3N v3s(float x, float y, float z) { return v3((floatN)(x), (floatN)(y), (floatN)(z)); }
inline vec3N v3_add(vec3N a, vec3N b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
inline vec3N v3_sub(vec3N a, vec3N b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
inline vec3N v3_mul(vec3N a, vec3N b) { return v3(a.x * b.x, a.y * b.y, a.z * b.z); }
inline vec3N v3_scale(vec3N a, floatN s) { return v3(a.x * s, a.y * s, a.z * s); }
inline vec3N v3_div(vec3N a, floatN s) { return v3(a.x / s, a.y / s, a.z / s); }
inline floatN v3_dot(vec3N a, vec3N b) { return fma(a.x, b.x, fma(a.y, b.y, a.z * b.z)); }
inline floatN v3_maxabs(vec3N a) { return fmax(fmax(fabs(a.x), fabs(a.y)), fabs(a.z)); }
// acc + a * s, component-wise (s a packet)
inline vec3N v3_fma(vec3N a, floatN s, vec3N acc) {
  return v3(fma(a.x, s, acc.x), fma(a.y, s, acc.y), fma(a.z, s, acc.z));
}
inline vec3N v3_select(vec3N a, vec3N b, intN m) {
  return v3(select(a.x, b.x, m), select(a.y, b.y, m), select(a.z, b.z, m));
}

// Plane loads for packet `packet` of a plane of n values. The last packet of an image whose
// size is not a multiple of LANES reads lane by lane, repeating the last pixel: the extra lanes
// compute a valid value that is never stored.
// The G-buffer's float planes (position, normal, uvs) as stored: float, or half in the
// half-gbuffer precision mode (HALF_GBUFFER, kernel_config.cpp), read by vload_half into float.
#ifndef HALF_GBUFFER
#define HALF_GBUFFER 0
#endif
#if HALF_GBUFFER
typedef half gplane;
#define GLOAD1(i, p) vload_half(i, p)
#define GLOADN(i, p) CLS_CAT(vload_half, LANES_SUFFIX)(i, p)
#else
typedef float gplane;
#define GLOAD1(i, p) ((p)[i])
#define GLOADN(i, p) GVLOADF(i, p)
#endif
// GSTRIDE: values from one pixel to the next in a float plane. 1 for planes; 4 where the
// G-buffer is three interleaved half RGBA targets (gbuffer.cl), each "plane" pointer then
// pointing at its channel of its target's first pixel. GAT(i): pixel i's value in a plane.
#ifndef GSTRIDE
#define GSTRIDE 1
#endif
#define GAT(i) ((size_t)(i) * GSTRIDE)
inline floatN load_plane(__global const gplane* restrict p, int packet, int n) {
  const int base = packet * LANES;
#if GSTRIDE == 1
  if (base <= n - LANES) return GLOADN(packet, p);  // not base + LANES <= n, which can overflow
#endif
  float a[LANES];
  for (int k = 0; k < LANES; ++k) a[k] = GLOAD1(GAT(min(base + k, n - 1)), p);
  return VLOADF(0, a);
}
inline intN load_plane_int(__global const int* restrict p, int packet, int n) {
  const int base = packet * LANES;
  if (base <= n - LANES) return GVLOADI(packet, p);
  int a[LANES];
  for (int k = 0; k < LANES; ++k) a[k] = p[min(base + k, n - 1)];
  return VLOADI(0, a);
}

// The number of true lanes of mask m among the first `count` (the last packet of an image may
// be partly outside it): a horizontal sum of the masks' low bits, no lane loop.
#if LANES == 1
inline int count_lanes(intN m, int count) { return count > 0 && m != 0; }
#else
#if LANES == 2
#define LANE_IDS (int2)(0, 1)
#elif LANES == 4
#define LANE_IDS (int4)(0, 1, 2, 3)
#elif LANES == 8
#define LANE_IDS (int8)(0, 1, 2, 3, 4, 5, 6, 7)
#else
#define LANE_IDS (int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
#endif
inline ALWAYS_INLINE int count_lanes(intN m, int count) {
  intN ones = (m & 1) & (LANE_IDS < count);
#if defined(NO_VECTOR_REDUCE) && NO_VECTOR_REDUCE
  // The same sum lane by lane: oclgrind 21.10 takes a vector's .hi half as uninitialised.
  int o[LANES], sum = 0;
  VSTOREI(ones, 0, o);
  for (int k = 0; k < LANES; ++k) sum += o[k];
  return sum;
#endif
#if LANES == 16
  const int8 s8 = ones.lo + ones.hi;
  const int4 s4 = s8.lo + s8.hi;
#elif LANES == 8
  const int4 s4 = ones.lo + ones.hi;
#elif LANES == 4
  const int4 s4 = ones;
#endif
#if LANES >= 4
  const int2 s2 = s4.lo + s4.hi;
#else
  const int2 s2 = ones;
#endif
  return s2.x + s2.y;
}
#endif

// Stores a packet's colours as float4 pixels. A whole 16-wide packet is transposed with
// shuffles and written as four float16 (the lane loop cost a sixth of a 0-light frame); other
// widths and the last, partial packet go lane by lane.
inline ALWAYS_INLINE void store_rgba(__global float4* restrict out, int base, int count, floatN r, floatN g, floatN b, floatN a) {
#if LANES == 16
  if (count == 16) {
    // A 4 x 4 transpose within each 128-bit quarter q (pixels 4q .. 4q + 3), then one of the
    // quarters across registers: 16 shuffles, each one instruction (unpack of floats, of
    // float pairs, vshuff32x4). KEEP holds each round in registers: without it LLVM merged
    // the rounds into two-source permutes with a mask load each, some 60 instructions.
    const uint16 lo = (uint16)(0, 16, 1, 17, 4, 20, 5, 21, 8, 24, 9, 25, 12, 28, 13, 29), hi = lo + 2u;
    float16 t0 = shuffle2(r, g, lo), t1 = shuffle2(r, g, hi);  // r g r g of pixels 4q, 4q+1 | 4q+2, 4q+3
    float16 t2 = shuffle2(b, a, lo), t3 = shuffle2(b, a, hi);
    KEEP(t0); KEEP(t1); KEEP(t2); KEEP(t3);
    const uint16 plo = (uint16)(0, 1, 16, 17, 4, 5, 20, 21, 8, 9, 24, 25, 12, 13, 28, 29), phi = plo + 2u;
    float16 u0 = shuffle2(t0, t2, plo), u1 = shuffle2(t0, t2, phi);  // pixel 4q, 4q + 1 in quarter q
    float16 u2 = shuffle2(t1, t3, plo), u3 = shuffle2(t1, t3, phi);  // pixel 4q + 2, 4q + 3
    KEEP(u0); KEEP(u1); KEEP(u2); KEEP(u3);
    const uint16 q01 = (uint16)(0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23), q23 = q01 + 8u;
    float16 v0 = shuffle2(u0, u1, q01), v1 = shuffle2(u2, u3, q01);  // quarters 0, 1 of each
    float16 v2 = shuffle2(u0, u1, q23), v3 = shuffle2(u2, u3, q23);  // quarters 2, 3
    KEEP(v0); KEEP(v1); KEEP(v2); KEEP(v3);
    const uint16 even = (uint16)(0, 1, 2, 3, 8, 9, 10, 11, 16, 17, 18, 19, 24, 25, 26, 27), odd = even + 4u;
    float16 o0 = shuffle2(v0, v1, even), o1 = shuffle2(v0, v1, odd);  // pixels 0-3, 4-7
    float16 o2 = shuffle2(v2, v3, even), o3 = shuffle2(v2, v3, odd);  // 8-11, 12-15
    KEEP(o0); KEEP(o1); KEEP(o2); KEEP(o3);
    __global floatN_u* u = (__global floatN_u*)(out + base);
    u[0] = o0;
    u[1] = o1;
    u[2] = o2;
    u[3] = o3;
    return;
  }
#endif
  float rr[LANES], gg[LANES], bb[LANES], aa[LANES];
  VSTOREF(r, 0, rr);
  VSTOREF(g, 0, gg);
  VSTOREF(b, 0, bb);
  VSTOREF(a, 0, aa);
  for (int k = 0; k < count; ++k) out[base + k] = (float4)(rr[k], gg[k], bb[k], aa[k]);
}
