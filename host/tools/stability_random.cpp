// The stability catalogue's random scenes (stability.hpp): moderate scenes of every feature
// from a seed, judged by the stated bound.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "clshade/stability.hpp"
#include "stability_build.hpp"

namespace clshade {
namespace {

using namespace catalogue;

Texture random_texture(Rng& r) {
  Texture t;
  t.path = "random";
  t.width = r.integer(1, 40);
  t.height = r.integer(1, 40);
  t.filter = r.chance(0.5) ? Filter::Nearest : Filter::Linear;
  const int w = r.integer(0, 2);
  t.wrap = w == 0 ? Wrap::Repeat : w == 1 ? Wrap::Clamp : Wrap::Mirror;
  t.flip_y = r.chance(0.5);
  t.texels.resize(std::size_t(t.width) * std::size_t(t.height) * 4);
  for (double& v : t.texels) v = r.uniform(0, 1);
  return t;
}

}  // namespace

std::vector<StabilityCase> random_stability_cases(std::uint64_t seed, int count) {
  std::vector<StabilityCase> out;
  Rng r(seed);
  for (int k = 0; k < count; ++k) {
    Scene s = base_scene(r.vec(-3, 3));
    s.eye[2] += 6;
    s.ambient = r.vec(0, 0.3);
    s.background = r.vec(0, 1);
    const int n_tex = r.integer(0, 2), n_mat = r.integer(1, 4), n_lights = r.integer(1, 30);
    for (int i = 0; i < n_tex; ++i) s.textures.push_back(random_texture(r));
    for (int i = 0; i < n_mat; ++i) {
      const int model = r.integer(0, 3);
      Material m = material(model == 0   ? SpecularModel::Phong
                            : model == 1 ? SpecularModel::BlinnPhong
                            : model == 2 ? SpecularModel::CookTorrance
                                         : SpecularModel::None,
                            r.chance(0.3) ? double(r.integer(0, 64)) : r.uniform(1, 200), r.uniform(0.05, 1));
      m.ka = r.vec(0, 1), m.kd = r.vec(0, 1), m.ks = r.vec(0, 1), m.f0 = r.vec(0.02, 0.9);
      m.lit = !r.chance(0.1);
      if (n_tex > 0) {
        m.texture0 = r.chance(0.7) ? r.integer(0, n_tex - 1) : -1;
        m.texture1 = r.chance(0.5) ? r.integer(0, n_tex - 1) : -1;
      }
      m.mix = r.uniform(0, 1);
      s.materials.push_back(m);
    }
    for (int i = 0; i < n_lights; ++i) {
      const int type = r.integer(0, 2);
      Light l = point(r.vec(-4, 4), {r.uniform(0, 1.5), r.chance(0.7) ? r.uniform(0, 0.3) : 0.0,
                                     r.chance(0.7) ? r.uniform(0, 0.1) : 0.0},
                      r.vec(0, 1));
      l.type = type == 0 ? LightType::Point : type == 1 ? LightType::Directional : LightType::Spot;
      if (l.type != LightType::Point) l.direction = r.unit();
      if (l.type != LightType::Directional && r.chance(0.33)) l.range = r.uniform(1, 10);
      if (l.type == LightType::Spot) {
        l.cutoff_deg = r.chance(0.2) ? 180 : r.uniform(5, 90);
        l.exponent = r.chance(0.2) ? 0 : r.uniform(0, 40);
        const double n = std::sqrt(l.position[0] * l.position[0] + l.position[1] * l.position[1] +
                                   l.position[2] * l.position[2]);
        if (n > 0 && r.chance(0.7)) l.direction = {-l.position[0] / n, -l.position[1] / n, -l.position[2] / n};
      }
      s.lights.push_back(l);
    }
    Pixels px;
    for (int i = 0; i < 33 * 17; ++i) {
      const Vec3 n = r.unit();
      const double len = r.chance(0.2) ? r.uniform(0.01, 100) : 1.0;
      px.add(r.vec(-2, 2), {n[0] * len, n[1] * len, std::abs(n[2]) * len * (r.chance(0.8) ? 1 : -1)},
             r.integer(0, n_mat - 1), float(r.uniform(-3, 3)), float(r.uniform(-3, 3)));
      px.v.back().uv[2] = float(r.uniform(-3, 3));
      px.v.back().uv[3] = float(r.uniform(-3, 3));
      if (r.chance(0.05)) px.v.back().n[0] = px.v.back().n[1] = px.v.back().n[2] = 0;  // background
    }
    StabilityCase c = make("R" + std::to_string(k + 1), 0,
                           "random scene: " + std::to_string(n_lights) + " lights, " + std::to_string(n_mat) +
                               " materials, " + std::to_string(n_tex) + " textures",
                           "moderate (random)", "The stated bound (clshade/judge.hpp's argument).", s, px);
    c.gbuffer.width = 33;
    c.gbuffer.height = 17;
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace clshade
