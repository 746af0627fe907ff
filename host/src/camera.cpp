// The pinhole camera of SPEC s.4 (camera.hpp). Core library: plain double arithmetic, no file I/O.
//
// The ray-caster (raycast.cpp) forms its rays here.
// The project builds with -ffp-contract=off: the expressions below are evaluated as written, and
// moving them here from raycast.cpp left the ray-caster's output bit for bit the same.
#include <cmath>
#include <numbers>

#include "clshade/camera.hpp"
#include "clshade/error.hpp"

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

}  // namespace clshade
