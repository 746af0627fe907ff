#pragma once
// Light culling by reach (kernels/cull.cl): the lights' culling planes, the reach that the
// --light-cutoff budget gives lights without a range, the tiles' boxes, headers and lists on
// the device, the list launches and the statistics they count. The shading kernel reads the
// lists through heads() and lists(); everything else about culling lives here, so that another
// culling scheme replaces this class alone.
#include <cstddef>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/frame_stats.hpp"
#include "clshade/scene.hpp"
#include "device_array.hpp"
#include "frame_geometry.hpp"

namespace clshade::detail {

class DeviceScene;

class LightCuller {
 public:
  // The culling kernels of a program, checked against the device's limits; made before
  // anything changes (Renderer's use_config) and taken by adopt().
  struct Kernels {
    cl::Kernel bounds, lists, offsets, blocks, reach;
    std::size_t group = 64, scan_group = 1;
  };
  static Kernels kernels(Context& context, const cl::Program& program);

  explicit LightCuller(Context& context) : context_(context) {}
  ~LightCuller() { wait_all(); }
  LightCuller(LightCuller&&) = delete;

  void adopt(Kernels k) { kernels_ = std::move(k); }
  void set_cutoff(double eps) { cutoff_ = eps; }
  double cutoff() const { return cutoff_; }
  // The planes of the scene's point lights and spots, their reaches (ranges, and the cutoff's
  // budget) and the scene's reach statistics; after the scene's lights, materials and textures.
  void upload_planes(const DeviceScene& scene);
  // Throws Error where the planes of these lights would pass the device's largest allocation;
  // before anything changes.
  void check_planes(const std::vector<Light>& lights) const;
  // Whether a frame of this scene is culled, with culling switched on: some point or spot light
  // has a reach.
  bool any_reach() const { return reach_.lights_with_reach > 0; }
  void reach_stats(SceneStats& s) const;

  // The culling buffers of one band of CULL_TILE rows of a `width`-pixel frame at most (every
  // light in every tile's list): slices keep theirs within list_limit_bytes().
  static std::size_t band_bytes(std::size_t width, int n_point, int n_spot);
  // The most bytes a slice's culling buffer may take: the device's largest allocation, and
  // list offsets within an int.
  static std::size_t list_limit_bytes(const DeviceLimits& limits);

  // Enqueues the boxes and lists of one slice after `wait` (may be null): the count pass, the
  // offsets, a blocking read of the list total (the list buffer grows to it before the fill
  // pass), the fill pass. The frame's statistics go to `counters` (layout.h's C_ slots).
  // Returns the first and last kernels' events.
  struct Launch {
    cl::Event bounds, lists;
    std::size_t tiles = 0;
  };
  Launch enqueue(const Slice& slice, int n_point, int n_spot, const cl::Buffer& counters,
                 const std::vector<cl::Event>* wait);
  // The statistics pass (pixel_reach) over a slice whose lists enqueue() made, after its
  // shading: the lights that reach each surface pixel, into `counters`' C_REACH_ slots.
  void enqueue_reach(const Slice& slice, int n_point, int n_spot, const cl::Buffer& counters);
  const cl::Buffer& heads() const { return tile_heads_; }
  const cl::Buffer& lists() const { return tile_lists_; }
  // The bytes the list buffer holds (its capacity, kept between frames).
  std::size_t list_bytes() const { return tile_list_ints_ * sizeof(cl_int); }

  // A collected frame's culling statistics from its counter lines and the events of its first
  // and last culling kernels (the lights that reach a pixel where out.reach_counted).
  static void fold(const std::vector<cl_int>& lines, int n_point, int n_spot, const cl::Event& first,
                   const cl::Event& last, CullStats& out);

  std::size_t buffers_created() const { return buffers_created_; }
  void wait_all() noexcept {
    if (planes_.written() != nullptr) planes_.written.wait();
  }

 private:
  void grow_tile_buffers(std::size_t tiles, std::size_t blocks, int n_point, int n_spot);

  Context& context_;
  Kernels kernels_;
  double cutoff_ = 0;
  SceneStats reach_;  // its reach fields
  DeviceArray planes_;
  std::vector<float> staging_;
  cl_int total_ = 0;  // the read-back list total of the last slice
  cl::Buffer tile_box_, tile_heads_, tile_groups_, block_groups_, tile_lists_;
  std::size_t tile_box_tiles_ = 0, tile_group_words_ = 0, block_group_words_ = 0, tile_list_ints_ = 0;  // capacities
  std::size_t buffers_created_ = 0;
};

}  // namespace clshade::detail
