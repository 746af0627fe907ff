// The analytic ray-caster of SPEC section 4: one primary ray per pixel centre against spheres,
// planes and axis-aligned boxes, written into a G-buffer. Computed in double, stored as float.
//
// Rules decided here (SPEC s.4 and where it is silent):
//  - The nearest hit at a distance t > 0 wins; on equal t the earlier object keeps the pixel
//    (objects are visited in order and a later one replaces the hit only if strictly nearer).
//  - Normals are the geometric outward ones and are never flipped toward the eye: a camera inside
//    a sphere or box sees back faces whose normals point away from it.
//  - Box: the hit distance comes from the slab test (entry distance, or the exit distance when
//    the ray starts inside). The face, and so the normal and the UV axes, is then chosen from
//    the hit point: the face plane it lies closest to (|p_k - min_k| or |max_k - p_k|). At an
//    edge or corner, where two or three faces are equally close, the lowest axis (x, then y, then
//    z) wins, and on one axis the min face before the max face.
//  - A plane whose u_axis is parallel to its normal takes as T the world axis least aligned
//    with the normal (x, y, z in that order on a tie), made perpendicular and unit.
//  - A box with zero extent on an axis gives that axis's UV coordinate 0 (not 0 / 0).
//  - A camera whose target equals its eye, or whose up is parallel to the view direction, and a
//    non-positive width, height or field of view are input errors.
//  - The tangent (SPEC s.4, s.5) is the unit direction of increasing u, with T.W the sign that
//    makes B' = T.W (n x T) point along increasing v: the sphere's (q.z, 0, -q.x) normalised
//    (zero at the poles, where u has no direction; T.W = +1 there), the plane's T (B = n x T:
//    T.W = +1), the box face's u axis (T.W = -1 on the faces where n x T points along -v).
#include "clshade/raycast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "clshade/camera.hpp"
#include "clshade/error.hpp"

namespace clshade {
namespace {

struct V3 {
  double x = 0, y = 0, z = 0;
  double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
};

V3 v3(const Vec3& a) { return {a[0], a[1], a[2]}; }
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double length(V3 a) { return std::sqrt(dot(a, a)); }
V3 normalize(V3 a) { return (1 / length(a)) * a; }

constexpr double kPi = std::numbers::pi;
constexpr double kNoHit = std::numeric_limits<double>::infinity();

struct Ray {
  V3 o, d;  // d unit
  V3 at(double t) const { return o + t * d; }
};

// What a hit writes into the G-buffer.
struct Surface {
  V3 p, n;
  double u = 0, v = 0;
  V3 t;          // unit direction of increasing u (zero where it has none)
  double w = 1;  // the bitangent's sign
};

// The pinhole camera is camera.hpp's, shared with positions_from_depth and the reference: the
// ray through a pixel's centre is defined once.
CameraFrame make_camera(const Scene& scene, const Geometry& geo) {
  if (geo.width <= 0 || geo.height <= 0)
    throw InputError(scene.source, "geometry.width", "width and height must be positive");
  return camera_frame(scene.eye, geo.camera, geo.width, geo.height, scene.source, "geometry.camera");
}
// The smallest root above zero of t^2 + 2 b t + cc = 0, or kNoHit. Uses the stable pair
// q = -b -/+ sqrt(b^2 - cc) and cc / q rather than subtracting nearly equal values.
double nearest_positive_root(double b, double cc) {
  const double disc = b * b - cc;
  if (disc < 0) return kNoHit;
  const double sq = std::sqrt(disc);
  const double q = b > 0 ? -b - sq : -b + sq;
  if (q == 0) return kNoHit;  // both roots 0: the ray starts on the sphere, tangentially
  double t0 = q, t1 = cc / q;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > 0) return t0;
  if (t1 > 0) return t1;
  return kNoHit;
}

double hit_sphere(const Object& s, const Ray& r) {
  const V3 oc = r.o - v3(s.center);
  return nearest_positive_root(dot(oc, r.d), dot(oc, oc) - s.radius * s.radius);
}

// Sphere UVs of SPEC s.4, with q = (P - center) / radius.
Surface sphere_surface(const Object& s, V3 p) {
  const V3 q = (1 / s.radius) * (p - v3(s.center));
  Surface out;
  out.p = p;
  out.n = normalize(p - v3(s.center));  // outward, whatever side the eye is on
  out.u = 0.5 + std::atan2(q.x, q.z) / (2 * kPi);
  out.v = 0.5 + std::asin(std::clamp(q.y, -1.0, 1.0)) / kPi;
  // d/dtheta of (sin theta, ., cos theta): u grows along (z, 0, -x); n x T then has the y
  // component x^2 + z^2 >= 0, along increasing v.
  const V3 t{q.z, 0, -q.x};
  if (length(t) > 0) out.t = normalize(t);
  return out;
}

double hit_plane(const Object& pl, const Ray& r) {
  const V3 n = normalize(v3(pl.normal));
  const double denom = dot(r.d, n);
  if (denom == 0) return kNoHit;  // parallel: never hits (or lies in the plane)
  const double t = dot(v3(pl.point) - r.o, n) / denom;
  // clang-tidy 14 reports "narrowing conversion from constant 'double' to 'double'" here (its
  // bug with a constant in a conditional); both operands are double.
  return t > 0 ? t : kNoHit;  // NOLINT(bugprone-narrowing-conversions)
}

// The plane's tangent T: u_axis made perpendicular to n and unit (Gram-Schmidt).
V3 plane_tangent(V3 n, V3 u_axis) {
  V3 t = u_axis - dot(u_axis, n) * n;
  if (length(t) > 1e-12 * length(u_axis)) return normalize(t);
  // u_axis parallel to n: fall back on the world axis least aligned with n.
  const V3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(n[k]) < std::fabs(n[best])) best = k;
  t = axes[best] - dot(axes[best], n) * n;
  return normalize(t);
}

Surface plane_surface(const Object& pl, V3 p) {
  const V3 n = normalize(v3(pl.normal));
  const V3 T = plane_tangent(n, v3(pl.u_axis));
  const V3 B = cross(n, T);
  const V3 rel = p - v3(pl.point);
  return {p, n, dot(rel, T), dot(rel, B), T, 1};
}

// Slab test: the entry distance if above zero, else the exit distance (the eye inside the box).
double hit_box(const Object& b, const Ray& r) {
  double t_near = -kNoHit, t_far = kNoHit;
  for (int k = 0; k < 3; ++k) {
    const double lo = b.min[k], hi = b.max[k], o = r.o[k], d = r.d[k];
    if (d == 0) {
      if (o < lo || o > hi) return kNoHit;  // parallel to this slab and outside it
      continue;
    }
    double t0 = (lo - o) / d, t1 = (hi - o) / d;
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far) return kNoHit;
  if (t_near > 0) return t_near;
  if (t_far > 0) return t_far;
  return kNoHit;
}

// The face the hit point lies closest to decides the normal (see the file's comment for ties).
Surface box_surface(const Object& b, V3 p) {
  int axis = 0;
  bool max_face = false;
  double best = kNoHit;
  for (int k = 0; k < 3; ++k) {
    const double to_min = std::fabs(p[k] - b.min[k]);
    const double to_max = std::fabs(b.max[k] - p[k]);
    if (to_min < best) best = to_min, axis = k, max_face = false;
    if (to_max < best) best = to_max, axis = k, max_face = true;
  }
  Surface out;
  out.p = p;
  double n[3] = {0, 0, 0};
  n[axis] = max_face ? 1 : -1;
  out.n = {n[0], n[1], n[2]};
  // The other two axes, in SPEC's order: x: (z, y); y: (x, z); z: (x, y).
  static constexpr int kUV[3][2] = {{2, 1}, {0, 2}, {0, 1}};
  auto coord = [&](int i) {
    const double extent = b.max[i] - b.min[i];
    return extent != 0 ? (p[i] - b.min[i]) / extent : 0.0;
  };
  out.u = coord(kUV[axis][0]);
  out.v = coord(kUV[axis][1]);
  double t[3] = {0, 0, 0};
  t[kUV[axis][0]] = 1;
  out.t = {t[0], t[1], t[2]};
  out.w = cross(out.n, out.t)[kUV[axis][1]] > 0 ? 1 : -1;
  return out;
}

double hit(const Object& obj, const Ray& r) {
  switch (obj.type) {
    case ObjectType::Sphere:
      return hit_sphere(obj, r);
    case ObjectType::Plane:
      return hit_plane(obj, r);
    case ObjectType::Box:
      return hit_box(obj, r);
  }
  return kNoHit;
}

Surface surface(const Object& obj, V3 p) {
  switch (obj.type) {
    case ObjectType::Sphere:
      return sphere_surface(obj, p);
    case ObjectType::Plane:
      return plane_surface(obj, p);
    case ObjectType::Box:
      return box_surface(obj, p);
  }
  return {};
}

}  // namespace

GBuffer raycast(const Scene& scene) {
  if (!scene.geometry) throw InputError(scene.source, "geometry", "the scene has no geometry to ray-cast");
  const Geometry& geo = *scene.geometry;
  const CameraFrame camera = make_camera(scene, geo);
  const V3 eye = v3(scene.eye);
  for (std::size_t k = 0; k < geo.objects.size(); ++k) {
    const int m = geo.objects[k].material;
    if (m < 0 || std::size_t(m) >= scene.materials.size())
      throw InputError(scene.source, "geometry.objects[" + std::to_string(k) + "].material",
                       "expected a material index below " + std::to_string(scene.materials.size()));
  }

  GBuffer g;
  g.resize(geo.width, geo.height);  // zero planes: a missed pixel is background, material 0
  g.add_tangents();
  for (int y = 0; y < geo.height; ++y) {
    for (int x = 0; x < geo.width; ++x) {
      const Ray ray{eye, v3(camera.ray(x, y))};
      double best = kNoHit;
      const Object* nearest = nullptr;
      for (const Object& obj : geo.objects) {
        const double t = hit(obj, ray);
        if (t < best) best = t, nearest = &obj;  // strictly nearer: the earlier object wins ties
      }
      if (!nearest) continue;
      const Surface s = surface(*nearest, ray.at(best));
      const std::size_t i = std::size_t(y) * std::size_t(geo.width) + std::size_t(x);
      g.px[i] = float(s.p.x), g.py[i] = float(s.p.y), g.pz[i] = float(s.p.z);
      g.nx[i] = float(s.n.x), g.ny[i] = float(s.n.y), g.nz[i] = float(s.n.z);
      g.u0[i] = float(s.u);  // u1, v1 stay empty: uv1 = uv0 (SPEC s.4)
      g.v0[i] = float(s.v);
      g.tx[i] = float(s.t.x), g.ty[i] = float(s.t.y), g.tz[i] = float(s.t.z);
      g.tw[i] = float(s.w);
      g.material[i] = nearest->material;
    }
  }
  return g;
}

GBuffer scene_gbuffer(const Scene& scene, const std::string& layer) {
  if (scene.geometry) return raycast(scene);
  if (scene.gbuffer.empty())
    throw InputError(scene.source, "gbuffer", "the scene has neither `geometry` nor `gbuffer`");
  GBuffer g = read_gbuffer(scene.gbuffer, layer);
  validate_gbuffer(g, scene, scene.gbuffer);
  if (needs_positions(g)) positions_from_depth(scene, g);  // SPEC s.5: depth instead of P
  return g;
}

}  // namespace clshade
