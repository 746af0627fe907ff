// The numerical-stability catalogue (stability.hpp, docs/NUMERICS.md). Each case says, beside
// its construction, what its result's condition number is and why its bound holds. The common
// argument (clshade/judge.hpp, docs/MODEL.md): every term of SPEC's sum is non-negative, so
// float32's unit roundoff u = 2^-24 (6e-8) per operation stays relative through the sum; the
// kernels form each ill-conditioned quantity in a well-conditioned way (numerics.cl, brdf.cl,
// shade.cl), so a term's error is a few u times its condition number in the quantities they
// form; 2e-5 relative and 1e-6 of the pixel's own terms' size cover that where the case's
// condition number times u is below ~1e-5. A case whose conditioning asks for more says so and
// takes more.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "clshade/stability.hpp"
#include "stability_build.hpp"

namespace clshade {
namespace layout {
#include "layout.h"  // SUM_BLOCK, the kernels' block of the light sum
}  // namespace layout
namespace {

using namespace catalogue;

constexpr double kU = 0x1p-24;  // float32's unit roundoff

// 1. Grazing and back-facing light, each specular model.
StabilityCase grazing() {
  Scene s = base_scene({0, 0, 4});
  s.lights.push_back(point({5, 0, 0}));  // L = (1, 0, 0) exactly at the origin
  // Shininess 200 and roughness 0.1 keep the highlights at the terminator below 1e-30, so
  // nothing is near a jump and every pixel is checked.
  s.materials = {material(SpecularModel::Phong, 200), material(SpecularModel::BlinnPhong, 200),
                 material(SpecularModel::CookTorrance, 32, 0.1), material(SpecularModel::None)};
  Pixels px;
  for (int m = 0; m < 4; ++m)
    for (double e : {1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, -1e-6, -1e-3, -1.0}) px.add({0, 0, 0}, {e, 0, 1}, m);
  for (int m = 0; m < 4; ++m) px.add({0, 0, 0}, {-1, 0, 0}, m);  // the light straight behind
  return make("1", 1, "grazing light, n.L = 1e-8 .. 1e-2, and back-facing; each model",
              "1/n.L (to 1e8) in n, L; absolute error u", 
              "n.L = cos(theta) has relative condition |tan theta| in the directions of n and L, up to 1e8 at "
              "n.L = 1e-8: the diffuse term's error is absolute, a few u times the term without its cosine, "
              "which the 1e-6 size floor covers; the relative part holds the rest.",
              s, px);
}

// 2. Shininess 0 .. 1e6 with R.V within 1e-9 .. 1e-3 of 1.
StabilityCase shininess() {
  Scene s = base_scene({0, 0, 4});
  s.lights.push_back(point({0, 0, 3}));  // L = V = +z at the origin
  const double sh[] = {0, 1, 1e3, 1e5, 1e6};
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::BlinnPhong})
    for (double v : sh) {
      Material m = material(model, v);
      m.kd = {0.05, 0.05, 0.05};  // the highlight dominates
      s.materials.push_back(m);
    }
  Pixels px;
  for (int m = 0; m < 10; ++m)
    for (double delta : {0.0, 1e-9, 1e-8, 3e-8, 1e-7, 1e-6, 1e-5, 1e-3}) {
      // A normal tilted by phi: Phong's R.V = cos(2 phi) = 1 - delta.
      const double phi = std::asin(std::sqrt(delta / 2));
      px.add({0, 0, 0}, {std::sin(phi), 0, std::cos(phi)}, m);
    }
  return make("2", 2, "shininess 0, 1, 1e3, 1e5, 1e6 with R.V within 1e-9 .. 1e-3 of 1 (Phong, Blinn-Phong)",
              "s in x = R.V (1e6); s t / (1 - t) = |ln x^s| in t = 1 - x",
              "x^s has relative condition s in x, so float's spacing near 1 alone would cost s u (6% at 1e6); "
              "in t = 1 - x it is s t / (1 - t) = |ln x^s|, and the kernels form t without cancellation "
              "(|R - V|^2 / 2, |W_t|^2 / |W|^2) to a few u: the power's error is a few u |ln x^s|, below 2e-5 "
              "where x^s > e^-100, and below the size floor elsewhere (y |ln y| <= 1/e).",
              s, px);
}

// 3. Light distances 0, 1e-20, 1e20, 1e30 with each attenuation.
std::vector<StabilityCase> distances() {
  std::vector<StabilityCase> out;
  const char* part[] = {"a", "b", "c", "d"};
  const double ds[] = {0, 1e-20, 1e20, 1e30};
  for (int k = 0; k < 4; ++k) {
    Scene s = base_scene({0.3, 0.4, 5});
    const double d = ds[k];
    const Vec3 q{0.48 * d, 0.6 * d, 0.64 * d};  // a unit direction times d
    s.lights.push_back(point(q, {0, 0, 0}, {1, 0.9, 0.8}));
    s.lights.push_back(point(q, {0, 0, 1}, {0.5, 0.45, 0.4}));
    s.lights.push_back(point(q, {1e-30, 0, 0}, {0.25, 0.2, 0.15}));
    s.lights.push_back(point(q, {0, 0, 1e30}, {0.125, 0.1, 0.075}));
    s.materials = {material(SpecularModel::Phong, 30), material(SpecularModel::BlinnPhong, 30),
                   material(SpecularModel::CookTorrance, 32, 0.3)};
    Pixels px;
    for (int m = 0; m < 3; ++m)
      for (Vec3 n : {Vec3{0, 0, 1}, Vec3{0.3, -0.2, 1}, Vec3{-0.5, 0.1, 0.8}, Vec3{0, 0, -1}, Vec3{0.48, 0.6, 0.64},
                     Vec3{1, 0, 0}})
        px.add({0, 0, 0}, n, m);
    char dn[32];
    std::snprintf(dn, sizeof dn, "%g", d);
    out.push_back(make(std::string("3") + part[k], 3,
                       std::string("a light at distance ") + dn +
                           " with attenuation [0,0,0], [0,0,1], [1e-30,0,0], [0,0,1e30]",
                       "1 in L (|Q|/|Q - P| = 1); 2 in d for 1/(c3 d^2)",
                       "P at the origin, so the direction to the light is as well-conditioned as it can be; d^2 "
                       "leaves float's range (1e-40, 1e40, 1e60) and the kernel takes its scaled path "
                       "(normalize_scaled); 1/(c1 + c2 d + c3 d^2) is the reference's within a few u or below "
                       "float's least normal (1e-40 and 1e-70 terms, far below the size floor).",
                       s, px));
    // P at the origin and Q a float pair: Q - P = hi + lo exactly, so a light 1e-20 away is not
    // near the light-at-the-point rule (L = n) in float, which the reference's margin assumes.
    out.back().skip_near = false;
    // d^2 = 1e40 and 1e60 overflow float: measured 49% off in the fast mode (the [0, 0, 1] light
    // taken at full strength), outside -cl-fast-relaxed-math's finite-math assumption.
    out.back().fast_math_domain = d < 1e19;
  }
  return out;
}

// 4. Normals of length 0, 1e-30 .. 1e30, not normalised, facing away from the viewer.
StabilityCase normals() {
  Scene s = base_scene({0.3, 0.4, 5});
  s.lights.push_back(point({1, 2, 3}, {1, 0.1, 0.02}));
  s.lights.push_back(directional({0.3, -1, -0.5}));
  Light spot = point({0, 0, 4}, {1, 0, 0});
  spot.type = LightType::Spot;
  spot.direction = {0, 0, -1};
  spot.cutoff_deg = 40;
  spot.exponent = 4;
  s.lights.push_back(spot);
  s.materials = {material(SpecularModel::Phong, 32), material(SpecularModel::BlinnPhong, 32),
                 material(SpecularModel::CookTorrance, 32, 0.3)};
  Pixels px;
  int j = 0;
  for (int m = 0; m < 3; ++m)
    for (Vec3 n : {Vec3{0, 0, 1}, Vec3{0.3, -0.2, 0.9}, Vec3{-0.6, 0.5, 0.4}, Vec3{0.2, 0.9, -0.3}, Vec3{0, 0, -1}})
      for (double len : {0.0, 1e-30, 1e-19, 1e-3, 1.0, 3.7, 1e19, 1e30}) {
        const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        px.add({0.1 * (j % 7) - 0.3, -0.05 * (j % 5), 0}, {n[0] / l * len, n[1] / l * len, n[2] / l * len}, m);
        ++j;
      }
  return make("4", 4, "normals of length 0, 1e-30, 1e-19, 1e-3, 1, 3.7, 1e19, 1e30, some facing away",
              "0 in |n| (n / |n| is scale-free)",
              "n / |n| does not depend on |n|; normalize_scaled divides by the largest component first, so "
              "|n|^2 neither overflows (1e60) nor underflows (1e-60): the unit normal is within a few u "
              "whatever the length. Length 0 is background (SPEC s.1), in both.",
              s, px);
}

// 5. Positions and the eye 1e4, 1e6, 1e7 from the origin, the light and eye near the point.
std::vector<StabilityCase> far_positions() {
  std::vector<StabilityCase> out;
  const char* part[] = {"a", "b", "c"};
  const double os[] = {1e4, 1e6, 1e7};
  for (int k = 0; k < 3; ++k) {
    const double o = os[k];
    Scene s = base_scene({o + 0.5, o + 1, o + 3});
    s.lights.push_back(point({o + 1, o + 2, o + 1.5}, {1, 0.1, 0.02}));
    Light spot = point({o - 1, o + 0.5, o + 2}, {1, 0, 0});
    spot.type = LightType::Spot;
    spot.direction = {0.4, -0.2, -0.9};
    spot.cutoff_deg = 50;
    spot.exponent = 5;
    s.lights.push_back(spot);
    s.materials = {material(SpecularModel::Phong, 50), material(SpecularModel::BlinnPhong, 50),
                   material(SpecularModel::CookTorrance, 32, 0.2)};
    Pixels px;
    for (int m = 0; m < 3; ++m)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
          const double dx = -1.5 + x, dy = -1.5 + y;
          px.add({o + dx, o + dy, o}, {0.1 * dx, -0.1 * dy, 1}, m);
        }
    char on[32];
    std::snprintf(on, sizeof on, "%g", o);
    out.push_back(make(std::string("5") + part[k], 5,
                       std::string("positions and eye ") + on + " from the origin, light and eye 1 to 3 away",
                       std::string("|Q| / |Q - P| = ") + on + " / 2 in Q - P",
                       "Q - P has relative condition |Q| / |Q - P| in Q: a float Q alone would lose the direction "
                       "(at 1e7 float's spacing is 1). The host sends Q as hi + lo floats and the kernel forms "
                       "(hi - P) + lo, hi - P exact (Sterbenz), so Q - P carries one rounding: the direction of L "
                       "and V within a few u, as near the origin.",
                       s, px));
  }
  return out;
}

// 6. Intensities 1e30 and 1e-30; 10,000 lights of very different strengths.
std::vector<StabilityCase> intensities() {
  std::vector<StabilityCase> out;
  {
    Scene s = base_scene({0.5, 1, 6});
    s.ambient = {1e30, 0, 1e-30};  // the green channel has no ambient: its size is its lights'
    s.lights.push_back(point({1, 2, 3}, {1, 0.1, 0.02}, {1e30, 1e30, 1e-30}));
    s.lights.push_back(point({-1, 1, 2}, {1, 0, 0}, {1e-30, 1e-30, 1e-30}));
    s.lights.push_back(directional({0.2, -0.5, -1}, {1e30, 0, 0}));
    s.materials = {material(SpecularModel::Phong, 32), material(SpecularModel::CookTorrance, 32, 0.3)};
    Pixels px;
    Rng r(6);
    for (int m = 0; m < 2; ++m)
      for (int i = 0; i < 17; ++i) px.add(r.vec(-1, 1), {r.uniform(-0.3, 0.3), r.uniform(-0.3, 0.3), 1}, m);
    out.push_back(make("6a", 6, "intensities and ambient 1e30 and 1e-30 (a channel with no ambient)",
                       "1 (the result is homogeneous in the intensities)",
                       "Every term is linear in its light's intensity, so scaling by 1e30 or 1e-30 changes no "
                       "relative error while the values stay within float's normal range (1e-38 .. 3e38): "
                       "the stated bound, with the size floor per channel (a channel without ambient is held "
                       "to its own lights' size).",
                       s, px));
  }
  // The sum over lights: each addition rounds by up to u of the partial sum, so a plain sum of
  // n terms can lose (n - 1) u of the total (Higham, Accuracy and Stability, s.4.2): 6e-4 at
  // n = 10,000, when a bright light comes first and the others are each below u of it. The
  // kernels sum in blocks of 64 lights of the scene's array (layout.h's SUM_BLOCK), which bounds
  // the loss by (63 + n / 64) u: 220 u = 1.3e-5 at n = 10,000. Measured before the blocks:
  // 6.3e-5 lost in case 6b, 9.9e-6 in 6c.
  constexpr int kSumBlock = layout::SUM_BLOCK;
  static_assert(kSumBlock == 64, "the cases' arguments below state the bound for blocks of 64");
  const double sum_bound = kRel + (kSumBlock - 1 + 10000.0 / kSumBlock + 1) * kU;
  const char* sum_argument =
      "A sum of non-negative terms has condition number 1; a plain float sum of n terms can lose up to (n - 1) u "
      "of the total (Higham s.4.2): 6e-4 at n = 10,000, reached when a bright light comes first and each later one "
      "is below u of it (measured 6.3e-5 before the kernels summed in blocks). The kernels sum blocks of 64 lights "
      "and then the blocks: at most (63 + n / 64) u, 220 u = 1.3e-5 at n = 10,000. The bound is the stated one plus "
      "that: 2e-5 + 220 u relative.";
  {
    Scene s = base_scene({0.3, 0.4, 5});
    s.ambient = {0, 0, 0};
    s.lights.push_back(point({0, 0, 3}, {1, 0, 0}, {1, 1, 1}));  // point lights come first
    Rng r(61);
    for (int i = 0; i < 9999; ++i) {
      Vec3 d = r.unit();
      d[2] = -std::abs(d[2]) - 0.2;  // from above
      s.lights.push_back(directional(d, {1e-8, 1e-8, 1e-8}));
    }
    s.materials = {material(SpecularModel::None), material(SpecularModel::Phong, 10)};
    Pixels px;
    for (int m = 0; m < 2; ++m)
      for (int i = 0; i < 17; ++i) px.add({0.05 * i - 0.4, 0.02 * i, 0}, {0.01 * i, -0.005 * i, 1}, m);
    StabilityCase c = make("6b", 6, "10,000 lights: one of 1 first, then 9,999 of 1e-8 (each below u of it)",
                           "1; the blocked sum's error up to (63 + n / 64) u = 1.3e-5", sum_argument, s, px);
    c.relative = sum_bound;
    out.push_back(std::move(c));
  }
  {
    Scene s = base_scene({0.3, 0.4, 5});
    s.ambient = {0, 0, 0};
    Rng r(62);
    for (int i = 0; i < 10000; ++i) {
      Vec3 d = r.unit();
      d[2] = std::abs(d[2]) + 0.3;
      const double ip = std::pow(10.0, r.uniform(-8, 0));
      s.lights.push_back(point({3 * d[0], 3 * d[1], 3 * d[2]}, {1, 0, 0}, {ip, ip, ip}));
    }
    s.materials = {material(SpecularModel::None), material(SpecularModel::BlinnPhong, 20)};
    Pixels px;
    for (int m = 0; m < 2; ++m)
      for (int i = 0; i < 17; ++i) px.add({0.05 * i - 0.4, 0.02 * i, 0}, {0.01 * i, -0.005 * i, 1}, m);
    StabilityCase c = make("6c", 6, "10,000 lights of intensity 1e-8 .. 1 (log-uniform), in random order",
                           "1; the blocked sum's error up to (63 + n / 64) u = 1.3e-5", sum_argument, s, px);
    c.relative = sum_bound;
    out.push_back(std::move(c));
  }
  {
    // Ip f_att well conditioned, its factors not: f_att down to 1e-42 (subnormal in float), or
    // c3 d^2 past float's largest value (docs/NUMERICS.md, the record's power-of-two scale).
    Scene s = base_scene({0.3, 0.4, 5});
    s.ambient = {0, 0, 0};
    for (const double c3 : {1e28, 1e30, 1e32}) s.lights.push_back(point({0, 0, 0}, {1, 0, c3}, {1e30, 1e30, 1e30}));
    s.materials = {material(SpecularModel::None), material(SpecularModel::Phong, 10)};
    Pixels px;
    for (int m = 0; m < 2; ++m)
      for (int i = 0; i <= 16; ++i) {
        const double d = std::pow(10.0, 3 + i / 8.0);  // 1e3 .. 1e5
        px.add({0.01 * d, -0.02 * d, -d}, {0.01 * i, 0.005 * i, 1}, m);
      }
    out.push_back(make("6d", 6, "intensity 1e30 under c3 = 1e28 .. 1e32 at d = 1e3 .. 1e5 (f_att to 1e-42)",
                       "1: Ip f_att from 1e-12 to 1e-4, a product of factors outside float's normal range",
                       "The product Ip / (c3 d^2) has condition number 1 in each input; the kernel forms it from "
                       "the light's record in a power-of-two scale, exact, so every factor stays normal and the "
                       "stated bound holds.",
                       s, px));
  }
  return out;
}

// 7. Texture coordinates 1e7, -1e7, NaN, infinite and exactly on texel edges; each filter and wrap.
StabilityCase textures() {
  Scene s = base_scene({0.3, 0.4, 5});
  s.lights.push_back(point({1, 2, 3}));
  Rng r(7);
  for (Filter f : {Filter::Nearest, Filter::Linear})
    for (Wrap w : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror}) {
      Texture t;
      t.path = "catalogue";
      t.width = 8;
      t.height = 4;
      t.filter = f;
      t.wrap = w;
      t.flip_y = s.textures.size() % 2 == 0;
      t.texels.resize(std::size_t{8} * 4 * 4);
      for (double& v : t.texels) v = r.uniform(0.05, 1);
      s.textures.push_back(t);
    }
  for (int k = 0; k < 6; ++k) {
    Material m = material(SpecularModel::None);
    m.lit = false;  // the output is T itself: the sharpest check of the sampler
    m.texture0 = k;
    s.materials.push_back(m);
  }
  Material lit = material(SpecularModel::Phong, 20);
  lit.texture0 = 4;  // linear, clamp
  lit.texture1 = 5;  // linear, mirror
  lit.mix = 0.375;
  s.materials.push_back(lit);
  const float nan = NAN, inf = INFINITY;
  // u on the texel edges of an 8-texel row (k / 8, exact), v on those of a 4-texel column.
  std::vector<std::pair<float, float>> uv = {{1e7f, 0.25f},   {-1e7f, 0.5f},   {nan, 0.75f},     {0.125f, nan},
                                             {inf, -inf},     {0.0f, 0.0f},    {1.0f, 1.0f},     {0.5f, 0.25f},
                                             {-0.125f, 0.75f}, {1.125f, -0.25f}, {2.375f, 1.75f}, {-3.625f, -2.5f},
                                             {0.0625f, 0.125f}, {3e5f + 0.125f, 7.0f}, {-0.26f, -0.76f},
                                             {1e-3f, 0.999f}, {-1e7f, 1e7f}};
  Pixels px;
  for (int m = 0; m < 7; ++m)
    for (const auto& [u, v] : uv) px.add({0, 0, 0}, {0.1, 0.2, 1}, m, u, v);
  return make("7", 7, "uv 1e7, -1e7, NaN, infinite, on texel edges; nearest and linear, each wrap",
              "0 in u for nearest (SPEC's float index); <= W u per u for linear",
              "Nearest is piecewise constant and SPEC fixes its float32 index, which the reference computes "
              "the same way: the same texel, exactly. Bilinear weights are Lipschitz in u with constant W; "
              "the wrap's rounding is recovered by TwoSum and x W's by an FMA, so each weight is within a "
              "few u and the blend within a few u of the texels (|1e7| is an integer in float: wrapped "
              "exactly). Non-finite coordinates sample at 0 (SPEC s.3).",
              s, px);
}

// 8. Cook-Torrance at n.H -> 1 and n.V -> 0, roughness 1e-4 to 1.
std::vector<StabilityCase> cook_torrance() {
  std::vector<StabilityCase> out;
  {
    Scene s = base_scene({0, 0, 4});
    s.lights.push_back(point({0, 0, 3}));  // L = V = H = +z at the origin
    for (double m : {1e-4, 1e-3, 0.1, 1.0}) s.materials.push_back(material(SpecularModel::CookTorrance, 32, m));
    Pixels px;
    for (int m = 0; m < 4; ++m)
      for (double phi : {0.0, 1e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 1e-2, 0.1, 0.5})
        px.add({0, 0, 0}, {std::sin(phi), 0, std::cos(phi)}, m);
    out.push_back(make("8a", 8, "Cook-Torrance at n.H -> 1 (1 - n.H from 0 to 0.12), roughness 1e-4, 1e-3, 0.1, 1",
                       "tan^2 / m^2 = |ln(D / D_peak)| in t = 1 - n.H",
                       "Beckmann's D = exp(-tan^2 / m^2) / (pi m^2 c^4) has relative condition about "
                       "2 t / m^2 = |ln(D / D_peak)| in t = 1 - n.H; the kernel forms t as |n - H|^2 / 2 and "
                       "tan^2 as t (2 - t) / c^2, each to a few u, so D is within a few u |ln(D / D_peak)|: "
                       "below 2e-5 while D > e^-100 D_peak, and below the size floor beyond. L = V = H = +z "
                       "exactly, so H carries no rounding for the sharp lobe to amplify: nothing is skipped.",
                       s, px));
    out.back().skip_near = false;
  }
  {
    Scene s = base_scene({0, 0, 4});            // V = +z at the origin
    s.lights.push_back(point({3, 0, 1.5}));     // L = (2, 0, 1) / sqrt 5, well in front
    for (double m : {1e-4, 0.3, 1.0}) s.materials.push_back(material(SpecularModel::CookTorrance, 32, m));
    Pixels px;
    for (int m = 0; m < 3; ++m)
      for (double e : {1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 0.1, 0.0, -1e-6})
        px.add({0, 0, 0}, {1, 0, e}, m);  // n.V = n.z: the float normal's z, exactly
    StabilityCase c = make("8b", 8, "Cook-Torrance at n.V = 1e-8 .. 0.1, 0 and -1e-6 (grazing eye)",
                           "0 in n.V (G / (4 n.V) = n.H / (2 V.H) there)",
                           "As n.V -> 0 the V-cavity term G / (4 n.V) = min(1 / (4 n.V), n.H min(1, n.L / n.V) / "
                           "(2 V.H)) takes its n.V-free branch: S does not depend on n.V, and jumps to 0 at "
                           "n.V <= 0. V = +z and n = (1, 0, e) make n.V = e exactly in float, so no pixel is on "
                           "the wrong side of the jump and none is skipped.",
                           s, px);
    c.skip_near = false;
    out.push_back(std::move(c));
  }
  return out;
}

// 9. Denormal inputs.
StabilityCase denormals() {
  StabilityCase result;
  Scene s = base_scene({0.3, 0.4, 5});
  s.ambient = {0.05, 1e-40, 0.05};
  s.lights.push_back(point({1, 2, 3}, {1, 0, 1e-40}, {1, 1e-40, 0.5}));
  // A light exactly at some pixels: its position the float denormal nearest 1e-40, so that the
  // G-buffer's float positions and the light's hi + lo pair hold the same point (a double 1e-40
  // would be 5e-46 away, which float's least denormal 1.4e-45 cannot carry in lo).
  const double dn = double(1e-40f);
  s.lights.push_back(point({dn, -dn, dn}, {1, 0, 0}, {0.5, 0.5, 0.5}));
  Texture t;
  t.path = "catalogue";
  t.width = 4;
  t.height = 4;
  t.filter = Filter::Linear;
  t.wrap = Wrap::Mirror;
  t.texels.assign(std::size_t{4} * 4 * 4, 0.5);
  for (std::size_t i = 0; i < t.texels.size(); i += 5) t.texels[i] = 1e-40;
  s.textures.push_back(t);
  Material a = material(SpecularModel::Phong, 20);
  a.ks = {0.5, 1e-40, 0.7};
  Material b = material(SpecularModel::CookTorrance, 32, 0.3);
  b.kd = {1e-40, 0.5, 0.4};
  Material c = material(SpecularModel::BlinnPhong, 1e-40);  // shininess below float's least normal
  c.texture0 = 0;
  Material d = c;
  d.lit = false;
  s.materials = {a, b, c, d};
  Pixels px;
  for (int m = 0; m < 4; ++m) {
    px.add({0, 0, 0}, {0, 0, 1}, m, float(dn), float(-dn));
    px.add({dn, -dn, dn}, {0, 0, 1}, m, 0.25f, float(dn));
    px.add({0.5, 0.2, 0}, {dn, 0, 0}, m);       // a normal of length 1e-40: a surface, not background
    px.add({0.5, 0.2, 0}, {dn, dn, dn}, m);
    px.add({0.5, 0.2, 0}, {0.3, dn, 1}, m, float(-dn), 0.5f);
    px.add({dn, 0.1, -dn}, {-dn, 0.2, 1}, m);
  }
  result = make("9", 9, "denormal normals, positions, uvs, intensities, ambient, ks, kd, c3, texels, shininess",
              "as the cases above; the question is what the device keeps",
              "The reference takes every float input as it is. Where the device keeps denormals, a normal of "
              "length 1e-40 is a surface (scaled by its largest component) and each denormal term is exact or "
              "below the size floor; a device that flushed them to 0 would make such a normal background "
              "(alpha wrong: the case fails) and the other terms 0 (below the floor). What the device does is "
              "reported by probe_denormals. The light 1e-40 from the pixels is exact in float (hi - P of "
              "denormals is exact), so nothing is skipped.",
              s, px);
  result.skip_near = false;
  // Measured: the fast mode (-cl-fast-relaxed-math) flushes them, so a normal of length 1e-40
  // takes no light there: outside that mode's domain.
  result.fast_math_domain = false;
  return result;
}

// 11. A light's range: d / r from 0 to 1 and just beyond.
StabilityCase range_window() {
  Scene s = base_scene({0.3, 0.4, 5});
  s.ambient = {0.01, 0.01, 0.01};
  const Vec3 q{0.1, 0.2, 2};
  const double r = 2.5;
  Light a = point(q, {1, 0.1, 0.02});
  a.range = r;
  Light b = point(q, {1, 0, 0});
  b.type = LightType::Spot;
  b.direction = {0, 0, -1};
  b.cutoff_deg = 60;
  b.exponent = 2;
  b.range = r;
  s.lights = {a, b};
  s.materials = {material(SpecularModel::Phong, 20), material(SpecularModel::BlinnPhong, 20)};
  Pixels px;
  std::vector<double> coeff;
  for (int m = 0; m < 2; ++m)
    for (double x : {0.0, 0.5, 0.8, 0.9, 0.99, 0.999, 0.9999, 1 - 1e-5, 1 - 1e-6, 1.0, 1 + 1e-6, 1.01})
      for (double beta : {0.1, 0.5}) {
        const Vec3 dir{std::sin(beta), 0, -std::cos(beta)};
        px.add({q[0] + x * r * dir[0], q[1], q[2] + x * r * dir[2]}, {0, 0, 1}, m);
        // The pixel's q = (d / r)^2 from its float position, as the reference takes it.
        const auto& p = px.v.back().p;
        const double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
        const double qq = (dx * dx + dy * dy + dz * dz) / (r * r);
        // W = (1 - q^2)^2: dW / W = 4 q^2 / (1 - q^2) dq / q, with q's relative error
        // at most 8 u (|D|^2 and 1/r^2 in float, a factor 2 of margin).
        coeff.push_back(qq < 1 ? 4 * qq * qq / (1 - qq * qq) * 8 * kU : 0);
      }
  StabilityCase c = make("11", 11, "a light's range (point and spot): d / r = 0 .. 1 - 1e-6, 1 and 1 + 1e-6, 1.01",
                         "4 q^2 / (1 - q^2) in q = (d / r)^2 (4e6 at d / r = 1 - 1e-6)",
                         "SPEC's window W = (1 - q^2)^2 cancels as d -> r: its relative condition in q = (d / r)^2 "
                         "is 4 q^2 / (1 - q^2), 4e5 at d / r = 1 - 1e-5. q itself carries a few u (|D|^2 and "
                         "1 / r^2 in float; 1 - q^2 is one FMA), so W's relative error is up to 4 q^2 / (1 - q^2) "
                         "8 u: each pixel gets that much of its size on top of the stated bound (0.48 of a "
                         "term that is 1.6e-11 of the light's; 4.9e-5 at d / r = 0.99). Beyond r both are 0.",
                         s, px);
  c.absolute_pixel = std::move(coeff);
  return c;
}

// 12. The glTF falloff (SPEC s.1): a point light at d = 0 .. 1e-3 (f_att at its cap 1e4), across
// the cap's edge d = 0.01 and out to its range, where w_g = 1 - q^2 cancels; a steep spot
// (cos(inner) - cos(outer) below 1e-3: s = 1e3) across its ramp, and a wide one.
StabilityCase gltf_falloff() {
  Scene s = base_scene({0.3, 0.4, 5});
  s.ambient = {0.01, 0.01, 0.01};
  const Vec3 q{0.1, 0.2, 2};
  const double r = 2.5;
  Light a = point(q);
  a.falloff = Falloff::Gltf;
  a.range = r;
  Light steep = point({0, 0, 2});
  steep.type = LightType::Spot;
  steep.falloff = Falloff::Gltf;
  steep.direction = {0, 0, -1};
  steep.outer_cone_deg = 30;
  steep.inner_cone_deg = 29.99;
  Light wide = steep;
  wide.position = {3, 0, 2};
  wide.outer_cone_deg = 60;
  wide.inner_cone_deg = 10;
  s.lights = {a, steep, wide};
  s.materials = {material(SpecularModel::Phong, 20), material(SpecularModel::BlinnPhong, 20)};
  Pixels px;
  std::vector<double> coeff;
  auto add = [&](Vec3 p, int m) {
    px.add(p, {0, 0, 1}, m);
    const auto& f = px.v.back().p;
    const double dx = q[0] - f[0], dy = q[1] - f[1], dz = q[2] - f[2];
    const double qq = (dx * dx + dy * dy + dz * dz) / (r * r);
    // w_g = 1 - q^2: dw / w = 2 q^2 / (1 - q^2) dq / q, q's relative error at most 8 u.
    coeff.push_back(qq < 1 ? 2 * qq * qq / (1 - qq * qq) * 8 * kU : 0);
  };
  for (int m = 0; m < 2; ++m) {
    for (double x : {0.0, 1e-3 / r, 0.0099 / r, 0.01 / r, 0.0101 / r, 0.1, 0.5, 0.9, 0.999, 1 - 1e-5, 1.0, 1.01})
      for (double beta : {0.1, 0.6}) {
        const Vec3 dir{std::sin(beta), 0, -std::cos(beta)};
        add({q[0] + x * r * dir[0], q[1], q[2] + x * r * dir[2]}, m);
      }
    // The steep ramp runs from 30 degrees in by 2e-3 radians (s = 1e3 from cos(outer)): floor
    // points at those angles from the spot's axis; the wide one's from 5 to 65 degrees.
    for (double deg = 29.8; deg <= 30.05; deg += 0.0125) {
      const double t = std::tan(deg * std::numbers::pi / 180) * 2;
      add({t, 0, 0}, m);
    }
    for (double deg = 5; deg <= 65; deg += 2.5) add({3 + 2 * std::tan(deg * std::numbers::pi / 180), 0.1, 0}, m);
  }
  StabilityCase c = make("12", 12, "the glTF falloff: d = 0 .. r (the 1e-4 floor on d^2, w_g near r), a steep spot "
                                   "(s = 1e3) across its ramp, a wide one",
                         "s = 1e3 in cos_a on the ramp; 2 q^2 / (1 - q^2) in q = (d / r)^2",
                         "f_att = w_g / max(d^2, 1e-4) is 1 / (d d) in float (the record's c3 = 1 with the bound "
                         "1e4): a few u. The window w_g = 1 - q^2 cancels near r: 2 q^2 / (1 - q^2) 8 u of each "
                         "pixel's size on top of the stated bound, as case 11. The spot's ramp c = s (1 - cos(outer) "
                         "- t), t = 1 - cos_a = |L + D|^2 / 2 to a few 1e-7, multiplies t's error by s; the "
                         "reference adds f_att 2 c s to each pixel's size (its cone_slope), which the stated 1e-6 "
                         "turns into an allowance of 1e-6 in cos_a.",
                         s, px);
  c.absolute_pixel = std::move(coeff);
  return c;
}

}  // namespace

std::vector<StabilityCase> stability_catalogue() {
  std::vector<StabilityCase> out;
  auto add = [&](StabilityCase c) { out.push_back(std::move(c)); };
  auto add_all = [&](std::vector<StabilityCase> v) {
    for (auto& c : v) out.push_back(std::move(c));
  };
  add(grazing());
  add(shininess());
  add_all(distances());
  add(normals());
  add_all(far_positions());
  add_all(intensities());
  add(textures());
  add_all(cook_torrance());
  add(denormals());
  add(range_window());
  add(gltf_falloff());
  add_all(role_cases());
  return out;
}

}  // namespace clshade
