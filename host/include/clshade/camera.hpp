#pragma once
// The pinhole camera of SPEC section 4, shared by the ray-caster (geometry.camera) and by
// position from depth (SPEC s.5, the scene's top-level camera): one definition of the ray
// through a pixel's centre, so that a depth G-buffer rebuilds exactly the rays that were cast.
// Double precision throughout; core library (no file I/O).
#include <string>

#include "clshade/scene.hpp"

namespace clshade {

struct CameraFrame {
  Vec3 eye{0, 0, 0};
  Vec3 forward{0, 0, -1};  // unit: from the eye toward the target (SPEC s.5's f)
  Vec3 right{1, 0, 0};     // unit
  Vec3 up{0, 1, 0};        // unit, perpendicular to forward and right
  double half_w = 0, half_h = 0;  // tan of half the horizontal and vertical fields of view
  int width = 0, height = 0;

  // The unit direction of the ray through the centre (x + 0.5, y + 0.5) of pixel (x, y),
  // y = 0 the top row: normalize(forward + sx right + sy up).
  Vec3 ray(int x, int y) const;
};

// The frame of a camera at `eye` for a width x height image. Throws InputError naming `file`
// and `key` + ".fov_deg" / ".target" / ".up" (`key` is "geometry.camera" or "camera") for a
// field of view outside (0, 180), a target at the eye or an up along the view; and `key` itself
// for a non-positive width or height.
CameraFrame camera_frame(const Vec3& eye, const Camera& camera, int width, int height, const std::string& file,
                         const std::string& key);

}  // namespace clshade
