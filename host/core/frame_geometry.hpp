#pragma once
// One launch's share of a frame, as the culling and shading kernels both take it: its rows,
// its input planes and output, and the constants that place its pixels in the kernel's
// coordinates (the eye, and the reconstruction of P from depth).
#include <array>

#include "clshade/kernel_config.hpp"
#include "clshade/scene.hpp"
#include "clshade/opencl.hpp"

namespace clshade::detail {

class DeviceScene;

// Where the kernel's pixels are: their eye and the reconstruction of P from depth.
struct FramePlacement {
  // The eye in the kernel's coordinates: at their origin where P comes from depth.
  cl_float4 eye_hi{}, eye_lo{};
  // Position from depth (kernels/gbuffer.cl): the ray's r = C + x A + y B for the whole frame's
  // size, or the inverse view-projection as float pairs; zeros for position planes.
  cl_float16 recon_hi{}, recon_lo{};
};
FramePlacement frame_placement(const GBufferLayout& layout, const DeviceScene& scene,
                               const std::array<double, 16>& inverse_vp, int width, int frame_height);

// A frame's input planes in the kernel's argument order: px py pz nx ny nz u0 v0 u1 v1 (as the
// layout gives them), the tangent's tx ty tz tw (uv0's u0 standing in for each where no role
// reads them), then the material plane.
constexpr int kFloatPlanes = 14;
constexpr int kInputPlanes = 15;
constexpr int kMaterialPlane = 14;
constexpr int kFirstTangentPlane = 10;
constexpr int kU0Plane = 6;

struct Slice {
  int width = 0, rows = 0, row0 = 0;
  int frame_height = 0;      // the whole frame's: slices need it for P
  const cl::Buffer* planes;  // kInputPlanes, in the order above
  cl::Buffer out;
  const FramePlacement* placement;
};

}  // namespace clshade::detail
