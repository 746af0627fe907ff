#pragma once
// The builders of the stability catalogue's scenes, shared by its named cases
// (stability_cases.cpp) and its random ones (stability_random.cpp); the bound's coefficients
// also by the runner (stability.cpp). Not installed.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "clshade/gbuffer.hpp"
#include "clshade/judge.hpp"
#include "clshade/scene.hpp"
#include "clshade/stability.hpp"

namespace clshade::catalogue {

// The stated bound's coefficients (judge.hpp argues them), short.
constexpr double kRel = kStatedRelative, kAbs = kStatedAbsolute;

// A small deterministic generator (splitmix64): the catalogue is the same on every machine.
struct Rng {
  std::uint64_t s;
  explicit Rng(std::uint64_t seed) : s(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform(double a, double b) { return a + (b - a) * double(next() >> 11) * 0x1p-53; }
  int integer(int a, int b) { return a + int(next() % std::uint64_t(b - a + 1)); }
  bool chance(double p) { return uniform(0, 1) < p; }
  Vec3 vec(double a, double b) { return {uniform(a, b), uniform(a, b), uniform(a, b)}; }
  Vec3 unit() {
    for (;;) {
      const Vec3 v = vec(-1, 1);
      const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (l > 0.1 && l <= 1) return {v[0] / l, v[1] / l, v[2] / l};
    }
  }
};

inline Material material(SpecularModel model, double shininess = 32, double roughness = 0.3) {
  Material m;
  m.ka = {0.3, 0.3, 0.3};
  m.kd = {0.6, 0.5, 0.4};
  m.ks = {0.5, 0.6, 0.7};
  m.shininess = shininess;
  m.specular = model;
  m.roughness = roughness;
  m.f0 = {0.04, 0.5, 0.9};
  return m;
}

inline Light point(Vec3 p, Vec3 att = {1, 0, 0}, Vec3 ip = {0.9, 0.8, 0.7}) {
  Light l;
  l.position = p;
  l.attenuation = att;
  l.intensity = ip;
  return l;
}

inline Light directional(Vec3 direction, Vec3 ip = {0.9, 0.8, 0.7}) {
  Light l;
  l.type = LightType::Directional;
  l.direction = direction;
  l.intensity = ip;
  return l;
}

// G-buffer pixels appended one by one (one row).
struct Pixels {
  struct Px {
    float p[3], n[3], uv[4];
    int material;
  };
  std::vector<Px> v;
  void add(Vec3 p, Vec3 n, int material, float u = 0.25f, float w = 0.25f) {
    v.push_back({{float(p[0]), float(p[1]), float(p[2])}, {float(n[0]), float(n[1]), float(n[2])}, {u, w, u, w}, material});
  }
  GBuffer gbuffer() const {
    GBuffer g(int(v.size()), 1);
    g.add_uv1();
    for (std::size_t i = 0; i < v.size(); ++i) {
      g.px[i] = v[i].p[0], g.py[i] = v[i].p[1], g.pz[i] = v[i].p[2];
      g.nx[i] = v[i].n[0], g.ny[i] = v[i].n[1], g.nz[i] = v[i].n[2];
      g.u0[i] = v[i].uv[0], g.v0[i] = v[i].uv[1], g.u1[i] = v[i].uv[2], g.v1[i] = v[i].uv[3];
      g.material[i] = v[i].material;
    }
    return g;
  }
};

inline Scene base_scene(Vec3 eye) {
  Scene s;
  s.eye = eye;
  s.ambient = {0.05, 0.05, 0.05};
  s.background = {0.2, 0.3, 0.4};
  return s;
}

inline StabilityCase make(std::string id, int number, std::string name, std::string condition,
                          std::string argument, Scene scene, const Pixels& px) {
  StabilityCase c;
  c.id = std::move(id);
  c.number = number;
  c.name = std::move(name);
  c.condition = std::move(condition);
  c.argument = std::move(argument);
  c.scene = std::move(scene);
  c.gbuffer = px.gbuffer();
  c.relative = kRel;
  c.absolute = kAbs;
  return c;
}

// Case 13, SPEC s.3's texture roles (stability_roles.cpp).
std::vector<StabilityCase> role_cases();

}  // namespace clshade::catalogue
