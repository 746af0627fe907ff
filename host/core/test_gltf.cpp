// SPEC s.1's falloff "gltf" in the kernels: random scenes against the double reference with the
// stated bound (the steep cones' rule included), culling exact with a range and within the
// cutoff budget without one, and the kernel of a scene without gltf lights left as it was.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "../../tests/common.hpp"

namespace clshade::test {
namespace {

// A random light made a gltf one: its cone from [1, 90] degrees, a third of them steep (the
// inner angle within 0.06 degrees of the outer: cos(inner) - cos(outer) below 1e-3, s at its
// cap of 1e3 or near it), half of the points and spots with a range.
void make_gltf(Random& r, Light& l) {
  l.falloff = Falloff::Gltf;
  l.attenuation = {1, 0, 0};
  l.cutoff_deg = 180;
  l.exponent = 0;
  if (l.type == LightType::Directional) return;
  l.range = r.chance(0.5) ? r.uniform(1.0, 8.0) : INFINITY;
  if (l.type == LightType::Spot) {
    l.outer_cone_deg = r.uniform(1, 90);
    l.inner_cone_deg = r.chance(0.33) ? std::max(0.0, l.outer_cone_deg - r.uniform(0.001, 0.06))
                                      : r.uniform(0, l.outer_cone_deg * 0.999);
  }
}

// A flat floor z = 0 facing +z, pixel (x, y) at (x0 + dx x, y0 + dy y, 0), material 0.
GBuffer floor_gbuffer(int w, int h, double x0, double y0, double dx, double dy) {
  GBuffer g(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      g.px[i] = float(x0 + dx * x);
      g.py[i] = float(y0 + dy * y);
      g.pz[i] = 0;
      g.nx[i] = g.ny[i] = 0;
      g.nz[i] = 1;
      g.u0[i] = float((x + 0.5) / w);
      g.v0[i] = float((y + 0.5) / h);
      g.material[i] = 0;
    }
  return g;
}

Image shade_poisoned(Renderer& renderer, const GBuffer& g) {
  Image image(g.width, g.height);
  std::fill(image.rgba.begin(), image.rgba.end(), std::nanf(""));
  renderer.shade(g, image);
  return image;
}

// Mixed scenes: lecture and gltf lights of every type side by side, so that each light's mark
// (layout.h) is read right in a kernel that has both; specialised and general variants.
TEST(GltfFalloff, RandomScenesAgreeWithReference) {
  Random r("GltfFalloffRandom");
  for (int round = 0; round < 3; ++round) {
    const int materials = r.integer(1, 3);
    Scene s = random_scene(r, 14, materials, 2);
    for (size_t i = 0; i < s.lights.size(); ++i)
      if (i % 3 != 2) make_gltf(r, s.lights[i]);
    const GBuffer g = random_gbuffer(r, 40, 24, materials);
    const Variant v = round == 2 ? Variant::General : Variant::Specialised;
    const KernelConfig config = kernel_config(s, context(), v);
    ASSERT_TRUE(config.gltf);
    const Judgement j = expect_agreement(s, g, "round " + std::to_string(round), &config);
    std::printf("[ gltf     ] round %d: worst error %.3g of the bound, max rel %.3g\n", round, j.worst_finite, j.max_rel);
  }
}

// A steep spot over a floor: cos(inner) - cos(outer) = 2.6e-5, so s = 1e3 (its cap) and the
// ramp runs from cos(outer) to cos(outer) + 1e-3, sampled densely. The bound's slope term
// (reference.cpp's cone_slope: f_att 2 c s times the term, at the stated 1e-6, which allows a
// cosine error of 1e-6 against the few 1e-7 of float's unit vectors) holds; and the rule is not
// loose: the same frame from a spot whose outer angle is 0.002 degrees wider (cos(outer) moves
// by 1.7e-5, 1.7% of the ramp) fails it.
TEST(GltfFalloff, SteepConeRule) {
  Scene s;
  s.eye = {0, 0, 5};
  Material m;
  m.kd = {0.8, 0.7, 0.6};
  m.ks = {0.3, 0.3, 0.3};
  m.shininess = 20;
  s.materials = {m};
  Light l;
  l.type = LightType::Spot;
  l.falloff = Falloff::Gltf;
  l.position = {0, 0, 2};
  l.direction = {0, 0, -1};
  l.intensity = {3, 2.5, 2};
  l.outer_cone_deg = 30;
  l.inner_cone_deg = 29.997;
  s.lights = {l};
  // On the floor the ramp is the ring r = 2 tan(a) from a = 30 degrees in by 2e-3 radians:
  // 5.3e-3 wide around r = 1.152. The pixels span 9.6e-3 across it (and 1.4e-2 along it, where
  // the ring curves by 1e-4).
  const int w = 64, h = 48;
  const GBuffer g = floor_gbuffer(w, h, 1.1520 - 32 * 1.5e-4, -24 * 3e-4, 1.5e-4, 3e-4);
  int on_ramp = 0;
  const double co = std::cos(30 * std::numbers::pi / 180);
  for (size_t i = 0; i < g.pixels(); ++i) {
    const double dx = g.px[i], dy = g.py[i], dz = -2.0;
    const double c = -dz / std::sqrt(dx * dx + dy * dy + dz * dz);
    on_ramp += c > co && c < co + 1e-3;
  }
  std::printf("[ steep    ] %d pixels of %zu on the ramp\n", on_ramp, g.pixels());
  ASSERT_GE(on_ramp, 500);
  Renderer renderer(context(), s);
  Image k;
  const Judgement j = expect_agreement(renderer, s, g, k, "steep cone");
  std::printf("[ steep    ] worst error %.3g of the bound\n", j.worst_finite);

  Scene wider = s;
  wider.lights[0].outer_cone_deg = 30.002;
  renderer.update(wider);
  const Image off = shade_poisoned(renderer, g);
  std::vector<double> sizes, jumps;
  std::vector<std::uint8_t> near;
  ReferenceOptions o;
  o.term_size = &sizes;
  o.jump = &jumps;
  o.near_discontinuity = &near;
  const ImageD ref = reference_shade(s, g, o);
  JudgeInputs in;
  in.sizes = &sizes;
  in.jumps = &jumps;
  in.near = &near;
  const Judgement bad = judge_image(ref, off, Bound{}, in);
  EXPECT_FALSE(bad.pass) << "a 3.5% shift of a steep ramp passes the rule: " << bad.worst_finite;
}

// With ranges, culled and unculled frames are the same bit for bit (the reach is the range: both
// windows are exactly 0 from d = r on), and lights do get culled.
TEST(GltfFalloff, CulledWithRangeBitIdentical) {
  Random r("GltfCulled");
  Scene s = random_scene(r, 60, 2, 1);
  for (Light& l : s.lights) {
    make_gltf(r, l);
    if (l.type == LightType::Directional) continue;
    l.position = {r.uniform(-4.5, 4.5), r.uniform(-3.5, 3.5), r.uniform(0.05, 1.5)};
    l.range = r.uniform(0.2, 3.0);
    if (l.type == LightType::Spot) l.direction = {r.uniform(-0.5, 0.5), r.uniform(-0.5, 0.5), -1};
  }
  const int w = 64, h = 48;
  GBuffer g = floor_gbuffer(w, h, -4, -3, 8.0 / w, 6.0 / h);
  for (size_t i = 0; i < g.pixels(); ++i) g.material[i] = int(i % 2);
  Renderer culled(context(), s);
  Renderer plain(context(), s);
  plain.set_culling(false);
  const Image a = shade_poisoned(culled, g), b = shade_poisoned(plain, g);
  ASSERT_TRUE(culled.stats().frame.cull.culled);
  EXPECT_GT(culled.stats().frame.cull.culled_share, 0.3);
  EXPECT_EQ(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)), 0);
}

// Without a range, --light-cutoff culls a gltf light where Ip_c R_c / max(d^2, 1e-4) < eps:
// each pixel differs from the unculled frame by at most the culled lights' sum there.
TEST(GltfFalloff, CutoffBudgetBound) {
  Random r("GltfCutoff");
  Scene s = random_scene(r, 0, 2, 0);
  // Lit materials: an unlit one takes no light, and a scene of unlit materials alone (1 in 100
  // seeds; CLSHADE_TEST_SEED=12093776350201964548) left nothing for the bound to measure.
  for (Material& m : s.materials) {
    m.lit = true;
    if (m.specular == SpecularModel::CookTorrance) m.specular = SpecularModel::Phong;
  }
  for (int i = 0; i < 150; ++i) {
    Light l;
    l.falloff = Falloff::Gltf;
    l.type = r.chance(0.2) ? LightType::Spot : LightType::Point;
    l.position = {r.uniform(-4, 4), r.uniform(-3, 3), r.uniform(0.05, 1)};
    l.direction = {0, 0, -1};
    l.outer_cone_deg = r.uniform(20, 90);
    l.inner_cone_deg = l.outer_cone_deg * 0.5;
    l.intensity = r.vec(0.0005, 0.005);
    s.lights.push_back(l);
  }
  const double eps = 2e-3;
  const int w = 80, h = 48;
  GBuffer g = floor_gbuffer(w, h, -4, -3, 8.0 / w, 6.0 / h);
  for (size_t i = 0; i < g.pixels(); ++i) g.material[i] = int(i % 2);
  Renderer culled(context(), s), plain(context(), s);
  plain.set_culling(false);
  culled.set_light_cutoff(eps);
  const Image a = shade_poisoned(culled, g), b = shade_poisoned(plain, g);
  ASSERT_TRUE(culled.stats().frame.cull.culled);
  EXPECT_GT(culled.stats().frame.cull.culled_share, 0.3);
  Vec3 R{0, 0, 0};
  for (const Material& m : s.materials)
    if (m.lit)
      for (size_t c = 0; c < 3; ++c) R[c] = std::max(R[c], m.kd[c] + (m.specular == SpecularModel::None ? 0.0 : m.ks[c]));
  double worst = 0;
  for (size_t i = 0; i < g.pixels(); ++i) {
    Vec3 most{0, 0, 0};
    for (const Light& l : s.lights) {
      const double dx = l.position[0] - g.px[i], dy = l.position[1] - g.py[i], dz = l.position[2] - g.pz[i];
      const double att = 1 / std::max(dx * dx + dy * dy + dz * dz, 1e-4);
      double M = 0;
      for (size_t c = 0; c < 3; ++c) M = std::max(M, l.intensity[c] * R[c]);
      if (att * M >= eps * (1 + 1e-5)) continue;
      for (size_t c = 0; c < 3; ++c) most[c] += att * l.intensity[c] * R[c];
    }
    for (size_t c = 0; c < 3; ++c) {
      const double va = a.rgba[4 * i + c], vb = b.rgba[4 * i + c];
      ASSERT_LE(std::abs(va - vb), most[c] + 1e-6 * std::abs(vb) + 1e-30) << "pixel " << i << " channel " << c;
      if (most[c] > 0) worst = std::max(worst, std::abs(va - vb) / most[c]);
    }
  }
  std::printf("[ cutoff   ] largest difference %.3g of the culled lights' sum\n", worst);
  EXPECT_GT(worst, 0.03);  // the bound is not vacuous
}

// Stiff gltf cases: a light 0.002 above a pixel (f_att at its cap 1e4), intensities of
// 1e30 (the record's power-of-two scale, capped lower for gltf's bound 1e4 2^e), lights 1e6
// away, a directional gltf light (f_att 1).
TEST(GltfFalloff, StiffCasesAgree) {
  Scene s;
  s.eye = {0.3, 0.2, 4};
  Material m;
  m.kd = {0.7, 0.6, 0.5};
  m.ks = {0.2, 0.2, 0.2};
  m.shininess = 8;
  m.specular = SpecularModel::BlinnPhong;
  s.materials = {m};
  auto light = [](LightType t, Vec3 p, Vec3 ip) {
    Light l;
    l.type = t;
    l.falloff = Falloff::Gltf;
    l.position = p;
    l.direction = {0.1, -0.2, -1};
    l.intensity = ip;
    return l;
  };
  s.lights = {light(LightType::Point, {0.5, 0.25, 0.002}, {1, 1, 1}),  // d = 0.002 under it: the cap
              light(LightType::Point, {0, 0, 1e6}, {1e12, 1e12, 1e12}),
              light(LightType::Spot, {-0.5, 0.3, 1e-3}, {1e30, 2e29, 1e30}),
              light(LightType::Directional, {0, 0, 0}, {0.2, 0.3, 0.4})};
  s.lights[2].outer_cone_deg = 80;
  s.lights[2].range = 1.5;
  GBuffer g = floor_gbuffer(32, 16, -1, -0.5, 2.0 / 32, 1.0 / 16);
  g.px[8 * 32 + 24] = 0.5f;  // exactly under the first light: d = 0.002
  g.py[8 * 32 + 24] = 0.25f;
  const Judgement j = expect_agreement(s, g, "stiff gltf");
  std::printf("[ stiff    ] worst error %.3g of the bound\n", j.worst_finite);
}

// A scene without gltf lights gets the options it had before (no -DHAS_GLTF at all, so the
// kernel is today's: the switch defaults to 0); a directional gltf light needs no switch.
TEST(GltfFalloff, SwitchOnlyWithGltfLights) {
  Random r("GltfSwitch");
  Scene s = random_scene(r, 6, 2, 1);
  for (Variant v : {Variant::Specialised, Variant::General}) {
    EXPECT_EQ(kernel_config(s, context(), v).build_options().find("HAS_GLTF"), std::string::npos);
    Scene d = s;
    d.lights.push_back(Light{});
    d.lights.back().type = LightType::Directional;
    d.lights.back().falloff = Falloff::Gltf;
    EXPECT_FALSE(kernel_config(d, context(), v).gltf);
    d.lights.back().type = LightType::Point;
    EXPECT_NE(kernel_config(d, context(), v).build_options().find("-DHAS_GLTF=1"), std::string::npos);
    EXPECT_FALSE(kernel_config(d, context(), v).constant_attenuation);
  }
}

}  // namespace
}  // namespace clshade::test
