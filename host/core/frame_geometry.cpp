#include "frame_geometry.hpp"

#include "clshade/camera.hpp"
#include "device_scene.hpp"

namespace clshade::detail {

FramePlacement frame_placement(const GBufferLayout& layout, const DeviceScene& scene,
                               const std::array<double, 16>& inverse_vp, int width, int frame_height) {
  FramePlacement f;
  const Scene& s = scene.scene();
  if (layout.position == GBufferLayout::Position::Depth) {
    const CameraFrame cam = camera_frame(s.eye, *s.camera, width, frame_height, s.source, "camera");
    // sx = (2 (x + 0.5) / W - 1) half_w = ax x + bx, sy = (1 - 2 (y + 0.5) / H) half_h = ay y + by
    // (camera.cpp's ray), and r / (r . f) = f + sx right + sy up: right and up are unit and
    // perpendicular to f. In double, each coefficient rounded to float once.
    const double W = width, H = frame_height;
    const double ax = 2 * cam.half_w / W, bx = (1 / W - 1) * cam.half_w;
    const double ay = -2 * cam.half_h / H, by = (1 - 1 / H) * cam.half_h;
    for (size_t k = 0; k < 3; ++k) {
      f.recon_hi.s[k] = float(cam.forward[k] + bx * cam.right[k] + by * cam.up[k]);
      f.recon_hi.s[4 + k] = float(ax * cam.right[k]);
      f.recon_hi.s[8 + k] = float(ay * cam.up[k]);
    }
  } else if (layout.position == GBufferLayout::Position::DepthNDC) {
    // The eye's translation folded in, in double: rows 0-2 minus E times row 3 give P - E
    // (Renderer's origin()).
    std::array<double, 16> m = inverse_vp;
    for (size_t i = 0; i < 3; ++i)
      for (size_t j = 0; j < 4; ++j) m[4 * i + j] -= s.eye[i] * inverse_vp[12 + j];
    for (size_t k = 0; k < 16; ++k) split(m[k], f.recon_hi.s[k], f.recon_lo.s[k]);
  }
  if (layout.position == GBufferLayout::Position::Planes) {
    f.eye_hi = scene.eye_hi();
    f.eye_lo = scene.eye_lo();
  }
  return f;
}

}  // namespace clshade::detail
