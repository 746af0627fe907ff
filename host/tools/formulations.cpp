// formulation_figures() (stability.hpp): each stable formulation of the kernels against the
// naive form it replaces, both evaluated in float32 on the host (FP contraction is off for this
// directory, so each float operation rounds as written) against double on the same float
// inputs. The kernel's own code is ported where the formulation is more than an expression
// (log2_one_minus, exp2_neg, the compensated integer power, the wrap's TwoSum and bilinear_base).
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "clshade/stability.hpp"

namespace clshade {
namespace {

struct F3 {
  float x, y, z;
};
float dot(F3 a, F3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
F3 sub(F3 a, F3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
F3 add(F3 a, F3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
F3 scale(F3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }

struct D3 {
  double x, y, z;
};
D3 d3(F3 a) { return {a.x, a.y, a.z}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 unit(D3 a) {
  const double l = std::sqrt(dot(a, a));
  return {a.x / l, a.y / l, a.z / l};
}
D3 sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 add(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }

double rel(double got, double want) {
  if (!std::isfinite(got)) return INFINITY;
  return want == 0 ? std::abs(got) : std::abs(got - want) / std::abs(want);
}

// numerics.cl's log2_one_minus and exp2_neg (precise mode), scalar.
float log2_one_minus(float t) {
  const float u = 1.0f - t;
  const bool near_one = t <= 0.29289322f;
  std::int32_t bits;
  std::memcpy(&bits, &u, 4);
  int e = ((bits >> 23) & 0xff) - 127;
  const std::int32_t mb = (bits & 0x007fffff) | 0x3f800000;
  float m;
  std::memcpy(&m, &mb, 4);
  if (m > 1.41421356f) m = 0.5f * m, e += 1;
  const float x = near_one ? -t : m - 1.0f;
  if (near_one) e = 0;
  float p = std::fma(x, 7.0376836292e-2f, -1.1514610310e-1f);
  p = std::fma(p, x, 1.1676998740e-1f);
  p = std::fma(p, x, -1.2420140846e-1f);
  p = std::fma(p, x, 1.4249322787e-1f);
  p = std::fma(p, x, -1.6668057665e-1f);
  p = std::fma(p, x, 2.0000714765e-1f);
  p = std::fma(p, x, -2.4999993993e-1f);
  p = std::fma(p, x, 3.3333331174e-1f);
  const float z = x * x;
  const float ln_m = x + std::fma(x * z, p, -0.5f * z);
  const float l = std::fma(ln_m, 1.442695040888963f, float(e));
  return u == 0.0f ? -INFINITY : l;
}
float exp2_neg(float x) {
  x = std::fmax(x, -150.0f);
  const float r = x + 0x1.8p23f;
  std::int32_t ri;
  std::memcpy(&ri, &r, 4);
  const int k = ri - 0x4b400000;
  const float f = (x - (r - 0x1.8p23f)) * 0.693147180559945f;
  float p = std::fma(f, 1.0f / 5040.0f, 1.0f / 720.0f);
  p = std::fma(p, f, 1.0f / 120.0f);
  p = std::fma(p, f, 1.0f / 24.0f);
  p = std::fma(p, f, 1.0f / 6.0f);
  p = std::fma(p, f, 0.5f);
  p = std::fma(p, f, 1.0f);
  p = std::fma(p, f, 1.0f);
  if (k < -126) return 0.0f;
  const std::int32_t sb = (k + 127) << 23;
  float sc;
  std::memcpy(&sc, &sb, 4);
  return p * sc;
}

// numerics.cl's pow_one_minus_int (the run-time loop), scalar.
float pow_one_minus_int(float t, int S) {
  if (S == 0) return 1.0f;
  const float c = 1.0f - t;
  const float c_lo = (1.0f - c) - t;
  int top = 0;
  while ((S >> (top + 1)) != 0) ++top;
  const int first_plain = std::min(top - 1, 2);
  float h = c, l = c_lo;
  for (int b = top - 1; b >= 0; --b) {
    if (b > first_plain) {
      float p = h * h;
      l = std::fma(h, l + l, std::fma(h, h, -p));
      h = p;
      if ((S >> b) & 1) {
        p = h * c;
        l = std::fma(h, c_lo, std::fma(l, c, std::fma(h, c, -p)));
        h = p;
      }
    } else {
      if (b == first_plain && top > 2) h = h + l;
      h = h * h;
      if ((S >> b) & 1) h = h * c;
    }
  }
  return h;
}
float plain_pow_int(float c, int S) {
  float r = 1.0f, b = c;
  for (int e = S; e; e >>= 1) {
    if (e & 1) r = r * b;
    b = b * b;
  }
  return r;
}

// texture.cl's wrap (repeat) and bilinear_base, scalar: the weight of texel floor(t).
float two_sum_error(float a, float b, float s) {
  const float bb = s - a;
  return (a - (s - bb)) + (b - bb);
}
float bilinear_weight(float x, float x_lo, float size) {
  const float p = x * size;
  const float e = std::fma(x, size, -p) + x_lo * size;
  const float th = p - 0.5f;
  const float b = std::floor(th);
  float w = (th - b) + e;
  if (w < 0.0f) w += 1.0f;
  if (w >= 1.0f) w -= 1.0f;
  return w;
}

// 1 - a.b as |a - b|^2 / 2 (Phong's R.V, the spot's cone, Cook-Torrance's n.H)
FormulationFigure one_minus_dot_figure(const std::vector<double>& thetas) {
  FormulationFigure f{"1 - a.b as |a - b|^2 / 2 (brdf.cl one_minus_cos, Phong's Y, the spot cone)",
                      "1 - a.b", "unit a, b at angles 1e-5 .. 1e-2 (t = 5e-11 .. 5e-5)", 0, 0};
  for (double th : thetas) {
    const F3 a{float(std::sin(th)), 0.0f, float(std::cos(th))}, b{0, 0, 1};
    const D3 ad = unit(d3(a)), bd = unit(d3(b));
    const D3 dd = sub(ad, bd);
    const double truth = 0.5 * dot(dd, dd);
    const F3 df = sub(a, b);
    f.before = std::max(f.before, rel(1.0f - dot(a, b), truth));
    f.after = std::max(f.after, rel(0.5f * dot(df, df), truth));
  }
  return f;
}

// x^s from t: log2_one_minus(t) and exp2_neg, against pow(fl(1 - t), s)
FormulationFigure pow_from_t_figure() {
  FormulationFigure f{"x^s = 2^(s log2_one_minus(t)), t formed directly (numerics.cl pow_one_minus)",
                      "pow(fl(1 - t), s)", "s = 1e6, t = 1e-9 .. 5e-5 (x^s from 1 to e^-50)", 0, 0};
  for (double t = 1e-9; t <= 5e-5; t *= 1.05) {
    const float tf = float(t);
    const double s = 1e6;
    const double truth = std::exp(s * std::log1p(-double(tf)));
    f.before = std::max(f.before, rel(std::pow(double(1.0f - tf), s), truth));
    f.after = std::max(f.after, rel(exp2_neg(float(s) * log2_one_minus(tf)), truth));
  }
  return f;
}

// the compensated integer power against plain repeated squaring
FormulationFigure int_pow_figure() {
  FormulationFigure f{"(1 - t)^S by compensated squaring, c + c_lo and hi + lo (numerics.cl pow_one_minus_int)",
                      "plain square-and-multiply of fl(1 - t)", "S = 4095, t = 1e-6 .. 1e-2", 0, 0};
  for (double t = 1e-6; t <= 1e-2; t *= 1.05) {
    const float tf = float(t);
    const int S = 4095;
    const double truth = std::exp(S * std::log1p(-double(tf)));
    if (truth < 1e-30) continue;
    f.before = std::max(f.before, rel(plain_pow_int(1.0f - tf, S), truth));
    f.after = std::max(f.after, rel(pow_one_minus_int(tf, S), truth));
  }
  return f;
}

// Q - P as (hi - P) + lo
FormulationFigure toward_light_figure() {
  FormulationFigure f{"Q - P as (hi - P) + lo, Q sent as float hi + lo (shade.cl toward_light, the eye)",
                      "fl(Q) - P", "P within 3 of Q, both 1e7 from the origin; error of the unit direction",
                      0, 0};
  const double o = 1e7;
  const double Q[3] = {o + 0.3, o + 0.7, o + 2.1};
  float hi[3], lo[3];
  for (int k = 0; k < 3; ++k) hi[k] = float(Q[k]), lo[k] = float(Q[k] - double(hi[k]));
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) {
      const float P[3] = {float(o + i), float(o + j), float(o)};
      const D3 truth = unit({Q[0] - P[0], Q[1] - P[1], Q[2] - P[2]});
      const F3 naive{hi[0] - P[0], hi[1] - P[1], hi[2] - P[2]};
      const F3 stable{(hi[0] - P[0]) + lo[0], (hi[1] - P[1]) + lo[1], (hi[2] - P[2]) + lo[2]};
      for (int pass = 0; pass < 2; ++pass) {
        const D3 got = unit(d3(pass ? stable : naive));
        const D3 e = sub(got, truth);
        (pass ? f.after : f.before) = std::max(pass ? f.after : f.before, std::sqrt(dot(e, e)));
      }
    }
  return f;
}

// normalize_scaled
FormulationFigure normalize_scaled_figure() {
  FormulationFigure f{"x / |x| scaled by the largest component first (numerics.cl normalize_scaled)",
                      "x / sqrt(x.x)", "normals of length 1e-30 .. 1e30 (x.x leaves float's range)", 0, 0};
  for (double len = 1e-30; len <= 1e30; len *= 10) {
    const F3 x{float(0.3 * len), float(-0.5 * len), float(0.8 * len)};
    const D3 truth = unit(d3(x));
    const float naive_l = std::sqrt(dot(x, x));
    const F3 naive = scale(x, 1.0f / naive_l);
    const float m = std::max({std::abs(x.x), std::abs(x.y), std::abs(x.z)});
    const F3 s{x.x / m, x.y / m, x.z / m};
    const float l = std::sqrt(dot(s, s));
    const F3 stable{s.x / l, s.y / l, s.z / l};
    for (int pass = 0; pass < 2; ++pass) {
      const F3 g = pass ? stable : naive;
      double e = INFINITY;
      if (std::isfinite(g.x) && std::isfinite(g.y) && std::isfinite(g.z)) {
        const D3 d = sub(d3(g), truth);
        e = std::sqrt(dot(d, d));
      }
      (pass ? f.after : f.before) = std::max(pass ? f.after : f.before, e);
    }
  }
  return f;
}

// V.H as |L + V| / 2
FormulationFigure v_dot_h_figure() {
  FormulationFigure f{"V.H as |L + V| / 2 (shade.cl, for Cook-Torrance's G and F)", "V.(L + V) / |L + V|",
                      "L and V nearly opposed: |L + V| = 1e-4 .. 0.2", 0, 0};
  for (double th = 1e-4; th <= 0.2; th *= 1.1) {
    const F3 V{0, 0, 1}, L{float(std::sin(th)), 0.0f, float(-std::cos(th))};
    const D3 s = add(unit(d3(L)), unit(d3(V)));
    const double truth = 0.5 * std::sqrt(dot(s, s));
    const F3 w = add(L, V);
    const float len = std::sqrt(dot(w, w));
    f.before = std::max(f.before, rel(dot(V, scale(w, 1.0f / len)), truth));
    f.after = std::max(f.after, rel(0.5f * len, truth));
  }
  return f;
}

// Blinn-Phong's 1 - (n.H)^2 as |W_t|^2 / |W|^2
FormulationFigure blinn_phong_figure(const std::vector<double>& thetas) {
  FormulationFigure f{"1 - (n.H)^2 as |W - n (n.W)|^2 / |W|^2 (shade.cl Blinn-Phong)", "1 - (n.W / |W|)^2",
                      "W at 1e-5 .. 1e-2 from n", 0, 0};
  for (double th : thetas) {
    const F3 n{0, 0, 1}, W{float(0.7 * std::sin(th)), float(0.3 * std::sin(th)), float(std::cos(th))};
    const D3 Wd = d3(W);
    const double truth = (Wd.x * Wd.x + Wd.y * Wd.y) / dot(Wd, Wd);
    const float h2 = dot(W, W), nW = dot(n, W);
    const float c = nW / std::sqrt(h2);
    const F3 Wt = sub(W, scale(n, nW));
    f.before = std::max(f.before, rel(1.0f - c * c, truth));
    f.after = std::max(f.after, rel(dot(Wt, Wt) * (1.0f / h2), truth));
  }
  return f;
}

// Cook-Torrance's tan^2 as t (2 - t) / c^2
FormulationFigure cook_torrance_figure(const std::vector<double>& thetas) {
  FormulationFigure f{"tan^2 = t (2 - t) / c^2, t = |n - H|^2 / 2, c = 1 - t (brdf.cl cook_torrance)",
                      "(1 - c^2) / c^2, c = n.H", "n at 1e-5 .. 1e-2 from H", 0, 0};
  for (double th : thetas) {
    const F3 n{float(std::sin(th)), 0.0f, float(std::cos(th))}, H{0, 0, 1};
    const D3 nd = unit(d3(n));
    const double c_true = nd.z;
    const double truth = (nd.x * nd.x) / (c_true * c_true);
    const float cn = dot(n, H);
    const F3 d = sub(n, H);
    const float t = 0.5f * dot(d, d), c = 1.0f - t;
    f.before = std::max(f.before, rel((1.0f - cn * cn) / (cn * cn), truth));
    f.after = std::max(f.after, rel(t * (2.0f - t) / (c * c), truth));
  }
  return f;
}

// the wrap's TwoSum
FormulationFigure wrap_figure() {
  FormulationFigure f{"bilinear weight with the wrap's rounding recovered by TwoSum (texture.cl wrap_error, "
                      "bilinear_base)",
                      "x = u - floor(u), t = x W - 0.5 in float",
                      "u in [-64, 0), W = 4096: absolute error of the weight", 0, 0};
  std::uint64_t s = 12345;
  for (int i = 0; i < 20000; ++i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const float u = -64.0f * float(double(s >> 11) * 0x1p-53);
    const float W = 4096.0f;
    const double x_true = double(u) - std::floor(double(u));
    const double t_true = x_true * 4096.0 - 0.5;
    const double w_true = t_true - std::floor(t_true);
    const float x = u - std::floor(u);
    const float lo = two_sum_error(u, -std::floor(u), x);
    const float tn = x * W - 0.5f;
    const float wn = tn - std::floor(tn);
    const float ws = bilinear_weight(x, lo, W);
    auto err = [](double a, double b) { return std::min(std::abs(a - b), 1 - std::abs(a - b)); };  // mod 1
    f.before = std::max(f.before, err(wn, w_true));
    f.after = std::max(f.after, err(ws, w_true));
  }
  return f;
}

// Horner attenuation
FormulationFigure attenuation_figure() {
  FormulationFigure f{"1 / fma(d, fma(d, c3, c2), c1), Horner (numerics.cl attenuation)", "1 / (c1 + c2 d + c3 d^2)",
                      "c = (1, 1e-3, 0), d = 1e19 .. 1e30 (d^2 overflows, 0 inf = NaN)", 0, 0};
  for (double d = 1e19; d <= 1e30; d *= 10) {
    const float df = float(d), c1 = 1, c2 = 1e-3f, c3 = 0;
    const double truth = 1 / (1 + double(c2) * double(df));
    f.before = std::max(f.before, rel(std::fmin(1.0f / (c1 + c2 * df + c3 * (df * df)), 1.0f), truth));
    f.after = std::max(f.after, rel(std::fmin(1.0f / std::fma(df, std::fma(df, c3, c2), c1), 1.0f), truth));
  }
  return f;
}

}  // namespace

std::vector<FormulationFigure> formulation_figures() {
  // Angles from 1e-5 to 1e-2 (1 - cos from 5e-11 to 5e-5).
  std::vector<double> thetas;
  for (double th = 1e-5; th <= 1e-2; th *= 1.07) thetas.push_back(th);
  return {one_minus_dot_figure(thetas), pow_from_t_figure(), int_pow_figure(), toward_light_figure(),
          normalize_scaled_figure(), v_dot_h_figure(), blinn_phong_figure(thetas), cook_torrance_figure(thetas),
          wrap_figure(), attenuation_figure()};
}

}  // namespace clshade
