#pragma once
// A frame in host memory as the device sees it: the G-buffer's planes and the image, used in
// place by a CPU device (CL_MEM_USE_HOST_PTR buffers over the caller's memory, kept while the
// address and size stay) or copied to and from device buffers elsewhere; the half-gbuffer
// mode's half planes; the checks a host frame passes before anything is allocated.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "frame_geometry.hpp"

// Where a host frame's image becomes current: FrameRing::wait() maps and unmaps an in-place
// image, or waits for the copied path's read-back, once the frame's kernels are done.

namespace clshade::detail {

class HostFrame {
 public:
  // In place where the device is a CPU, unless CLSHADE_HOST_BUFFERS=copy is in the environment.
  explicit HostFrame(Context& context);
  HostFrame(HostFrame&&) = delete;

  // The frame's checks: its planes as the layout reads them, and the host memory it needs (the
  // caller's planes, its image, the half planes). Throws InputError naming the plane or bytes.
  // `tangents`: the frame reads the tangent planes (reads_tangents()).
  void check_frame(const GBuffer& g, PixelFormat format, const KernelConfig& config, bool inverse_vp_set,
                   bool tangents) const;
  // Buffers come in sets: set 0 serves shade(), set 1 + k the frame ring's slot k, so that
  // frames in flight never share one and a loop over the same G-buffers and images makes none.
  static constexpr std::size_t kSyncSet = 0;
  // The half-gbuffer mode's planes of set `set`, rounded from the float planes once per frame.
  void stage(std::size_t set, const GBuffer& g, const KernelConfig& config, bool tangents);
  // Slice `s` of a frame shaded in slices of `rows` rows: its kInputPlanes input buffers (written, or in
  // place marked current) and its image's buffer over `image` (width * height pixels of `bpp`
  // bytes). The copied path uses one set of buffers for every slice.
  struct Buffers {
    cl::Buffer in[kInputPlanes];
    cl::Buffer out;
  };
  Buffers slice(std::size_t set, const GBuffer& g, const KernelConfig& config, bool tangents, std::size_t s, int rows,
                void* image, std::size_t bpp);
  // After slice `s`'s kernel: its rows read back where copied (the read's event; null in place).
  cl::Event read_back(std::size_t set, const GBuffer& g, std::size_t s, int rows, void* image, std::size_t bpp);

  bool in_place() const { return in_place_; }
  std::size_t buffers_created() const { return buffers_created_; }

 private:
  // A host G-buffer plane or image as the device sees it.
  struct Plane {
    const void* ptr = nullptr;
    std::size_t bytes = 0;
    cl::Buffer buffer;
  };
  static constexpr int kImage = kInputPlanes;  // the image's index among a slice's planes
  const cl::Buffer& plane(std::size_t set, std::size_t slice, int k, const void* ptr, std::size_t bytes,
                          cl_mem_flags access);

  Context& context_;
  bool in_place_ = true;
  std::vector<std::vector<std::array<Plane, kInputPlanes + 1>>> planes_;  // per set, per slice (one on the copied path)
  std::vector<std::array<std::vector<std::uint16_t>, kFloatPlanes>> half_planes_;  // per set
  std::size_t buffers_created_ = 0;
};

// The float planes the kernel reads from a host G-buffer, in its argument order, as the
// configuration gives them: where a plane is not read (nz with octahedral normals, py and pz
// with position from depth, the tangent without normal or bump maps) another plane of the same
// size stands in, and px is the depth plane. Empty u1 and v1 (uv1 = uv0) are u0 and v0.
std::array<const std::vector<float>*, kFloatPlanes> host_float_planes(const GBuffer& g, const KernelConfig& config,
                                                                     bool tangents);

// Whether a frame of `scene` reads the tangent planes: the kernel has normal or bump maps (the
// general variant always has) and some lit material of the scene uses one.
bool reads_tangents(const KernelConfig& config, const Scene& scene);

}  // namespace clshade::detail
