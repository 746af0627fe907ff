// The renderer: the steps of a frame over its parts (host/core/*.hpp). What the parts hold and
// how they serve a frame is theirs; here is only the order of things and the decisions that
// need more than one part (whether a frame is culled, how it is sliced, when to rebuild).
#include "clshade/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "clshade/camera.hpp"
#include "device_frame.hpp"
#include "device_scene.hpp"
#include "frame_geometry.hpp"
#include "frame_ring.hpp"
#include "host_frame.hpp"
#include "layout.hpp"
#include "light_culler.hpp"
#include "scene_check.hpp"
#include "shading_kernel.hpp"

namespace clshade {

using detail::FrameRing;
using detail::LightCuller;
using detail::Slice;

struct Renderer::Parts {
  explicit Parts(Context& c) : context(c), scene(c), culler(c), host(c), ring(c), kernel(c) {}

  Context& context;
  detail::DeviceScene scene;
  LightCuller culler;
  detail::HostFrame host;
  FrameRing ring;
  detail::ShadingKernel kernel;
  int lanes = 16;  // pinned for the renderer's life
  bool culling = true;
  bool cull_efficiency = false;  // the statistics pass after each culled slice (pixel_reach)
  std::array<double, 16> inverse_vp{};  // the DepthNDC layout's matrix
  bool inverse_vp_set = false;
  bool rebuilt = false;
  std::size_t rebuilds = 0;
  std::size_t sub_buffers = 0;  // made for sliced device frames
  mutable FrameStats stats;

  // A frame being launched: its slot, and the decisions made for it at its start.
  struct Launch {
    FrameRing::Slot* slot = nullptr;
    bool cull = false;
    bool first = false;  // the first launch of the kernel in use
  };

  const KernelConfig& config() const { return kernel.config(); }
  // Where the kernel's coordinates have their origin. The world's for position planes. Where P
  // comes from depth, the eye's: P - E is what depth gives (Z r, or the inverse view-projection
  // with the eye's translation folded in), so the kernel never rounds P itself to float, and
  // the lights are uploaded as Q - E, computed in double. A surface, its lights and the eye 1e7
  // from the world's origin then keep the accuracy they have near it.
  Vec3 origin() const {
    return config().layout.position == GBufferLayout::Position::Planes ? Vec3{0, 0, 0} : scene.scene().eye;
  }
  // Whether frames read the G-buffer's tangent planes (host_frame.hpp).
  bool reads_tangents() const { return detail::reads_tangents(config(), scene.scene()); }
  bool will_cull() const {
    return culling && culler.any_reach() && scene.n_point() + scene.n_spot() > 0 &&
           config().precision != Precision::Fp64;
  }

  void use_config(const KernelConfig& config) {
    detail::ShadingKernel::Built built = detail::ShadingKernel::build(context, config);
    // Nothing has changed yet: a failure above leaves the renderer as it was.
    culler.adopt(std::move(built.cull));
    kernel.adopt(std::move(built));
  }
  KernelConfig derive(const Scene& s) const {
    KernelConfig c = kernel_config(s, context, config().variant, config().precision);
    c.lanes = lanes;
    c.packets_per_item = config().packets_per_item;
    c.layout = config().layout;
    return c;
  }
  void adopt_config(const Scene& s) {
    KernelConfig c = derive(s);
    rebuilt = c.build_options() != config().build_options();
    if (rebuilt) {
      use_config(c);  // a BuildError leaves the renderer as it was
      ++rebuilds;
    } else {
      kernel.config() = std::move(c);  // same kernel; the materials' loop numbers (case_of) may still differ
    }
  }
  void upload_lights(const std::vector<Light>& lights) {
    scene.upload_lights(lights, origin());
    culler.upload_planes(scene);
  }
  void check_layout(const Scene& s) const;
  int slice_rows(int width, int height, std::size_t quantum, std::size_t own_image_bytes_per_pixel) const;
  Launch begin_frame(int rows, std::size_t slices);
  void launch_slice(const Launch& f, const Slice& slice, PixelFormat format, const std::vector<cl::Event>* wait);
  FrameRing::Slot& launch_host(const GBuffer& g, void* image, PixelFormat format, bool sync);
  FrameRing::Slot& launch_device(const DeviceGBuffer& g, const cl::Buffer* planes, const cl::Buffer& rgba,
                                 PixelFormat format, const std::vector<cl::Event>* wait, bool sync);
  const FrameStats& refresh() const;
};

// --- The scene ------------------------------------------------------------------------------

Renderer::Renderer(Context& context, const Scene& scene) : Renderer(context, scene, Variant::Specialised) {}

Renderer::Renderer(Context& context, const Scene& scene, Variant variant)
    : Renderer(context, scene, kernel_config(scene, context, variant)) {}

Renderer::Renderer(Context& context, const Scene& scene, const KernelConfig& config)
    : p_(std::make_unique<Parts>(context)) {
  cl_command_queue_properties props = 0;
  check(context.queue().getInfo(CL_QUEUE_PROPERTIES, &props), "clGetCommandQueueInfo(CL_QUEUE_PROPERTIES)");
  if (props & CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE)
    throw Error(
        "Renderer: the context's command queue has CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE set in its "
        "CL_QUEUE_PROPERTIES; clshade orders its uploads, launches and read-backs by the queue and needs an "
        "in-order queue (make the Context with a queue created without that property)");
  validate_scene(scene);
  p_->lanes = config.lanes;
  p_->kernel.config() = config;  // check_layout() reads the layout and precision asked for
  p_->check_layout(scene);
  p_->scene.check_lights(scene.lights);
  p_->culler.check_planes(scene.lights);
  p_->use_config(config);
  p_->scene.set_frame_constants(scene);  // first: the eye is the lights' origin where P comes from depth
  p_->scene.upload_lights(scene.lights, p_->origin());
  p_->scene.upload_materials(scene.materials, p_->config().case_of, p_->config().custom_models);
  p_->scene.upload_textures(scene.textures, true);
  p_->culler.upload_planes(p_->scene);  // after the lights, materials and textures are in
}

Renderer::Renderer(Renderer&&) noexcept = default;

// The parts wait for their own outstanding commands as they go: the ring for its read-backs,
// the scene and the culler for the writes from their staging memory.
Renderer::~Renderer() = default;

void Renderer::update(const Scene& scene) {
  validate_scene(scene);
  p_->check_layout(scene);
  p_->scene.check_lights(scene.lights);
  p_->culler.check_planes(scene.lights);
  p_->adopt_config(scene);
  p_->scene.set_frame_constants(scene);
  p_->scene.upload_lights(scene.lights, p_->origin());
  p_->scene.upload_materials(scene.materials, p_->config().case_of, p_->config().custom_models);
  p_->scene.upload_textures(scene.textures, false);
  p_->culler.upload_planes(p_->scene);
}

// What the renderer's G-buffer layout needs (GBufferLayout): a camera for position from depth,
// and float position planes in the modes that read positions otherwise. Checked before anything
// changes.
void Renderer::Parts::check_layout(const Scene& s) const {
  const GBufferLayout& l = config().layout;
  // The interleaved targets hold position, normal and the uvs, no tangent (docs/DECISIONS.md):
  // a lit material with a normal or bump map is refused rather than shaded without its map.
  if (l.interleaved_half)
    for (std::size_t k = 0; k < s.materials.size(); ++k) {
      const Material& m = s.materials[k];
      if (!m.lit || !m.needs_tangent()) continue;
      throw InputError(s.source, detail::element_key("materials", k) + (m.normal_map.texture >= 0 ? ".normal_map" : ".bump_map"),
                       "needs the G-buffer's tangent, which the interleaved half RGBA targets "
                       "(GBufferLayout::interleaved_half) do not carry; shade this scene from float planes");
    }
  if (config().precision == Precision::Fp64 && !(l == GBufferLayout{}))
    throw Error("GBufferLayout: the fp64 mode reads float position, normal and uv planes only");
  if (l.position == GBufferLayout::Position::Planes) return;
  if (l.interleaved_half || config().precision == Precision::HalfGBuffer)
    throw Error("GBufferLayout: position from depth needs float planes, not half ones (interleaved targets or "
                "the half-gbuffer mode)");
  if (l.position == GBufferLayout::Position::Depth) {
    if (!s.camera)
      throw InputError(s.source, "camera",
                       "missing: the renderer rebuilds P from depth (GBufferLayout::Position::Depth), which needs "
                       "the scene's top-level \"camera\" (SPEC s.5)");
    (void)camera_frame(s.eye, *s.camera, 1, 1, s.source, "camera");  // its own checks
  }
}

void Renderer::set_inverse_view_projection(const std::array<double, 16>& m) {
  for (double v : m)
    if (!std::isfinite(v)) throw InputError(p_->scene.scene().source, "inverse_view_projection", "expected 16 finite numbers");
  p_->inverse_vp = m;
  p_->inverse_vp_set = true;
}

void Renderer::set_eye(const Vec3& eye) {
  for (double v : eye)
    if (!std::isfinite(v)) throw InputError(p_->scene.scene().source, "eye", "expected 3 finite numbers");
  p_->scene.set_eye(eye);
  // The lights are held relative to the eye (origin()): written again, into the same buffers.
  if (p_->config().layout.position != GBufferLayout::Position::Planes) p_->upload_lights(p_->scene.scene().lights);
}

void Renderer::set_lights(const std::vector<Light>& lights) {
  // The scene as held has everything but the texels, which check_fields does not look at.
  Scene s = p_->scene.scene();
  s.lights = lights;
  detail::check_fields(s, s.source);
  p_->scene.check_lights(lights);
  p_->culler.check_planes(lights);
  const std::vector<int> old_cases = p_->config().case_of;
  p_->adopt_config(s);
  p_->scene.upload_lights(lights, p_->origin());
  // A rebuild that replaced a hand-made config may number the materials' loops otherwise.
  if (p_->config().case_of != old_cases)
    p_->scene.upload_materials(p_->scene.scene().materials, p_->config().case_of, p_->config().custom_models);
  p_->culler.upload_planes(p_->scene);
}

void Renderer::set_light_cutoff(double eps) {
  if (!(eps >= 0 && std::isfinite(eps)))
    throw InputError("", "light cutoff", "expected a finite number >= 0 (linear output units), got " + std::to_string(eps));
  p_->culler.set_cutoff(eps);
  p_->culler.upload_planes(p_->scene);
}

double Renderer::light_cutoff() const { return p_->culler.cutoff(); }
void Renderer::set_culling(bool on) { p_->culling = on; }
void Renderer::set_cull_efficiency(bool on) { p_->cull_efficiency = on; }
bool Renderer::cull_efficiency() const { return p_->cull_efficiency; }
void Renderer::set_opaque_background(bool on) { p_->scene.set_opaque_background(on); }
bool Renderer::opaque_background() const { return p_->scene.opaque_background(); }
bool Renderer::culling() const { return p_->culling; }
const KernelConfig& Renderer::config() const { return p_->config(); }
std::size_t Renderer::outstanding() const { return p_->ring.outstanding(); }

// --- A frame's steps ------------------------------------------------------------------------

// Rows per launch of a width x height frame: all of them where the frame fits one launch's
// pixels (ContextOptions::max_launch_pixels, at most kMaxLaunchPixels), the device's largest
// allocation for the image's bytes where the renderer makes the frame's buffers (its bytes a
// pixel given, else 0), and for the culling lists of its tiles; else the most rows that fit, a
// multiple of `quantum` (itself a multiple of the culling tile's rows).
int Renderer::Parts::slice_rows(int width, int height, std::size_t quantum, std::size_t own_image_bytes_per_pixel) const {
  const DeviceLimits& lim = context.limits();
  const size_t w = size_t(width);
  size_t pixels = std::min(lim.max_launch_pixels, kMaxLaunchPixels);
  const size_t bpp = own_image_bytes_per_pixel;
  if (bpp > 0) pixels = std::min(pixels, lim.max_alloc_bytes / bpp);
  size_t rows = pixels / w;
  size_t band_bytes = 0;  // the culling buffers of one band of tiles
  if (will_cull()) {
    band_bytes = LightCuller::band_bytes(w, scene.n_point(), scene.n_spot());
    rows = std::min(rows, LightCuller::list_limit_bytes(lim) / band_bytes * size_t(layout::CULL_TILE));
  }
  if (rows >= size_t(height)) return height;
  rows = rows / quantum * quantum;
  if (rows == 0)
    throw Error("a frame " + std::to_string(width) + " pixels wide cannot be sliced: its smallest slice of " +
                std::to_string(quantum) + " rows has " + std::to_string(quantum * w) + " pixels (a launch takes " +
                std::to_string(lim.max_launch_pixels) + ") and needs " + std::to_string(quantum * w * bpp) +
                " bytes of image and " + std::to_string(quantum / layout::CULL_TILE * band_bytes) +
                " of culling lists per buffer (CL_DEVICE_MAX_MEM_ALLOC_SIZE " + std::to_string(lim.max_alloc_bytes) +
                ")");
  return int(rows);
}

// A frame's first step: its slot, whether it is culled, and its result's launch fields.
Renderer::Parts::Launch Renderer::Parts::begin_frame(int rows, std::size_t slices) {
  Launch f;
  f.slot = &ring.begin(scene.n_point(), scene.n_spot(), scene.scene().materials.size());
  f.cull = will_cull();
  f.first = kernel.first_launch();
  FrameResult& r = f.slot->result;
  r.slices = slices;
  r.slice_rows = rows;
  r.cull.culled = f.cull;
  r.cull.reach_counted = f.cull && cull_efficiency;
  return f;
}

// One launch over a slice: the culling kernels where the frame is culled, then the shading
// kernel, in the in-order queue. Slices are whole bands of culling tiles (but for the last), so
// each slice's tiles are the frame's.
void Renderer::Parts::launch_slice(const Launch& f, const Slice& slice, PixelFormat format,
                                   const std::vector<cl::Event>* wait) {
  FrameRing::Slot& slot = *f.slot;
  const std::vector<cl::Event>* shade_wait = wait && !wait->empty() ? wait : nullptr;
  detail::ShadingKernel::Lists lists;
  if (f.cull) {
    const LightCuller::Launch l = culler.enqueue(slice, scene.n_point(), scene.n_spot(), slot.counters, shade_wait);
    slot.result.cull.tiles += l.tiles;
    if (slot.cull() == nullptr) slot.cull = l.bounds;
    slot.cull_end = l.lists;
    slot.result.cull.list_bytes = culler.list_bytes();
    shade_wait = nullptr;  // the in-order queue runs the shading after the culling kernels
    lists = {&culler.heads(), &culler.lists()};
  }
  slot.kernels.push_back(kernel.enqueue(slice, scene, f.cull ? &lists : nullptr, slot.counters, format, shade_wait));
  // After the shading kernel, whose end closes the frame's device time (but for the slices
  // before the last, which the next slice's culling follows).
  if (slot.result.cull.reach_counted) culler.enqueue_reach(slice, scene.n_point(), scene.n_spot(), slot.counters);
}

// A frame of the caller's device buffers: one launch where it fits, else slices over
// sub-buffers whose origins (row0 * width * bytes a value, for 2-, 4- and 16-byte values) are
// multiples of CL_DEVICE_MEM_BASE_ADDR_ALIGN, as clCreateSubBuffer requires.
FrameRing::Slot& Renderer::Parts::launch_device(const DeviceGBuffer& g, const cl::Buffer* planes, const cl::Buffer& rgba,
                                                PixelFormat format, const std::vector<cl::Event>* wait, bool sync) {
  const size_t w = size_t(g.width), n = w * size_t(g.height);
  const size_t value_bytes = detail::plane_value_bytes(config());
  const size_t align = context.limits().base_align_bytes;
  size_t quantum = layout::CULL_TILE;
  for (size_t v : {value_bytes, sizeof(cl_int), bytes_per_pixel(format)})
    quantum = std::lcm(quantum, align / std::gcd(align, w * v));
  const int rows = slice_rows(g.width, g.height, quantum, 0);
  const size_t slices = (size_t(g.height) + size_t(rows) - 1) / size_t(rows);
  const detail::FramePlacement placement =
      detail::frame_placement(config().layout, scene, inverse_vp, g.width, g.height);
  const Launch f = begin_frame(rows, slices);
  if (slices == 1) {
    launch_slice(f, Slice{g.width, g.height, 0, g.height, planes, rgba, &placement}, format, wait);
  } else {
    const bool tangents = reads_tangents();
    for (size_t s = 0; s < slices; ++s) {
      const size_t row0 = s * size_t(rows), h = std::min(size_t(rows), size_t(g.height) - row0);
      cl::Buffer sub[detail::kInputPlanes];
      for (int k = 0; k < detail::kInputPlanes; ++k) {
        // The tangent's stand-ins (no role reads them) share uv0's sub-buffer.
        if (k >= detail::kFirstTangentPlane && k < detail::kMaterialPlane && !tangents) {
          sub[k] = sub[detail::kU0Plane];
          continue;
        }
        sub[k] = detail::sub_rows(planes[k], w, row0, h, k == detail::kMaterialPlane ? sizeof(cl_int) : value_bytes,
                                  "clCreateSubBuffer(G-buffer plane)");
        ++sub_buffers;
      }
      const cl::Buffer out = detail::sub_rows(rgba, w, row0, h, bytes_per_pixel(format), "clCreateSubBuffer(image)");
      ++sub_buffers;
      launch_slice(f, Slice{g.width, int(h), int(row0), g.height, sub, out, &placement}, format,
                   s == 0 ? wait : nullptr);
    }
  }
  ring.end(*f.slot, n, f.first, sync);
  return *f.slot;
}

// --- Frames ---------------------------------------------------------------------------------

Image Renderer::shade(const GBuffer& gbuffer) {
  Image image;
  shade(gbuffer, image);
  return image;
}

namespace {
template <class T>
void fit_image(BasicImage<T>& image, int width, int height) {
  const size_t n = size_t(width) * size_t(height) * 4;
  if (image.width != width || image.height != height || image.rgba.size() != n) {
    image.width = width;
    image.height = height;
    image.rgba.assign(n, T(0));
  }
}
}  // namespace

void Renderer::shade(const GBuffer& g, Image& image) {
  collect();
  p_->host.check_frame(g, PixelFormat::RGBA32F, p_->config(), p_->inverse_vp_set, p_->reads_tangents());
  fit_image(image, g.width, g.height);
  shade_host(g, image.rgba.data(), PixelFormat::RGBA32F);
}

void Renderer::shade(const GBuffer& g, ImageHalf& image) {
  collect();
  p_->host.check_frame(g, PixelFormat::RGBA16F, p_->config(), p_->inverse_vp_set, p_->reads_tangents());
  fit_image(image, g.width, g.height);
  shade_host(g, image.rgba.data(), PixelFormat::RGBA16F);
}

void Renderer::shade(const GBuffer& g, Image8& image) {
  collect();
  p_->host.check_frame(g, PixelFormat::SRGBA8, p_->config(), p_->inverse_vp_set, p_->reads_tangents());
  fit_image(image, g.width, g.height);
  shade_host(g, image.rgba.data(), PixelFormat::SRGBA8);
}

// A checked host frame into `image`, width * height pixels of `format`: launched, and with
// `sync` waited for and collected.
FrameRing::Slot& Renderer::Parts::launch_host(const GBuffer& g, void* image, PixelFormat format, bool sync) {
  const size_t bpp = bytes_per_pixel(format);
  const int rows = slice_rows(g.width, g.height, layout::CULL_TILE, bpp);
  const size_t slices = (size_t(g.height) + size_t(rows) - 1) / size_t(rows);
  const detail::FramePlacement placement = detail::frame_placement(config().layout, scene, inverse_vp, g.width, g.height);
  try {
    const Launch f = begin_frame(rows, slices);
    // The slot's own buffers for a frame in flight; shade()'s set for a frame waited for.
    const size_t set = sync ? detail::HostFrame::kSyncSet : 1 + size_t(f.slot - &ring.slot(0));
    host.stage(set, g, config(), reads_tangents());
    for (size_t s = 0; s < slices; ++s) {
      const detail::HostFrame::Buffers b = host.slice(set, g, config(), reads_tangents(), s, rows, image, bpp);
      const int row0 = int(s) * rows, h = std::min(rows, g.height - row0);
      launch_slice(f, Slice{g.width, h, row0, g.height, b.in, b.out, &placement}, format, nullptr);
      if (host.in_place()) f.slot->host_images.emplace_back(b.out, size_t(h) * size_t(g.width) * bpp);
      else f.slot->image_read = host.read_back(set, g, s, rows, image, bpp);
    }
    ring.end(*f.slot, g.pixels(), f.first, sync);
    if (sync) ring.wait(*f.slot);
    return *f.slot;
  } catch (...) {
    // The writes above may still read the caller's memory, and reads write it: not after this returns.
    context.queue().finish();
    throw;
  }
}

void Renderer::shade_host(const GBuffer& g, void* image, PixelFormat format) {
  p_->launch_host(g, image, format, true);
  try {
    collect();
  } catch (const InputError& e) {
    // The device counts bad material indices; the host's own G-buffer says where the first is.
    if (e.key() != "mat") throw;
    const int n_materials = int(p_->scene.scene().materials.size());
    for (size_t i = 0; i < g.pixels(); ++i)
      if ((g.material[i] < 0 || g.material[i] >= n_materials) && !is_background(g, i))
        throw InputError(e.file(), e.key(),
                         e.problem() + "; the first at (" +
                             std::to_string(i % size_t(g.width)) + ", " + std::to_string(i / size_t(g.width)) +
                             ") is " + std::to_string(g.material[i]));
    throw;
  }
}

template <class T>
cl::Event Renderer::enqueue_host(const GBuffer& g, BasicImage<T>& image, PixelFormat format) {
  p_->host.check_frame(g, format, p_->config(), p_->inverse_vp_set, p_->reads_tangents());
  fit_image(image, g.width, g.height);
  return p_->launch_host(g, image.rgba.data(), format, false).kernels.back();
}

cl::Event Renderer::enqueue(const GBuffer& g, Image& image) { return enqueue_host(g, image, PixelFormat::RGBA32F); }
cl::Event Renderer::enqueue(const GBuffer& g, ImageHalf& image) { return enqueue_host(g, image, PixelFormat::RGBA16F); }
cl::Event Renderer::enqueue(const GBuffer& g, Image8& image) { return enqueue_host(g, image, PixelFormat::SRGBA8); }

void Renderer::shade(const DeviceGBuffer& g, const cl::Buffer& rgba, PixelFormat format) {
  collect();
  cl::Buffer planes[detail::kInputPlanes];
  detail::check_device_gbuffer(g, rgba, format, p_->config(), p_->inverse_vp_set, p_->reads_tangents(), planes);
  p_->ring.wait(p_->launch_device(g, planes, rgba, format, nullptr, true));
  collect();
}

cl::Event Renderer::enqueue(const DeviceGBuffer& g, const cl::Buffer& rgba, const std::vector<cl::Event>& wait,
                            PixelFormat format) {
  cl::Buffer planes[detail::kInputPlanes];
  detail::check_device_gbuffer(g, rgba, format, p_->config(), p_->inverse_vp_set, p_->reads_tangents(), planes);
  return p_->launch_device(g, planes, rgba, format, &wait, false).kernels.back();
}

std::vector<FrameResult> Renderer::collect() { return p_->ring.collect(); }

// --- Statistics -----------------------------------------------------------------------------

// Assembled from the parts when asked: each part keeps its own figures.
const FrameStats& Renderer::Parts::refresh() const {
  FrameStats& s = stats;
  s.frame = ring.last();
  s.scene.lights = scene.scene().lights.size();
  s.scene.materials = scene.scene().materials.size();
  culler.reach_stats(s.scene);
  s.scene.light_cutoff = culler.cutoff();
  s.kernel = kernel.stats();
  s.kernel.device = context.info().platform + ": " + context.info().name;
  s.kernel.first_launch_ms = ring.first_launch_ms();
  const DeviceLimits& lim = context.limits();
  s.limits = {lim.max_alloc_bytes, lim.max_launch_pixels, lim.fp64};
  s.lifetime.rebuilt = rebuilt;
  s.lifetime.rebuilds = rebuilds;
  s.lifetime.frames = ring.launched();
  s.lifetime.buffers_created = scene.buffers_created() + culler.buffers_created() + host.buffers_created() +
                               ring.buffers_created() + kernel.buffers_created() + sub_buffers;
  s.lifetime.texture_uploads = scene.texture_uploads();
  return s;
}

const FrameStats& Renderer::stats() const { return p_->refresh(); }

}  // namespace clshade
