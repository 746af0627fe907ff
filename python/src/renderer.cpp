// clshade.Renderer: a Renderer over numpy G-buffers. Planar float32 planes on a CPU device are
// the device's buffers themselves (CL_MEM_USE_HOST_PTR over the arrays' memory, through the
// DeviceGBuffer call); interleaved ones, and every frame on another device, are copied into a
// host GBuffer the renderer keeps (its planes keep their addresses from frame to frame).
#include "renderer.hpp"

#include <cstring>
#include <utility>

#include "clshade/error.hpp"
#include "clshade/kernel_config.hpp"

namespace clshade::python {

namespace {

Variant parse_variant(const std::string& name) {
  if (name == "specialised") return Variant::Specialised;
  if (name == "general") return Variant::General;
  throw InputError("", "variant", "\"" + name + "\": expected specialised or general");
}

}  // namespace

PyRenderer::PyRenderer(PyContext& context, const Scene& scene, const std::string& variant, const std::string& precision)
    : context_(context), scene_(scene), variant_(parse_variant(variant)) {
  if (!parse_precision(precision, &precision_))
    throw InputError("", "precision",
                     "\"" + precision + "\": expected precise, fast, poly-pow, schlick-pow, half-gbuffer or fp64");
  // As `clshade render` does: a scene with a top-level camera comes with a depth G-buffer
  // (SPEC s.5), whose positions the kernel rebuilds; the half-gbuffer and fp64 modes read
  // position planes, which the host makes from the depth.
  const bool depth_kernel = scene.camera && precision_ != Precision::HalfGBuffer && precision_ != Precision::Fp64;
  make(depth_kernel ? GBufferLayout::Position::Depth : GBufferLayout::Position::Planes);
}

void PyRenderer::make(GBufferLayout::Position position) {
  KernelConfig config = kernel_config(scene_, context_.context, variant_, precision_);
  config.layout.position = position;
  auto r = std::make_unique<Renderer>(context_.context, scene_, config);
  r->set_culling(culling_);
  r->set_light_cutoff(light_cutoff_);
  r->set_opaque_background(opaque_background_);
  renderer_ = std::move(r);
  position_ = position;
}

Renderer& PyRenderer::live() {
  if (!renderer_) throw InputError("", "renderer", "closed: make a new clshade.Renderer");
  return *renderer_;
}

void PyRenderer::close() {
  const std::lock_guard<std::mutex> lock(mutex_);
  renderer_.reset();
}

void PyRenderer::update(const Scene& scene) {
  const std::lock_guard<std::mutex> lock(mutex_);
  live().update(scene);
  scene_ = scene;
}

FrameChange PyRenderer::apply(const Scene& next) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const FrameChange c = apply_frame(live(), scene_, next);
  scene_ = next;
  return c;
}

void PyRenderer::change(const py::dict& changes) {
  const std::lock_guard<std::mutex> lock(mutex_);
  Scene s = with_overrides(scene_, changes);
  apply_frame(live(), scene_, s);
  scene_ = std::move(s);
}

void PyRenderer::set_culling(bool on) {
  const std::lock_guard<std::mutex> lock(mutex_);
  live().set_culling(on);
  culling_ = on;
}

void PyRenderer::set_light_cutoff(double eps) {
  const std::lock_guard<std::mutex> lock(mutex_);
  live().set_light_cutoff(eps);
  light_cutoff_ = eps;
}

void PyRenderer::set_opaque_background(bool on) {
  const std::lock_guard<std::mutex> lock(mutex_);
  live().set_opaque_background(on);
  opaque_background_ = on;
}

py::object PyRenderer::stats() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return from_json(stats_json(live().stats()));
}

py::object PyRenderer::config() {
  const std::lock_guard<std::mutex> lock(mutex_);
  const KernelConfig& c = live().config();
  py::dict d;
  d["build_options"] = c.build_options();
  d["describe"] = c.describe();
  d["variant"] = c.variant == Variant::General ? "general" : "specialised";
  d["precision"] = precision_name(c.precision);
  d["depth"] = c.layout.position == GBufferLayout::Position::Depth;
  return d;
}

// Called with the GIL released and the mutex held.
void PyRenderer::shade_frame(const FrameArrays& f, void* image, PixelFormat format) {
  // Which kernel this frame needs: the depth one where it gives depth and the scene a camera
  // (the precision modes that read position planes apart); the planes one otherwise (a depth
  // G-buffer then gets its positions on the host, or the InputError naming `camera`).
  const bool modes_with_planes = precision_ == Precision::HalfGBuffer || precision_ == Precision::Fp64;
  const auto want = f.has_depth && scene_.camera && !modes_with_planes ? GBufferLayout::Position::Depth
                                                                       : GBufferLayout::Position::Planes;
  if (want != position_) make(want);
  Renderer& r = live();
  const bool in_place = context_.context.is_cpu() && f.planar && precision_ != Precision::HalfGBuffer &&
                        (f.has_position || want == GBufferLayout::Position::Depth);
  if (in_place) return shade_in_place(f, image, format);

  copy_to_gbuffer(f, scratch_);
  if (needs_positions(scratch_) && want == GBufferLayout::Position::Planes) positions_from_depth(scene_, scratch_);
  const size_t n = f.pixels();
  // The host path's images: the library's own, moved into place and out again so that the
  // caller's array is written once, by the copy below (a CPU device writes it in place on the
  // planar path instead).
  if (format == PixelFormat::RGBA16F) {
    r.shade(scratch_, half_);
    std::memcpy(image, half_.rgba.data(), n * 8);
  } else if (format == PixelFormat::SRGBA8) {
    r.shade(scratch_, srgb8_);
    std::memcpy(image, srgb8_.rgba.data(), n * 4);
  } else {
    r.shade(scratch_, float_);
    std::memcpy(image, float_.rgba.data(), n * 16);
  }
}

void PyRenderer::shade_in_place(const FrameArrays& f, void* image, PixelFormat format) {
  const cl::Context& ctx = context_.context.context();
  const size_t n = f.pixels();
  auto wrap = [&](const void* p, size_t bytes, cl_mem_flags access) {
    cl_int err = CL_SUCCESS;
    cl::Buffer b(ctx, access | CL_MEM_USE_HOST_PTR, bytes, const_cast<void*>(p), &err);
    if (err != CL_SUCCESS) throw CLError("clCreateBuffer(numpy plane)", err);
    return b;
  };
  DeviceGBuffer g;
  g.width = f.width;
  g.height = f.height;
  const size_t plane = n * sizeof(float);
  if (position_ == GBufferLayout::Position::Depth) g.px = wrap(f.plane[DEPTH], plane, CL_MEM_READ_ONLY);
  else {
    g.px = wrap(f.plane[PX], plane, CL_MEM_READ_ONLY);
    g.py = wrap(f.plane[PY], plane, CL_MEM_READ_ONLY);
    g.pz = wrap(f.plane[PZ], plane, CL_MEM_READ_ONLY);
  }
  g.nx = wrap(f.plane[NX], plane, CL_MEM_READ_ONLY);
  g.ny = wrap(f.plane[NY], plane, CL_MEM_READ_ONLY);
  g.nz = wrap(f.plane[NZ], plane, CL_MEM_READ_ONLY);
  g.u0 = wrap(f.plane[U0], plane, CL_MEM_READ_ONLY);
  g.v0 = wrap(f.plane[V0], plane, CL_MEM_READ_ONLY);
  if (f.has_uv1) {
    g.u1 = wrap(f.plane[U1], plane, CL_MEM_READ_ONLY);
    g.v1 = wrap(f.plane[V1], plane, CL_MEM_READ_ONLY);
  }
  if (f.has_tangent) {  // four planes here: a three-channel tangent takes the copying path
    g.tx = wrap(f.plane[TX], plane, CL_MEM_READ_ONLY);
    g.ty = wrap(f.plane[TY], plane, CL_MEM_READ_ONLY);
    g.tz = wrap(f.plane[TZ], plane, CL_MEM_READ_ONLY);
    g.tw = wrap(f.plane[TW], plane, CL_MEM_READ_ONLY);
  }
  g.material = wrap(f.material, n * sizeof(std::int32_t), CL_MEM_READ_ONLY);
  const size_t bytes = n * bytes_per_pixel(format);
  cl::Buffer out = wrap(image, bytes, CL_MEM_WRITE_ONLY);
  live().shade(g, out, format);
  // The image is current in the array's memory once mapped (OpenCL's rule for a host pointer
  // buffer; PoCL's CPU device wrote it there already, so the map copies nothing).
  const cl::CommandQueue& q = context_.context.queue();
  cl_int err = CL_SUCCESS;
  void* mapped = q.enqueueMapBuffer(out, CL_TRUE, CL_MAP_READ, 0, bytes, nullptr, nullptr, &err);
  if (err != CL_SUCCESS) throw CLError("clEnqueueMapBuffer(image)", err);
  cl::Event done;
  err = q.enqueueUnmapMemObject(out, mapped, nullptr, &done);
  if (err != CL_SUCCESS) throw CLError("clEnqueueUnmapMemObject(image)", err);
  err = done.wait();
  if (err != CL_SUCCESS) throw CLError("clWaitForEvents(unmap image)", err);
}

py::array PyRenderer::shade(const py::dict& gbuffer, const std::string& pixel_format, const py::object& out) {
  PixelFormat format = PixelFormat::RGBA32F;
  if (!parse_pixel_format(pixel_format, &format))
    throw InputError("", "pixel_format", "\"" + pixel_format + "\": expected float, half or srgb8");
  const FrameArrays f = frame_arrays(gbuffer);
  // A scene whose lit materials have a normal or bump map needs the tangent (SPEC s.3); said
  // here with the dict's key rather than the file channel's name the library uses.
  if (!f.has_tangent)
    for (size_t i = 0; i < scene_.materials.size(); ++i)
      if (scene_.materials[i].lit && scene_.materials[i].needs_tangent())
        throw InputError("", "gbuffer.tangent",
                         std::string("missing: materials[") + std::to_string(i) + "] has a " +
                             (scene_.materials[i].normal_map.texture >= 0 ? "normal_map" : "bump_map") +
                             ", which needs the tangent (4, H, W) or (H, W, 4): x, y, z and the bitangent's sign");
  py::array image = image_array(format, f.width, f.height, out);
  void* data = image.mutable_data();
  {
    const py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    shade_frame(f, data, format);
  }
  return image;
}

}  // namespace clshade::python
