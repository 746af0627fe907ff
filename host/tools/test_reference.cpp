// Tests of the scalar reference (SPEC s.1-s.3) and the ray-caster (SPEC s.4).
//
// Single-pixel cases are computed by hand in the test, from SPEC's formulas written out again
// (not from the reference's helpers), and the golden cases compare with an independent
// implementation's expected.exr.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "clshade/camera.hpp"
#include "clshade/error.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/raycast.hpp"
#include "clshade/reference.hpp"
#include "clshade/scene.hpp"
#include "common.hpp"

using namespace clshade;

namespace {

constexpr double kPi = std::numbers::pi;
const double kInvSqrt2 = 1 / std::sqrt(2.0);
constexpr double kTol = 1e-12;

// ------------------------------------------------------------------------------------------------
// Builders.

Material plain(Vec3 kd, Vec3 ks = {0, 0, 0}, SpecularModel model = SpecularModel::Phong, double s = 1) {
  Material m;
  m.ka = {0, 0, 0};
  m.kd = kd;
  m.ks = ks;
  m.specular = model;
  m.shininess = s;
  return m;
}

Light point_light(Vec3 pos, Vec3 att = {1, 0, 0}, Vec3 intensity = {1, 1, 1}) {
  Light l;
  l.type = LightType::Point;
  l.position = pos;
  l.attenuation = att;
  l.intensity = intensity;
  return l;
}

Light directional(Vec3 dir, Vec3 intensity = {1, 1, 1}) {
  Light l;
  l.type = LightType::Directional;
  l.direction = dir;
  l.intensity = intensity;
  return l;
}

Light spot(Vec3 pos, Vec3 dir, double cutoff, double e) {
  Light l = point_light(pos);
  l.type = LightType::Spot;
  l.direction = dir;
  l.cutoff_deg = cutoff;
  l.exponent = e;
  return l;
}

Scene scene_with(Material m, std::vector<Light> lights, Vec3 eye = {0, 0, 5}) {
  Scene s;
  s.eye = eye;
  s.materials = {m};
  s.lights = std::move(lights);
  return s;
}

// A G-buffer of one pixel.
GBuffer pixel(Vec3 p, Vec3 n = {0, 0, 1}, float u0 = 0, float v0 = 0, float u1 = 0, float v1 = 0, int mat = 0) {
  GBuffer g(1, 1);
  g.add_uv1();
  g.px[0] = float(p[0]), g.py[0] = float(p[1]), g.pz[0] = float(p[2]);
  g.nx[0] = float(n[0]), g.ny[0] = float(n[1]), g.nz[0] = float(n[2]);
  g.u0[0] = u0, g.v0[0] = v0, g.u1[0] = u1, g.v1[0] = v1;
  g.material[0] = mat;
  return g;
}

std::array<double, 4> shade1(const Scene& s, const GBuffer& g) {
  const ImageD img = reference_shade(s, g);
  return {img.rgba[0], img.rgba[1], img.rgba[2], img.rgba[3]};
}

void expect_rgb(const std::array<double, 4>& got, double r, double g, double b, double tol = kTol) {
  EXPECT_NEAR(got[0], r, tol);
  EXPECT_NEAR(got[1], g, tol);
  EXPECT_NEAR(got[2], b, tol);
}
void expect_grey(const std::array<double, 4>& got, double v, double tol = kTol) { expect_rgb(got, v, v, v, tol); }

// A W x H texture whose texel (column i, image row r) is (i, r, i + 10 r, 1) / 100 as RGBA.
Texture index_texture(int w, int h, Filter f = Filter::Nearest, Wrap wrap = Wrap::Repeat, bool flip_y = true) {
  Texture t;
  t.path = "index";
  t.width = w, t.height = h;
  t.filter = f, t.wrap = wrap, t.flip_y = flip_y;
  t.texels.resize(std::size_t(w) * h * 4);
  for (int r = 0; r < h; ++r)
    for (int i = 0; i < w; ++i) {
      double* px = &t.texels[(std::size_t(r) * w + i) * 4];
      px[0] = i / 100.0, px[1] = r / 100.0, px[2] = (i + 10 * r) / 100.0, px[3] = 1;
    }
  return t;
}
int column_of(const std::array<double, 4>& c) { return int(std::lround(c[0] * 100)); }
int row_of(const std::array<double, 4>& c) { return int(std::lround(c[1] * 100)); }

}  // namespace

// ================================================================================================
// Section 1: lights and attenuation.

TEST(ReferenceLights, PointLightStraightAboveWithAttenuation) {
  // d = 2, f_att = 1 / (1 + 0.5 * 2 + 0.25 * 4) = 1 / 3; n.L = 1.
  Scene s = scene_with(plain({0.5, 0.25, 1}), {point_light({0, 0, 2}, {1, 0.5, 0.25}, {1, 2, 3})});
  const auto c = shade1(s, pixel({0, 0, 0}));
  expect_rgb(c, 0.5 / 3, 0.25 * 2 / 3, 3.0 / 3);
  EXPECT_EQ(c[3], 1);
}

TEST(ReferenceLights, AttenuationIsClampedToOneAndZeroDenominatorGivesOne) {
  Scene s = scene_with(plain({1, 1, 1}), {point_light({0, 0, 2}, {0.25, 0, 0})});
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);  // min(1 / 0.25, 1)
  s.lights[0].attenuation = {0, 0, 0};
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);
}

TEST(ReferenceLights, LambertCosine) {
  // Travelling along (-1, 0, -1): L = (1, 0, 1) / sqrt 2, n.L = cos 45.
  Scene s = scene_with(plain({1, 0.5, 0.25}), {directional({-1, 0, -1}, {2, 2, 2})});
  expect_rgb(shade1(s, pixel({0, 0, 0})), 2 * kInvSqrt2, kInvSqrt2, 0.5 * kInvSqrt2);
}

TEST(ReferenceLights, AmbientTimesKaTimesT) {
  Material m = plain({0, 0, 0});
  m.ka = {0.5, 1, 2};
  Scene s = scene_with(m, {});
  s.ambient = {0.2, 0.4, 0.1};
  expect_rgb(shade1(s, pixel({0, 0, 0})), 0.1, 0.4, 0.2);
}

TEST(ReferenceLights, BackFacingLightGivesNoDiffuseAndNoSpecular) {
  // Shininess 0 would make a Phong S of 1 anywhere; behind the surface it must still be 0.
  Scene s = scene_with(plain({1, 1, 1}, {1, 1, 1}, SpecularModel::Phong, 0), {point_light({0, 0, -2})});
  expect_grey(shade1(s, pixel({0, 0, 0})), 0);
  s.materials[0].specular = SpecularModel::BlinnPhong;
  expect_grey(shade1(s, pixel({0, 0, 0})), 0);
  s.materials[0].specular = SpecularModel::CookTorrance;
  expect_grey(shade1(s, pixel({0, 0, 0})), 0);
}

TEST(ReferenceLights, SpotInsideOutsideAndAtCentre) {
  // Spot at height 2 pointing down, cone 30 degrees, e = 2, no attenuation.
  Scene s = scene_with(plain({1, 1, 1}), {spot({0, 0, 2}, {0, 0, -1}, 30, 2)});
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);  // cos_a = 1, n.L = 1
  const double a20 = 20 * kPi / 180;
  const double x20 = 2 * std::tan(a20);
  // The G-buffer stores float positions: compute the expectation from the stored point.
  const double xf = float(x20);
  const double cos_a = 2 / std::sqrt(xf * xf + 4);
  expect_grey(shade1(s, pixel({x20, 0, 0})), std::pow(cos_a, 2) * cos_a, 1e-12);
  const double x40 = 2 * std::tan(40 * kPi / 180);
  expect_grey(shade1(s, pixel({x40, 0, 0})), 0);  // outside the cone
}

TEST(ReferenceLights, SpotCutoff180IsOneWhateverExponentEvenBehind) {
  // The spot points away from the surface (cos_a = -1) with e = 5: OpenGL gives factor 1.
  Scene s = scene_with(plain({1, 1, 1}), {spot({0, 0, 2}, {0, 0, 1}, 180, 5)});
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);
  // With a real cone the same light lights nothing.
  s.lights[0].cutoff_deg = 90;
  expect_grey(shade1(s, pixel({0, 0, 0})), 0);
}

TEST(ReferenceLights, SpotExponentZeroInsideIsOne) {
  Scene s = scene_with(plain({1, 1, 1}), {spot({0, 0, 2}, {0, 0, -1}, 60, 0)});
  const double x = 2 * std::tan(45 * kPi / 180);  // cos_a = cos 45 inside 60, factor 1
  const double xf = float(x);
  expect_grey(shade1(s, pixel({x, 0, 0})), 2 / std::sqrt(xf * xf + 4), 1e-12);
}

// ================================================================================================
// Section 1: specular models.

TEST(ReferenceSpecular, PhongPeakAndOffPeak) {
  // L = (1, 0, 1) / sqrt 2; R = (-1, 0, 1) / sqrt 2.
  Scene s = scene_with(plain({0, 0, 0}, {1, 0.5, 0.25}, SpecularModel::Phong, 8), {directional({-1, 0, -1})},
                       {-5, 0, 5});
  expect_rgb(shade1(s, pixel({0, 0, 0})), 1, 0.5, 0.25);  // the eye on R: R.V = 1
  s.eye = {0, 0, 5};                                      // R.V = cos 45, (1/sqrt 2)^8 = 1/16
  expect_rgb(shade1(s, pixel({0, 0, 0})), 1.0 / 16, 0.5 / 16, 0.25 / 16);
}

TEST(ReferenceSpecular, BlinnPhong) {
  // L at 45 degrees, V = n: H halfway, n.H = cos 22.5.
  Scene s = scene_with(plain({0, 0, 0}, {1, 1, 1}, SpecularModel::BlinnPhong, 4), {directional({-1, 0, -1})});
  expect_grey(shade1(s, pixel({0, 0, 0})), std::pow(std::cos(kPi / 8), 4));
}

TEST(ReferenceSpecular, CookTorranceAt45Degrees) {
  // L at 45 degrees in the x-z plane, V = n = z: H at 22.5 degrees, c = n.H = V.H = cos 22.5.
  Material m = plain({0, 0, 0}, {1, 1, 1}, SpecularModel::CookTorrance);
  m.roughness = 0.3;
  m.f0 = {0.04, 0.5, 0.9};
  Scene s = scene_with(m, {directional({-1, 0, -1})});
  const double c = std::cos(kPi / 8), mr = 0.3, NdotV = 1, NdotL = kInvSqrt2, VdotH = c;
  const double D = std::exp(-(1 - c * c) / (c * c * mr * mr)) / (kPi * mr * mr * c * c * c * c);
  const double G = std::min({1.0, 2 * c * NdotV / VdotH, 2 * c * NdotL / VdotH});
  EXPECT_DOUBLE_EQ(G, 1.0);  // min(1, 2, sqrt 2)
  auto F = [&](double f0) { return f0 + (1 - f0) * std::pow(1 - VdotH, 5); };
  const double k = D * G / (4 * NdotV);
  expect_rgb(shade1(s, pixel({0, 0, 0})), k * F(0.04), k * F(0.5), k * F(0.9), 1e-12);
}

TEST(ReferenceSpecular, CookTorranceShadowedBranchOfG) {
  // A grazing light: n.L small makes G = 2 c (n.L) / (V.H) < 1.
  Material m = plain({0, 0, 0}, {1, 1, 1}, SpecularModel::CookTorrance);
  m.roughness = 0.5;
  m.f0 = {0.04, 0.04, 0.04};
  const double th = 80 * kPi / 180;  // light 80 degrees from the normal, eye on the normal
  Scene s = scene_with(m, {directional({-std::sin(th), 0, -std::cos(th)})});
  const double NdotL = std::cos(th), NdotV = 1;
  const double c = std::cos(th / 2), VdotH = c;
  const double D = std::exp(-(1 - c * c) / (c * c * 0.25)) / (kPi * 0.25 * c * c * c * c);
  const double G = std::min({1.0, 2 * c * NdotV / VdotH, 2 * c * NdotL / VdotH});
  EXPECT_LT(G, 1.0);
  const double F = 0.04 + 0.96 * std::pow(1 - VdotH, 5);
  expect_grey(shade1(s, pixel({0, 0, 0})), D * F * G / (4 * NdotV), 1e-12);
}

TEST(ReferenceSpecular, CookTorranceZeroWhereEyeBelow) {
  Material m = plain({0, 0, 0}, {1, 1, 1}, SpecularModel::CookTorrance);
  Scene s = scene_with(m, {directional({0, 0, -1})}, {0, 0, -5});
  expect_grey(shade1(s, pixel({0, 0, 0})), 0);
}

TEST(ReferenceSpecular, NoneHasNoHighlight) {
  Scene s = scene_with(plain({0, 0, 0}, {1, 1, 1}, SpecularModel::None, 0), {directional({0, 0, -1})});
  expect_grey(shade1(s, pixel({0, 0, 0})), 0);
}

TEST(ReferenceSpecular, ZeroToTheZeroIsOne) {
  // Phong with s = 0 and R.V < 0: max(R.V, 0)^0 = 0^0 = 1 (n.L > 0, so S applies).
  Scene s = scene_with(plain({0, 0, 0}, {1, 1, 1}, SpecularModel::Phong, 0), {directional({-1, 0, -1})},
                       {5, 0, 0.001});
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);
  s.materials[0].shininess = 2;  // 0^2 = 0
  expect_grey(shade1(s, pixel({0, 0, 0})), 0);
}

// ================================================================================================
// Section 1: degenerate directions.

TEST(ReferenceDegenerate, LightAtThePointUsesLEqualsN) {
  // d = 0: L = n, f_att = 1 / c1; the eye on the normal sees the Phong peak (R = n = V).
  Scene s = scene_with(plain({0.5, 0.5, 0.5}, {0.25, 0.25, 0.25}, SpecularModel::Phong, 10),
                       {point_light({1, 2, 3}, {2, 1, 1})}, {1, 2, 8});
  expect_grey(shade1(s, pixel({1, 2, 3})), (0.5 + 0.25) / 2);
}

TEST(ReferenceDegenerate, EyeAtThePointUsesVEqualsN) {
  // V = n, light along n: R = n, R.V = 1.
  Scene s = scene_with(plain({0, 0, 0}, {1, 1, 1}, SpecularModel::Phong, 50), {directional({0, 0, -1})},
                       {0, 0, 0});
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);
  s.materials[0].specular = SpecularModel::BlinnPhong;
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);
}

TEST(ReferenceDegenerate, BlinnWithLPlusVZeroHasNoHighlight) {
  // L = (1, 0, 1) / sqrt 2 and the eye exactly opposite: L + V = 0; n.L > 0, so only the rule
  // "L + V = 0 gives S = 0" keeps S from being undefined.
  Scene s = scene_with(plain({0, 0, 0}, {1, 1, 1}, SpecularModel::BlinnPhong, 0), {directional({-1, 0, -1})},
                       {-4, 0, -4});
  const auto c = shade1(s, pixel({0, 0, 0}));
  expect_grey(c, 0);
  s.materials[0].specular = SpecularModel::CookTorrance;
  expect_grey(shade1(s, pixel({0, 0, 0})), 0);
}

// ================================================================================================
// Section 1: background, unlit.

TEST(ReferenceBackground, ZeroNormalNaNPositionInfNormal) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  Scene s = scene_with(plain({1, 1, 1}), {directional({0, 0, -1})});
  s.background = {0.1, 0.2, 0.3};
  GBuffer g(5, 1);
  for (int i = 0; i < 5; ++i) g.nz[i] = 1;  // surfaces facing the light
  g.nz[1] = 0;                              // zero normal
  g.px[2] = nan;                            // NaN position
  g.ny[3] = inf;                            // infinite normal
  const ImageD img = reference_shade(s, g);
  for (int i : {1, 2, 3}) {
    EXPECT_EQ(img.rgba[i * 4 + 0], 0.1) << i;
    EXPECT_EQ(img.rgba[i * 4 + 1], 0.2) << i;
    EXPECT_EQ(img.rgba[i * 4 + 2], 0.3) << i;
    EXPECT_EQ(img.rgba[i * 4 + 3], 0) << i;
  }
  for (int i : {0, 4}) {  // neighbours untouched
    EXPECT_EQ(img.rgba[i * 4 + 0], 1) << i;
    EXPECT_EQ(img.rgba[i * 4 + 3], 1) << i;
  }
}

TEST(ReferenceUnlit, OutputsTAlone) {
  Texture t = index_texture(4, 2);
  Material m = plain({1, 1, 1}, {1, 1, 1});
  m.lit = false;
  m.texture0 = 0;
  Scene s = scene_with(m, {directional({0, 0, -1}, {7, 7, 7})});
  s.ambient = {3, 3, 3};
  s.textures = {t};
  // u = 0.6 -> column 2; v = 0.25 -> j = 0, the bottom row (image row 1).
  const auto c = shade1(s, pixel({0, 0, 0}, {0, 0, 1}, 0.6f, 0.25f));
  expect_rgb(c, 0.02, 0.01, 0.12);
  EXPECT_EQ(c[3], 1);
}

TEST(ReferenceUnlit, WithoutTextureIsWhite) {
  Material m;
  m.lit = false;
  Scene s = scene_with(m, {});
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);
}

// ================================================================================================
// Section 3: textures.

TEST(ReferenceTexture, NearestAtTexelBoundaries) {
  // u exactly k / W lands on texel k (x * W = k exactly for W a power of two).
  Texture t = index_texture(8, 1);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(column_of(reference_sample(t, k / 8.0f, 0.5f)), k) << k;
  // Just below k / W: the texel before.
  for (int k = 1; k < 8; ++k)
    EXPECT_EQ(column_of(reference_sample(t, std::nextafter(k / 8.0f, 0.0f), 0.5f)), k - 1) << k;
}

TEST(ReferenceTexture, NearestIndexIsSpecsFloatExpression) {
  // For W = 10 (k / W not exact in binary) the texel is floor(float(x * W)), computed here as
  // SPEC writes it, for the floats around every boundary.
  Texture t = index_texture(10, 1);
  for (int k = 0; k <= 10; ++k) {
    float u = float(k) / 10.0f;
    for (int step = 0; step < 4; ++step) u = std::nextafter(u, -1.0f);
    for (int step = 0; step < 9; ++step, u = std::nextafter(u, 2.0f)) {
      volatile float fl = std::floor(u);
      volatile float x = u - fl;
      volatile float scaled = x * 10.0f;
      const int expected = int(std::min(std::floor(float(scaled)), 9.0f));
      EXPECT_EQ(column_of(reference_sample(t, u, 0.5f)), expected) << "u = " << u;
    }
  }
}

TEST(ReferenceTexture, NegativeLargeAndNonFiniteU) {
  Texture t = index_texture(4, 1);
  EXPECT_EQ(column_of(reference_sample(t, -0.25f, 0.5f)), 3);         // x = 0.75
  EXPECT_EQ(column_of(reference_sample(t, -1e-9f, 0.5f)), 3);         // x rounds to 1: min(.., W - 1)
  EXPECT_EQ(column_of(reference_sample(t, 1000000.25f, 0.5f)), 1);    // exact in float
  EXPECT_EQ(column_of(reference_sample(t, 1e20f, 0.5f)), 0);          // an integer in float
  EXPECT_EQ(column_of(reference_sample(t, 1.0f, 0.5f)), 0);           // repeat: x = 0
  EXPECT_EQ(column_of(reference_sample(t, std::numeric_limits<float>::quiet_NaN(), 0.5f)), 0);
  EXPECT_EQ(column_of(reference_sample(t, -std::numeric_limits<float>::infinity(), 0.5f)), 0);
  t.wrap = Wrap::Clamp;  // non-finite samples as 0 under every mode
  EXPECT_EQ(column_of(reference_sample(t, std::numeric_limits<float>::infinity(), 0.5f)), 0);
}

TEST(ReferenceTexture, WrapModes) {
  Texture t = index_texture(4, 1, Filter::Nearest, Wrap::Clamp);
  EXPECT_EQ(column_of(reference_sample(t, -5.0f, 0.5f)), 0);
  EXPECT_EQ(column_of(reference_sample(t, 5.0f, 0.5f)), 3);
  EXPECT_EQ(column_of(reference_sample(t, 1.0f, 0.5f)), 3);  // x = 1 -> min(W, W - 1)
  EXPECT_EQ(column_of(reference_sample(t, 0.3f, 0.5f)), 1);
  t.wrap = Wrap::Mirror;
  EXPECT_EQ(column_of(reference_sample(t, 0.25f, 0.5f)), 1);
  EXPECT_EQ(column_of(reference_sample(t, 1.25f, 0.5f)), 3);   // w = 1.25, x = 0.75
  EXPECT_EQ(column_of(reference_sample(t, 1.9f, 0.5f)), 0);    // x = 0.1
  EXPECT_EQ(column_of(reference_sample(t, -0.25f, 0.5f)), 1);  // w = 1.75, x = 0.25
  EXPECT_EQ(column_of(reference_sample(t, 2.6f, 0.5f)), 2);    // w = 0.6
  t.wrap = Wrap::Repeat;
  EXPECT_EQ(column_of(reference_sample(t, 2.6f, 0.5f)), 2);
  EXPECT_EQ(column_of(reference_sample(t, -1.9f, 0.5f)), 0);  // x = 0.1
}

TEST(ReferenceTexture, FlipY) {
  Texture t = index_texture(1, 4);
  // flip_y: v = 0 is the bottom row (image row 3); v in [0.25, 0.5) is j = 1 -> row 2.
  EXPECT_EQ(row_of(reference_sample(t, 0.5f, 0.0f)), 3);
  EXPECT_EQ(row_of(reference_sample(t, 0.5f, 0.3f)), 2);
  EXPECT_EQ(row_of(reference_sample(t, 0.5f, 0.99f)), 0);
  t.flip_y = false;
  EXPECT_EQ(row_of(reference_sample(t, 0.5f, 0.0f)), 0);
  EXPECT_EQ(row_of(reference_sample(t, 0.5f, 0.3f)), 1);
  EXPECT_EQ(row_of(reference_sample(t, 0.5f, 0.99f)), 3);
  t.filter = Filter::Linear;  // bilinear honours flip_y too: the centre of j = 0 is row 3
  EXPECT_NEAR(reference_sample(t, 0.5f, 0.125f)[1], 0.00, 1e-15);
  t.flip_y = true;
  EXPECT_NEAR(reference_sample(t, 0.5f, 0.125f)[1], 0.03, 1e-15);
}

TEST(ReferenceTexture, BilinearAtCentresAndMidway) {
  Texture t = index_texture(4, 2, Filter::Linear, Wrap::Repeat, false);
  // Texel centres (i + 0.5) / W give the texel exactly.
  for (int i = 0; i < 4; ++i)
    for (int r = 0; r < 2; ++r) {
      const auto c = reference_sample(t, (i + 0.5f) / 4, (r + 0.5f) / 2);
      EXPECT_DOUBLE_EQ(c[0], i / 100.0);
      EXPECT_DOUBLE_EQ(c[1], r / 100.0);
    }
  // Midway between columns 1 and 2, on row 0's centre: the average.
  auto c = reference_sample(t, 0.5f, 0.25f);
  EXPECT_NEAR(c[0], 0.015, 1e-15);
  EXPECT_NEAR(c[1], 0.0, 1e-15);
  // A quarter of the way: weights 0.75 / 0.25.
  c = reference_sample(t, 0.4375f, 0.25f);  // t = 1.25
  EXPECT_NEAR(c[0], 0.0125, 1e-15);
  // Between the two rows, midway between columns: the average of four texels.
  c = reference_sample(t, 0.5f, 0.5f);
  EXPECT_NEAR(c[0], 0.015, 1e-15);
  EXPECT_NEAR(c[1], 0.005, 1e-15);
}

TEST(ReferenceTexture, BilinearWrapsTheFootprint) {
  Texture t = index_texture(4, 1, Filter::Linear, Wrap::Repeat, false);
  // u = 0: t = -0.5, texels -1 and 0 half each. Repeat: texel 3 and 0.
  EXPECT_NEAR(reference_sample(t, 0.0f, 0.5f)[0], 0.015, 1e-15);
  t.wrap = Wrap::Clamp;  // texel 0 twice
  EXPECT_NEAR(reference_sample(t, 0.0f, 0.5f)[0], 0.0, 1e-15);
  EXPECT_NEAR(reference_sample(t, 1.0f, 0.5f)[0], 0.03, 1e-15);  // t = 3.5: texels 3 and 4 -> 3
  t.wrap = Wrap::Mirror;  // -1 mirrors to 0; 4 mirrors to 3
  EXPECT_NEAR(reference_sample(t, 0.0f, 0.5f)[0], 0.0, 1e-15);
  EXPECT_NEAR(reference_sample(t, 1.0f, 0.5f)[0], 0.03, 1e-15);
  t.wrap = Wrap::Repeat;  // t = 3.5: texels 3 and 0
  EXPECT_NEAR(reference_sample(t, 0.999999f, 0.5f)[0], 0.015, 1e-6);
}

TEST(ReferenceTexture, MixOfTwoAndOnlyTexture1) {
  Texture a = index_texture(4, 1), b = index_texture(4, 1);
  for (std::size_t k = 0; k < b.texels.size(); k += 4) b.texels[k] += 0.5;  // tell them apart
  Material m;
  m.ka = {1, 1, 1};
  m.texture0 = 0;
  m.texture1 = 1;
  m.mix = 0.25;
  Scene s = scene_with(m, {});
  s.ambient = {1, 1, 1};
  s.textures = {a, b};
  // tex0 at u0 = 0.1 (column 0), tex1 at u1 = 0.9 (column 3).
  auto c = shade1(s, pixel({0, 0, 0}, {0, 0, 1}, 0.1f, 0.5f, 0.9f, 0.5f));
  EXPECT_NEAR(c[0], 0.75 * 0.00 + 0.25 * (0.03 + 0.5), 1e-15);
  // Only texture1: sampled at uv1.
  s.materials[0].texture0 = -1;
  c = shade1(s, pixel({0, 0, 0}, {0, 0, 1}, 0.1f, 0.5f, 0.9f, 0.5f));
  EXPECT_NEAR(c[0], 0.53, 1e-15);
  // Only texture0: at uv0.
  s.materials[0].texture0 = 0;
  s.materials[0].texture1 = -1;
  c = shade1(s, pixel({0, 0, 0}, {0, 0, 1}, 0.6f, 0.5f, 0.9f, 0.5f));
  EXPECT_NEAR(c[0], 0.02, 1e-15);
  // None: T = 1.
  s.materials[0].texture0 = -1;
  expect_grey(shade1(s, pixel({0, 0, 0})), 1);
}

TEST(ReferenceTexture, TextureColourMultipliesAmbientAndDiffuseNotSpecular) {
  Texture t = index_texture(4, 1);
  Material m = plain({1, 1, 1}, {0.5, 0.5, 0.5}, SpecularModel::Phong, 1);
  m.ka = {1, 1, 1};
  m.texture0 = 0;
  Scene s = scene_with(m, {directional({0, 0, -1})});
  s.ambient = {0.5, 0.5, 0.5};
  s.textures = {t};
  // Column 2: T = (0.02, 0, 0.02); I = 0.5 T + T * 1 + 0.5 * 1.
  const auto c = shade1(s, pixel({0, 0, 0}, {0, 0, 1}, 0.6f, 0.5f));
  expect_rgb(c, 1.5 * 0.02 + 0.5, 0.5, 1.5 * 0.02 + 0.5);
}

// ================================================================================================
// Section 2: extreme but finite inputs stay finite.

TEST(ReferenceExtreme, AllFinite) {
  std::vector<Material> materials;
  for (SpecularModel model :
       {SpecularModel::Phong, SpecularModel::BlinnPhong, SpecularModel::CookTorrance, SpecularModel::None})
    for (double s : {0.0, 1.0, 1e6}) {
      Material m = plain({1, 1, 1}, {1, 1, 1}, model, s);
      m.roughness = s == 1e6 ? 1e-3 : 0.5;
      materials.push_back(m);
    }
  std::vector<Light> lights = {
      point_light({0, 0, 1e30}, {0, 0, 0}, {1e30, 1e30, 1e30}),  // far, no attenuation, HDR
      point_light({1e30, -1e30, 1e30}, {1, 1, 1}),
      point_light({0, 0, 0}, {0, 0, 0}),  // at the surface point with a zero denominator
      point_light({1e7, 1e7, 1e7 + 1}),   // at the point far from the origin
      directional({1, 0, -1e-30}),        // grazing
      directional({0, 0, 1}),             // from behind
      spot({0, 0, 1e30}, {0, 0, -1}, 10, 1e6),
  };
  for (int k = 0; k < 10000; ++k) lights.push_back(point_light({double(k % 7), 1, 2}, {1, 0, 0}, {1e20, 1e20, 1e20}));
  Scene s;
  s.eye = {0, 0, 5};
  s.materials = materials;
  s.lights = lights;
  const std::vector<Vec3> normals = {{0, 0, 1e-30}, {0, 0, 1e30}, {1e30, 1e30, 1e-30}, {1, 0, 0}, {0, 0, -1}};
  const std::vector<Vec3> positions = {{0, 0, 0}, {1e7, 1e7, 1e7}, {0, 0, 5}, {-1e7, 3, 1}};
  const int w = int(normals.size() * positions.size());
  const int h = int(materials.size());
  GBuffer g(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      const Vec3& n = normals[x % normals.size()];
      const Vec3& p = positions[x / normals.size()];
      g.px[i] = float(p[0]), g.py[i] = float(p[1]), g.pz[i] = float(p[2]);
      g.nx[i] = float(n[0]), g.ny[i] = float(n[1]), g.nz[i] = float(n[2]);
      g.material[i] = y;
    }
  const ImageD img = reference_shade(s, g);
  for (std::size_t k = 0; k < img.rgba.size(); ++k) ASSERT_TRUE(std::isfinite(img.rgba[k])) << "value " << k;
}

TEST(ReferenceExtreme, TinyAndHugeNormalsShadeAsUnitOnes) {
  Scene s = scene_with(plain({1, 1, 1}, {1, 1, 1}, SpecularModel::BlinnPhong, 10), {directional({-1, 0, -1})});
  const auto unit = shade1(s, pixel({0, 0, 0}, {0, 0, 1}));
  for (double len : {1e-30, 1e30}) {
    const auto c = shade1(s, pixel({0, 0, 0}, {0, 0, len}));
    expect_rgb(c, unit[0], unit[1], unit[2], 1e-15);
  }
}

TEST(ReferenceExtreme, FarLightGivesDirectionAlongIt) {
  // A light 1e30 away along the normal, attenuation [1, 0, 0]: like a directional light.
  Scene s = scene_with(plain({0.5, 0.5, 0.5}), {point_light({0, 0, 1e30})});
  expect_grey(shade1(s, pixel({1, 2, 0})), 0.5);
  s.lights[0].attenuation = {0, 0, 1};  // 1 / d^2 = 1e-60, no overflow to NaN
  const auto c = shade1(s, pixel({1, 2, 0}));
  EXPECT_NEAR(c[0], 0.5e-60, 1e-72);
}

// ================================================================================================
// ReferenceOptions::near_discontinuity.

TEST(ReferenceDiscontinuity, MarksTerminatorWithSpecularAndConeEdge) {
  Scene s = scene_with(plain({1, 1, 1}, {1, 1, 1}, SpecularModel::Phong, 0), {directional({-1, 0, -1e-6})});
  GBuffer g(2, 1);
  g.nz[0] = 1;
  g.nx[1] = 1;  // light along n: far from any discontinuity
  std::vector<uint8_t> flags;
  ReferenceOptions opt;
  opt.near_discontinuity = &flags;
  reference_shade(s, g, opt);
  ASSERT_EQ(flags.size(), 2u);
  EXPECT_EQ(flags[0], 1);
  EXPECT_EQ(flags[1], 0);
  // A spot cone's edge.
  Scene sp = scene_with(plain({1, 1, 1}), {spot({0, 0, 1}, {0, 0, -1}, 45, 1)});
  GBuffer e(2, 1);
  e.nz[0] = e.nz[1] = 1;
  e.px[0] = 1.0f;  // exactly on the 45-degree edge
  reference_shade(sp, e, opt);
  EXPECT_EQ(flags[0], 1);
  EXPECT_EQ(flags[1], 0);
}

// ================================================================================================
// Section 4: the ray-caster.

namespace {

Scene geometry_scene(Vec3 eye, Vec3 target, std::vector<Object> objects, int w = 5, int h = 5, Vec3 up = {0, 1, 0}) {
  Scene s;
  s.eye = eye;
  s.materials = {Material{}, Material{}, Material{}};
  Geometry geo;
  geo.width = w;
  geo.height = h;
  geo.camera.target = target;
  geo.camera.up = up;
  geo.camera.fov_deg = 60;
  geo.objects = std::move(objects);
  s.geometry = geo;
  return s;
}

Object sphere(Vec3 c, double r, int mat = 0) {
  Object o;
  o.type = ObjectType::Sphere;
  o.center = c;
  o.radius = r;
  o.material = mat;
  return o;
}

Object box(Vec3 lo, Vec3 hi, int mat = 0) {
  Object o;
  o.type = ObjectType::Box;
  o.min = lo;
  o.max = hi;
  o.material = mat;
  return o;
}

Object plane(Vec3 p, Vec3 n, Vec3 u_axis, int mat = 0) {
  Object o;
  o.type = ObjectType::Plane;
  o.point = p;
  o.normal = n;
  o.u_axis = u_axis;
  o.material = mat;
  return o;
}

struct Texel {
  Vec3 p, n;
  double u, v;
  int mat;
};

Texel at(const GBuffer& g, int x, int y) {
  const std::size_t i = std::size_t(y) * g.width + x;
  EXPECT_TRUE(g.u1.empty() && g.v1.empty());  // SPEC s.4: uv1 = uv0
  return {{g.px[i], g.py[i], g.pz[i]}, {g.nx[i], g.ny[i], g.nz[i]}, g.u0[i], g.v0[i], g.material[i]};
}

void expect_vec(const Vec3& a, const Vec3& b, double tol = 1e-6) {
  EXPECT_NEAR(a[0], b[0], tol);
  EXPECT_NEAR(a[1], b[1], tol);
  EXPECT_NEAR(a[2], b[2], tol);
}

}  // namespace

TEST(Raycast, SphereHeadOn) {
  const GBuffer g = raycast(geometry_scene({0, 0, 5}, {0, 0, 0}, {sphere({0, 0, 0}, 1, 2)}));
  ASSERT_EQ(g.width, 5);
  ASSERT_EQ(g.height, 5);
  const Texel c = at(g, 2, 2);  // the centre pixel's ray is the view axis
  expect_vec(c.p, {0, 0, 1});
  expect_vec(c.n, {0, 0, 1});
  EXPECT_NEAR(c.u, 0.5, 1e-7);
  EXPECT_NEAR(c.v, 0.5, 1e-7);
  EXPECT_EQ(c.mat, 2);
  // A corner misses: every plane zero, material 0.
  const Texel m = at(g, 0, 0);
  expect_vec(m.p, {0, 0, 0}, 0);
  expect_vec(m.n, {0, 0, 0}, 0);
  EXPECT_EQ(m.u, 0);
  EXPECT_EQ(m.mat, 0);
  EXPECT_TRUE(is_background(g, 0));
}

TEST(Raycast, PixelCentresAndOrientation) {
  // Pixel (x, y) through (x + 0.5, y + 0.5), y = 0 at the top; 60 degrees vertical field of view.
  // Looking down -z at a plane z = 0 from z = 1: pixel (0, 0) of a 2x2 image hits
  // (-a, a, 0) with a = tan(30) / 2 (half the half-height, square image).
  const GBuffer g = raycast(geometry_scene({0, 0, 1}, {0, 0, 0}, {plane({0, 0, 0}, {0, 0, 1}, {1, 0, 0})}, 2, 2));
  const double a = std::tan(kPi / 6) / 2;
  expect_vec(at(g, 0, 0).p, {-a, a, 0});
  expect_vec(at(g, 1, 0).p, {a, a, 0});
  expect_vec(at(g, 0, 1).p, {-a, -a, 0});
  // A wide image: the horizontal extent scales with the aspect ratio.
  const GBuffer w = raycast(geometry_scene({0, 0, 1}, {0, 0, 0}, {plane({0, 0, 0}, {0, 0, 1}, {1, 0, 0})}, 4, 2));
  expect_vec(at(w, 0, 0).p, {-3 * a, a, 0});
}

TEST(Raycast, SphereUVs) {
  // A sphere seen from +x: the centre pixel hits q = (1, 0, 0): u = 0.5 + atan2(1, 0) / 2 pi = 0.75.
  const GBuffer g = raycast(geometry_scene({5, 0, 0}, {0, 0, 0}, {sphere({0, 0, 0}, 2)}));
  const Texel c = at(g, 2, 2);
  expect_vec(c.p, {2, 0, 0});
  expect_vec(c.n, {1, 0, 0});
  EXPECT_NEAR(c.u, 0.75, 1e-7);
  EXPECT_NEAR(c.v, 0.5, 1e-7);
  // From the top (up = z): q = (0, 1, 0), v = 0.5 + asin(1) / pi = 1.
  const GBuffer t = raycast(geometry_scene({0, 5, 0}, {0, 0, 0}, {sphere({0, 0, 0}, 2)}, 5, 5, {0, 0, -1}));
  EXPECT_NEAR(at(t, 2, 2).v, 1.0, 1e-7);
  expect_vec(at(t, 2, 2).n, {0, 1, 0});
}

TEST(Raycast, PlaneUVs) {
  // Plane z = -2 facing the camera, u_axis (1, 1, 0): T = (1, 1, 0) / sqrt 2, B = n x T = (-1, 1, 0) / sqrt 2.
  const Scene s = geometry_scene({0, 0, 5}, {0, 0, 0}, {plane({0.5, 0, -2}, {0, 0, 2}, {1, 1, 0}, 1)});
  const GBuffer g = raycast(s);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 5; ++x) {
      const Texel t = at(g, x, y);
      EXPECT_NEAR(t.p[2], -2, 1e-6);
      expect_vec(t.n, {0, 0, 1});  // unit, as given
      EXPECT_NEAR(t.u, ((t.p[0] - 0.5) + t.p[1]) * kInvSqrt2, 1e-6);
      EXPECT_NEAR(t.v, (-(t.p[0] - 0.5) + t.p[1]) * kInvSqrt2, 1e-6);
      EXPECT_EQ(t.mat, 1);
    }
  // u_axis not perpendicular to n: Gram-Schmidt. (1, 0, 1) with n = z gives T = x, B = y.
  const GBuffer h = raycast(geometry_scene({0, 0, 5}, {0, 0, 0}, {plane({0, 0, -2}, {0, 0, 1}, {1, 0, 1})}));
  const Texel t = at(h, 0, 0);
  EXPECT_NEAR(t.u, t.p[0], 1e-6);
  EXPECT_NEAR(t.v, t.p[1], 1e-6);
  // Seen from behind, the plane keeps its normal.
  const GBuffer b = raycast(geometry_scene({0, 0, -5}, {0, 0, 0}, {plane({0, 0, 0}, {0, 0, 1}, {1, 0, 0})}));
  expect_vec(at(b, 2, 2).n, {0, 0, 1});
}

TEST(Raycast, BoxFaceNormalsAndUVs) {
  const Object b = box({-1, -2, -1}, {3, 2, 1});
  // +z face: (x, y) -> u = (0 + 1) / 4, v = (0 + 2) / 4.
  Texel t = at(raycast(geometry_scene({0, 0, 5}, {0, 0, 0}, {b})), 2, 2);
  expect_vec(t.p, {0, 0, 1});
  expect_vec(t.n, {0, 0, 1}, 0);
  EXPECT_NEAR(t.u, 0.25, 1e-7);
  EXPECT_NEAR(t.v, 0.5, 1e-7);
  // -z face.
  t = at(raycast(geometry_scene({0.5, 1, -5}, {0.5, 1, 0}, {b})), 2, 2);
  expect_vec(t.n, {0, 0, -1}, 0);
  EXPECT_NEAR(t.u, 0.375, 1e-7);
  EXPECT_NEAR(t.v, 0.75, 1e-7);
  // +x face: (z, y) -> u = (0.5 + 1) / 2, v = (0 + 2) / 4.
  t = at(raycast(geometry_scene({5, 0, 0.5}, {0, 0, 0.5}, {b})), 2, 2);
  expect_vec(t.p, {3, 0, 0.5});
  expect_vec(t.n, {1, 0, 0}, 0);
  EXPECT_NEAR(t.u, 0.75, 1e-7);
  EXPECT_NEAR(t.v, 0.5, 1e-7);
  // -x face.
  t = at(raycast(geometry_scene({-5, 1, 0}, {0, 1, 0}, {b})), 2, 2);
  expect_vec(t.n, {-1, 0, 0}, 0);
  EXPECT_NEAR(t.u, 0.5, 1e-7);
  EXPECT_NEAR(t.v, 0.75, 1e-7);
  // +y face: (x, z) -> u = (0.5 + 1) / 4, v = (0.5 + 1) / 2.
  t = at(raycast(geometry_scene({0.5, 5, 0.5}, {0.5, 0, 0.5}, {b}, 5, 5, {0, 0, -1})), 2, 2);
  expect_vec(t.p, {0.5, 2, 0.5});
  expect_vec(t.n, {0, 1, 0}, 0);
  EXPECT_NEAR(t.u, 0.375, 1e-7);
  EXPECT_NEAR(t.v, 0.75, 1e-7);
  // -y face.
  t = at(raycast(geometry_scene({0, -5, 0}, {0, 0, 0}, {b}, 5, 5, {0, 0, 1})), 2, 2);
  expect_vec(t.n, {0, -1, 0}, 0);
}

TEST(Raycast, BoxEdgeTakesTheNearestFaceAndIsUnit) {
  // Aimed at the edge x = 1, z = 1 of the unit box: either face, a unit axis normal.
  const GBuffer g = raycast(geometry_scene({5, 0, 5}, {1, 0, 1}, {box({-1, -1, -1}, {1, 1, 1})}));
  const Texel t = at(g, 2, 2);
  const bool x_face = t.n == Vec3{1, 0, 0}, z_face = t.n == Vec3{0, 0, 1};
  EXPECT_TRUE(x_face || z_face);
}

TEST(Raycast, CameraInsideSeesBackFacesWithOutwardNormals) {
  const GBuffer g = raycast(geometry_scene({0, 0, 0}, {0, 0, -1}, {sphere({0, 0, 0}, 2)}));
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    ASSERT_FALSE(is_background(g, i)) << i;
    // Outward: the normal points the same way as the ray (away from the eye at the centre).
    const double dot = g.px[i] * g.nx[i] + g.py[i] * g.ny[i] + g.pz[i] * g.nz[i];
    EXPECT_GT(dot, 0) << i;
  }
  expect_vec(at(g, 2, 2).p, {0, 0, -2});
  expect_vec(at(g, 2, 2).n, {0, 0, -1});
  // Inside a box: the far face, its normal outward.
  const GBuffer b = raycast(geometry_scene({0, 0, 0}, {0, 0, -1}, {box({-1, -1, -3}, {1, 1, 3})}));
  expect_vec(at(b, 2, 2).p, {0, 0, -3});
  expect_vec(at(b, 2, 2).n, {0, 0, -1}, 0);
}

TEST(Raycast, NearestWinsAndTiesGoToTheEarlierObject) {
  // The far sphere listed first still loses to the near one.
  GBuffer g = raycast(geometry_scene({0, 0, 5}, {0, 0, 0}, {sphere({0, 0, -3}, 1, 1), sphere({0, 0, 0}, 1, 2)}));
  EXPECT_EQ(at(g, 2, 2).mat, 2);
  // Two identical spheres: the earlier one, whichever material it has.
  g = raycast(geometry_scene({0, 0, 5}, {0, 0, 0}, {sphere({0, 0, 0}, 1, 1), sphere({0, 0, 0}, 1, 2)}));
  EXPECT_EQ(at(g, 2, 2).mat, 1);
  g = raycast(geometry_scene({0, 0, 5}, {0, 0, 0}, {sphere({0, 0, 0}, 1, 2), sphere({0, 0, 0}, 1, 1)}));
  EXPECT_EQ(at(g, 2, 2).mat, 2);
  // A box face and a plane in the same place: the earlier object.
  g = raycast(geometry_scene({0, 0, 5}, {0, 0, 0},
                             {plane({0, 0, 1}, {0, 0, 1}, {1, 0, 0}, 1), box({-1, -1, -1}, {1, 1, 1}, 2)}));
  EXPECT_EQ(at(g, 2, 2).mat, 1);
}

TEST(Raycast, ErrorsAndSceneGBuffer) {
  Scene s = geometry_scene({0, 0, 5}, {0, 0, 0}, {sphere({0, 0, 0}, 1, 7)});
  EXPECT_THROW(raycast(s), InputError);  // material out of range
  s.geometry->objects[0].material = 0;
  s.geometry->camera.target = s.eye;
  EXPECT_THROW(raycast(s), InputError);  // no view direction
  s.geometry->camera.target = {0, 0, 0};
  s.geometry->camera.up = {0, 0, 1};
  EXPECT_THROW(raycast(s), InputError);  // up along the view
  s.geometry->camera.up = {0, 1, 0};
  const GBuffer a = raycast(s), b = scene_gbuffer(s);
  EXPECT_EQ(a.nz, b.nz);
  EXPECT_EQ(a.u0, b.u0);
  Scene none;
  none.materials = {Material{}};
  EXPECT_THROW(raycast(none), InputError);
  EXPECT_THROW(scene_gbuffer(none), InputError);
}

TEST(Raycast, ShadesThroughTheReference) {
  // End to end: a lit sphere head-on; the centre pixel faces the light and the eye.
  Scene s = geometry_scene({0, 0, 5}, {0, 0, 0}, {sphere({0, 0, 0}, 1)});
  s.materials[0] = plain({0.5, 0.5, 0.5});
  s.lights = {directional({0, 0, -1})};
  const ImageD img = reference_shade(s, raycast(s));
  const std::size_t centre = 2 * 5 + 2;
  EXPECT_NEAR(img.rgba[centre * 4], 0.5, 1e-7);
  EXPECT_EQ(img.rgba[3], 0);  // the corner is background
}

// ================================================================================================
// SPEC s.5: a G-buffer that gives depth. The reference rebuilds P from the depth in double.

namespace {

// A one-pixel depth G-buffer: the ray through the only pixel is the view axis, so P = E + Z f.
GBuffer depth_pixel(float z, Vec3 n = {0, 0, 1}) {
  GBuffer g = pixel({0, 0, 0}, n);
  g.px.clear();
  g.py.clear();
  g.pz.clear();
  g.depth = {z};
  return g;
}

}  // namespace

TEST(ReferenceDepth, RebuildsPositionInDouble) {
  // 1e7 + 0.3 has no float: float positions would put the point 0.3 away from where the depth
  // puts it. A light 1 above the exact point lights it at n.L = 1; from float P, at n.L = 0.958.
  const double x = 1e7 + 0.3;
  Scene s = scene_with(plain({0.5, 0.5, 0.5}), {point_light({x, 0, 1})}, {x, 0, 5});
  s.camera = Camera{};
  s.camera->target = {x, 0, 0};
  const std::array<double, 4> c = shade1(s, depth_pixel(5));
  expect_grey(c, 0.5);
  EXPECT_EQ(c[3], 1);
  // The float positions positions_from_depth() gives are not what the reference uses...
  GBuffer g = depth_pixel(5);
  positions_from_depth(s, g);
  EXPECT_EQ(g.px[0], float(x));
  EXPECT_NE(double(g.px[0]), x);
  expect_grey(shade1(s, g), 0.5);
  // ...and without the depth, the float P shades differently: the check is a real one.
  GBuffer no_depth = g;
  no_depth.depth.clear();
  EXPECT_LT(shade1(s, no_depth)[0], 0.49);
  // The positions are not read at all when depth and camera are there.
  g.px[0] = g.py[0] = g.pz[0] = 1e6f;
  expect_grey(shade1(s, g), 0.5);
}

TEST(ReferenceDepth, MatchesRayCastPositionsAndBackground) {
  Scene s = geometry_scene({1.5, 1, 5}, {0, 0, 0}, {sphere({0, 0, 0}, 1), plane({0, -1, 0}, {0, 1, 0}, {1, 0, 0}, 1)},
                           24, 16);
  s.materials[0] = plain({0.6, 0.5, 0.4}, {0.3, 0.3, 0.3}, SpecularModel::BlinnPhong, 20);
  s.materials[1] = plain({0.2, 0.4, 0.6});
  s.lights = {point_light({2, 3, 2}, {1, 0.1, 0.01}), directional({0, -1, -0.5}, {0.3, 0.3, 0.3})};
  s.background = {0.1, 0.2, 0.3};
  const GBuffer ray = raycast(s);
  const CameraFrame cam = camera_frame(s.eye, s.geometry->camera, ray.width, ray.height, "", "camera");
  GBuffer d = ray;
  d.px.clear();
  d.py.clear();
  d.pz.clear();
  d.depth.resize(ray.pixels());
  for (std::size_t i = 0; i < ray.pixels(); ++i) {
    const Vec3 pe{ray.px[i] - s.eye[0], ray.py[i] - s.eye[1], ray.pz[i] - s.eye[2]};
    d.depth[i] = is_background(ray, i) ? std::numeric_limits<float>::infinity()
                                       : float(pe[0] * cam.forward[0] + pe[1] * cam.forward[1] + pe[2] * cam.forward[2]);
  }
  Scene ds = s;
  ds.camera = s.geometry->camera;
  ds.geometry.reset();
  const ImageD from_ray = reference_shade(s, ray), from_depth = reference_shade(ds, d);
  double worst = 0;
  std::size_t background = 0;
  for (std::size_t i = 0; i < ray.pixels(); ++i) {
    EXPECT_EQ(from_depth.rgba[4 * i + 3], from_ray.rgba[4 * i + 3]) << i;
    if (from_ray.rgba[4 * i + 3] == 0) {
      ++background;
      EXPECT_EQ(from_depth.rgba[4 * i], 0.1);
      continue;
    }
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(from_depth.rgba[4 * i + c] - from_ray.rgba[4 * i + c]) /
                                  std::max(from_ray.rgba[4 * i + c], 1e-3));
  }
  EXPECT_GT(background, 0u);
  // The two differ by the float rounding of P and of the depth (about 1e-7 of the distances).
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(worst, 0.0);  // not the same numbers: P came from the depth
  std::printf("[ depth    ] reference from depth vs from ray-cast float P: max relative difference %.3g\n", worst);
}

TEST(ReferenceDepth, WithoutCameraIsAnError) {
  Scene s = scene_with(plain({0.5, 0.5, 0.5}), {});
  s.source = "nocam.json";
  try {
    shade1(s, depth_pixel(5));
    ADD_FAILURE() << "a depth G-buffer without a camera was shaded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "camera");
    EXPECT_EQ(e.file(), "nocam.json");
  }
  // A G-buffer with positions needs no camera; its depth (if any) is then not used.
  GBuffer g = pixel({0, 0, 0});
  g.depth = {1e20f};
  EXPECT_EQ(shade1(s, g)[3], 1);
}

// ================================================================================================
// Golden cases: an independent double implementation's expected.exr (tests/data/golden).
//
// Both implementations evaluate the model in double; expected.exr stores float32, so the only
// difference left is that file's rounding, 2^-24 relative (round to nearest), plus the two
// double evaluations' own error, far below 1e-12 relative. Every value of every pixel is held to
// 2^-24 + 1e-12 relative (plus 1e-30 absolute for exact zeros). A texel decoded an ulp off (float
// instead of double scale) measured up to 2.5e-7, premultiplied alpha 0.2: both would fail it.

namespace {

void golden(const std::string& name) {
  const std::string dir = std::string(CLSHADE_GOLDEN_DIR) + "/" + name;
  const Scene scene = load_scene(dir + "/scene.json");
  const GBuffer g = scene_gbuffer(scene);
  const ImageD got = reference_shade(scene, g);
  const ImageD want = read_image(dir + "/expected.exr");
  ASSERT_EQ(got.width, want.width);
  ASSERT_EQ(got.height, want.height);
  ASSERT_EQ(got.rgba.size(), want.rgba.size());
  double max_abs = 0, max_rel = 0;
  std::size_t bad = 0, worst = 0;
  const double bound = 0x1p-24 + 1e-12;
  for (std::size_t k = 0; k < got.rgba.size(); ++k) {
    const double a = got.rgba[k], b = want.rgba[k], err = std::fabs(a - b);
    if (err > max_abs) max_abs = err, worst = k;
    if (std::fabs(b) > 1e-6) max_rel = std::max(max_rel, err / std::fabs(b));
    if (!(err <= bound * std::fabs(b) + 1e-30) && ++bad <= 5)
      ADD_FAILURE() << name << ": pixel (" << (k / 4) % std::size_t(got.width) << ", " << (k / 4) / std::size_t(got.width)
                    << ") channel " << k % 4 << ": reference " << a << ", expected " << b;
  }
  std::printf("[golden %s] %dx%d: max abs %.3g, max rel %.3g (where |expected| > 1e-6), largest error at value "
              "%zu: %.12g vs %.12g; %zu over 2^-24 relative\n",
              name.c_str(), got.width, got.height, max_abs, max_rel, worst, got.rgba[worst], want.rgba[worst], bad);
  EXPECT_EQ(bad, 0u);
}

}  // namespace

TEST(Golden, Lecture) { golden("lecture"); }
TEST(Golden, Many7) { golden("many7"); }

TEST(Golden, LectureExampleSceneRaycasts) {
  // The project's own lecture example: loads, ray-casts and shades to finite values.
  const Scene scene = load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/lecture/scene.json");
  const GBuffer g = scene_gbuffer(scene);
  EXPECT_EQ(g.width, 640);
  EXPECT_EQ(g.height, 480);
  const ImageD img = reference_shade(scene, g);
  std::size_t surfaces = 0;
  for (std::size_t i = 0; i < img.pixels(); ++i) {
    for (int c = 0; c < 4; ++c) ASSERT_TRUE(std::isfinite(img.rgba[i * 4 + c]));
    surfaces += img.rgba[i * 4 + 3] == 1;
  }
  EXPECT_GT(surfaces, img.pixels() / 2);
}

// ------------------------------------------------------------------------------------------------
// The judge (clshade/judge.hpp) on images made by hand: the bound at its edge, the floor from
// sizes or from the image, the skip rule with and without jumps, and the failures that no
// bound excuses (a non-finite value, a wrong alpha).

namespace {

// A 3x1 reference with values 1, 2, 4 (surface) and the kernel's copy of it.
ImageD judge_reference() {
  ImageD r(3, 1);
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t c = 0; c < 3; ++c) r.rgba[4 * i + c] = double(1u << i);
    r.rgba[4 * i + 3] = 1;
  }
  return r;
}

}  // namespace

TEST(Judge, StatedBoundAtItsEdge) {
  const ImageD r = judge_reference();
  Image k = to_float(r);
  // The image's largest value is 4: pixel 0's bound is 2e-5 * 1 + 1e-6 * 4 = 2.4e-5.
  const double bound = kStatedRelative * 1 + kStatedAbsolute * 4;
  k.rgba[0] = float(1 + 0.9 * bound);
  Judgement j = judge_image(r, k);
  EXPECT_TRUE(j.pass);
  EXPECT_EQ(j.checked, 3u);
  EXPECT_NEAR(j.worst_finite, 0.9, 0.01);
  EXPECT_EQ(j.worst_pixel, 0u);
  k.rgba[0] = float(1 + 1.1 * bound);
  j = judge_image(r, k);
  EXPECT_FALSE(j.pass);
  EXPECT_NEAR(j.worst_ratio, 1.1, 0.01);
  EXPECT_EQ(j.worst_channel, 0);
  // With sizes of 1 the floor is 1, not the image's 4: the same error fails by more.
  const std::vector<double> sizes(9, 1.0);
  JudgeInputs in;
  in.sizes = &sizes;
  j = judge_image(r, k, Bound{}, in);
  EXPECT_FALSE(j.pass);
  EXPECT_GT(j.worst_ratio, 1.1 * bound / (kStatedRelative + kStatedAbsolute) * 0.99);
}

TEST(Judge, SkipsOnlyWhereTheJumpCouldPassTheBound) {
  const ImageD r = judge_reference();
  Image k = to_float(r);
  k.rgba[4] = 2.5f;  // pixel 1 took the other side of a discontinuity
  const std::vector<std::uint8_t> near = {0, 1, 0};
  JudgeInputs in;
  in.near = &near;
  Judgement j = judge_image(r, k, Bound{}, in);  // no jumps known: every flagged pixel skipped
  EXPECT_TRUE(j.pass);
  EXPECT_EQ(j.skipped, 1u);
  EXPECT_EQ(j.checked, 2u);
  std::vector<double> jumps = {0, 0.5, 0};
  in.jumps = &jumps;
  j = judge_image(r, k, Bound{}, in);  // a jump of 0.5 could pass: skipped
  EXPECT_TRUE(j.pass);
  EXPECT_EQ(j.skipped, 1u);
  jumps[1] = 1e-9;  // a jump within the bound: checked like any pixel, and the 0.5 fails
  j = judge_image(r, k, Bound{}, in);
  EXPECT_FALSE(j.pass);
  EXPECT_EQ(j.skipped, 0u);
  EXPECT_EQ(j.worst_pixel, 1u);
}

TEST(Judge, NonFiniteAndWrongAlphaFail) {
  const ImageD r = judge_reference();
  Image k = to_float(r);
  k.rgba[4 * 2 + 1] = std::numeric_limits<float>::quiet_NaN();
  Judgement j = judge_image(r, k, Bound{1e30, 1e30});
  EXPECT_FALSE(j.pass);
  EXPECT_EQ(j.nonfinite, 1u);
  EXPECT_EQ(j.worst_pixel, 2u);
  EXPECT_TRUE(std::isinf(j.worst_ratio));
  // A mode that does not promise finite values: the rest is judged, the pixel counted.
  JudgeInputs in;
  in.finite_required = false;
  j = judge_image(r, k, Bound{}, in);
  EXPECT_TRUE(j.pass);
  EXPECT_EQ(j.nonfinite, 1u);
  k = to_float(r);
  k.rgba[3] = 0;  // a surface pixel shaded as background
  j = judge_image(r, k, Bound{1e30, 1e30}, in);
  EXPECT_FALSE(j.pass);
  EXPECT_EQ(j.alpha_wrong, 1u);
  EXPECT_NE(j.describe(r, k).find("alpha wrong 1"), std::string::npos) << j.describe(r, k);
  EXPECT_THROW(judge_image(r, Image(2, 1)), Error);
}

// SPEC s.4's tangent: the unit direction of increasing u, T.W the sign that makes
// B' = T.W (n x T) point along increasing v. Checked by the ray-caster's own neighbours: where two
// adjacent pixels lie on one face, u grows along T and v along B' (their differences' signs
// agree with the position difference projected on T and B'), away from the uv seams.
TEST(Raycast, TangentsPointAlongIncreasingUAndV) {
  Scene s = geometry_scene({2.5, 1.7, 4}, {0, 0, 0},
                           {sphere({-1.2, 0.3, 0}, 1, 0), plane({0, -1, 0}, {0, 1, 0.1}, {1, 0, 0.4}, 1),
                            Object{}});
  s.geometry->objects[2].material = 2;
  s.geometry->objects[2].type = ObjectType::Box;
  s.geometry->objects[2].min = {0.4, -0.8, -0.5};
  s.geometry->objects[2].max = {1.6, 0.6, 0.9};
  s.geometry->width = 96;
  s.geometry->height = 72;
  const GBuffer g = raycast(s);
  ASSERT_TRUE(g.has_tangents());
  int checked_u = 0, checked_v = 0, negative_w = 0;
  for (int y = 0; y + 1 < g.height; ++y)
    for (int x = 0; x + 1 < g.width; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(g.width) + std::size_t(x);
      if (is_background(g, i)) continue;
      const double T[3] = {g.tx[i], g.ty[i], g.tz[i]}, n[3] = {g.nx[i], g.ny[i], g.nz[i]};
      const double tl = std::sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]);
      if (tl == 0) continue;  // a sphere's pole
      EXPECT_NEAR(tl, 1, 1e-6);
      EXPECT_NEAR(T[0] * n[0] + T[1] * n[1] + T[2] * n[2], 0, 1e-6);
      EXPECT_TRUE(g.tw[i] == 1.0f || g.tw[i] == -1.0f);
      negative_w += g.tw[i] < 0;
      const double B[3] = {g.tw[i] * (n[1] * T[2] - n[2] * T[1]), g.tw[i] * (n[2] * T[0] - n[0] * T[2]),
                           g.tw[i] * (n[0] * T[1] - n[1] * T[0])};
      for (std::size_t j : {i + 1, i + std::size_t(g.width)}) {
        if (is_background(g, j) || g.material[j] != g.material[i]) continue;
        const double nd = n[0] * g.nx[j] + n[1] * g.ny[j] + n[2] * g.nz[j];
        if (nd < 0.9) continue;  // another face of the box
        const double dp[3] = {double(g.px[j]) - g.px[i], double(g.py[j]) - g.py[i], double(g.pz[j]) - g.pz[i]};
        const double du = double(g.u0[j]) - g.u0[i], dv = double(g.v0[j]) - g.v0[i];
        const double along_t = dp[0] * T[0] + dp[1] * T[1] + dp[2] * T[2];
        const double along_b = dp[0] * B[0] + dp[1] * B[1] + dp[2] * B[2];
        const double dl = std::sqrt(dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]);
        if (std::fabs(du) < 0.25 && std::fabs(along_t) > 0.3 * dl && std::fabs(du) > 1e-5) {
          EXPECT_GT(du * along_t, 0) << "pixel (" << x << ", " << y << ") material " << g.material[i];
          ++checked_u;
        }
        if (std::fabs(dv) < 0.25 && std::fabs(along_b) > 0.3 * dl && std::fabs(dv) > 1e-5) {
          EXPECT_GT(dv * along_b, 0) << "pixel (" << x << ", " << y << ") material " << g.material[i] << " T.W "
                                     << g.tw[i];
          ++checked_v;
        }
      }
    }
  EXPECT_GT(checked_u, 500);
  EXPECT_GT(checked_v, 500);
  EXPECT_GT(negative_w, 20);  // some box faces have T.W = -1
  std::printf("[ tangents ] %d u and %d v differences checked, %d pixels with T.W = -1\n", checked_u, checked_v,
              negative_w);
}
