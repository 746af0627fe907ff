// model.cl: the contract of a user's shading model (SPEC s.1, docs/CUSTOM-MODELS.md). A model is
// one function over `real`, a packet of LANES float lanes in the float kernel (shade.cl) and a
// scalar double in the fp64 kernel (shade_fp64.cl, the model's double reference), written once
// and compiled into both from the same text. The host inserts the scene's models where the
// marker line at the end of this file stands (host/core/custom_models.cpp); a scene without
// custom models compiles none of this (N_CUSTOM = 0).
//
// The helpers below are the same functions of `real` in both builds, so a model that uses them
// (or OpenCL's built-ins with `real` arguments) reads the same in both.

#include "layout.h"  // SPEC_CUSTOM
#include "packet.cl"  // floatN, intN, vec3N, FP_CONTRACT OFF

#ifndef N_CUSTOM
#define N_CUSTOM 0
#endif
#if N_CUSTOM

#if FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;  // one pixel's value
typedef double scalar;  // a material's parameter: the same for every lane of a call
typedef long mask;  // a comparison's result, for choose()
typedef struct {
  double x, y, z;
} real3;
#else
typedef floatN real;
typedef float scalar;
typedef intN mask;
typedef vec3N real3;
#endif

// What a model is given for one light at one pixel (SPEC s.1): unit n, L (toward the light) and
// V (toward the eye), their cosines, kd T, ks, and the material's parameters.
typedef struct {
  real3 n, L, V;
  real nL, nV;
  real3 kdT, ks;
  scalar p[8];
} ModelInput;

#define R_PI ((real)(3.14159265358979323846))

inline real3 make3(real x, real y, real z) {
  real3 r;
  r.x = x;
  r.y = y;
  r.z = z;
  return r;
}
inline real3 splat3(real s) { return make3(s, s, s); }
inline real3 add3(real3 a, real3 b) { return make3(a.x + b.x, a.y + b.y, a.z + b.z); }
inline real3 sub3(real3 a, real3 b) { return make3(a.x - b.x, a.y - b.y, a.z - b.z); }
inline real3 mul3(real3 a, real3 b) { return make3(a.x * b.x, a.y * b.y, a.z * b.z); }
inline real3 scale3(real3 a, real s) { return make3(a.x * s, a.y * s, a.z * s); }
inline real3 neg3(real3 a) { return make3(-a.x, -a.y, -a.z); }
inline real dot3(real3 a, real3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline real3 cross3(real3 a, real3 b) {
  return make3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
inline real length3(real3 a) { return sqrt(dot3(a, a)); }
// a / |a|; the zero vector where a is zero (no NaN).
inline real3 normalize3(real3 a) {
  const real l2 = dot3(a, a);
  const real inv = l2 > (real)(0) ? (real)(1) / sqrt(l2) : (real)(0);
  return scale3(a, inv);
}
// yes where m holds, else no: per lane in the float build. Both sides are evaluated.
#if FP64
inline real choose(mask m, real yes, real no) { return m ? yes : no; }
#else
inline real choose(mask m, real yes, real no) { return select(no, yes, m); }
#endif
inline real3 choose3(mask m, real3 yes, real3 no) {
  return make3(choose(m, yes.x, no.x), choose(m, yes.y, no.y), choose(m, yes.z, no.z));
}
inline real rmax(real a, real b) { return fmax(a, b); }
inline real rmin(real a, real b) { return fmin(a, b); }
inline real rclamp(real x, real lo, real hi) { return fmin(fmax(x, lo), hi); }
inline real rsaturate(real x) { return fmin(fmax(x, (real)(0)), (real)(1)); }
inline real rabs(real x) { return fabs(x); }
inline real rsqr(real x) { return x * x; }
// x^y for x >= 0 with SPEC's 0^0 = 1 and 0^y = 0 for y > 0.
inline real rpow(real x, real y) {
  return choose(y == (real)(0), (real)(1), choose(x == (real)(0), (real)(0), pow(x, y)));
}
inline real rexp(real x) { return exp(x); }
inline real rlog(real x) { return log(x); }
inline real rfma(real a, real b, real c) { return fma(a, b, c); }

#endif  // N_CUSTOM
//@clshade-custom-models
