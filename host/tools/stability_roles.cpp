// The numerical-stability catalogue's texture-role cases (SPEC s.3; case 13 of
// stability_cases.cpp's list): normal maps at the tangent test's threshold and tangents of
// extreme lengths, bump maps at cell edges and large scales, light maps with HDR texels. Each
// case's argument is beside it, as in stability_cases.cpp.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "clshade/stability.hpp"
#include "stability_build.hpp"

namespace clshade::catalogue {
namespace {

// A texture given in code, w x h, linear, raw values from f(i, j) (j the row from the top).
template <typename F>
Texture code_texture(int w, int h, Wrap wrap, F f) {
  Texture t;
  t.path = "code";
  t.width = w;
  t.height = h;
  t.wrap = wrap;
  t.color_space = ColorSpace::Raw;
  t.texels.resize(std::size_t(w) * std::size_t(h) * 4);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const Vec3 c = f(i, j);
      double* x = &t.texels[(std::size_t(j) * std::size_t(w) + std::size_t(i)) * 4];
      // Float values, as the kernel holds them (a bump map's derivative multiplies a texel's
      // rounding by W |scale|: docs/NUMERICS.md).
      x[0] = float(c[0]), x[1] = float(c[1]), x[2] = float(c[2]), x[3] = 1;
    }
  return t;
}

}  // namespace

// 13. SPEC s.3's roles at their stiff points.
std::vector<StabilityCase> role_cases() {
  std::vector<StabilityCase> out;
  {
    // 13a: normal maps with tangents from 1.0001e-4 to 1 of |T| off the normal's line, of
    // lengths 1e-30 .. 1e30, T.W = +1 and -1, "+y" and "-y", scales 0.01 .. 100.
    Scene s = base_scene({0, 0, 4});
    s.lights = {point({1, 2, 3}), directional({-0.3, -0.2, -1})};
    s.textures.push_back(code_texture(4, 4, Wrap::Repeat, [](int i, int j) {
      return Vec3{0.5 + 0.12 * i, 0.3 + 0.1 * j, 0.9};
    }));
    for (double scale : {0.01, 1.0, 100.0})
      for (bool green : {false, true}) {
        Material m = material(SpecularModel::BlinnPhong, 40);
        m.normal_map = {0, scale, green};
        s.materials.push_back(m);
      }
    Pixels px;
    std::vector<Vec3> tangents;
    std::vector<float> signs;
    for (int m = 0; m < 6; ++m)
      for (double e : {1.0001e-4, 1.001e-4, 3e-4, 1e-3, 1e-2, 0.3, 1.0})
        for (double len : {1e-30, 1.0, 1e30}) {
          px.add({0.1, -0.2, 0}, {0, 0.2, 1}, m, 0.3f + 0.05f * float(m), 0.7f);
          // n0 = (0, 0.2, 1) / |.|; T = len (n0 + e P), P = (1, 0, 0) perpendicular to n0.
          const double nn = std::sqrt(1.04);
          tangents.push_back({len * e, len * 0.2 / nn, len * 1 / nn});
          signs.push_back(m % 2 ? -1.0f : 1.0f);
        }
    StabilityCase c = make("13a", 13, "normal maps: tangents 1.0001e-4 .. 1 of |T| off the normal, |T| 1e-30 .. 1e30, T.W -1",
                           "1 in T: the tangent frame is formed without cancellation",
                           "T - (T.n0) n0 cancels as T nears the normal's line, and float's n0 alone would turn "
                           "it by u |T| / |T - (T.n0) n0| (6e-4 radians at the threshold). The kernel forms it "
                           "as (N x T) x N from the G-buffer's N with exact differences of products, after "
                           "power-of-two scaling: a few u whatever the angle and length, so the stated bound "
                           "holds to the threshold.",
                           s, px);
    c.gbuffer.add_tangents();
    for (std::size_t i = 0; i < tangents.size(); ++i) {
      c.gbuffer.tx[i] = float(tangents[i][0]), c.gbuffer.ty[i] = float(tangents[i][1]);
      c.gbuffer.tz[i] = float(tangents[i][2]), c.gbuffer.tw[i] = signs[i];
    }
    out.push_back(std::move(c));
  }
  {
    // 13b: bump maps of scale 0 .. 1e3 on a 4096-texel height field at coordinates a hair off
    // its cell edges, and far out (u = 1e3, mirror and clamp).
    Scene s = base_scene({0, 0, 4});
    s.lights = {point({0.5, 1, 2}), directional({0.2, -0.1, -1})};
    for (Wrap w : {Wrap::Repeat, Wrap::Mirror, Wrap::Clamp})
      s.textures.push_back(code_texture(4096, 2, w, [](int i, int j) {
        const double h = 0.5 + 0.4 * std::sin(i * 0.37) * std::cos(j + 0.2);
        return Vec3{h, h, h};
      }));
    for (double scale : {0.0, 1e-3, 1.0, 1e3})
      for (int t = 0; t < 3; ++t) {
        Material m = material(SpecularModel::Phong, 16);
        m.bump_map = {t, scale};
        s.materials.push_back(m);
      }
    Pixels px;
    for (int m = 0; m < 12; ++m)
      for (float u : {0.1f + 0.25f / 4096, 0.5001f, 0.9999f, 1.0f, 1e3f + 0.123f, -0.377f})
        px.add({0, 0, 0}, {0.1, 0.05, 1}, m, u, 0.37f);
    StabilityCase c = make("13b", 13, "bump maps: scale 0 .. 1e3, a 4096-texel height field, u far out, each wrap",
                           "scale W |dh| in n0 (4e5): n is a unit vector, its error a few u",
                           "h_u = W x'(u) ((1 - b)(h10 - h00) + b (h11 - h01)) takes its cell as SPEC's float32 "
                           "t = x W - 0.5 says, and its weight from the exact t (x W's and the wrap's rounding "
                           "recovered, as the bilinear filter does: 2.4e-4 of a weight otherwise at 4096 "
                           "texels). n = normalize(n0 - s g) is a unit vector however large s g, to a few u.",
                           s, px);
    c.gbuffer.add_tangents();
    for (std::size_t i = 0; i < c.gbuffer.pixels(); ++i) c.gbuffer.tx[i] = 1, c.gbuffer.tw[i] = i % 2 ? 1.0f : -1.0f;
    out.push_back(std::move(c));
  }
  {
    // 13c: light maps with HDR texels 1e-3 .. 1e4 on either uv set, strength 0 .. 1e3.
    Scene s = base_scene({0, 0, 4});
    s.lights = {point({1, 1, 2})};
    s.textures.push_back(code_texture(8, 8, Wrap::Repeat, [](int i, int j) {
      const double v = std::pow(10.0, -3 + 7 * (i + 8 * j) / 63.0);
      return Vec3{v, 0.5 * v, 0.25 * v};
    }));
    for (double strength : {0.0, 1.0, 1e3})
      for (int uv : {0, 1}) {
        Material m = material(SpecularModel::Phong, 8);
        m.light_map = {0, uv, strength};
        s.materials.push_back(m);
      }
    Pixels px;
    for (int m = 0; m < 6; ++m)
      for (int k = 0; k < 8; ++k) px.add({0, 0, 0}, {0, 0, 1}, m, (float(k) + 0.5f) / 8, (float(7 - k) + 0.5f) / 8);
    out.push_back(make("13c", 13, "light maps: HDR texels 1e-3 .. 1e4, strength 0 .. 1e3, either uv set",
                       "1: ka T (Ia + LM) is a sum of non-negative terms",
                       "The light map adds a non-negative term to the ambient one; float's rounding stays "
                       "relative (a few u), whatever the texel's size.",
                       s, px));
  }
  return out;
}

}  // namespace clshade::catalogue
