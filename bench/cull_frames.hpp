#pragma once
// Light culling's frames, shared by bench_cull and bench_frame's Culling/FRAME/N cases: 960x540,
// ray-cast, 4 materials, point lights with a range just above the ground, seen from three
// cameras that differ in height and depth range:
//   horizon  a low camera over spheres on a plane, the horizon in view (long thin tile boxes)
//   above    the same ground seen steeply from above (short depth range per tile)
//   edge     near spheres before a far wall (tiles spanning a depth edge)
// at 4,096 lights of range 1.5 and 16,384 of range 0.75 (kCullCounts); and what the host counts
// of them outside timing, in double: the lights whose range reaches each surface pixel and the
// packet floor.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "clshade/clshade.hpp"

namespace clshade::bench::cull {

constexpr int kWidth = 960, kHeight = 540;

// The light counts and their ranges: the range shrinks with the count, so that the lights
// reaching a pixel stay a few percent of the scene's.
struct Count {
  int lights;
  double range;
};
constexpr Count kCounts[] = {{4096, 1.5}, {16384, 0.75}};

inline Material material(SpecularModel model, double shininess, Vec3 kd, Vec3 ks) {
  Material m;
  m.ka = {1, 1, 1};
  m.kd = kd;
  m.ks = ks;
  m.shininess = shininess;
  m.specular = model;
  return m;
}

inline Object sphere(double x, double y, double z, double r, int m) {
  Object o;
  o.type = ObjectType::Sphere;
  o.center = {x, y, z};
  o.radius = r;
  o.material = m;
  return o;
}

inline Object plane(Vec3 point, Vec3 normal, Vec3 u, int m) {
  Object o;
  o.type = ObjectType::Plane;
  o.point = point;
  o.normal = normal;
  o.u_axis = u;
  o.material = m;
  return o;
}

struct Frame {
  std::string name;
  Scene scene;  // without lights
  // Where the lights go: a box of positions (uniform), over the surfaces in view.
  Vec3 lo, hi;
};

inline Scene base_scene(Vec3 eye, Vec3 target) {
  Scene s;
  s.eye = eye;
  s.ambient = {0.05, 0.05, 0.05};
  s.background = {0.02, 0.02, 0.03};
  s.materials = {
      material(SpecularModel::Phong, 16, {0.8, 0.8, 0.8}, {0.5, 0.5, 0.5}),
      material(SpecularModel::Phong, 128, {0.8, 0.7, 0.6}, {0.6, 0.6, 0.6}),
      material(SpecularModel::BlinnPhong, 64, {0.7, 0.7, 0.9}, {0.5, 0.5, 0.5}),
      material(SpecularModel::BlinnPhong, 8, {0.6, 0.6, 0.6}, {0.2, 0.2, 0.2}),
  };
  Geometry g;
  g.width = kWidth;
  g.height = kHeight;
  g.camera.fov_deg = 50;
  g.camera.target = target;
  s.geometry = g;
  return s;
}

// bench_frame's ten spheres on the ground plane (x in [-5.2, 5.2], z in [-5, 3.4]).
inline void ground_spheres(Scene& s) {
  const struct {
    double x, z, r;
    int m;
  } spheres[] = {{-3.4, 0.0, 0.9, 0},  {-1.1, 1.3, 0.75, 1}, {1.3, -0.4, 1.1, 2}, {3.6, 0.9, 0.85, 0},
                 {-2.3, 3.2, 0.5, 2},  {0.5, 3.4, 0.45, 1},  {2.4, 3.0, 0.6, 3},  {0.0, -4.0, 1.4, 1},
                 {-5.0, -3.0, 1.0, 2}, {5.2, -2.5, 1.0, 1}};
  for (const auto& o : spheres) s.geometry->objects.push_back(sphere(o.x, o.r, o.z, o.r, o.m));
  s.geometry->objects.push_back(plane({0, 0, 0}, {0, 1, 0}, {1, 0, 0}, 3));
}

// The lights as bench_frame's culling frames place them: just above the ground, x in [-7, 7],
// height 0.05 to 1.2, z in [-10, 6] (the edge frame's up to a height of 4, filling the space
// between the spheres and the wall).
inline std::vector<Frame> frames() {
  std::vector<Frame> f;
  {
    Scene s = base_scene({0, 1.0, 9.5}, {0, 0.8, 0});  // nearly level: the horizon just above the centre
    ground_spheres(s);
    f.push_back({"horizon", s, {-7, 0.05, -10}, {7, 1.2, 6}});
  }
  {
    Scene s = base_scene({0, 16, 5}, {0, 0, -1.5});
    ground_spheres(s);
    f.push_back({"above", s, {-7, 0.05, -10}, {7, 1.2, 6}});
  }
  {
    Scene s = base_scene({0, 2, 9.5}, {0, 1.6, 0});
    s.geometry->objects = {sphere(-2.2, 1.0, 4.5, 1.0, 0), sphere(0.3, 0.8, 5.5, 0.8, 1),
                           sphere(2.4, 1.1, 4.0, 1.1, 2),  sphere(-0.9, 2.6, 3.5, 0.6, 1),
                           sphere(1.3, 2.9, 3.0, 0.5, 0),  sphere(-3.6, 2.8, 5.0, 0.6, 2)};
    s.geometry->objects.push_back(plane({0, 0, -10}, {0, 0, 1}, {1, 0, 0}, 3));  // the far wall
    s.geometry->objects.push_back(plane({0, 0, 0}, {0, 1, 0}, {1, 0, 0}, 3));    // the ground
    f.push_back({"edge", s, {-7, 0.05, -10}, {7, 4, 6}});
  }
  return f;
}

inline std::vector<Light> lights(const Frame& f, int n, double range) {
  std::mt19937 rng(20261215 + unsigned(n));
  std::uniform_real_distribution<double> x(f.lo[0], f.hi[0]), y(f.lo[1], f.hi[1]), z(f.lo[2], f.hi[2]);
  const double ip = 1 / std::sqrt(double(n));
  std::vector<Light> out;
  for (int i = 0; i < n; ++i) {
    Light l;
    l.position = {x(rng), y(rng), z(rng)};
    l.intensity = {ip, ip, ip};
    l.attenuation = {1, 0.2, 0.05};
    l.range = range;
    out.push_back(l);
  }
  return out;
}

// The lights whose range reaches each surface pixel (d < range: the window is non-zero), on
// average over the surface pixels, and the floor of any list a packet takes: per surface pixel,
// the lights that reach some surface pixel of its packet (16 pixels of a row, which the shading
// kernel shades together: a tile's row where the width is a multiple of 16). A grid of cells of the range's size, in double.
struct Reach {
  double pixel = 0, packet = 0;
};
inline Reach reaching_per_pixel(const GBuffer& g, const std::vector<Light>& ls, double range) {
  auto key = [](long long i, long long j, long long k) { return (i * 73856093) ^ (j * 19349663) ^ (k * 83492791); };
  std::unordered_map<long long, std::vector<int>> grid;
  auto cell = [&](double v) { return (long long)std::floor(v / range); };
  for (size_t k = 0; k < ls.size(); ++k)
    grid[key(cell(ls[k].position[0]), cell(ls[k].position[1]), cell(ls[k].position[2]))].push_back(int(k));
  double sum = 0, packet_sum = 0;
  size_t pixels = 0;
  std::vector<int> packet;  // the lights reaching the current packet's pixels
  size_t packet_pixels = 0;
  auto end_packet = [&] {
    std::sort(packet.begin(), packet.end());
    packet_sum += double(std::unique(packet.begin(), packet.end()) - packet.begin()) * double(packet_pixels);
    packet.clear();
    packet_pixels = 0;
  };
  for (size_t i = 0; i < g.pixels(); ++i) {
    if (i % 16 == 0) end_packet();
    if (is_background(g, i)) continue;
    const double p[3] = {g.px[i], g.py[i], g.pz[i]};
    const long long c[3] = {cell(p[0]), cell(p[1]), cell(p[2])};
    size_t n = 0;
    for (long long a = -1; a <= 1; ++a)
      for (long long b = -1; b <= 1; ++b)
        for (long long d = -1; d <= 1; ++d) {
          const auto it = grid.find(key(c[0] + a, c[1] + b, c[2] + d));
          if (it == grid.end()) continue;
          for (int k : it->second) {
            const Vec3& q = ls[size_t(k)].position;
            // The hash may collide: only the lights of this very cell count.
            if (cell(q[0]) != c[0] + a || cell(q[1]) != c[1] + b || cell(q[2]) != c[2] + d) continue;
            const double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
            if (dx * dx + dy * dy + dz * dz < range * range) {
              ++n;
              packet.push_back(k);
            }
          }
        }
    sum += double(n);
    ++pixels;
    ++packet_pixels;
  }
  end_packet();
  return pixels ? Reach{sum / double(pixels), packet_sum / double(pixels)} : Reach{};
}

}  // namespace clshade::bench::cull
