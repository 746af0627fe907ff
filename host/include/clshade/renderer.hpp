#pragma once
// The deferred lighting pass: a scene uploaded to a device, shading G-buffers into images.
#include <cstddef>
#include <string>

#include "clshade/context.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/scene.hpp"

namespace clshade {

// A G-buffer the caller already holds on the device, structure of arrays: each buffer holds
// width * height values, row 0 the top row. Position, normal and uv planes are float; material
// is int32. uv1 planes may be left null: then uv1 = uv0.
struct DeviceGBuffer {
  int width = 0;
  int height = 0;
  cl::Buffer px, py, pz, nx, ny, nz, u0, v0, u1, v1, material;
};

struct FrameStats {
  std::size_t pixels = 0;
  std::size_t background_pixels = 0;  // counted by the kernel
  std::size_t lights = 0;
  std::size_t materials = 0;
  std::string device;
  int lanes = 0;
  std::string build_options;
  double build_ms = 0;   // getting the program when the renderer was made (0: from memory)
  std::string program_source;  // "built", "memory cache" or "disk cache"
  // The first launch's wall time: PoCL compiles a kernel's work-group function at its first
  // launch (and caches that itself), so this is part of the cost of a new variant.
  double first_launch_ms = 0;
  double kernel_ms = 0;  // the last launch, from OpenCL profiling events
};

// Holds a reference to its Context, which must outlive it.
class Renderer {
 public:
  // Builds (or takes from the context's cache) the kernel for the scene and uploads its
  // lights, materials and textures. Throws InputError on an invalid scene.
  Renderer(Context& context, const Scene& scene);
  Renderer(Context& context, const Scene& scene, const KernelConfig& config);

  // Host memory in, host memory out. On a CPU device the G-buffer's planes and the image are
  // used in place by the device (CL_MEM_USE_HOST_PTR): no copy. Throws InputError if a surface
  // pixel's material index is out of range.
  Image shade(const GBuffer& gbuffer);
  // The same into `image` (resized if its size differs): a caller that shades many frames
  // keeps one image, and tests poison it before the launch.
  void shade(const GBuffer& gbuffer, Image& image);

  // Device buffers in and out, no copy: `rgba` must hold width * height float4 (RGBA). Waits
  // for the kernel to finish. Throws InputError if a surface pixel's material index is out of
  // range (the pixel is shaded with material 0 meanwhile).
  void shade(const DeviceGBuffer& gbuffer, const cl::Buffer& rgba);

  const FrameStats& stats() const { return stats_; }
  const KernelConfig& config() const { return config_; }

 private:
  void launch(int width, int height, const cl::Buffer* planes, const cl::Buffer& rgba);

  Context& context_;
  KernelConfig config_;
  cl::Kernel kernel_;
  cl::Buffer point_lights_, directional_lights_, spot_lights_, materials_, texture_info_, texels_, counters_;
  size_t work_group_size_ = 1;
  bool launched_ = false;
  int n_point_ = 0, n_directional_ = 0, n_spot_ = 0;
  float eye_hi_[3] = {0, 0, 0}, eye_lo_[3] = {0, 0, 0};
  float ambient_[3] = {0, 0, 0}, background_[3] = {0, 0, 0};
  FrameStats stats_;
};

}  // namespace clshade
