// SPEC's degenerate rules checked by value, with nothing skipped: a light at the point (L = n),
// the eye at the point (V = n), Blinn-Phong's L + V = 0 (S = 0), the terminator n.L = 0, and a
// spot cone's edge at exactly cos_a = cos(cutoff) (cutoffs 0 and 90 degrees). Each case is built
// so that the rule's test is exact in float: axis-aligned n and L, lights on grid points, eye
// on the axis. The expected value is written out from SPEC s.1 by hand, in double; the
// reference must give it to 1e-12 and each kernel variant and precision mode within its own
// bound (host/core/test_precision.cpp: a |I| + c L, with I of order 1 here so the absolute terms
// are at most 1e-5). The random tests skip pixels near these discontinuities; these do not.
#include <cmath>
#include <cstring>

#include "common.hpp"

namespace clshade::test {
namespace {

constexpr Vec3 kKa{0.25, 0.5, 0.125}, kKd{0.5, 0.25, 0.75}, kKs{0.375, 0.5, 0.25}, kIa{0.5, 0.5, 0.5};
constexpr Vec3 kIp{1, 0.5, 0.25};

Material material(SpecularModel model) {
  Material m;
  m.ka = kKa;
  m.kd = kKd;
  m.ks = kKs;
  m.shininess = 20;
  m.specular = model;
  return m;
}

Light point_at(Vec3 p) {
  Light l;
  l.position = p;
  l.intensity = kIp;
  l.attenuation = {1, 0, 0};  // f_att = 1 at any distance
  return l;
}

// One surface pixel at the origin with normal +z (16 copies: a whole packet, and a lone pixel
// in a second packet's tail).
GBuffer origin_pixel() {
  GBuffer g(17, 1);
  for (size_t i = 0; i < g.pixels(); ++i) g.nz[i] = 1;
  return g;
}

struct Case {
  std::string name;
  Scene scene;
  double diffuse, specular;  // the factors of kd Ip and ks Ip: I = Ia ka + Ip (kd d + ks s)
};

Case make(const std::string& name, SpecularModel model, Vec3 eye, std::vector<Light> lights, double d, double s) {
  Case c{name, Scene{}, d, s};
  c.scene.eye = eye;
  c.scene.ambient = kIa;
  c.scene.background = {0.1, 0.2, 0.3};
  c.scene.materials = {material(model)};
  c.scene.lights = std::move(lights);
  return c;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  const Vec3 above{0, 0, 4};
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::BlinnPhong}) {
    const std::string m = model == SpecularModel::Phong ? "phong" : "blinn-phong";
    // L = n at d = 0; V = n from the eye above: R = n (Phong), H = n (Blinn): S = 1.
    out.push_back(make(m + ", light at the point", model, above, {point_at({0, 0, 0})}, 1, 1));
    // The eye at the point: V = n; a light straight above: L = n, S = 1.
    out.push_back(make(m + ", eye at the point", model, {0, 0, 0}, {point_at({0, 0, 3})}, 1, 1));
    // The terminator: the light in the surface's plane, n.L = 0 exactly: no diffuse, S = 0.
    out.push_back(make(m + ", terminator", model, above, {point_at({2, 0, 0})}, 0, 0));
    // Behind the surface: n.L = -1, nothing.
    out.push_back(make(m + ", light behind", model, above, {point_at({0, 0, -2})}, 0, 0));
  }
  // Blinn-Phong's L + V = 0: the eye below the surface, the light above, on the axis: n.L = 1,
  // S = 0 by SPEC.
  out.push_back(make("blinn-phong, L + V = 0", SpecularModel::BlinnPhong, {0, 0, -4}, {point_at({0, 0, 2})}, 1, 0));
  // Phong with the eye below: R = n, V = -n, R.V = -1: S = max(-1, 0)^s = 0.
  out.push_back(make("phong, R.V = -1", SpecularModel::Phong, {0, 0, -4}, {point_at({0, 0, 2})}, 1, 0));

  // Spot cones at their edges: cos_a = (-L).D, L from the point (the origin) to the spot.
  auto spot = [](Vec3 pos, Vec3 dir, double cutoff, double exponent) {
    Light l = point_at(pos);
    l.type = LightType::Spot;
    l.direction = dir;
    l.cutoff_deg = cutoff;
    l.exponent = exponent;
    return l;
  };
  const double c45 = std::sqrt(0.5);  // n.L for a light at 45 degrees
  // Cutoff 0, the point exactly on the axis: cos_a = 1 = cos(0): inside, cone 1^e = 1.
  out.push_back(make("spot cutoff 0 on its axis", SpecularModel::None, above,
                     {spot({0, 0, 2}, {0, 0, -1}, 0, 7)}, 1, 0));
  // Cutoff 90 with the point at right angles to the axis: a spot straight above aimed along +x,
  // L = n, cos_a = 0 = cos(90) (taken exactly; the kernel's t = |L + D|^2 / 2 = 1 = t_cut):
  // inside; the cone factor is 0^e: 1 for e = 0, 0 for e > 0.
  out.push_back(make("spot cutoff 90 at its edge, e = 0", SpecularModel::None, above,
                     {spot({0, 0, 1}, {1, 0, 0}, 90, 0)}, 1, 0));
  out.push_back(make("spot cutoff 90 at its edge, e = 2", SpecularModel::None, above,
                     {spot({0, 0, 1}, {1, 0, 0}, 90, 2)}, 0, 0));
  // Just inside 90 the same point is outside the cone.
  out.push_back(make("spot cutoff 89.9, the point outside", SpecularModel::None, above,
                     {spot({0, 0, 1}, {1, 0, 0}, 89.9, 0)}, 0, 0));
  // A 45-degree spot aimed down its diagonal at the point: cos_a = 1, cone 1.
  out.push_back(make("spot cutoff 45 aimed at the point", SpecularModel::None, above,
                     {spot({-1, 0, 1}, {1, 0, -1}, 45, 3)}, c45, 0));
  return out;
}

struct Mode {
  Variant variant;
  Precision precision;
  double relative;
};

TEST(Degenerate, RulesByValue) {
  const GBuffer g = origin_pixel();
  const Mode modes[] = {{Variant::Specialised, Precision::Precise, kStatedRelative},
                        {Variant::General, Precision::Precise, kStatedRelative},
                        {Variant::Specialised, Precision::Fast, 2e-4},
                        {Variant::General, Precision::PolyPow, kStatedRelative + 1e-5},
                        {Variant::Specialised, Precision::SchlickPow, kStatedRelative + 0.21},
                        // The inputs are exact in half.
                        {Variant::Specialised, Precision::HalfGBuffer, kStatedRelative},
                        // Exact inputs in float: the final rounding alone (where the device has fp64).
                        {Variant::General, Precision::Fp64, 1e-7}};
  for (const Case& c : cases()) {
    double expect[3];
    for (size_t k = 0; k < 3; ++k)
      expect[k] = kIa[k] * kKa[k] + kIp[k] * (kKd[k] * c.diffuse + kKs[k] * c.specular);
    const ImageD ref = reference_shade(c.scene, g);
    for (size_t i = 0; i < g.pixels(); ++i)
      for (size_t k = 0; k < 3; ++k)
        ASSERT_NEAR(ref.rgba[4 * i + k], expect[k], 1e-12 * std::abs(expect[k]) + 1e-300)
            << c.name << ": the reference, channel " << k;
    for (const Mode& m : modes) {
      if (!precision_supported(context(), m.precision)) continue;
      // Schlick's power is exact where x is 0 or 1, which is all these cases have.
      const double rel = m.precision == Precision::SchlickPow ? kStatedRelative : m.relative;
      Renderer r(context(), c.scene, kernel_config(c.scene, context(), m.variant, m.precision));
      Image img(g.width, g.height);
      std::fill(img.rgba.begin(), img.rgba.end(), std::nanf(""));
      r.shade(g, img);
      for (size_t i = 0; i < g.pixels(); ++i) {
        for (size_t k = 0; k < 3; ++k)
          ASSERT_NEAR(img.rgba[4 * i + k], expect[k], rel * std::abs(expect[k]) + 1e-7)
              << c.name << ", " << precision_name(m.precision)
              << (m.variant == Variant::General ? ", general" : ", specialised") << ": pixel " << i << " channel "
              << k;
        ASSERT_EQ(img.rgba[4 * i + 3], 1.0f) << c.name;
      }
    }
  }
}

}  // namespace
}  // namespace clshade::test
