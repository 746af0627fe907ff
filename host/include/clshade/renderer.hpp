#pragma once
// The deferred lighting pass: a scene uploaded to a device, shading G-buffers into images, frame
// after frame. The scene's frame state (eye, lights, ambient, background, material colours,
// textures) can change between frames without a rebuild; only a change of what the kernel
// variant depends on (KernelConfig::build_options()) builds, or takes from the cache, another
// kernel.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/scene.hpp"

namespace clshade {

// A G-buffer the caller already holds on the device, structure of arrays: each buffer holds
// width * height values, row 0 the top row. Position, normal and uv planes are float (half in
// the half-gbuffer precision mode, Precision::HalfGBuffer); material is int32. uv1 planes may
// be left null: then uv1 = uv0. The renderer's GBufferLayout (kernel_config.hpp) may say
// otherwise: octahedral normals in nx and ny (nz null), or three interleaved half RGBA targets
// in px, nx and u0.
struct DeviceGBuffer {
  int width = 0;
  int height = 0;
  cl::Buffer px, py, pz, nx, ny, nz, u0, v0, u1, v1, material;
};

struct FrameStats {
  // The last frame collected: by shade(), or by collect() (or a later shade()) after enqueue().
  std::size_t pixels = 0;
  std::size_t background_pixels = 0;  // counted by the kernel
  double kernel_ms = 0;  // from OpenCL profiling events (0 if the queue has no profiling)

  // The scene as last given (constructor, update(), set_lights()).
  std::size_t lights = 0;
  std::size_t materials = 0;

  // The kernel in use.
  std::string device;
  int lanes = 0;
  std::string build_options;
  double build_ms = 0;   // getting the program when the renderer was made or last rebuilt (0: from memory)
  std::string program_source;  // "built", "memory cache" or "disk cache"
  // The first launch of the kernel in use: PoCL compiles a kernel's work-group function at its
  // first launch (and caches that itself), so this is part of the cost of a new variant. Wall
  // time from enqueueing to the counters' read-back when shade() made that launch; from the
  // profiling events (queued to end) when enqueue() did.
  double first_launch_ms = 0;

  // The per-frame API.
  bool rebuilt = false;      // the last update() or set_lights() changed the kernel variant
  std::size_t rebuilds = 0;  // how many changes of the scene did, since the renderer was made
  std::size_t frames = 0;    // frames launched (shade() and enqueue()), since the renderer was made
  // OpenCL buffers this renderer created, since it was made: its scene arrays and counters at
  // construction, a scene array grown past its capacity, host G-buffer planes and images whose
  // address or size changed. A steady frame loop leaves it unchanged.
  std::size_t buffers_created = 0;
  std::size_t texture_uploads = 0;  // writes of the textures to the device (1 at construction)
  // Light culling (kernels/cull.cl) in the last frame: its tiles of 16 x 16 pixels and the most
  // point lights and spots a tile's lists hold (a tile reached by more takes every light of that
  // type). Not culled where it is off (set_culling), or where no point or spot light has a reach.
  bool culled = false;
  std::size_t tiles = 0, tile_capacity = 0, spot_tile_capacity = 0;
  // Of a culled frame, over its surface tiles (those with a surface pixel; the others shade
  // nothing): how many there were, the fewest, mean and most point and spot lights their pixels
  // take, and the share of the scene's point and spot lights left out, on average.
  std::size_t surface_tiles = 0, tile_lights_min = 0, tile_lights_max = 0;
  double tile_lights_mean = 0, culled_share = 0;
  double cull_ms = 0;  // building the boxes and lists on the device (profiling events; else 0)
  // Slicing (docs/ROBUSTNESS.md): the last frame was shaded in `slices` launches of `slice_rows`
  // rows (the last one may be shorter); 1 and the frame's height where it fit one launch. The
  // counters above (pixels, background pixels, tiles, the tile statistics) are the frame's, summed
  // over its slices; kernel_ms runs from the first slice's first kernel to the last one's end.
  std::size_t slices = 0;
  int slice_rows = 0;
  // The device's limits the renderer works within (Context::limits(), options applied).
  std::size_t max_alloc_bytes = 0, max_launch_pixels = 0;
  std::size_t work_group_size = 0;  // work-items per group of the shading kernel
  bool fp64 = false;                // the device has double precision (the kernels need none)
  // The scene's reaches: point and spot lights with a range, or with a finite reach from the
  // light cutoff's budget (set_light_cutoff), and the shortest and longest reach among them.
  std::size_t lights_with_reach = 0;
  double reach_min = 0, reach_max = 0;
};

// Thread safety: a Renderer is used by one thread at a time (no call of it may overlap another,
// const ones included). Renderers on one Context may run on different threads: the context's
// program cache is locked, every renderer has its own kernel object and buffers, and each waits
// only for its own commands' events. They share the context's command queue (OpenCL makes
// enqueueing thread-safe), so their commands run one after another in the order enqueued; a
// Context per thread, over the same cl::Context, gives each its own queue.
// Context::set_disk_cache() is not locked: call it before the context is shared.
//
// The context's queue must be in order: the renderer relies on it to order its uploads, its
// launches and their read-backs without events between them. A queue with
// CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE in its CL_QUEUE_PROPERTIES is refused at construction.
//
// Holds a reference to its Context, which must outlive it. Movable (not while another thread
// uses it), not copyable. The destructor waits for the renderer's outstanding frames.
class Renderer {
 public:
  // Builds (or takes from the context's cache) the kernel for the scene, in `variant`
  // (Specialised by default), and uploads its lights, materials and textures. Throws InputError
  // on an invalid scene, Error if the context's queue is out of order.
  Renderer(Context& context, const Scene& scene);
  Renderer(Context& context, const Scene& scene, Variant variant);
  // With an explicit configuration, used as given until the first change of the scene. The
  // configuration pins the lanes and the variant: update() and set_lights() derive the features
  // from the new scene as kernel_config(scene, context, config.variant) with config.lanes, and
  // rebuild if that gives other build options than the kernel in use. So an explicit config that
  // kernel_config() made (other lanes allowed) is kept through changes of the frame state; a
  // hand-edited feature set is replaced, with a rebuild reported in FrameStats, by the first
  // update() or set_lights().
  Renderer(Context& context, const Scene& scene, const KernelConfig& config);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  Renderer& operator=(Renderer&&) = delete;

  // --- Changing the scene between frames -------------------------------------------------------
  // Takes the new scene's frame state: eye, ambient, background, lights (any count and fields),
  // materials (any count and fields) and textures. Validates it first (validate_scene: throws
  // InputError and changes nothing). Rebuilds only if the variant's build options for the new
  // scene differ from the current ones (a light type or specular model appearing or going, a
  // constant shininess changing, the attenuation becoming per light, one material becoming
  // several, ...); stats().rebuilt says whether it did. The light count is never part of the
  // variant. Lights and materials are written into the existing device buffers
  // (enqueueWriteBuffer), which grow geometrically when they are too small. Textures are written
  // only if they differ from the ones on the device, compared by value: what would be uploaded
  // (size, filter, wrap, flip_y and every texel as a float, bit for bit); the path and colour
  // space are not looked at. A scene's geometry and gbuffer path are not used (only validated).
  //
  // A CLError part-way (an upload or a build that OpenCL refuses) may leave part of the new
  // state taken; a BuildError leaves the old kernel in use.
  //
  // Frames enqueued before an update() shade with the scene as it was when they were enqueued.
  // The renderer keeps its own copy of the scene (textures as the float texels uploaded): the
  // caller's scene may change or go away after the call.
  void update(const Scene& scene);
  // Cheaper changes: no texture comparison, no material upload (but for a rebuild that
  // renumbers the materials' constant loops). set_eye() never rebuilds; set_lights() rebuilds
  // when update() with those lights would. Both validate first (InputError, nothing changed).
  void set_eye(const Vec3& eye);
  void set_lights(const std::vector<Light>& lights);
  // Light culling by reach (on by default): per tile of 16 x 16 pixels, only the point lights
  // whose range reaches the tile's positions, and the spots whose range and cone do, are shaded;
  // the image is the same bit for bit (see kernels/cull.cl). Off: every pixel takes every light
  // (for tests and benchmarks). The fp64 precision mode never culls (its kernel takes every
  // light at every pixel), so set_light_cutoff() has no effect there.
  void set_culling(bool on) { culling_ = on; }
  bool culling() const { return culling_; }
  // The error budget for lights without a range (0, the default: none; they are never culled).
  // With eps > 0, each point or spot light without a range is culled as if it had the reach
  // beyond which its largest possible contribution to any channel of any pixel is below eps, in
  // linear output units: f_att(d) max_c(Ip_c R_c) < eps, where R_c is the largest response of a
  // lit material of the scene, kd_c times its largest texel (1 without textures) plus ks_c
  // (Phong's and Blinn-Phong's S is at most 1; a spot's cone factor too). Where no finite reach
  // exists the light is not culled: attenuation with c2 = c3 = 0 and c1 < that largest
  // contribution / eps, or any lit Cook-Torrance material (S grows without bound at grazing
  // view). A pixel's value then differs from the unculled one by at most eps times the number
  // of such lights culled at it, plus float rounding. Throws InputError for a negative or
  // non-finite eps.
  void set_light_cutoff(double eps);
  // The inverse view-projection matrix of the DepthNDC layout (GBufferLayout::Position),
  // row-major: world (x, y, z, w) = m * (ndc_x, ndc_y, d, 1). Frame state, like the eye (no
  // rebuild); must be set before the first frame of such a renderer. Throws InputError (key
  // "inverse_view_projection") for a non-finite entry.
  void set_inverse_view_projection(const std::array<double, 16>& m);
  double light_cutoff() const { return light_cutoff_; }

  // --- Synchronous frames ----------------------------------------------------------------------
  // Host memory in, host memory out. On a CPU device the G-buffer's planes and the image are
  // used in place by the device (CL_MEM_USE_HOST_PTR): no copy. The buffer objects over them are
  // kept from frame to frame and made again only when a plane's address or size changes (so
  // keep the same GBuffer and Image from frame to frame). Elsewhere, and on a CPU device with
  // CLSHADE_HOST_BUFFERS=copy in the environment when the renderer was made, device buffers are
  // made once (again only when a larger G-buffer comes) and written each frame. Throws
  // InputError if a surface pixel's material index is out of range. First collects the frames
  // that enqueue() left outstanding, so it throws their errors (collect()) before shading.
  //
  // Frames of any size the host holds: a frame whose image would exceed the device's largest
  // allocation, or whose pixels exceed a launch's (Context::limits()), is shaded in slices of
  // whole rows, a multiple of the culling tile's 16 rows: the same image, bit for bit. In place,
  // each slice has its own buffers over the planes at its row (kept from frame to frame like the
  // whole planes'); copied, one set of slice-sized device buffers takes each slice in turn. A
  // frame whose G-buffer, image (and half planes) need more than the host's memory
  // (DeviceLimits::max_host_bytes) throws InputError (key "gbuffer") naming the bytes, before
  // anything is allocated or enqueued.
  Image shade(const GBuffer& gbuffer);
  // The same into `image` (resized if its size differs): a caller that shades many frames
  // keeps one image, and tests poison it before the launch.
  void shade(const GBuffer& gbuffer, Image& image);
  // The same in the other output formats (PixelFormat, image.hpp), encoded on the device: half
  // RGBA (above 65504 clamped) and 8-bit RGBA with sRGB colour, bit for bit write_image()'s PNG
  // bytes for the float image.
  void shade(const GBuffer& gbuffer, ImageHalf& image);
  void shade(const GBuffer& gbuffer, Image8& image);

  // Device buffers in and out, no copy: `rgba` must hold width * height float4 (RGBA). Waits
  // for the kernel to finish. Throws InputError if a surface pixel's material index is out of
  // range (the pixel is shaded with material 0 meanwhile). Collects outstanding frames first.
  // A frame beyond a launch's pixels is shaded in slices over sub-buffers of the caller's
  // (clCreateSubBuffer, made per frame and counted in buffers_created), whose heights are
  // multiples of 16 rows that also put each slice's origin on CL_DEVICE_MEM_BASE_ADDR_ALIGN.
  // `format` says what `rgba` holds: width * height pixels of bytes_per_pixel(format) each.
  void shade(const DeviceGBuffer& gbuffer, const cl::Buffer& rgba, PixelFormat format = PixelFormat::RGBA32F);

  // --- Asynchronous frames ---------------------------------------------------------------------
  // Enqueues the frame on the context's queue and returns without waiting: the kernel runs after
  // the events in `wait` and after everything enqueued on the queue before (it is in order). The
  // returned event completes when `rgba` is written; until then the caller must not write the
  // G-buffer's buffers nor use `rgba` otherwise (OpenCL keeps the buffers alive meanwhile). The
  // frame's counters (background pixels, bad material indices) are read back by a non-blocking
  // read into a ring of slots: up to kFramesInFlight frames are outstanding; enqueueing one more
  // waits for the oldest's read-back.
  //
  // How errors reach the caller:
  //  - Wrong arguments (a null plane, a buffer shorter than width * height values, an empty or
  //    too large G-buffer) throw InputError from enqueue() itself; nothing is enqueued.
  //  - An OpenCL call that fails while enqueueing throws CLError from enqueue().
  //  - A surface pixel whose material index is out of range in the caller's buffers is found on
  //    the device: the kernel shades it with material 0 and counts it. collect() (or the next
  //    shade(), which calls it) throws InputError (key "mat") once it has waited for every
  //    outstanding frame: the message names the first such frame by its number (frames are
  //    numbered from 1 in launch order; FrameStats::frames is the latest) and its count of
  //    pixels, and how many frames and pixels were bad in all. The frames are collected all the
  //    same: the renderer stays usable and the next collect() reports only newer frames.
  //  - A command that fails on the device (a negative execution status) throws CLError from the
  //    call that waits for it: collect(), shade(), enqueue() reusing its slot, or update() /
  //    set_lights() waiting for an upload's staging memory.
  // Returns the event of the kernel (of the last slice's, for a sliced frame: the queue is in
  // order, so the whole of `rgba` is written when it completes); waiting for it does not collect
  // the statistics.
  cl::Event enqueue(const DeviceGBuffer& gbuffer, const cl::Buffer& rgba, const std::vector<cl::Event>& wait = {},
                    PixelFormat format = PixelFormat::RGBA32F);
  // Waits for every outstanding frame, folds their counters into stats() (pixels, background,
  // kernel time: the latest frame's) and throws as said above. Returns stats().
  const FrameStats& collect();
  std::size_t outstanding() const { return std::size_t(launched_frames_ - collected_frames_); }
  static constexpr std::size_t kFramesInFlight = 4;

  const FrameStats& stats() const { return stats_; }
  const KernelConfig& config() const { return config_; }
  Variant variant() const { return config_.variant; }

 private:
  // A device array of the scene (lights of one type, materials, texture info, texels): a buffer
  // of `capacity` bytes, and the event of the last write from its host staging memory, which
  // must stay unchanged until that write is done.
  struct Array {
    cl::Buffer buffer;
    std::size_t capacity = 0;
    cl::Event written;
  };
  // One frame's counters on the device and their host copy, in flight or collected: lines of
  // ints, one per group of work-groups, so that the device's threads do not fight over one cache
  // line with atomic adds (their layout: kernels/layout.h, COUNTER_LINES).
  struct Slot {
    cl::Buffer counters;
    std::vector<cl_int> lines;  // sized once, at construction
    cl_int counts[2] = {0, 0};  // background pixels, bad material indices: the lines summed
    cl::Event kernel, read;             // the last slice's kernel; the counters' read-back
    std::vector<cl::Event> kernels;     // every slice's kernel, first to last
    cl::Event cull;      // the first culling kernel where the frame was culled: kernel_ms starts there
    cl::Event cull_end;  // the last culling kernel
    int n_point = 0, n_spot = 0;  // the frame's light counts, for the tile statistics
    std::size_t frame = 0, pixels = 0, materials = 0;
    bool pending = false;  // launched, not yet collected
    bool waited = false;   // its kernel and read are done
    bool first = false, sync = false;
    std::chrono::steady_clock::time_point start, done;
  };
  // A host G-buffer plane or image as the device sees it.
  struct HostPlane {
    const void* ptr = nullptr;
    std::size_t bytes = 0;
    cl::Buffer buffer;
  };
  struct Bad {
    std::size_t frames = 0, pixels = 0, first_frame = 0, first_pixels = 0, first_materials = 0;
    bool first_sync = false;
  };

  void use_config(const KernelConfig& config);
  KernelConfig derive(const Scene& scene) const;
  void adopt_config(const Scene& scene);  // the rebuild decision
  void upload_lights(const std::vector<Light>& lights);
  void upload_materials(const std::vector<Material>& list);
  void upload_textures(const std::vector<Texture>& textures, bool force);
  void upload_cull_planes();  // after the lights, materials and textures are in
  void set_frame_constants(const Scene& scene);
  void write(Array& array, const void* data, std::size_t bytes, std::size_t min_bytes, const char* what);
  const cl::Buffer& host_plane(std::size_t slice, int k, const void* ptr, std::size_t bytes, cl_mem_flags access);
  void check_device_gbuffer(const DeviceGBuffer& g, const cl::Buffer& rgba, PixelFormat format, cl::Buffer* planes) const;
  void check_host_frame(const GBuffer& g, PixelFormat format) const;
  std::array<const std::vector<float>*, 10> host_float_planes(const GBuffer& g) const;
  void check_layout(const Scene& scene) const;  // the layout's needs of the scene (a camera)
  // Where the kernel's coordinates have their origin. The world's for position planes. Where P
  // comes from depth, the eye's: P - E is what depth gives (Z r, or the inverse view-projection
  // with the eye's translation folded in), so the kernel never rounds P itself to float, and
  // the lights are uploaded as Q - E, computed in double. A surface, its lights and the eye 1e7
  // from the world's origin then keep the accuracy they have near it.
  Vec3 origin() const {
    return config_.layout.position == GBufferLayout::Position::Planes ? Vec3{0, 0, 0} : scene_.eye;
  }
  // Bytes a pixel of a device G-buffer's float plane: 4, 2 for half planes, 8 for a half RGBA target.
  std::size_t plane_value_bytes() const {
    return config_.layout.interleaved_half ? 8 : config_.precision == Precision::HalfGBuffer ? 2 : 4;
  }
  void shade_host(const GBuffer& g, void* image, PixelFormat format);
  void check_lights(const std::vector<Light>& lights) const;  // against the device's largest allocation
  bool will_cull() const {
    return culling_ && any_reach_ && n_point_ + n_spot_ > 0 && config_.precision != Precision::Fp64;
  }
  int slice_rows(int width, int height, std::size_t quantum, std::size_t own_image_bytes_per_pixel) const;
  Slot& launch_device(const DeviceGBuffer& g, const cl::Buffer* planes, const cl::Buffer& rgba, PixelFormat format,
                      const std::vector<cl::Event>* wait, bool sync);
  Slot& begin_frame(int rows, std::size_t slices);
  void launch_slice(Slot& slot, int width, int rows, int row0, const cl::Buffer* planes, const cl::Buffer& rgba,
                    PixelFormat format, const std::vector<cl::Event>* wait);
  void end_frame(Slot& slot, std::size_t pixels, bool sync);
  void wait_read(Slot& slot);
  void fold(Slot& slot);
  void wait_all() noexcept;

  Context& context_;
  KernelConfig config_;
  int lanes_ = 16;        // pinned for the renderer's life
  bool in_place_ = true;  // host planes used in place (CL_MEM_USE_HOST_PTR)
  cl::Kernel kernel_;
  cl::Kernel tile_bounds_, tile_lights_;  // kernels/cull.cl
  bool culling_ = true;
  double light_cutoff_ = 0;
  bool any_reach_ = false;  // some point or spot light has a finite reach: the frame is culled
  float max_texel_ = 0;     // the largest R, G or B of the uploaded texels (for the cutoff)
  size_t cull_group_ = 64;  // work-group size of the culling kernels
  cl::Buffer tile_box_, tile_counts_, tile_lists_;
  cl::Buffer srgb_table_;  // the SRGBA8 output's thresholds (kernels/output.cl), made once
  std::size_t tile_box_tiles_ = 0, tile_list_ints_ = 0;  // their capacities
  size_t work_group_size_ = 1;
  bool launched_ = false;  // the kernel in use has been launched

  // The scene as last given, without the texels (for set_lights()' checks and the variant).
  Scene scene_;
  Array point_lights_, directional_lights_, spot_lights_, materials_, texture_info_, texels_;
  // The point lights' and spots' positions, 1/reach and cones as planes padded to multiples of
  // 16, for the culling kernel's 16-light vector tests (kernels/cull.cl).
  Array cull_lights_;
  std::vector<float> point_staging_, directional_staging_, spot_staging_, material_staging_, cull_staging_;
  std::vector<cl_int4> info_staging_;     // also what is on the device: compared by update()
  std::vector<cl_float4> texel_staging_;  // likewise
  int n_point_ = 0, n_directional_ = 0, n_spot_ = 0;
  float eye_hi_[3] = {0, 0, 0}, eye_lo_[3] = {0, 0, 0};
  float ambient_[3] = {0, 0, 0}, background_[3] = {0, 0, 0};
  std::array<double, 16> inverse_vp_{};  // the DepthNDC layout's matrix
  bool inverse_vp_set_ = false;
  int frame_height_ = 0;  // the frame being launched (slices need the whole frame's for P)

  // Per slice (one for an unsliced frame, and on the copied path): 10 float planes, material, image.
  std::vector<std::array<HostPlane, 12>> host_planes_;
  std::array<std::vector<std::uint16_t>, 10> half_planes_;  // the half-gbuffer mode's planes
  std::unique_ptr<std::array<Slot, kFramesInFlight>> slots_;  // on the heap: reads land there
  unsigned long long launched_frames_ = 0, collected_frames_ = 0;
  Bad bad_;
  FrameStats stats_;
};

}  // namespace clshade
