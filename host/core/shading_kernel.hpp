#pragma once
// The shading kernel in use: its program (from the context's cache, built where missing), the
// work-group size it runs in, the sRGB8 output's table, and the binding of a frame's arguments
// by kernels/layout.h's parameter list.
#include <cstddef>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/frame_stats.hpp"
#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "frame_geometry.hpp"
#include "light_culler.hpp"

namespace clshade::detail {

class DeviceScene;

class ShadingKernel {
 public:
  // A configuration's program and kernels, checked against the device's limits. Nothing of a
  // renderer changes until adopt(): a failure leaves it as it was.
  struct Built {
    KernelConfig config;
    cl::Kernel kernel;
    LightCuller::Kernels cull;
    std::size_t work_group_size = 1;
    KernelStats stats;  // all but device and first_launch_ms
  };
  static Built build(Context& context, const KernelConfig& config);

  explicit ShadingKernel(Context& context);
  ShadingKernel(ShadingKernel&&) = delete;

  void adopt(Built built);
  const KernelConfig& config() const { return config_; }
  KernelConfig& config() { return config_; }
  const KernelStats& stats() const { return stats_; }
  // The kernel in use has not been launched yet (its first launch compiles its work-group code).
  bool first_launch() const { return !launched_; }
  std::size_t buffers_created() const { return buffers_created_; }

  // The tile lists a culled slice reads (LightCuller's headers and lists).
  struct Lists {
    const cl::Buffer* heads = nullptr;
    const cl::Buffer* lists = nullptr;
  };
  // Binds one slice's arguments and enqueues it after `wait` (may be null); `lists` null where
  // the frame is not culled. Returns the kernel's event.
  cl::Event enqueue(const Slice& slice, const DeviceScene& scene, const Lists* lists, const cl::Buffer& counters,
                    PixelFormat format, const std::vector<cl::Event>* wait);

 private:
  Context& context_;
  KernelConfig config_;
  cl::Kernel kernel_;
  std::size_t work_group_size_ = 1;
  KernelStats stats_;
  bool launched_ = false;
  cl::Buffer srgb_table_;  // the SRGBA8 output's thresholds (kernels/output.cl), made once
  std::size_t buffers_created_ = 0;
};

}  // namespace clshade::detail
