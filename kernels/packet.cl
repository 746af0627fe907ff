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

#define CLS_CAT_(a, b) a##b
#define CLS_CAT(a, b) CLS_CAT_(a, b)

#if LANES == 1
#define LANES_SUFFIX
typedef float floatN;
typedef int intN;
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
#define VLOADF(i, p) CLS_CAT(vload, LANES)(i, p)
#define VLOADI(i, p) CLS_CAT(vload, LANES)(i, p)
#define VSTOREF(v, i, p) CLS_CAT(vstore, LANES)(v, i, p)
#define VSTOREI(v, i, p) CLS_CAT(vstore, LANES)(v, i, p)
#define TO_INTN(x) CLS_CAT(convert_int, LANES)(x)
#define TO_FLOATN(x) CLS_CAT(convert_float, LANES)(x)
#define ANY(m) any(m)
#define ALL(m) all(m)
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
inline floatN load_plane(__global const float* restrict p, int packet, int n) {
  const int base = packet * LANES;
  if (base + LANES <= n) return VLOADF(packet, p);
  float a[LANES];
  for (int k = 0; k < LANES; ++k) a[k] = p[min(base + k, n - 1)];
  return VLOADF(0, a);
}
inline intN load_plane_int(__global const int* restrict p, int packet, int n) {
  const int base = packet * LANES;
  if (base + LANES <= n) return VLOADI(packet, p);
  int a[LANES];
  for (int k = 0; k < LANES; ++k) a[k] = p[min(base + k, n - 1)];
  return VLOADI(0, a);
}
