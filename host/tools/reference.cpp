// The scalar reference of SPEC section 1, in double precision.
//
// Written to be read next to SPEC, not to be fast: one small function per term of the lighting
// model, named as in the SPEC (and pbrt / the lecture). It shares no code with the kernels, so
// that a mistake in one does not hide in the other.
//
// Robustness (SPEC s.2: finite results for all finite inputs, however extreme):
//  - lengths are computed after scaling by the largest absolute component, so that vectors of
//    length 1e-30 or 1e30 (and squared lengths up to 1e60 and beyond) neither underflow nor
//    overflow;
//  - the attenuation denominator adds only the terms whose coefficient is non-zero (0 * inf
//    would be NaN for a light whose d^2 overflows), and an infinite denominator gives 0;
//  - every direction used by the model is unit, so dot products stay in [-1, 1].
#include "clshade/reference.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "clshade/camera.hpp"
#include "clshade/error.hpp"
#include "reference_texture.hpp"

namespace clshade {
namespace {

using RGBA = std::array<double, 4>;
using detail::bump_gradient;
using detail::light_map_term;
using detail::texture_colour;
using detail::texture_sample;

// ---------------------------------------------------------------------------------------------
// A tiny double vector, local to the reference.

struct V3 {
  double x = 0, y = 0, z = 0;
};

V3 v3(const Vec3& a) { return {a[0], a[1], a[2]}; }
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
V3 operator*(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }  // component-wise (colours)
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double max_abs(V3 a) { return std::max({std::fabs(a.x), std::fabs(a.y), std::fabs(a.z)}); }
bool is_finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

// |a| without overflow or underflow of the squares: scale by the largest component first.
double length(V3 a) {
  const double m = max_abs(a);
  if (m == 0 || !std::isfinite(m)) return m;
  const V3 s = (1 / m) * a;
  return m * std::sqrt(dot(s, s));
}

// a / |a|, or `fallback` where a is zero (the degenerate directions of SPEC s.1).
V3 normalize_or(V3 a, V3 fallback) {
  const double m = max_abs(a);
  if (m == 0 || !std::isfinite(m)) return fallback;
  const V3 s = (1 / m) * a;  // exact-ish scaling into [-1, 1] before squaring
  return (1 / std::sqrt(dot(s, s))) * s;
}

// Clamps a cosine computed from unit vectors that rounding may have pushed just outside [-1, 1].
double clamp_cos(double c) { return std::min(std::max(c, -1.0), 1.0); }

// x^s with SPEC s.1's special cases: 0^0 = 1 and 0^s = 0 for s > 0 (std::pow agrees; kept
// explicit because the rule is the SPEC's, not the library's).
double power(double x, double s) {
  if (s == 0) return 1;
  if (x == 0) return 0;
  return std::pow(x, s);
}

// ---------------------------------------------------------------------------------------------
// Section 1: the lighting model.

constexpr double kPi = std::numbers::pi;

// SPEC s.1: background where N is zero or P or N holds a NaN or infinity. The reference checks
// the rule itself (rather than calling is_background) so that it stays an independent oracle.
bool background_pixel(V3 p, V3 n) { return !is_finite(p) || !is_finite(n) || (n.x == 0 && n.y == 0 && n.z == 0); }

// SPEC s.5: a depth that is not finite or at least 1e10 (Blender's background) is background.
bool background_depth(double z) { return !std::isfinite(z) || z >= 1e10; }

// f_att = min(1 / (c1 + c2 d + c3 d^2), 1); a zero denominator gives 1. Terms with a zero
// coefficient are left out so that 0 * inf (d^2 overflowing) cannot make a NaN; an infinite
// denominator gives 0.
double attenuation(const Vec3& c, double d) {
  double denom = c[0];
  if (c[1] != 0) denom += c[1] * d;
  if (c[2] != 0) denom += (c[2] * d) * d;
  if (denom == 0) return 1;
  return std::min(1 / denom, 1.0);
}

// SPEC s.1's range window w(d) = max(0, 1 - (d/r)^4)^2: 1 without a range (r infinite), exactly
// 0 from d = r on.
double range_window(double d, double r) {
  if (!std::isfinite(r)) return 1;
  if (!(d < r)) return 0;
  const double q = (d / r) * (d / r);
  const double t = 1 - q * q;
  return t * t;
}

// cos(cutoff): exact at 90 degrees (the half-space cos_a >= 0), where std::cos(pi / 2) would be
// 6e-17 and exclude cos_a = 0.
double cos_cutoff(double cutoff_deg) {
  if (cutoff_deg == 90) return 0;
  if (cutoff_deg == 0) return 1;
  return std::cos(cutoff_deg * kPi / 180);
}

// The spot factor: max(cos_a, 0)^e inside the cone cos_a >= cos(cutoff), else 0; with cutoff 180
// (no cone) it is 1 whatever e (OpenGL's fixed-function spot).
double spot_factor(const Light& light, V3 L) {
  if (light.cutoff_deg == 180) return 1;
  const V3 D = normalize_or(v3(light.direction), V3{});
  if (D.x == 0 && D.y == 0 && D.z == 0) return 0;  // a cone without an axis lights nothing
  const double cos_a = clamp_cos(dot(-L, D));
  if (cos_a < cos_cutoff(light.cutoff_deg)) return 0;
  return power(std::max(cos_a, 0.0), light.exponent);
}

// SPEC s.1's falloff "gltf": w_g(d) / max(d^2, 1e-4) with w_g = min(max(1 - (d/r)^4, 0), 1),
// not squared; w_g = 1 without a range.
double gltf_attenuation(double d, double r) {
  const double f = 1 / std::max(d * d, 1e-4);
  if (!std::isfinite(r)) return f;
  const double q = (d / r) * (d / r);
  return f * std::min(std::max(1 - q * q, 0.0), 1.0);
}

// A gltf spot's ramp c = cos_a s + o, with s = 1 / max(1e-3, cos(inner) - cos(outer)) and
// o = -cos(outer) s; its factor is min(max(c, 0), 1)^2. *slope gets s.
double gltf_ramp(const Light& light, V3 L, double* slope) {
  const V3 D = normalize_or(v3(light.direction), V3{});
  const double cos_outer = cos_cutoff(light.outer_cone_deg), cos_inner = cos_cutoff(light.inner_cone_deg);
  const double s = 1 / std::max(1e-3, cos_inner - cos_outer);
  if (slope) *slope = s;
  return dot(-L, D) * s - cos_outer * s;
}

// Lambert's cosine law: max(n.L, 0).
double lambert(V3 n, V3 L) { return std::max(dot(n, L), 0.0); }

// Phong 1975: R = 2 (n.L) n - L, S = max(R.V, 0)^s.
double phong(V3 n, V3 L, V3 V, double s) {
  const V3 R = (2 * dot(n, L)) * n - L;
  return power(std::max(clamp_cos(dot(R, V)), 0.0), s);
}

// The half vector H = (L + V) / |L + V|; false where L + V = 0.
bool half_vector(V3 L, V3 V, V3& H) {
  const V3 sum = L + V;
  if (max_abs(sum) == 0) return false;
  H = normalize_or(sum, V3{});
  return true;
}

// Blinn-Phong: S = max(n.H, 0)^s; 0 where L + V = 0.
double blinn_phong(V3 n, V3 L, V3 V, double s) {
  V3 H;
  if (!half_vector(L, V, H)) return 0;
  return power(std::max(clamp_cos(dot(n, H)), 0.0), s);
}

// Beckmann distribution D = exp(-(1 - c^2) / (c^2 m^2)) / (pi m^2 c^4), c = n.H in (0, 1].
// Where the exponential underflows D is 0 (returned before the c^4 that could underflow too, which
// would make 0 / 0). m^2 is kept at least DBL_MIN so that an absurdly small roughness stays finite.
double beckmann(double c, double m) {
  const double c2 = c * c;
  const double m2 = std::max(m * m, DBL_MIN);
  const double tan2 = std::max(1 - c2, 0.0) / c2;
  const double e = std::exp(-tan2 / m2);
  if (e == 0) return 0;
  return e / (kPi * m2 * c2 * c2);
}

// Schlick's Fresnel approximation F = f0 + (1 - f0) (1 - V.H)^5, per channel.
V3 schlick(V3 f0, double VdotH) {
  const double k = power(std::max(1 - VdotH, 0.0), 5);
  return {f0.x + (1 - f0.x) * k, f0.y + (1 - f0.y) * k, f0.z + (1 - f0.z) * k};
}

// Cook-Torrance geometric attenuation G = min(1, 2 c (n.V) / (V.H), 2 c (n.L) / (V.H)).
double cook_torrance_G(double c, double NdotV, double NdotL, double VdotH) {
  return std::min({1.0, 2 * c * NdotV / VdotH, 2 * c * NdotL / VdotH});
}

// Cook-Torrance S = D F G / (4 n.V) (RGB because F is); 0 where n.V <= 0 or c = n.H <= 0.
V3 cook_torrance(V3 n, V3 L, V3 V, const Material& m) {
  const double NdotV = clamp_cos(dot(n, V));
  if (NdotV <= 0) return {};
  V3 H;
  if (!half_vector(L, V, H)) return {};
  const double c = clamp_cos(dot(n, H));
  if (c <= 0) return {};
  const double VdotH = clamp_cos(dot(V, H));  // = |L + V| / 2 > 0 here
  if (VdotH <= 0) return {};
  const double NdotL = clamp_cos(dot(n, L));
  const double D = beckmann(c, m.roughness);
  const V3 F = schlick(v3(m.f0), VdotH);
  const double G = cook_torrance_G(c, NdotV, NdotL, VdotH);
  return (D * (G / (4 * NdotV))) * F;
}

// S_i of SPEC s.1 for the material's model, without the n.L <= 0 cut (the caller applies it).
V3 specular(const Material& m, V3 n, V3 L, V3 V) {
  switch (m.specular) {
    case SpecularModel::None:
      return {};
    case SpecularModel::Phong: {
      const double s = phong(n, L, V, m.shininess);
      return {s, s, s};
    }
    case SpecularModel::BlinnPhong: {
      const double s = blinn_phong(n, L, V, m.shininess);
      return {s, s, s};
    }
    case SpecularModel::CookTorrance:
      return cook_torrance(n, L, V, m);
    case SpecularModel::Custom:
      return {};  // the caller evaluates the model (its twin) instead
  }
  return {};
}

// The direction to a light and its attenuation (and spot factor) at P.
struct Incidence {
  V3 L;
  double factor = 0;   // f_att times the spot factor
  double distance = 0; // d for point and spot lights, inf for directional
  // A gltf spot on its ramp: d(factor) / d(cos_a) = f_att 2 c s, by which float's error in cos_a
  // is magnified (reference_shade adds it to the term size); 0 elsewhere.
  double cone_slope = 0;
};

Incidence incidence(const Light& light, V3 P, V3 n) {
  Incidence in;
  if (light.type == LightType::Directional) {
    const V3 D = v3(light.direction);
    if (max_abs(D) == 0) return in;  // no direction: the light contributes nothing
    in.L = normalize_or(-D, n);
    in.factor = 1;
    in.distance = INFINITY;
    return in;
  }
  const V3 toward = v3(light.position) - P;
  in.distance = length(toward);
  in.L = normalize_or(toward, n);  // d = 0: L = n
  if (light.falloff == Falloff::Gltf) {
    in.factor = gltf_attenuation(in.distance, light.range);
    if (light.type == LightType::Spot) {
      double s = 0;
      const double raw = gltf_ramp(light, in.L, &s);
      const double c = std::min(std::max(raw, 0.0), 1.0);
      // Within s 1e-6 of the ramp's ends (a cosine error of 1e-6) float may take either side:
      // the slope is counted there too, at least 2 s (s 1e-6) at the foot, where the factor
      // float gives is at most (s 1e-6)^2.
      const double e = s * 1e-6;
      if (raw > -e && raw < 1 + e) in.cone_slope = in.factor * 2 * s * std::max(std::min(raw, 1.0), e);
      in.factor *= c * c;
    }
    return in;
  }
  in.factor = attenuation(light.attenuation, in.distance) * range_window(in.distance, light.range);
  if (light.type == LightType::Spot) in.factor *= spot_factor(light, in.L);
  return in;
}


// How much a highlight that depends on H = (L + V) / |L + V| changes per radian that H turns, as
// a share of the highlight: H is ill-conditioned where L and V nearly oppose (back faces, double
// grazing; a front face lit from the front has |L + V| >= n.L + n.V). Float32's rounding of L and
// V, a few u each, turns H by a few u / |L + V|, which the highlight's sharpness amplifies:
// Blinn-Phong's c^s (c = n.H = cos theta) changes by s tan(theta) of itself per radian; Beckmann's
// exp(-tan^2 theta / m^2) / cos^4 theta by 2 tan(theta) / (m^2 cos^2 theta) + 4 tan(theta).
// The caller adds an eighth of this, times the highlight, to the pixel's term size: the test
// rule's absolute coefficient (1e-6, some 17 u) then allows H about 2 u / |L + V| of rounding
// (L and V rounded about once each after their normalisation, then summed). Measured: the
// stability catalogue's random scene R2 (seed 17072336804443302973, half-gbuffer inputs) has a
// Blinn-Phong pixel at |L + V| = 1.2e-3, s = 6, whose highlight was 1e-4 off: 0.4 u / |L + V|.
// (Weighing this as a "likely error" among the jumps, as was done before, let that pixel fail.)
double halfway_sensitivity(const Material& m, V3 n, V3 L, V3 V) {
  if (m.specular != SpecularModel::BlinnPhong && m.specular != SpecularModel::CookTorrance) return 0;
  const double lv = length(L + V);
  if (!(lv > 0)) return 0;  // L + V = 0: a jump (discontinuity_jump), S = 0
  const double c = dot(n, (1.0 / lv) * (L + V));
  if (!(c > 0)) return 0;  // S = 0 where n.H <= 0
  const double tan_theta = std::sqrt(std::max(1.0 - c * c, 0.0)) / c;
  const double rel = m.specular == SpecularModel::BlinnPhong
                         ? m.shininess * tan_theta
                         : 2.0 * tan_theta / (std::max(m.roughness * m.roughness, 1e-300) * c * c) + 4.0 * tan_theta;
  return rel / lv;  // per radian, over |L + V|
}

// How much this light's term could jump if float32 inputs put the pixel on the other side of a
// discontinuity of the model within `margin` (see ReferenceOptions): 0 where it is not near one.
// The caller flags the pixel only where the jump is not negligible against the pixel's value,
// so a thousand lights with a faint highlight at their terminators flag nothing.
// `custom`: a custom model's value for this light (infinite where no twin evaluates it: the
// jump is then unknown, and a pixel near a discontinuity is always skipped).
double discontinuity_jump(const Light& light, const Material& m, V3 P, V3 n, V3 V, V3 T, const Incidence& in,
                          double eye_distance, double margin, double custom = 0) {
  const V3 Ip = v3(light.intensity);
  const double ip = max_abs(Ip);
  const bool is_custom = m.specular == SpecularModel::Custom;
  const V3 S = m.specular == SpecularModel::None || is_custom ? V3{} : specular(m, n, in.L, V);
  const double spec = is_custom ? custom : max_abs(v3(m.ks) * S);
  const double whole = ip * (max_abs(v3(m.kd) * T) + spec);  // the light's term, unattenuated
  // L = n for a light at the point, V = n for an eye there. float32 positions with clshade's
  // hi + lo split of light and eye positions keep Q - P to ~2^-48 of |P|, hence 1e-10.
  const double near_point = 1e-10 * std::max(1.0, max_abs(P));
  // (A gltf light's f_att reaches 1e4 there, the lecture's 1.)
  if (light.type != LightType::Directional && in.distance < near_point) return whole * std::max(1.0, in.factor);
  if (eye_distance < near_point) return whole;
  if (light.type == LightType::Spot && light.falloff == Falloff::Lecture && light.cutoff_deg != 180) {
    const V3 D = normalize_or(v3(light.direction), V3{});
    const double cos_a = dot(-in.L, D);
    if (std::fabs(cos_a - cos_cutoff(light.cutoff_deg)) < margin) {
      const double cone = light.exponent == 0 ? 1.0 : std::pow(std::max(cos_a, 0.0), light.exponent);
      return attenuation(light.attenuation, in.distance) * range_window(in.distance, light.range) * cone * whole;
    }
  }
  if (in.factor == 0) return 0;  // unlit by this light (outside its cone: checked above)
  double jump = 0;
  if (std::fabs(dot(n, in.L)) < margin) jump = std::max(jump, in.factor * ip * spec);  // S = 0 at n.L <= 0
  if (is_custom) return jump;  // a custom model's own discontinuities are its own
  // H undefined at L + V = 0: S jumps to 0 there. Near it H is ill-conditioned, which is not a
  // jump but a larger error: halfway_sensitivity() adds it to the pixel's term size instead.
  if (m.specular == SpecularModel::BlinnPhong || m.specular == SpecularModel::CookTorrance) {
    if (length(in.L + V) < margin) jump = std::max(jump, in.factor * ip * spec);
  }
  // x^s for s < 1 rises from 0 (x = 0, SPEC's 0^s = 0) to b^s within b of it (all of 1 at
  // s = 1e-39): float may take x on either side of 0, or a tiny x as 0. The band b is ten times
  // a float cosine's error: 1e-6 for Phong's R.V (unit vectors, a few roundings of 6e-8), and
  // 1e-6 / |L + V| for Blinn-Phong's n.H (H's direction: halfway_sensitivity), at most `margin`.
  // For s >= 1 x^s is continuous with a bounded slope, and the term size covers its error.
  if ((m.specular == SpecularModel::Phong || m.specular == SpecularModel::BlinnPhong) && m.shininess > 0 &&
      m.shininess < 1 && dot(n, in.L) > -margin) {  // (no highlight from behind)
    double x = 1, band = std::min(margin, 1e-6);
    if (m.specular == SpecularModel::Phong) {
      x = dot((2 * dot(n, in.L)) * n - in.L, V);
    } else if (const double lv = length(in.L + V); lv > 0) {  // (L + V = 0: the jump above)
      x = dot(n, (1.0 / lv) * (in.L + V));
      band = std::min(margin, 1e-6 / lv);
    }
    if (std::fabs(x) < band) jump = std::max(jump, in.factor * ip * max_abs(v3(m.ks)) * std::pow(band, m.shininess));
  }
  if (m.specular == SpecularModel::CookTorrance && std::fabs(dot(n, V)) < margin)
    jump = std::max(jump, in.factor * ip * spec);  // D F G / (4 n.V) does not go to 0 as n.V -> 0
  return jump;
}

// ---------------------------------------------------------------------------------------------
// Section 3's normal and bump maps: the perturbed normal (their texels in reference_texture.cpp).

V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// What the reference says of a pixel's normal map or bump map beside the bumped normal.
struct MappedNormal {
  V3 n;
  bool near_edge = false;  // near the tangent test's threshold, or at a bump cell's edge
};

// SPEC s.3: the normal of a lit material with a normal or bump map, n0 where the map is not
// applied (no tangent, a tangent that is not finite, or one within 1e-4 of parallel to n0).
// `near_edge` where the tangent test is within a hair of its threshold (float32 may take the
// other side: the map applied or not) or a bump coordinate at a cell's edge.
MappedNormal mapped_normal(const Scene& scene, const Material& m, const GBuffer& g, std::size_t i, V3 n0) {
  MappedNormal out{n0};
  const bool normal = m.normal_map.texture >= 0, bump = m.bump_map.texture >= 0;
  if (!(normal || bump) || !g.has_tangents()) return out;
  const V3 T{g.tx[i], g.ty[i], g.tz[i]};
  if (!is_finite(T) || max_abs(T) == 0) return out;
  const V3 Ts = (1 / max_abs(T)) * T;
  const V3 perp = Ts - dot(Ts, n0) * n0;
  const double ratio = length(perp) / length(Ts);
  // The kernels' test is float32 arithmetic on the same inputs, exact to a few u of the ratio.
  if (std::fabs(ratio / 1e-4 - 1) < 1e-5) out.near_edge = true;
  if (!(ratio > 1e-4)) return out;
  const V3 Tp = normalize_or(perp, V3{});
  const double sgn = g.tw[i] < 0 ? -1 : 1;
  const V3 Bp = sgn * cross(n0, Tp);
  if (normal) {
    const RGBA c = texture_sample(scene, m.normal_map.texture, g.u0[i], g.v0[i]);
    const double tx = (2 * c[0] - 1) * m.normal_map.scale;
    const double ty = (2 * c[1] - 1) * m.normal_map.scale * (m.normal_map.green_down ? -1 : 1);
    const double tz = 2 * c[2] - 1;
    out.n = normalize_or(tx * Tp + ty * Bp + tz * n0, n0);  // a sum of length 0 keeps n0
  } else {
    bool edge = false;
    const auto [hu, hv] = bump_gradient(scene, m.bump_map.texture, g.u0[i], g.v0[i], &edge);
    out.near_edge = out.near_edge || edge;
    out.n = normalize_or(n0 - m.bump_map.scale * (hu * Tp + hv * Bp), n0);
  }
  return out;
}

}  // namespace

namespace {

// One lit pixel's sum over the scene's lights (SPEC s.1), added to `sum.I` (which holds the
// ambient term), with the size of its terms and the jump of the discontinuities near it.
struct PixelSum {
  V3 I, size;
  double jump = 0;
  bool custom_unknown = false;  // a custom model without a C++ twin: the value is its double build's
};
void add_lights(const Scene& scene, const Material& m, const ModelTwin* twin, V3 P, V3 n, V3 V, V3 T,
                double eye_distance, const ReferenceOptions& options, PixelSum& sum) {
  const V3 kd = v3(m.kd), ks = v3(m.ks);
  for (const Light& light : scene.lights) {
    const Incidence in = incidence(light, P, n);
    const double NdotL = dot(n, in.L);
    V3 value{};  // a custom model's colour for this light
    if (m.specular == SpecularModel::Custom && twin && NdotL > 0 && in.factor != 0) {
      ModelInputs mi_in;
      mi_in.n = {n.x, n.y, n.z}, mi_in.L = {in.L.x, in.L.y, in.L.z}, mi_in.V = {V.x, V.y, V.z};
      mi_in.nL = NdotL, mi_in.nV = dot(n, V);
      mi_in.kdT = {kd.x * T.x, kd.y * T.y, kd.z * T.z}, mi_in.ks = m.ks, mi_in.p = m.params;
      const Vec3 c = (*twin)(mi_in);
      value = V3{c[0], c[1], c[2]};
    }
    if (options.near_discontinuity || options.jump)
      sum.jump += discontinuity_jump(light, m, P, n, V, T, in, eye_distance, options.margin,
                                 twin ? max_abs(v3(m.kd) * T) + max_abs(value) : INFINITY);
    if (in.factor == 0) continue;
    if (m.specular == SpecularModel::Custom) {
      const V3 Ip = v3(light.intensity);
      if (NdotL > 0) {
        sum.I = sum.I + in.factor * (Ip * value);
        sum.custom_unknown |= twin == nullptr;
      }
      if (options.term_size)
        sum.size = sum.size + in.factor * (Ip * (kd * T + ks + V3{std::fabs(value.x), std::fabs(value.y), std::fabs(value.z)}));
      continue;
    }
    const V3 S = NdotL > 0 ? specular(m, n, in.L, V) : V3{};  // no highlight from behind
    const V3 Ip = v3(light.intensity);
    sum.I = sum.I + in.factor * (Ip * (lambert(n, in.L) * (kd * T) + ks * S));
    if (options.term_size) {
      sum.size = sum.size + in.factor * (Ip * (kd * T + ks + (1.0 + halfway_sensitivity(m, n, in.L, V) / 8.0) * (ks * S)));
      // A gltf spot's ramp: float's error in cos_a (a few 1e-7: unit vectors of float
      // components, shade.cl's t = |L + D|^2 / 2) is multiplied by the ramp's slope f_att 2 c s,
      // up to 2e3 f_att; the stated absolute coefficient (1e-6) of this size allows 1e-6 there.
      sum.size = sum.size + in.cone_slope * (Ip * (kd * T + ks + ks * S));
    }
  }
}

}  // namespace

ImageD reference_shade(const Scene& scene, const GBuffer& g, const ReferenceOptions& options) {
  const std::size_t count = g.pixels();
  ImageD out(g.width, g.height);
  if (options.near_discontinuity) options.near_discontinuity->assign(count, 0);
  if (options.term_size) options.term_size->assign(3 * count, 0.0);
  if (options.jump) options.jump->assign(count, 0.0);
  const V3 E = v3(scene.eye);
  const V3 Ia = v3(scene.ambient);

  // SPEC s.5: with a depth plane and the scene's camera, P is rebuilt here from the depth, in
  // double, rather than read from the float px, py, pz that positions_from_depth() rounded: the
  // kernels' error against the reference then includes that rounding (camera.cpp). The ray is
  // the ray-caster's (camera.hpp): the one definition of a pixel's ray, not the kernels' code.
  const bool from_depth = !g.depth.empty() && scene.camera.has_value();
  if (g.px.empty() && !g.depth.empty() && !scene.camera)
    throw InputError(scene.source, "camera",
                     "missing: the G-buffer gives depth instead of position, and rebuilding P needs the scene's "
                     "top-level \"camera\" (SPEC s.5)");
  if (from_depth && g.depth.size() != count)
    throw InputError(scene.source, "depth", "the depth plane does not hold width * height values");
  CameraFrame camera;
  if (from_depth && count > 0) camera = camera_frame(scene.eye, *scene.camera, g.width, g.height, scene.source, "camera");
  const V3 forward = v3(camera.forward);
  // Empty u1 and v1 mean uv1 = uv0 (SPEC s.5), as the renderer reads them; one of them alone is
  // refused, as the renderer refuses it.
  const bool own_uv1 = g.has_uv1();
  for (const auto& [plane, name] : {std::pair{&g.u1, "gbuffer.u1"}, std::pair{&g.v1, "gbuffer.v1"}})
    if (own_uv1 && plane->size() != count)
      throw InputError(scene.source, name,
                       "holds " + std::to_string(plane->size()) + " values, expected width * height = " +
                           std::to_string(count) + " (or u1 and v1 both empty: uv1 = uv0)");

  // The tangent planes, where there are any, all four and whole (GBuffer::add_tangents).
  if (g.has_tangents())
    for (const auto& [plane, name] : {std::pair{&g.tx, "gbuffer.tx"}, std::pair{&g.ty, "gbuffer.ty"},
                                      std::pair{&g.tz, "gbuffer.tz"}, std::pair{&g.tw, "gbuffer.tw"}})
      if (plane->size() != count)
        throw InputError(scene.source, name,
                         "holds " + std::to_string(plane->size()) + " values, expected width * height = " +
                             std::to_string(count) + " (or all four tangent planes empty: no tangent)");

  for (std::size_t i = 0; i < count; ++i) {
    double* px = &out.rgba[i * 4];
    V3 P;
    bool background = false;
    if (from_depth) {
      const double z = g.depth[i];
      background = background_depth(z);
      if (!background) {
        const int x = int(i % std::size_t(g.width)), y = int(i / std::size_t(g.width));
        const V3 r = v3(camera.ray(x, y));
        P = E + (z / dot(r, forward)) * r;
      }
    } else {
      P = V3{g.px[i], g.py[i], g.pz[i]};
    }
    const V3 N{g.nx[i], g.ny[i], g.nz[i]};
    if (background || background_pixel(P, N)) {
      px[0] = scene.background[0], px[1] = scene.background[1], px[2] = scene.background[2], px[3] = 0;
      continue;
    }
    const int mi = g.material[i];
    if (mi < 0 || std::size_t(mi) >= scene.materials.size())
      throw InputError(scene.source, "mat", "pixel " + std::to_string(i) + " names material " + std::to_string(mi) +
                                                ", the scene has " + std::to_string(scene.materials.size()));
    const Material& m = scene.materials[std::size_t(mi)];
    const RGBA t = own_uv1 ? texture_colour(scene, m, g.u0[i], g.v0[i], g.u1[i], g.v1[i])
                           : texture_colour(scene, m, g.u0[i], g.v0[i], g.u0[i], g.v0[i]);
    const V3 T{t[0], t[1], t[2]};
    px[3] = 1;
    if (!m.lit) {  // the lecture's multi-texture demo: T alone
      px[0] = T.x, px[1] = T.y, px[2] = T.z;
      continue;
    }

    // SPEC s.3: a normal or bump map perturbs n, and every rule below uses the perturbed one.
    const MappedNormal mapped = mapped_normal(scene, m, g, i, normalize_or(N, N));  // N non-zero, finite here
    const V3 n = mapped.n;
    const double eye_distance = length(E - P);
    const V3 V = normalize_or(E - P, n);  // eye at the point: V = n
    // SPEC s.1: ka T (Ia + LM), LM the light map's (zero without one).
    const V3 LM = v3(own_uv1 ? light_map_term(scene, m, g.u0[i], g.v0[i], g.u1[i], g.v1[i])
                             : light_map_term(scene, m, g.u0[i], g.v0[i], g.u0[i], g.v0[i]));
    const V3 ambient_term = (Ia + LM) * v3(m.ka) * T;
    const ModelTwin* twin = nullptr;
    if (m.specular == SpecularModel::Custom) {
      if (options.twins)
        if (auto it = options.twins->find(m.model); it != options.twins->end()) twin = &it->second;
      if (!twin && !options.custom_sizes_only)
        throw InputError(scene.source, "materials[" + std::to_string(mi) + "].model",
                         "custom model \"" + m.model +
                             "\" has no C++ twin here: its reference is its double build (clshade test-model, "
                             "clshade render --precision fp64)");
    }
    PixelSum sum{ambient_term, ambient_term};
    add_lights(scene, m, twin, P, n, V, T, eye_distance, options, sum);
    const V3 I = sum.I, size = sum.size;
    double jump = sum.jump;
    px[0] = I.x, px[1] = I.y, px[2] = I.z;
    if (options.term_size) {
      double* z = &(*options.term_size)[3 * i];
      z[0] = std::fabs(size.x), z[1] = std::fabs(size.y), z[2] = std::fabs(size.z);
    }
    // Near the tangent test's threshold or a bump cell's edge the map may apply on one side and
    // not the other: the whole pixel may change.
    if (mapped.near_edge) jump = std::max(jump, 2 * std::max(max_abs(I), max_abs(size)) + 1);
    // A jump below 1e-6 of the pixel's value is within any stated bound: not worth skipping.
    if (options.near_discontinuity && jump > 1e-6 * std::max(max_abs(I), 1e-300))
      (*options.near_discontinuity)[i] = 1;
    if (options.jump) (*options.jump)[i] = jump;
    if (sum.custom_unknown) px[0] = px[1] = px[2] = NAN;  // the model's value is its double build's
  }
  return out;
}

}  // namespace clshade
