// The kernels against the double reference: every SPEC s.1 feature alone, random combinations
// (fresh seed each run, printed), odd image sizes, light counts 0 to 1000, extreme inputs, the
// device-buffer path, every packet width, and the golden images. The bound is stated in
// clshade/judge.hpp (kStatedRelative, kStatedAbsolute).
#include <CL/opencl.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common.hpp"

namespace clshade::test {
namespace {

Scene one_material_scene(const Material& m) {
  Scene s;
  s.eye = {0.5, 1, 6};
  s.ambient = {0.1, 0.12, 0.08};
  s.background = {0.2, 0.3, 0.4};
  s.materials.push_back(m);
  return s;
}

Light point(Vec3 p, Vec3 att = {1, 0.1, 0.02}) {
  Light l;
  l.position = p;
  l.attenuation = att;
  l.intensity = {0.9, 0.8, 0.7};
  return l;
}

Material shiny(SpecularModel model, double s = 32) {
  Material m;
  m.kd = {0.6, 0.5, 0.4};
  m.ks = {0.5, 0.6, 0.7};
  m.ka = {0.3, 0.3, 0.3};
  m.shininess = s;
  m.specular = model;
  m.roughness = 0.3;
  m.f0 = {0.04, 0.5, 0.9};
  return m;
}

struct FeatureCase {
  std::string name;
  Scene scene;
};

std::vector<FeatureCase> feature_cases() {
  std::vector<FeatureCase> cases;
  auto add = [&](std::string name, Scene s) { cases.push_back({std::move(name), std::move(s)}); };
  {
    Scene s = one_material_scene(shiny(SpecularModel::Phong));
    add("ambient_only_no_lights", s);
  }
  for (auto [name, model] : {std::pair{"phong", SpecularModel::Phong},
                             {"blinn_phong", SpecularModel::BlinnPhong},
                             {"cook_torrance", SpecularModel::CookTorrance},
                             {"no_specular", SpecularModel::None}}) {
    Scene s = one_material_scene(shiny(model));
    s.lights.push_back(point({1, 2, 3}));
    add(std::string("point_") + name, s);
  }
  {
    Scene s = one_material_scene(shiny(SpecularModel::Phong));
    Light l;
    l.type = LightType::Directional;
    l.direction = {0.3, -1, -0.5};
    s.lights.push_back(l);
    add("directional", s);
  }
  {
    Scene s = one_material_scene(shiny(SpecularModel::BlinnPhong));
    Light l = point({0, 0, 4});
    l.type = LightType::Spot;
    l.direction = {0, 0, -1};
    l.cutoff_deg = 25;
    l.exponent = 8;
    s.lights.push_back(l);
    add("spot", s);
    s.lights[0].cutoff_deg = 180;  // no cone: factor 1 whatever the exponent
    s.lights[0].direction = {0, 0, 1};
    add("spot_cutoff_180", s);
  }
  {
    Scene s = one_material_scene(shiny(SpecularModel::Phong));
    s.lights.push_back(point({1, 2, 3}, {0, 0, 0}));  // zero denominator: f_att = 1
    s.lights.push_back(point({-1, 1, 2}, {0.5, 0, 0}));  // constant attenuation, above 1 clamped
    add("attenuation_edge_cases", s);
  }
  {
    // SPEC s.1's range window: the light at z = 3 reaches the nearest points of the random
    // G-buffer (|z| <= 1 or so) only partly, so some pixels lie inside, some on the window's
    // slope and some beyond (exactly unlit); a spot with a range and a constant attenuation.
    Scene s = one_material_scene(shiny(SpecularModel::BlinnPhong));
    Light a = point({0.5, 0.2, 2.5});
    a.range = 3.0;
    s.lights.push_back(a);
    Light b = point({-1, 1, 2}, {0.8, 0, 0});
    b.type = LightType::Spot;
    b.direction = {0.3, -0.2, -1};
    b.cutoff_deg = 40;
    b.exponent = 2;
    b.range = 3.5;
    s.lights.push_back(b);
    add("range_window", s);
  }
  for (auto [name, model] : {std::pair{"tiny_shininess_phong", SpecularModel::Phong},
                             {"tiny_shininess_blinn_phong", SpecularModel::BlinnPhong}}) {
    // A shininess below float's smallest normal: x^s is 1 where x > 0 and 0 where x = 0 (SPEC:
    // 0^s = 0 for s > 0); flushed to 0 on upload it would give 1 everywhere (0^0 = 1).
    Scene s = one_material_scene(shiny(model, 1e-39));
    s.lights.push_back(point({1, 2, 3}));
    s.lights.push_back(point({-2, -1, 1}));
    add(name, s);
  }
  {
    Material m = shiny(SpecularModel::Phong);
    m.lit = false;
    Scene s = one_material_scene(m);
    s.lights.push_back(point({1, 2, 3}));
    add("unlit_no_texture", s);
  }
  return cases;
}

TEST(KernelFeature, EachAloneAgreesWithReference) {
  Random r("KernelFeature");
  for (const auto& c : feature_cases()) {
    const GBuffer g = random_gbuffer(r, 67, 31, 1);
    expect_agreement(c.scene, g, c.name);
  }
}

// Blinn-Phong's c = n.H close to 0 (a back face lit from its front: n.L > 0 > n.V), with a
// shininess below 2, where (c^2)^(s/2) is steep at 0: c^2 taken as fl(1 - u2) knew c only to
// 2.4e-4 and gave 0 for every c below 1.7e-4 (1 against 0 at s = 1e-39, c^0.5 = 3e-3 against 0
// at c = 1e-5). Each pixel's normal is n0 + c W / |W|, n0 across W = L + V, so that n.H = c
// (to the normal's float rounding, 6e-8, far below the smallest c here); P = 0 for all, the light
// and eye far enough that L and V are the same at every pixel. Both variants (the specialised
// kernel's shininess is a constant, the general one's read per pixel).
TEST(KernelFeature, BlinnPhongNearZeroCosineWithSmallShininess) {
  const double L[3] = {0.6, 0.0, 0.8}, Vd[3] = {-0.48, 0.6, -0.64};  // unit, L.V = -0.8
  double W[3], Wl = 0;
  for (int k = 0; k < 3; ++k) W[k] = L[k] + Vd[k], Wl += W[k] * W[k];
  Wl = std::sqrt(Wl);
  for (double& w : W) w /= Wl;
  const double LW = L[0] * W[0] + L[1] * W[1] + L[2] * W[2];
  double n0[3], n0l = 0;
  for (int k = 0; k < 3; ++k) n0[k] = L[k] - LW * W[k], n0l += n0[k] * n0[k];
  n0l = std::sqrt(n0l);
  for (double& v : n0) v /= n0l;
  const std::vector<double> cosines = {3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 1e-2, 0.1};
  const std::vector<double> shininess = {1e-39, 0.5, 1.5};
  Scene s;
  s.eye = {10 * Vd[0], 10 * Vd[1], 10 * Vd[2]};
  s.ambient = {0, 0, 0};
  for (double sh : shininess) {
    Material m = shiny(SpecularModel::BlinnPhong, sh);
    m.kd = {0, 0, 0};  // the highlight alone
    s.materials.push_back(m);
  }
  s.lights.push_back(point({10 * L[0], 10 * L[1], 10 * L[2]}, {1, 0, 0}));
  GBuffer g(int(cosines.size()), int(shininess.size()));
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(g.width) + std::size_t(x);
      const double c = cosines[std::size_t(x)], a = std::sqrt(1 - c * c);
      g.nx[i] = float(a * n0[0] + c * W[0]);
      g.ny[i] = float(a * n0[1] + c * W[1]);
      g.nz[i] = float(a * n0[2] + c * W[2]);
      g.material[i] = y;
    }
  for (Variant v : {Variant::Specialised, Variant::General}) {
    const KernelConfig config = kernel_config(s, context(), v);
    const Judgement a = expect_agreement(s, g, v == Variant::General ? "general" : "specialised", &config);
  }
}

TEST(KernelFeature, TexturesAloneAgreeWithReference) {
  Random r("KernelTextures");
  for (Filter f : {Filter::Nearest, Filter::Linear})
    for (Wrap w : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror})
      for (bool flip : {true, false})
        for (int slots : {1, 2, 3}) {  // texture0 alone, both, texture1 alone
          Material m = shiny(SpecularModel::Phong);
          Scene s = one_material_scene(m);
          for (int k = 0; k < 2; ++k) {
            Texture t = random_texture(r, r.integer(1, 9), r.integer(1, 9));
            t.filter = f;
            t.wrap = w;
            t.flip_y = flip;
            s.textures.push_back(t);
          }
          s.materials[0].texture0 = slots & 1 ? 0 : -1;
          s.materials[0].texture1 = slots & 2 ? 1 : -1;
          s.materials[0].mix = 0.3;
          s.lights.push_back(point({1, 2, 3}));
          const GBuffer g = random_gbuffer(r, 40, 20, 1);
          expect_agreement(s, g, "texture filter " + std::to_string(int(f)) + " wrap " + std::to_string(int(w)) +
                                     " flip " + std::to_string(flip) + " slots " + std::to_string(slots));
        }
}

// Random scenes: every light type, specular model, texture mode and unlit materials mixed, with
// 0, 1, 7, 64 and 1000 lights, on odd sizes (packets that do not fill the last LANES).
TEST(KernelRandom, CombinationsAgreeWithReference) {
  Random r("KernelRandom");
  struct Size {
    int w, h;
  };
  const std::vector<std::pair<int, Size>> runs = {
      {0, {1, 1}},   {1, {1, 1}},    {7, {17, 3}},  {64, {17, 3}},  {1, {33, 7}},   {7, {64, 48}},
      {64, {61, 29}}, {1000, {23, 11}}, {7, {641, 479}}, {0, {100, 3}}, {1, {641, 479}}, {64, {5, 97}}};
  for (const auto& [lights, size] : runs) {
    const int materials = r.integer(1, 6);
    const Scene s = random_scene(r, lights, materials, r.integer(0, 3));
    const GBuffer g = random_gbuffer(r, size.w, size.h, materials);
    expect_agreement(s, g, std::to_string(lights) + " lights, " + std::to_string(size.w) + "x" + std::to_string(size.h));
  }
}

// Every packet width gives the reference's answer; LANES = 1 is the GPU shape.
TEST(KernelRandom, EveryPacketWidthAgrees) {
  Random r("KernelLanes");
  const Scene s = random_scene(r, 7, 4, 2);
  const GBuffer g = random_gbuffer(r, 37, 13, 4);
  for (int lanes : {1, 2, 4, 8, 16}) {
    KernelConfig c = kernel_config(s, context());
    c.lanes = lanes;
    expect_agreement(s, g, "lanes " + std::to_string(lanes), &c);
  }
}

// The specialised variant (features from the scene, integer shininess compiled as constants)
// against the reference and against the general variant, on random scenes with every model,
// light type and texture mode, and shininess drawn from integers that exercise every branch of
// the constant power (0, 1, powers of two, odd and large exponents) and from non-integers. Both
// variants hold the stated bound against the reference, so they differ from each other by at
// most twice it: |a - b| <= 2 (kStatedRelative max(|a|, |b|) + kStatedAbsolute scale). A wrong constant (s
// off by one) moves a highlight by about 1/s of itself, a hundred times that.
TEST(KernelRandom, SpecialisedVariantAgreesWithGeneralAndReference) {
  Random r("KernelSpecialisedVariant");
  const std::vector<double> shininess = {0, 1, 2, 3, 5, 8, 13, 16, 31, 64, 100, 128, 255, 1000, 4096, 17.5, 300.25};
  for (int run = 0; run < 4; ++run) {
    const int materials = run == 0 ? r.integer(2, 6) : r.integer(1, 6);
    Scene s = random_scene(r, r.integer(1, 9), materials, r.integer(0, 3));
    // Run 0 draws integers alone (the first 15) and Phong or Blinn-Phong, so that every lit
    // material has a case and the run-time loops are compiled out (RUNTIME_LOOPS=0; a case
    // index clamped wrongly shades a material with another's model and shininess: materials 0
    // and 1 have two different cases); run 1 gives material 0 a fraction, so that the run-time
    // loops are compiled in beside the cases.
    for (Material& m : s.materials) {
      m.shininess = shininess[size_t(r.integer(0, run == 0 ? 14 : int(shininess.size()) - 1))];
      if (run == 0) m.specular = r.chance(0.5) ? SpecularModel::Phong : SpecularModel::BlinnPhong;
    }
    if (run == 0) {  // at least two cases
      s.materials[0].lit = s.materials[1].lit = true;
      s.materials[0].specular = SpecularModel::Phong;
      s.materials[0].shininess = 16;
      s.materials[1].specular = SpecularModel::BlinnPhong;
      s.materials[1].shininess = 5;
    }
    if (run == 1) {
      s.materials[0].shininess = 17.5;
      s.materials[0].lit = true;
      s.materials[0].specular = SpecularModel::Phong;
    }
    const GBuffer g = random_gbuffer(r, 97, 41, materials);
    const std::string what = "specialised run " + std::to_string(run);
    const KernelConfig special = kernel_config(s, context(), Variant::Specialised);
    const KernelConfig general = kernel_config(s, context(), Variant::General);
    if (run == 0) {
      EXPECT_FALSE(special.runtime_loops) << special.build_options();
    } else if (run == 1) {
      EXPECT_TRUE(special.runtime_loops) << special.build_options();
    }
    std::printf("[ variant  ] %s: %s\n", what.c_str(), special.build_options().c_str());
    expect_agreement(s, g, what, &special);
    expect_agreement(s, g, "general run " + std::to_string(run), &general);
    Renderer rs(context(), s, special), rg(context(), s, general);
    const Image a = rs.shade(g), b = rg.shade(g);
    double scale = 1;
    for (float v : b.rgba) scale = std::max(scale, double(std::abs(v)));
    size_t bad = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i) {
      const double x = a.rgba[i], y = b.rgba[i];
      const double bound = 2 * (kStatedRelative * std::max(std::abs(x), std::abs(y)) + kStatedAbsolute * scale);
      if (!(std::abs(x - y) <= bound) && ++bad <= 3) ADD_FAILURE() << what << ": value " << i << ": " << x << " vs " << y;
    }
    EXPECT_EQ(bad, 0u) << what;
  }
}

// The constant power alone, at every integer shininess that changes its code path, on a
// highlight that sweeps from its peak to nothing: one directional light, Phong and Blinn-Phong.
// Up to eight shininesses share a scene (one material and one constant case each, one row of
// the G-buffer each: a packet never straddles two), so that 19 values take 3 kernel builds per
// model instead of 19; each case is the same constant power a one-material scene compiles.
TEST(KernelSpecialised, ConstantShininessHoldsTheBound) {
  Random r("KernelConstantShininess");
  const std::vector<int> all = {1, 2, 3, 4, 7, 8, 9, 15, 16, 17, 63, 64, 127, 128, 129, 1023, 2048, 4095, 4096};
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::BlinnPhong})
    for (size_t first = 0; first < all.size(); first += 8) {
      const std::vector<int> group(all.begin() + std::ptrdiff_t(first),
                                   all.begin() + std::ptrdiff_t(std::min(first + 8, all.size())));
      Scene s = one_material_scene(shiny(model, group[0]));
      for (size_t k = 1; k < group.size(); ++k) s.materials.push_back(shiny(model, group[k]));
      Light l;
      l.type = LightType::Directional;
      l.direction = {0, 0, -1};
      l.intensity = {1, 1, 1};
      s.lights.push_back(l);
      s.eye = {0, 0, 1e3};
      // A plane z = 0 seen from far above: n = (0, 0, 1), normals tilted a little per pixel so
      // that R.V (or n.H) runs from 1 down to well past the highlight's edge; row k has
      // material k and its shininess's sweep.
      GBuffer g(256, int(group.size()));
      for (size_t i = 0; i < g.pixels(); ++i) {
        const size_t x = i % 256, k = i / 256;
        const double a = std::sqrt(double(x) / 255.0) * 4 / std::sqrt(double(group[k]));
        g.px[i] = g.py[i] = g.pz[i] = 0;
        g.nx[i] = float(std::sin(a));
        g.ny[i] = float(r.uniform(-1e-3, 1e-3));
        g.nz[i] = float(std::cos(a));
        g.material[i] = int(k);
      }
      const KernelConfig c = kernel_config(s, context());
      ASSERT_EQ(c.cases.size(), group.size());
      for (size_t k = 0; k < group.size(); ++k) ASSERT_EQ(c.cases[size_t(c.case_of[k] - 1)].shininess, group[k]);
      EXPECT_FALSE(c.runtime_loops) << c.build_options();
      std::string what = model == SpecularModel::Phong ? "phong" : "blinn-phong";
      for (int sh : group) what += " " + std::to_string(sh);
      expect_agreement(s, g, what, &c);
    }
}

// What the host decides from hand-written scenes (kernel_config.cpp).
TEST(KernelSpecialised, FeaturesDerivedFromTheScene) {
  {
    Scene s = one_material_scene(shiny(SpecularModel::Phong, 16));
    Light l;
    l.type = LightType::Directional;
    l.direction = {0, -1, 0};
    s.lights.push_back(l);
    const KernelConfig c = kernel_config(s, context());
    EXPECT_TRUE(c.phong);
    EXPECT_FALSE(c.blinn_phong || c.cook_torrance || c.textures || c.unlit);
    EXPECT_TRUE(c.directional_lights);
    EXPECT_FALSE(c.point_lights || c.spot_lights);
    EXPECT_TRUE(c.one_material);
    ASSERT_EQ(c.cases.size(), 1u);
    EXPECT_EQ(c.cases[0], (KernelConfig::ConstantCase{1, 16}));
    EXPECT_EQ(c.case_of, std::vector<int>{1});
    EXPECT_FALSE(c.runtime_loops);  // every material has its case
    EXPECT_NE(c.build_options().find("-DRUNTIME_LOOPS=0"), std::string::npos) << c.build_options();
  }
  {
    Scene s = one_material_scene(shiny(SpecularModel::BlinnPhong, 64));
    s.materials.push_back(shiny(SpecularModel::Phong, 12.5));     // not an integer: run time
    s.materials.push_back(shiny(SpecularModel::BlinnPhong, 64));  // shares the first one's loop
    s.materials.push_back(shiny(SpecularModel::Phong, 1e6));       // above the limit
    Material dull = shiny(SpecularModel::CookTorrance);
    dull.ks = {0, 0, 0};  // no specular term at all
    s.materials.push_back(dull);
    s.lights.push_back(point({1, 2, 3}, {2, 0, 0}));
    Light spot = point({0, 3, 0}, {1, 0, 0});
    spot.type = LightType::Spot;
    spot.direction = {0, -1, 0};
    spot.cutoff_deg = 30;
    s.lights.push_back(spot);
    KernelConfig c = kernel_config(s, context());
    EXPECT_TRUE(c.phong && c.blinn_phong);
    EXPECT_FALSE(c.cook_torrance);  // its only material has ks = 0
    EXPECT_TRUE(c.point_lights && c.spot_lights);
    EXPECT_FALSE(c.directional_lights);
    EXPECT_TRUE(c.constant_attenuation);
    EXPECT_FALSE(c.one_material);
    ASSERT_EQ(c.cases.size(), 1u);
    EXPECT_EQ(c.case_of, (std::vector<int>{1, 0, 1, 0, 0}));
    EXPECT_TRUE(c.runtime_loops);
    s.lights[0].attenuation = {1, 0.1, 0};
    EXPECT_FALSE(kernel_config(s, context()).constant_attenuation);
    // A spot with cutoff 180 is a point light.
    s.lights[1].cutoff_deg = 180;
    c = kernel_config(s, context());
    EXPECT_FALSE(c.spot_lights);
  }
  {
    // The general variant keeps everything and no constant.
    const Scene s = one_material_scene(shiny(SpecularModel::Phong, 16));
    const KernelConfig c = kernel_config(s, context(), Variant::General);
    EXPECT_TRUE(c.phong && c.blinn_phong && c.cook_torrance && c.textures && c.point_lights && c.spot_lights &&
                c.directional_lights && c.unlit);
    EXPECT_FALSE(c.one_material || c.constant_attenuation);
    EXPECT_TRUE(c.cases.empty());
    EXPECT_TRUE(c.runtime_loops);
    // The light count is never part of a variant.
    Scene more = s;
    more.lights.assign(7, point({1, 2, 3}));
    EXPECT_EQ(kernel_config(more, context()).build_options(),
              kernel_config([&] { Scene t = more; t.lights.resize(1); return t; }(), context()).build_options());
  }
}

// SPEC s.2's extreme inputs: all results finite, and still within the bound.
TEST(KernelExtreme, StiffInputsStayFiniteAndAgree) {
  Random r("KernelExtreme");
  Material m = shiny(SpecularModel::Phong);
  std::vector<std::pair<std::string, Scene>> cases;
  auto base = [&](Material mat) { return one_material_scene(mat); };
  {
    Scene s = base(m);
    s.lights.push_back(point({0, 0, 0}, {0, 0, 0}));  // a light at some surface points
    s.lights.push_back(point({1e30, 1e30, 1e30}));
    s.lights.push_back(point({-1e30, 2, 3}, {0, 0, 0}));  // far away, no attenuation
    cases.push_back({"lights_at_point_and_1e30_away", s});
  }
  for (double sh : {0.0, 1e6}) {
    for (SpecularModel model : {SpecularModel::Phong, SpecularModel::BlinnPhong}) {
      Scene s = base(shiny(model, sh));
      s.lights.push_back(point({0.3, 0.2, 4}));
      cases.push_back({"shininess_" + std::to_string(sh), s});
    }
  }
  {
    Scene s = base(m);
    Light l = point({1, 2, 3});
    l.intensity = {1e30, 1e30, 1e30};
    s.lights.push_back(l);
    s.ambient = {1e30, 0, 1e30};
    cases.push_back({"hdr_1e30", s});
  }
  {
    Scene s = base(shiny(SpecularModel::CookTorrance));
    for (int i = 0; i < 10000; ++i) s.lights.push_back(point(r.vec(-3, 3), {1, 0.5, 0.5}));
    cases.push_back({"ten_thousand_lights", s});
  }
  for (const auto& [name, s] : cases) {
    GBuffer g = random_gbuffer(r, name == "ten_thousand_lights" ? 4 : 41, 7, 1);
    // Unnormalised normals of length 1e-30 and 1e30, grazing light from the point (0,0,0).
    for (size_t i = 0; i < g.pixels(); i += 3) {
      const float k = (i % 2) ? 1e-30f : 1e30f;
      g.nx[i] *= k;
      g.ny[i] *= k;
      g.nz[i] *= k;
    }
    g.px[1] = g.py[1] = g.pz[1] = 0;  // exactly at the first light of the first case
    g.nz[1] = 1;
    g.material[1] = 0;
    expect_agreement(s, g, name);
  }
}

// A point light of intensity 1e30 with a huge quadratic attenuation (c3 from 1e28 to 1e32) seen
// from 1e3 to 1e5 away: f_att reaches 1e-42, below float's normal range, while Ip f_att, from
// 1e-12 to 1e-4, is well conditioned. The record's power-of-two scaling (device_scene.cpp) keeps
// every factor normal; within the stated bound over the family, in both variants.
TEST(KernelExtreme, HugeIntensityWithHugeQuadraticAttenuation) {
  Random r("KernelHugeAttenuation");
  for (const double c3 : {1e28, 1e29, 1e30, 1e31, 1e32})
    for (const Variant v : {Variant::Specialised, Variant::General}) {
      Scene s = one_material_scene(shiny(SpecularModel::Phong));
      s.ambient = {0, 0, 0};
      s.eye = {0, 0, 10};
      Light l = point({0, 0, 0});
      l.intensity = {1e30, 5e29, 2e29};
      l.attenuation = {1, 0, c3};
      s.lights = {l};
      GBuffer g(24, 16);
      for (size_t i = 0; i < g.pixels(); ++i) {
        const double d = std::pow(10.0, r.uniform(3, 5));  // log-uniform in [1e3, 1e5]
        g.px[i] = float(r.uniform(-0.3, 0.3) * d), g.py[i] = float(r.uniform(-0.3, 0.3) * d), g.pz[i] = float(-d);
        g.nx[i] = float(r.uniform(-0.2, 0.2)), g.ny[i] = float(r.uniform(-0.2, 0.2)), g.nz[i] = 1;
      }
      Renderer renderer(context(), s, v);
      Image k;
      char what[64];
      std::snprintf(what, sizeof what, "Ip 1e30, c3 %g", c3);
      const Judgement a = expect_agreement(renderer, s, g, k, what);
      // Relative to each pixel's own value: the image is far below any absolute floor.
      EXPECT_LE(a.max_rel_own, 2e-5) << what;
      EXPECT_GT(a.checked, 0u);
    }
}

// Positions 1e7 from the origin: the eye and lights near the surface, far from the origin.
TEST(KernelExtreme, FarFromOrigin) {
  Random r("KernelFar");
  Scene s = one_material_scene(shiny(SpecularModel::BlinnPhong));
  const double o = 1e7;
  s.eye = {o + 0.5, o + 1, o + 6};
  s.lights.push_back(point({o + 1, o + 2, o + 3}));
  GBuffer g = random_gbuffer(r, 33, 9, 1);
  for (size_t i = 0; i < g.pixels(); ++i) {
    g.px[i] = float(o + double(g.px[i]));
    g.py[i] = float(o + double(g.py[i]));
    g.pz[i] = float(o + double(g.pz[i]));
  }
  expect_agreement(s, g, "1e7 from the origin");
}

TEST(KernelErrors, MaterialIndexOutOfRangeIsAnError) {
  Scene s = one_material_scene(shiny(SpecularModel::Phong));
  GBuffer g(5, 5);
  for (size_t i = 0; i < g.pixels(); ++i) g.nz[i] = 1;
  g.material[7] = 1;  // the scene has one material
  g.material[12] = -3;
  Renderer renderer(context(), s);
  try {
    renderer.shade(g);
    FAIL() << "no error";
  } catch (const InputError& e) {
    // The count, and the first such pixel of a host G-buffer by (x, y) and value.
    EXPECT_EQ(e.key(), "mat");
    EXPECT_NE(std::string(e.what()).find("2 surface pixels have a material index"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("the first at (2, 1) is 1"), std::string::npos) << e.what();
  }
}

// A plane of the wrong size is named, with its count and the one expected.
TEST(KernelErrors, WrongPlaneSizeNamesThePlane) {
  Scene s = one_material_scene(shiny(SpecularModel::Phong));
  GBuffer g(5, 4);
  g.v0.pop_back();
  Renderer renderer(context(), s);
  try {
    renderer.shade(g);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "gbuffer.v0");
    EXPECT_NE(std::string(e.what()).find("holds 19 values, expected width * height = 5 x 4 = 20"), std::string::npos)
        << e.what();
  }
}

// A G-buffer built in code whose uv1 is never written (u1, v1 empty) means uv1 = uv0 (SPEC s.5),
// as a file without uv1 channels does: texture1 is sampled at uv0, and the image is bit for bit
// the one of the same G-buffer with u1 = u0, v1 = v0 written out, in both variants and with the
// half-gbuffer planes; the reference gives the same doubles for both and bounds the image.
TEST(KernelUv1, EmptyPlanesMeanUv0) {
  Random r("KernelUv1.EmptyPlanesMeanUv0");
  Scene s = random_scene(r, 5, 3, 3);
  s.materials[0].texture0 = -1, s.materials[0].texture1 = 0;  // texture1 alone
  s.materials[1].texture0 = 1, s.materials[1].texture1 = 2;   // both, mixed
  s.materials[2].texture0 = -1, s.materials[2].texture1 = 1, s.materials[2].lit = false;  // T alone
  const GBuffer filled = random_gbuffer(r, 37, 19, 3);
  GBuffer g(filled.width, filled.height);
  g.px = filled.px, g.py = filled.py, g.pz = filled.pz;
  g.nx = filled.nx, g.ny = filled.ny, g.nz = filled.nz;
  g.u0 = filled.u0, g.v0 = filled.v0, g.material = filled.material;
  ASSERT_FALSE(g.has_uv1());
  GBuffer same = g;
  same.u1 = g.u0;
  same.v1 = g.v0;
  ASSERT_TRUE(same.has_uv1());

  for (const Variant v : {Variant::Specialised, Variant::General})
    for (const Precision p : {Precision::Precise, Precision::HalfGBuffer}) {
      SCOPED_TRACE(std::string(v == Variant::Specialised ? "specialised" : "general") +
                   (p == Precision::HalfGBuffer ? ", half planes" : ""));
      Renderer renderer(context(), s, kernel_config(s, context(), v, p));
      const Image a = renderer.shade(g), b = renderer.shade(same);
      ASSERT_EQ(a.rgba.size(), b.rgba.size());
      EXPECT_EQ(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)), 0);
      if (v == Variant::Specialised && p == Precision::Precise) expect_within_bound(s, same, a, "uv1 empty");
    }
  const ImageD ra = reference_shade(s, g), rb = reference_shade(s, same);
  EXPECT_TRUE(ra.rgba == rb.rgba) << "the reference reads empty u1, v1 as uv0";
  // The planes are not empty either: uv1 of its own changes the textured pixels.
  GBuffer other = same;
  for (float& u : other.u1) u += 0.37f;
  EXPECT_FALSE(reference_shade(s, other).rgba == ra.rgba);
}

// u1 without v1 (or the reverse) is neither uv1 of its own nor uv1 = uv0: refused, naming the
// plane that does not fit, by the renderer and by the reference.
TEST(KernelErrors, Uv1PlaneAloneNamesTheOther) {
  Scene s = one_material_scene(shiny(SpecularModel::Phong));
  GBuffer g(5, 4);
  for (size_t i = 0; i < g.pixels(); ++i) g.nz[i] = 1;
  g.u1.assign(g.pixels(), 0.5f);
  Renderer renderer(context(), s);
  for (const bool reference : {false, true}) {
    try {
      if (reference) reference_shade(s, g);
      else renderer.shade(g);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), "gbuffer.v1");
      EXPECT_NE(std::string(e.what()).find("holds 0 values"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("u1 and v1 both empty"), std::string::npos) << e.what();
    }
  }
  g.u1.clear();
  g.v1.assign(g.pixels(), 0.5f);
  try {
    renderer.shade(g);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "gbuffer.u1");
  }
}

TEST(KernelErrors, BuildFailureCarriesLog) {
  try {
    context().program("-DLANES=5");  // there is no float5: the build must fail
    FAIL() << "no error";
  } catch (const BuildError& e) {
    EXPECT_NE(std::string(e.what()).find("clBuildProgram"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos) << e.what();
    EXPECT_FALSE(e.log().empty());
  }
}

TEST(KernelErrors, UnknownDeviceNamesTheDevices) {
  try {
    Context c("no-such-platform:no-such-device");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no OpenCL device matches"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(context().info().name), std::string::npos) << e.what();
  }
}

// Light culling by range (kernels/cull.cl) leaves out only lights that would add exactly +0, so
// the culled image equals the unculled one bit for bit. Positions here lie on a wavy surface
// (a tile's box is small, as in a rendered frame) spanning [-4, 4] x [-3, 3]; most point lights
// get a range from 0.2 to 3, so tiles keep some lights and drop others; widths that are and are
// not multiples of the packet width (straddling packets take every light); a corner tile all
// background; 0, 1 and 300 lights. Against the reference too, through expect_agreement.
TEST(KernelCulling, SameImageAsUnculledBitForBit) {
  Random r("KernelCulling");
  struct Case {
    int lights, w, h;
  };
  // 600 lights: many groups of 16, in space order (device_scene.cpp), whose spheres
  // (cull.cl's group_misses) leave out whole groups for blocks and tiles.
  for (const Case c : {Case{0, 64, 32}, Case{1, 64, 32}, Case{40, 64, 48}, Case{40, 37, 29}, Case{120, 64, 48},
                       Case{600, 96, 64}, Case{1, 17, 1}, Case{12, 1, 40}}) {
    const int materials = r.integer(1, 4);
    Scene s = random_scene(r, c.lights, materials, r.integer(0, 2));
    bool any_range = false;
    for (Light& l : s.lights) {
      if (l.type == LightType::Directional) continue;
      l.position = {r.uniform(-4.5, 4.5), r.uniform(-3.5, 3.5), r.uniform(0.05, 1.5)};
      if (r.chance(0.85)) l.range = r.uniform(0.2, 3.0);
      any_range |= std::isfinite(l.range);
    }
    GBuffer g = random_gbuffer(r, c.w, c.h, materials);
    for (int y = 0; y < c.h; ++y)
      for (int x = 0; x < c.w; ++x) {
        const size_t i = size_t(y) * size_t(c.w) + size_t(x);
        // random_gbuffer's background pixels (non-finite P or N) stay as they are.
        if (!std::isfinite(g.px[i]) || !std::isfinite(g.py[i]) || !std::isfinite(g.pz[i])) continue;
        const double u = -4 + 8 * (x + 0.5) / c.w, v = -3 + 6 * (y + 0.5) / c.h;
        g.px[i] = float(u);
        g.py[i] = float(v);
        g.pz[i] = float(0.2 * std::sin(2 * u) * std::cos(1.5 * v));
        if (x < 16 && y < 16 && c.w >= 32 && c.h >= 32) g.nx[i] = g.ny[i] = g.nz[i] = 0;  // background tile
      }
    const std::string what = std::to_string(c.lights) + " lights, " + std::to_string(c.w) + "x" + std::to_string(c.h);
    Renderer culled(context(), s, kernel_config(s, context()));
    Renderer plain(context(), s, kernel_config(s, context()));
    plain.set_culling(false);
    Image a(c.w, c.h), b(c.w, c.h);
    std::fill(a.rgba.begin(), a.rgba.end(), std::nanf(""));
    std::fill(b.rgba.begin(), b.rgba.end(), std::nanf(""));
    culled.shade(g, a);
    plain.shade(g, b);
    EXPECT_EQ(culled.stats().frame.cull.culled, any_range) << what;
    EXPECT_FALSE(plain.stats().frame.cull.culled) << what;
    EXPECT_EQ(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)), 0) << what;
    expect_agreement(s, g, "culled, " + what);
  }
}

Light point_light(Vec3 p, double intensity) {
  Light l = point(p);
  l.intensity = {intensity, 0.8 * intensity, 0.6 * intensity};
  return l;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A G-buffer of a flat floor z = 0 facing +z: pixel (x, y) at (x0 + dx x, y0 + dy y, 0), with
// material 0 and uvs in [0, 1].
GBuffer floor_gbuffer(int w, int h, double x0, double y0, double dx, double dy) {
  GBuffer g(w, h);
  g.add_uv1();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      g.px[i] = float(x0 + dx * x);
      g.py[i] = float(y0 + dy * y);
      g.pz[i] = 0;
      g.nx[i] = g.ny[i] = 0;
      g.nz[i] = 1;
      g.u0[i] = g.u1[i] = float((x + 0.5) / w);
      g.v0[i] = g.v1[i] = float((y + 0.5) / h);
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

// Spots culled by their cones (kernels/cull.cl): above a floor, aimed down or sideways, with
// cutoffs from 0 to 90 degrees (a half-space), with and without a range. The cone test leaves
// out only spots whose cone test in the shading kernel fails at every pixel of a tile, so the
// image is the same bit for bit; and it does leave some out (the culled share is checked, so
// a cone test that keeps everything fails here).
TEST(KernelCulling, SpotConesCulledExactly) {
  Random r("KernelCullingSpots");
  for (int round = 0; round < 3; ++round) {
    Scene s = one_material_scene(shiny(round == 1 ? SpecularModel::BlinnPhong : SpecularModel::Phong));
    for (int i = 0; i < 60; ++i) {
      Light l;
      l.type = LightType::Spot;
      l.position = {r.uniform(-4, 4), r.uniform(-3, 3), r.uniform(0.1, 2)};
      l.direction = r.chance(0.8) ? Vec3{r.uniform(-0.3, 0.3), r.uniform(-0.3, 0.3), -1} : r.unit();
      const double cutoffs[] = {0, 0.5, 5, 20, 45, 89.9, 90};
      l.cutoff_deg = r.chance(0.7) ? cutoffs[r.integer(0, 6)] : r.uniform(0, 90);
      l.exponent = r.chance(0.3) ? 0 : r.uniform(0, 20);
      l.intensity = r.vec(0.5, 3);
      l.attenuation = {1, 0.1, 0.05};
      if (r.chance(0.5)) l.range = r.uniform(0.5, 4);
      s.lights.push_back(l);
    }
    if (round == 2) s.lights.push_back(point_light({0, 0, 1}, 1.0));  // beside a point light
    const int w = round == 0 ? 96 : 83, h = round == 0 ? 64 : 47;
    const GBuffer g = floor_gbuffer(w, h, -4, -3, 8.0 / w, 6.0 / h);
    Renderer culled(context(), s, kernel_config(s, context()));
    Renderer plain(context(), s, kernel_config(s, context()));
    plain.set_culling(false);
    const Image a = shade_poisoned(culled, g), b = shade_poisoned(plain, g);
    const std::string what = "round " + std::to_string(round);
    ASSERT_TRUE(culled.stats().frame.cull.culled) << what;
    EXPECT_GT(culled.stats().frame.cull.culled_share, 0.3) << what;
    EXPECT_EQ(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)), 0) << what;
    expect_agreement(s, g, "spots culled, " + what);
  }
}

// Lights at a tile's reach: each at a distance r (1 + f) from a pixel on a tile's edge, f from
// -1e-6 to 1e-6, straight above it or off to the side beyond the tile, with intensities of 1e9
// so that a light just inside its reach (window about 1e-11) still moves the pixel. Culling must
// keep every light whose window is not exactly 0 at some pixel of the tile: the image is the
// same bit for bit.
TEST(KernelCulling, LightsAtTheReach) {
  Random r("KernelCullingReach");
  Scene s = one_material_scene(shiny(SpecularModel::Phong));
  const int w = 64, h = 32;
  const double step = 0.05;
  const GBuffer g = floor_gbuffer(w, h, 0, 0, step, step);
  const double fractions[] = {-1e-6, -1e-7, 0, 1e-7, 1e-6};
  for (int i = 0; i < 40; ++i) {
    const int x = r.chance(0.5) ? 16 * r.integer(1, 3) - 1 : 16 * r.integer(0, 3);  // a tile's last or first column
    const int y = r.integer(0, h - 1);
    const double px = double(g.px[size_t(y) * w + size_t(x)]), py = double(g.py[size_t(y) * w + size_t(x)]);
    const double reach = r.uniform(0.05, 0.6) * (1 + fractions[r.integer(0, 4)]);
    const double range = reach / (1 + fractions[r.integer(0, 4)]);
    Light l = point_light({px, py, reach}, 1e9);
    if (r.chance(0.5)) {  // beside the tile, at the same distance
      const double a = r.uniform(0.2, 0.9) * reach, side = x % 16 == 0 ? -1 : 1;
      l.position = {px + side * a, py, std::sqrt(reach * reach - a * a)};
    }
    l.range = range;
    s.lights.push_back(l);
  }
  Renderer culled(context(), s, kernel_config(s, context()));
  Renderer plain(context(), s, kernel_config(s, context()));
  plain.set_culling(false);
  const Image a = shade_poisoned(culled, g), b = shade_poisoned(plain, g);
  ASSERT_TRUE(culled.stats().frame.cull.culled);
  EXPECT_GT(culled.stats().frame.cull.culled_share, 0.2);
  for (size_t i = 0; i < a.rgba.size(); ++i)
    ASSERT_TRUE(same_bits(a.rgba[i], b.rgba[i])) << "value " << i << ": culled " << a.rgba[i] << ", unculled " << b.rgba[i];
}

// The tile statistics on a frame whose lists are known: three tiles of 16 x 16, the third all
// background; light A reaches the first tile only, B the second only, C (no range) both, and a
// directional light is in every list without being counted there (its loop is not culled).
TEST(KernelCulling, TileStatistics) {
  Scene s = one_material_scene(shiny(SpecularModel::Phong));
  GBuffer g = floor_gbuffer(48, 16, 0, 0, 0.1, 0.1);
  for (size_t i = 0; i < g.pixels(); ++i)
    if (i % 48 >= 32) g.nx[i] = g.ny[i] = g.nz[i] = 0;
  Light a = point_light({0.7, 0.8, 0.1}, 1), b = point_light({2.4, 0.8, 0.1}, 1), c = point_light({1.6, 0.8, 1}, 1);
  a.range = 0.5;
  b.range = 0.5;
  Light d;
  d.type = LightType::Directional;
  d.direction = {0, 0, -1};
  s.lights = {a, d, b, c};
  Renderer renderer(context(), s, kernel_config(s, context()));
  shade_poisoned(renderer, g);
  const FrameStats& st = renderer.stats();
  ASSERT_TRUE(st.frame.cull.culled);
  EXPECT_EQ(st.frame.cull.tiles, 3u);
  EXPECT_EQ(st.frame.cull.surface_tiles, 2u);
  EXPECT_EQ(st.frame.cull.tile_lights_min, 2u);
  EXPECT_EQ(st.frame.cull.tile_lights_max, 2u);
  EXPECT_DOUBLE_EQ(st.frame.cull.tile_lights_mean, 2.0);
  EXPECT_NEAR(st.frame.cull.culled_share, 1.0 / 3, 1e-12);
  EXPECT_EQ(st.scene.lights_with_reach, 2u);
  EXPECT_DOUBLE_EQ(st.scene.reach_min, 0.5);
  EXPECT_DOUBLE_EQ(st.scene.reach_max, 0.5);
  // Off: no statistics of culling.
  renderer.set_culling(false);
  shade_poisoned(renderer, g);
  EXPECT_FALSE(renderer.stats().frame.cull.culled);
  EXPECT_EQ(renderer.stats().frame.cull.surface_tiles, 0u);
}

// The light cutoff's budget (Renderer::set_light_cutoff): lights without a range are culled
// where their largest possible contribution is below eps. Per pixel and channel c, the culled
// image then differs from the unculled one by at most the sum of f_att(d) Ip_c R_c over the
// lights that could have been culled there: those with f_att(d) max_c(Ip_c R_c) < eps
// (1 + 1e-5) at the pixel, R_c the largest response of the scene's lit materials
// (kd_c T_max + ks_c), computed here from that definition and not from the renderer's reach.
// That is tighter than the stated eps per culled light (checked too). Plus float rounding of the sum:
// the same lights in the same order minus the culled ones, so within 1e-6 of the value (the
// kernel's per-term rounding is 6e-8 of each term; 16x that over the partial sums). The budget
// must cull (the share is checked), and a cutoff of 0 culls nothing without a range.
TEST(KernelCulling, CutoffBudgetBound) {
  Random r("KernelCullingCutoff");
  for (int round = 0; round < 3; ++round) {
    const int materials = 3;
    Scene s = random_scene(r, 0, materials, 2);
    // Lit materials: an unlit one takes no light, and with every material unlit the bound would
    // have nothing to measure (as GltfFalloff.CutoffBudgetBound met).
    for (Material& m : s.materials) {
      m.lit = true;
      if (m.specular == SpecularModel::CookTorrance) m.specular = SpecularModel::BlinnPhong;
    }
    for (int i = 0; i < 200; ++i) {
      Light l = point_light({r.uniform(-4, 4), r.uniform(-3, 3), r.uniform(0.05, 1)}, 1);
      l.intensity = r.vec(0.001, 0.02);
      l.attenuation = {r.uniform(0.5, 1), r.uniform(0, 1), r.chance(0.8) ? r.uniform(1, 4) : 0.0};
      if (r.chance(0.2)) {
        l.type = LightType::Spot;
        l.direction = {0, 0, -1};
        l.cutoff_deg = r.uniform(10, 90);
      }
      s.lights.push_back(l);
    }
    const double eps = round == 0 ? 1e-3 : round == 1 ? 3e-3 : 1e-2;
    const int w = 80, h = 48;
    GBuffer g = floor_gbuffer(w, h, -4, -3, 8.0 / w, 6.0 / h);
    for (size_t i = 0; i < g.pixels(); ++i) g.material[i] = int(i % materials);
    Renderer culled(context(), s, kernel_config(s, context()));
    Renderer plain(context(), s, kernel_config(s, context()));
    plain.set_culling(false);
    EXPECT_FALSE(shade_poisoned(culled, g).rgba.empty());
    EXPECT_FALSE(culled.stats().frame.cull.culled) << "a cutoff of 0 culls nothing without a range";
    culled.set_light_cutoff(eps);
    const Image a = shade_poisoned(culled, g), b = shade_poisoned(plain, g);
    ASSERT_TRUE(culled.stats().frame.cull.culled);
    EXPECT_GT(culled.stats().frame.cull.culled_share, 0.3) << "eps " << eps;

    Vec3 R{0, 0, 0};
    double max_texel = 0;
    for (const Texture& t : s.textures)
      for (size_t i = 0; i < t.texels.size(); ++i)
        if (i % 4 != 3) max_texel = std::max(max_texel, std::abs(double(float(t.texels[i]))));
    for (const Material& m : s.materials)
      if (m.lit)
        for (size_t c = 0; c < 3; ++c)
          R[c] = std::max(R[c], m.kd[c] * (m.texture0 >= 0 || m.texture1 >= 0 ? max_texel : 1.0) +
                                    (m.specular == SpecularModel::None ? 0.0 : m.ks[c]));
    double worst = 0;  // the largest difference as a share of the budget's part of the bound
    for (size_t i = 0; i < g.pixels(); ++i) {
      // Each light that could be culled here adds at most att Ip_c R_c to channel c (< eps).
      int could = 0;
      Vec3 most{0, 0, 0};
      for (const Light& l : s.lights) {
        const double dx = l.position[0] - g.px[i], dy = l.position[1] - g.py[i], dz = l.position[2] - g.pz[i];
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        const double att = std::min(1.0, 1.0 / (l.attenuation[0] + l.attenuation[1] * d + l.attenuation[2] * d * d));
        double M = 0;
        for (size_t c = 0; c < 3; ++c) M = std::max(M, l.intensity[c] * R[c]);
        if (att * M >= eps * (1 + 1e-5)) continue;
        ++could;
        for (size_t c = 0; c < 3; ++c) most[c] += att * l.intensity[c] * R[c];
      }
      for (int c = 0; c < 3; ++c) {
        const double va = a.rgba[4 * i + size_t(c)], vb = b.rgba[4 * i + size_t(c)];
        ASSERT_LE(most[size_t(c)], could * eps * (1 + 1e-5));
        const double bound = most[size_t(c)] + 1e-6 * std::abs(vb) + 1e-30;
        ASSERT_LE(std::abs(va - vb), bound) << "eps " << eps << ", pixel " << i << " channel " << c << ": " << could
                                            << " lights could be culled";
        if (most[size_t(c)] > 0) worst = std::max(worst, std::abs(va - vb) / most[size_t(c)]);
      }
    }
    // The bound is not vacuous: somewhere the culled lights' sum is a good part of it.
    std::printf("[ cutoff   ] eps %g: %.1f%% of point and spot lights culled per tile, largest difference %.3g of "
                "the culled lights' largest sum\n", eps, 100 * culled.stats().frame.cull.culled_share, worst);
    EXPECT_GT(worst, 0.03) << "eps " << eps;
  }
}

// A cutoff that is negative or not finite is refused, and nothing changes.
TEST(KernelCulling, CutoffMustBeFiniteAndNonNegative) {
  Scene s = one_material_scene(shiny(SpecularModel::Phong));
  s.lights = {point_light({0, 0, 1}, 1)};
  Renderer renderer(context(), s);
  for (double bad : {-1e-3, double(NAN), double(INFINITY)}) EXPECT_THROW(renderer.set_light_cutoff(bad), InputError);
  EXPECT_EQ(renderer.light_cutoff(), 0.0);
}

// The same input gives the same bytes on every run: a fresh renderer (and program) and a reused
// one, each output poisoned with NaN before the launch. Nothing in the kernel depends on the
// order work-groups run in (the counters are sums of integers).
TEST(KernelDeterminism, RerunsAreBitIdentical) {
  Random r("KernelDeterminism");
  const int materials = r.integer(1, 5);
  const Scene s = random_scene(r, r.integer(1, 40), materials, r.integer(0, 3));
  const GBuffer g = random_gbuffer(r, 97, 41, materials);
  Renderer first(context(), s, kernel_config(s, context()));
  Image a;
  first.shade(g, a);
  for (int run = 0; run < 3; ++run) {
    Renderer fresh(context(), s, kernel_config(s, context()));
    Image b(g.width, g.height), c(g.width, g.height);
    std::fill(b.rgba.begin(), b.rgba.end(), std::nanf(""));
    std::fill(c.rgba.begin(), c.rgba.end(), std::nanf(""));
    fresh.shade(g, b);
    first.shade(g, c);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    EXPECT_EQ(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)), 0) << "fresh renderer, run " << run;
    EXPECT_EQ(std::memcmp(a.rgba.data(), c.rgba.data(), a.rgba.size() * sizeof(float)), 0) << "same renderer, run " << run;
  }
}

// The device-buffer path: caller-owned cl::Buffers in and out, no copy; same image as the host
// path, bit for bit. The output buffer is poisoned with NaN first.
TEST(KernelDeviceBuffers, SameAsHostPath) {
  Random r("KernelDevice");
  const Scene s = random_scene(r, 7, 3, 2);
  const GBuffer g = random_gbuffer(r, 45, 17, 3);
  Renderer renderer(context(), s);
  const Image host = renderer.shade(g);

  const cl::Context& ctx = context().context();
  cl_int err = CL_SUCCESS;
  DeviceGBuffer d = upload_gbuffer(g);
  cl::Buffer out(ctx, CL_MEM_READ_WRITE, g.pixels() * 16, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  const cl_float nan = NAN;
  ASSERT_EQ(context().queue().enqueueFillBuffer(out, nan, 0, g.pixels() * 16), CL_SUCCESS);
  renderer.shade(d, out);
  std::vector<float> got(g.pixels() * 4);
  ASSERT_EQ(context().queue().enqueueReadBuffer(out, CL_TRUE, 0, got.size() * 4, got.data()), CL_SUCCESS);
  for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], host.rgba[i]) << "value " << i;

  // uv1 left null means uv1 = uv0.
  GBuffer same = g;
  same.u1 = g.u0;
  same.v1 = g.v0;
  const Image expect = renderer.shade(same);
  d.u1 = cl::Buffer();
  d.v1 = cl::Buffer();
  renderer.shade(d, out);
  ASSERT_EQ(context().queue().enqueueReadBuffer(out, CL_TRUE, 0, got.size() * 4, got.data()), CL_SUCCESS);
  for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expect.rgba[i]) << "value " << i;

  // A buffer shorter than the image is refused before the launch.
  DeviceGBuffer short_one = d;
  short_one.height += 1;
  EXPECT_THROW(renderer.shade(short_one, out), InputError);
}

// Ray-cast G-buffers (real surfaces: front faces, silhouettes, texture seams) with every light
// type and specular model, every filter and wrap mode.
TEST(KernelRaycast, LectureAndMixedScenesAgree) {
  Random r("KernelRaycast");
  Scene lecture = load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/lecture/scene.json");
  lecture.geometry->width = 161;
  lecture.geometry->height = 121;
  expect_agreement(lecture, raycast(lecture), "lecture example, 161x121");

  Scene s = lecture;  // its textures, a new set of materials and lights
  s.textures[0].filter = Filter::Linear;
  s.textures[0].wrap = Wrap::Mirror;
  s.textures[1].wrap = Wrap::Clamp;
  s.textures[1].flip_y = false;
  s.materials = {random_material(r, 2), random_material(r, 2), random_material(r, 2)};
  s.materials[0].specular = SpecularModel::CookTorrance;
  s.materials[1].specular = SpecularModel::BlinnPhong;
  s.materials[2].specular = SpecularModel::Phong;
  for (auto& m : s.materials) m.lit = true;
  s.lights.clear();
  for (int i = 0; i < 9; ++i) s.lights.push_back(random_light(r));
  expect_agreement(s, raycast(s), "mixed materials and lights on the lecture geometry");
}

// A context made of the caller's own OpenCL objects shades like clshade's own.
TEST(KernelContext, WrapsCallerObjects) {
  Random r("KernelWrap");
  const Scene s = random_scene(r, 3, 2, 1);
  const GBuffer g = random_gbuffer(r, 19, 5, 2);
  Context mine(context().context(), context().device(), context().queue());
  EXPECT_EQ(mine.info().name, context().info().name);
  const Image a = Renderer(mine, s).shade(g), b = Renderer(context(), s).shade(g);
  for (size_t i = 0; i < a.rgba.size(); ++i) ASSERT_EQ(a.rgba[i], b.rgba[i]) << "value " << i;
}

// CLSHADE_LANES overrides the packet width the device suggests; other values are refused.
TEST(KernelContext, LanesFromEnvironment) {
  Scene s;
  s.materials.emplace_back();
  ::unsetenv("CLSHADE_LANES");
  const int device_lanes = kernel_config(s, context()).lanes;
  if (!context().is_cpu()) {
    EXPECT_EQ(device_lanes, 1);
  }
  ::setenv("CLSHADE_LANES", device_lanes == 4 ? "8" : "4", 1);
  EXPECT_EQ(kernel_config(s, context()).lanes, device_lanes == 4 ? 8 : 4);
  ::setenv("CLSHADE_LANES", "3", 1);
  EXPECT_THROW(kernel_config(s, context()), Error);
  ::unsetenv("CLSHADE_LANES");
  EXPECT_EQ(kernel_config(s, context()).lanes, device_lanes);
}

// The golden cases (tests/data/golden) through the kernels.
class Golden : public ::testing::TestWithParam<std::string> {};

// Two checks, both with the kernels' stated bound: against clshade's reference on the golden
// G-buffer, and against the independent implementation's expected.exr on every pixel.
TEST_P(Golden, KernelMatchesReferenceAndExpected) {
  const std::string dir = std::string(CLSHADE_GOLDEN_DIR) + "/" + GetParam();
  const Scene s = load_scene(dir + "/scene.json");
  const GBuffer g = scene_gbuffer(s);
  const Judgement own = expect_agreement(s, g, GetParam() + " against the reference");

  const ImageD expected = read_image(dir + "/expected.exr");
  Renderer renderer(context(), s);
  Image k(g.width, g.height);
  std::fill(k.rgba.begin(), k.rgba.end(), NAN);
  renderer.shade(g, k);
  const Judgement a = judge_image(expected, k, bound_of());
  expect_pass(a, expected, k, GetParam() + " against expected.exr");
  std::cout << "[ golden   ] " << GetParam() << ": against the reference max abs " << own.max_abs << ", max rel "
            << own.max_rel << "; against expected.exr max abs " << a.max_abs << ", max rel " << a.max_rel << "\n";
}

INSTANTIATE_TEST_SUITE_P(Cases, Golden, ::testing::Values("lecture", "many7"));

}  // namespace
}  // namespace clshade::test
