#pragma once
// The deferred lighting pass: a scene uploaded to a device, shading G-buffers into images, frame
// after frame. The scene's frame state (eye, lights, ambient, background, material colours,
// textures) can change between frames without a rebuild; only a change of what the kernel
// variant depends on (KernelConfig::build_options()) builds, or takes from the cache, another
// kernel.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/frame_stats.hpp"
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
  // The tangent (SPEC s.5) as float planes (half in the half-gbuffer mode) of width * height
  // values: x, y, z and the bitangent's sign w. Read only where the scene's lit materials use a
  // normal or bump map, and then all four are required (null: an InputError naming T.X, or
  // T.W). May be null otherwise. The interleaved half layout carries no tangent: a renderer in
  // that layout refuses such a scene.
  cl::Buffer tx, ty, tz, tw;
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
  void set_culling(bool on);
  bool culling() const;
  // The culling-efficiency figure (off by default): after each culled frame's shading, a
  // statistics pass counts the lights that reach each surface pixel (CullStats::pixel_reach,
  // beside pixel_lights, the lights its list gives it). Outside the frame's timed kernels where
  // it is one launch; it adds about a pass of the lists over the frame.
  void set_cull_efficiency(bool on);
  bool cull_efficiency() const;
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
  double light_cutoff() const;
  // Background pixels get alpha 1 instead of SPEC s.6's 0 (their colour is the scene's
  // `background` either way): for images composited as they are. Frame state: no rebuild.
  void set_opaque_background(bool on);
  bool opaque_background() const;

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
  // Host memory in, host memory out, without waiting: the frame is enqueued as above, its image
  // (resized where its size differs) complete once collect() has returned (or a later shade()
  // or a full ring's enqueue() has folded it). The G-buffer and the image must stay alive and
  // unchanged until then: an animation alternates two of each, and each slot of the ring keeps
  // its own buffers over the memory it was given (made again only when an address or size
  // changes), so a loop over the same G-buffers and images makes none after its first frames.
  // Checks and errors as shade()'s. Returns the last slice's kernel event.
  cl::Event enqueue(const GBuffer& gbuffer, Image& image);
  cl::Event enqueue(const GBuffer& gbuffer, ImageHalf& image);
  cl::Event enqueue(const GBuffer& gbuffer, Image8& image);
  // Waits for every outstanding frame and returns each one's statistics (FrameResult: its
  // counts, its shading and culling times apart), oldest first; stats().frame is then the
  // latest. Throws as said above, once every frame is folded (their results are then lost but
  // for stats().frame).
  std::vector<FrameResult> collect();
  std::size_t outstanding() const;
  static constexpr std::size_t kFramesInFlight = 4;

  const FrameStats& stats() const;
  const KernelConfig& config() const;
  Variant variant() const { return config().variant; }

 private:
  // The parts a frame is made of (host/core/): the scene on the device, the light culler, the
  // host frame, the ring of frames in flight and the shading kernel; and the steps of a frame
  // over them (renderer.cpp).
  struct Parts;
  void shade_host(const GBuffer& g, void* image, PixelFormat format);
  template <class T>
  cl::Event enqueue_host(const GBuffer& g, BasicImage<T>& image, PixelFormat format);
  std::unique_ptr<Parts> p_;
};

}  // namespace clshade
