// The pinhole camera of SPEC s.4 (camera.hpp) and position from depth of SPEC s.5
// (positions_from_depth, gbuffer.hpp). Core library: plain double arithmetic, no file I/O.
//
// The ray-caster (raycast.cpp), positions_from_depth and the double reference (reference.cpp)
// all form their rays here, so a depth written from a ray-cast G-buffer rebuilds the same rays.
// The project builds with -ffp-contract=off: the expressions below are evaluated as written, and
// moving them here from raycast.cpp left the ray-caster's output bit for bit the same.
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>

#include "clshade/camera.hpp"
#include "clshade/error.hpp"
#include "clshade/gbuffer.hpp"

namespace clshade {
namespace {

Vec3 operator+(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 operator-(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 operator*(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double length(const Vec3& a) { return std::sqrt(dot(a, a)); }
Vec3 normalize(const Vec3& a) { return (1 / length(a)) * a; }

// SPEC s.5: a depth that is not finite or at least 1e10 (Blender's background) is background.
bool background_depth(float z) { return !std::isfinite(z) || z >= 1e10f; }

}  // namespace

Vec3 CameraFrame::ray(int x, int y) const {
  const double sx = (2 * (x + 0.5) / width - 1) * half_w;
  const double sy = (1 - 2 * (y + 0.5) / height) * half_h;
  return normalize(forward + sx * right + sy * up);
}

CameraFrame camera_frame(const Vec3& eye, const Camera& camera, int width, int height, const std::string& file,
                         const std::string& key) {
  if (width <= 0 || height <= 0)
    throw InputError(file, key,
                     "the image must be at least 1x1 pixels, got " + std::to_string(width) + "x" + std::to_string(height));
  if (!(camera.fov_deg > 0 && camera.fov_deg < 180))
    throw InputError(file, key + ".fov_deg", "expected a field of view in (0, 180) degrees");
  CameraFrame c;
  c.eye = eye;
  const Vec3 view = camera.target - eye;
  if (!(length(view) > 0) || !std::isfinite(length(view)))
    throw InputError(file, key + ".target", "the target must differ from the eye");
  c.forward = normalize(view);
  const Vec3 side = cross(c.forward, camera.up);
  if (!(length(side) > 1e-12 * length(camera.up)))
    throw InputError(file, key + ".up", "up must not be parallel to the view direction");
  c.right = normalize(side);
  c.up = cross(c.right, c.forward);
  c.width = width;
  c.height = height;
  c.half_h = std::tan(camera.fov_deg * std::numbers::pi / 360);
  c.half_w = c.half_h * width / height;
  return c;
}

// P = E + Z r / (r . f) per pixel, in double, rounded to float once per component.
//
// Precision of the float positions. Given the depth the file holds, each component is the double
// value rounded to nearest: |P_k - exact_k| <= 2^-24 |exact_k| (plus the double evaluation's
// 1e-16 relative). That bound is relative to the distance from the world's origin, not from the
// eye: a surface 1e7 from the origin is placed to within 0.5 units however close the camera is,
// so what the kernels compute from float P (V = (E - P) / |E - P|, L for a near light) can be off
// by 2^-24 |P| / |E - P| radians, which a depth G-buffer far from the origin makes large. The
// double reference therefore rebuilds P from the depth itself (reference.cpp), so that comparing
// the kernels with it measures this rounding too. The depth's own quantisation is on top of it and
// is relative to the distance from the eye: 2^-24 |P - E| for a float channel, 2^-11 |P - E| for
// half (a half depth places a point 10 units away to within 5e-3). A depth large enough that
// float(P) overflows gives an infinite P: background.
void positions_from_depth(const Scene& scene, GBuffer& g) {
  const std::size_t n = g.pixels();
  if (g.depth.size() != n)
    throw InputError(scene.source, "depth",
                     "the G-buffer's depth plane has " + std::to_string(g.depth.size()) + " values; expected " +
                         std::to_string(n) + " (" + std::to_string(g.width) + "x" + std::to_string(g.height) + ")");
  if (!scene.camera)
    throw InputError(scene.source, "camera",
                     "missing: the G-buffer gives depth instead of position, and rebuilding P needs the scene's "
                     "top-level \"camera\" (SPEC s.5)");
  g.px.assign(n, 0.0f);
  g.py.assign(n, 0.0f);
  g.pz.assign(n, 0.0f);
  if (n == 0) return;
  const CameraFrame cam = camera_frame(scene.eye, *scene.camera, g.width, g.height, scene.source, "camera");
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(g.width) + std::size_t(x);
      const float z = g.depth[i];
      if (background_depth(z)) {  // a NaN position: background for the kernels and is_background()
        g.px[i] = g.py[i] = g.pz[i] = kNaN;
        continue;
      }
      const Vec3 r = cam.ray(x, y);
      const Vec3 P = scene.eye + (double(z) / dot(r, cam.forward)) * r;
      g.px[i] = float(P[0]);
      g.py[i] = float(P[1]);
      g.pz[i] = float(P[2]);
    }
  }
}

}  // namespace clshade
