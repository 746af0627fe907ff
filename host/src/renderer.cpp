#include "clshade/renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cfloat>
#include <cmath>
#include <numbers>

namespace clshade {
namespace {

// The layouts kernels/shade.cl reads (POINT_STRIDE, ...); keep the two in step.
constexpr int kPointStride = 16, kDirectionalStride = 8, kSpotStride = 20, kMaterialStride = 24;
constexpr int kTexLinear = 1, kTexWrapShift = 1, kTexFlipY = 8;

// A double as hi + lo floats: hi = fl(x), lo = fl(x - hi). The kernel forms Q - P as
// (hi - P) + lo, close to the double difference where P is near Q.
// Not inlined: GCC 12.2 at -O3 vectorised three inlined calls (the x, y, z of a position) and
// computed lo as x - x = 0 for y and z, dropping their low parts (docs/DECISIONS.md).
[[gnu::noinline]] void split(double x, float& hi, float& lo) {
  hi = float(x);
  lo = float(x - double(hi));
}

float to_float_clamped(double x) { return float(std::clamp(x, -double(FLT_MAX), double(FLT_MAX))); }

void push_position_and_attenuation(std::vector<float>& out, const Light& l) {
  float hi[3], lo[3];
  for (int k = 0; k < 3; ++k) split(l.position[size_t(k)], hi[k], lo[k]);
  out.insert(out.end(), {hi[0], hi[1], hi[2], lo[0], lo[1], lo[2]});
  for (double v : l.intensity) out.push_back(to_float_clamped(v));
  for (double v : l.attenuation) out.push_back(to_float_clamped(v));
  // Constant attenuation (c2 = c3 = 0) is one number per light, computed here in double.
  const bool constant = l.attenuation[1] == 0 && l.attenuation[2] == 0;
  const double c1 = l.attenuation[0];
  out.push_back(float(c1 == 0 ? 1.0 : std::min(1.0 / c1, 1.0)));
  out.push_back(constant ? 1.0f : 0.0f);
}

Vec3 unit(const Vec3& v) {
  const double m = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  const Vec3 s{v[0] / m, v[1] / m, v[2] / m};
  const double l = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  return {s[0] / l, s[1] / l, s[2] / l};
}

template <class T>
cl::Buffer upload(const cl::Context& ctx, const std::vector<T>& data, const char* what) {
  // OpenCL has no zero-sized buffers; an empty array gets one unused element.
  std::vector<T> copy;
  const std::vector<T>* src = &data;
  if (data.empty()) {
    copy.resize(1);
    src = &copy;
  }
  cl_int err = CL_SUCCESS;
  cl::Buffer b(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, src->size() * sizeof(T),
               const_cast<T*>(src->data()), &err);
  check(err, what);
  return b;
}

}  // namespace

Renderer::Renderer(Context& context, const Scene& scene) : Renderer(context, scene, kernel_config(scene, context)) {}

Renderer::Renderer(Context& context, const Scene& scene, const KernelConfig& config)
    : context_(context), config_(config) {
  validate_scene(scene);
  const cl::Context& ctx = context.context();

  stats_.device = context.info().platform + ": " + context.info().name;
  stats_.lanes = config_.lanes;
  stats_.build_options = config_.build_options();
  stats_.lights = scene.lights.size();
  stats_.materials = scene.materials.size();
  Context::ProgramSource source = Context::ProgramSource::Built;
  cl::Program program = context.program(stats_.build_options, &stats_.build_ms, &source);
  stats_.program_source = source == Context::ProgramSource::Built    ? "built"
                          : source == Context::ProgramSource::Memory ? "memory cache"
                                                                     : "disk cache";
  cl_int err = CL_SUCCESS;
  kernel_ = cl::Kernel(program, "shade", &err);
  check(err, "clCreateKernel(shade)");
  size_t max_group = 0;
  check(kernel_.getWorkGroupInfo(context.device(), CL_KERNEL_WORK_GROUP_SIZE, &max_group),
        "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
  work_group_size_ = std::max<size_t>(1, std::min<size_t>(context.is_cpu() ? 8 : 64, max_group));

  // Lights, sorted by type so the kernel's loops have no branch on it.
  std::vector<float> points, directionals, spots;
  for (const Light& l : scene.lights) {
    if (l.type == LightType::Directional) {
      const Vec3 L = unit(l.direction);  // L = -D / |D|
      directionals.insert(directionals.end(), {float(-L[0]), float(-L[1]), float(-L[2])});
      for (double v : l.intensity) directionals.push_back(to_float_clamped(v));
      directionals.resize(directionals.size() + (kDirectionalStride - 6), 0.0f);
    } else if (l.type == LightType::Point || l.cutoff_deg == 180) {
      // SPEC: a spot with cutoff 180 has factor 1 whatever its exponent: a point light.
      push_position_and_attenuation(points, l);
      points.resize(points.size() + (kPointStride - 14), 0.0f);
    } else {
      push_position_and_attenuation(spots, l);
      const Vec3 D = unit(l.direction);
      spots.insert(spots.end(), {float(D[0]), float(D[1]), float(D[2])});
      // 1 - cos(cutoff) as 2 sin^2(cutoff / 2): no cancellation for narrow cones.
      const double half = l.cutoff_deg * std::numbers::pi / 360.0;
      spots.push_back(float(2.0 * std::sin(half) * std::sin(half)));
      spots.push_back(to_float_clamped(l.exponent));
      spots.resize(spots.size() + (kSpotStride - 19), 0.0f);
    }
  }
  n_point_ = int(points.size() / kPointStride);
  n_directional_ = int(directionals.size() / kDirectionalStride);
  n_spot_ = int(spots.size() / kSpotStride);

  std::vector<float> materials;
  for (size_t k = 0; k < scene.materials.size(); ++k) {
    const Material& m = scene.materials[k];
    for (const Vec3* c : {&m.ka, &m.kd, &m.ks})
      for (double v : *c) materials.push_back(to_float_clamped(v));
    materials.push_back(to_float_clamped(m.shininess));
    materials.push_back(float(kernel_model_id(m)));
    materials.push_back(float(m.texture0));
    materials.push_back(float(m.texture1));
    // The weight of the second slot: mix with two textures, 1 with texture1 alone, else 0.
    const double w = (m.texture0 >= 0 && m.texture1 >= 0) ? m.mix : (m.texture1 >= 0 ? 1.0 : 0.0);
    materials.push_back(float(w));
    materials.push_back(m.lit ? 1.0f : 0.0f);
    const double m2 = m.roughness * m.roughness;
    materials.push_back(to_float_clamped(1.0 / m2));
    materials.push_back(to_float_clamped(1.0 / (std::numbers::pi * m2)));
    for (double v : m.f0) materials.push_back(float(v));
    // The loop compiled for this material's constant shininess (0: the run-time one).
    materials.push_back(float(config_.case_of.empty() ? 0 : config_.case_of[k]));
    materials.resize(materials.size() + (kMaterialStride - 21), 0.0f);
  }

  // All textures in one buffer of float4 texels; tex_info[k] = (width, height, offset, flags).
  std::vector<cl_int4> info;
  std::vector<cl_float4> texels;
  for (const Texture& t : scene.textures) {
    const int flags = (t.filter == Filter::Linear ? kTexLinear : 0) |
                      ((t.wrap == Wrap::Clamp ? 1 : t.wrap == Wrap::Mirror ? 2 : 0) << kTexWrapShift) |
                      (t.flip_y ? kTexFlipY : 0);
    info.push_back(cl_int4{{t.width, t.height, int(texels.size()), flags}});
    for (size_t i = 0; i < t.texels.size(); i += 4)
      texels.push_back(cl_float4{{float(t.texels[i]), float(t.texels[i + 1]), float(t.texels[i + 2]),
                                  float(t.texels[i + 3])}});
  }

  point_lights_ = upload(ctx, points, "clCreateBuffer(point lights)");
  directional_lights_ = upload(ctx, directionals, "clCreateBuffer(directional lights)");
  spot_lights_ = upload(ctx, spots, "clCreateBuffer(spot lights)");
  materials_ = upload(ctx, materials, "clCreateBuffer(materials)");
  texture_info_ = upload(ctx, info, "clCreateBuffer(texture info)");
  texels_ = upload(ctx, texels, "clCreateBuffer(texels)");
  counters_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, 2 * sizeof(cl_int), nullptr, &err);
  check(err, "clCreateBuffer(counters)");

  for (int k = 0; k < 3; ++k) {
    split(scene.eye[size_t(k)], eye_hi_[k], eye_lo_[k]);
    ambient_[k] = to_float_clamped(scene.ambient[size_t(k)]);
    background_[k] = to_float_clamped(scene.background[size_t(k)]);
  }
}

Image Renderer::shade(const GBuffer& gbuffer) {
  Image image;
  shade(gbuffer, image);
  return image;
}

void Renderer::shade(const GBuffer& g, Image& image) {
  const size_t n = g.pixels();
  const std::vector<float>* planes[10] = {&g.px, &g.py, &g.pz, &g.nx, &g.ny, &g.nz, &g.u0, &g.v0, &g.u1, &g.v1};
  for (auto* p : planes)
    if (p->size() != n) throw InputError("", "gbuffer", "a plane does not hold width * height values");
  if (g.material.size() != n) throw InputError("", "gbuffer", "the material plane does not hold width * height values");
  if (n == 0) throw InputError("", "gbuffer", "an empty G-buffer (width and height must be at least 1)");
  if (image.width != g.width || image.height != g.height || image.rgba.size() != n * 4) {
    image.width = g.width;
    image.height = g.height;
    image.rgba.assign(n * 4, 0.0f);
  }

  // On a CPU device the device reads and writes host memory in place; elsewhere it is copied.
  const bool in_place = context_.is_cpu();
  const cl::Context& ctx = context_.context();
  cl_int err = CL_SUCCESS;
  auto wrap = [&](const void* data, size_t bytes, cl_mem_flags access, const char* what) {
    const cl_mem_flags flags = access | (in_place ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR);
    cl::Buffer b(ctx, flags, bytes, const_cast<void*>(data), &err);
    check(err, what);
    return b;
  };
  cl::Buffer in[11];
  for (int k = 0; k < 10; ++k)
    in[k] = wrap(planes[k]->data(), n * sizeof(float), CL_MEM_READ_ONLY, "clCreateBuffer(G-buffer plane)");
  in[10] = wrap(g.material.data(), n * sizeof(int32_t), CL_MEM_READ_ONLY, "clCreateBuffer(G-buffer material)");
  cl::Buffer out = wrap(image.rgba.data(), n * 4 * sizeof(float), CL_MEM_WRITE_ONLY, "clCreateBuffer(image)");

  launch(g.width, g.height, in, out);

  if (in_place) {
    // Mapping a CL_MEM_USE_HOST_PTR buffer makes the host memory current: no copy on PoCL.
    void* p = context_.queue().enqueueMapBuffer(out, CL_TRUE, CL_MAP_READ, 0, n * 4 * sizeof(float), nullptr,
                                                nullptr, &err);
    check(err, "clEnqueueMapBuffer(image)");
    check(context_.queue().enqueueUnmapMemObject(out, p), "clEnqueueUnmapMemObject(image)");
    check(context_.queue().finish(), "clFinish");
  } else {
    check(context_.queue().enqueueReadBuffer(out, CL_TRUE, 0, n * 4 * sizeof(float), image.rgba.data()),
          "clEnqueueReadBuffer(image)");
  }
}

void Renderer::shade(const DeviceGBuffer& g, const cl::Buffer& rgba) {
  if (g.width <= 0 || g.height <= 0) throw InputError("", "gbuffer", "width and height must be at least 1");
  const bool own_uv1 = g.u1() != nullptr && g.v1() != nullptr;
  const cl::Buffer planes[11] = {g.px, g.py, g.pz, g.nx, g.ny, g.nz, g.u0, g.v0,
                                 own_uv1 ? g.u1 : g.u0, own_uv1 ? g.v1 : g.v0, g.material};
  // The kernel trusts these sizes: a short buffer would be read or written out of bounds.
  const size_t n = size_t(g.width) * size_t(g.height);
  auto bytes = [](const cl::Buffer& b, const char* what) {
    size_t size = 0;
    check(b.getInfo(CL_MEM_SIZE, &size), what);
    return size;
  };
  for (const auto& b : planes) {
    if (b() == nullptr) throw InputError("", "gbuffer", "a device G-buffer plane is null (only uv1 may be)");
    if (bytes(b, "clGetMemObjectInfo(G-buffer plane)") < n * 4)
      throw InputError("", "gbuffer", "a device G-buffer plane holds fewer than width * height values");
  }
  if (rgba() == nullptr || bytes(rgba, "clGetMemObjectInfo(image)") < n * 16)
    throw InputError("", "rgba", "the output buffer holds fewer than width * height float4 pixels");
  launch(g.width, g.height, planes, rgba);
  check(context_.queue().finish(), "clFinish");
}

void Renderer::launch(int width, int height, const cl::Buffer* planes, const cl::Buffer& rgba) {
  const size_t n = size_t(width) * size_t(height);
  if (n > size_t(INT32_MAX) - 64) throw InputError("", "gbuffer", "more than 2^31 pixels");
  const cl::CommandQueue& q = context_.queue();
  const cl_int zero = 0;
  check(q.enqueueFillBuffer(counters_, zero, 0, 2 * sizeof(cl_int)), "clEnqueueFillBuffer(counters)");

  cl_uint a = 0;
  auto arg = [&](const auto& value) { check(kernel_.setArg(a++, value), "clSetKernelArg"); };
  arg(cl_int(n));
  for (int k = 0; k < 11; ++k) arg(planes[k]);
  arg(rgba);
  arg(point_lights_);
  arg(cl_int(n_point_));
  arg(directional_lights_);
  arg(cl_int(n_directional_));
  arg(spot_lights_);
  arg(cl_int(n_spot_));
  arg(materials_);
  arg(cl_int(stats_.materials));
  arg(texture_info_);
  arg(texels_);
  arg(cl_float4{{eye_hi_[0], eye_hi_[1], eye_hi_[2], 0}});
  arg(cl_float4{{eye_lo_[0], eye_lo_[1], eye_lo_[2], 0}});
  arg(cl_float4{{ambient_[0], ambient_[1], ambient_[2], 0}});
  arg(cl_float4{{background_[0], background_[1], background_[2], 0}});
  arg(counters_);

  // The work-group size is set, not left to the runtime: PoCL's CPU device otherwise picks up to
  // thousands of work-items per group and keeps their private arrays (the packet's lane
  // buffers, about 2 KiB) on one thread's stack, which overflowed at 641 x 479 pixels. On a CPU
  // a group is the unit one thread takes, and each work-item is already a packet of LANES
  // pixels, so small groups lose nothing. The global size is padded; extra work-items return.
  const size_t packets = (n + size_t(config_.lanes) - 1) / size_t(config_.lanes);
  const size_t local = std::min(work_group_size_, packets);
  const size_t global = (packets + local - 1) / local * local;
  const auto start = std::chrono::steady_clock::now();
  cl::Event done;
  check(q.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(global), cl::NDRange(local), nullptr, &done),
        "clEnqueueNDRangeKernel(shade)");
  cl_int counts[2] = {0, 0};
  check(q.enqueueReadBuffer(counters_, CL_TRUE, 0, sizeof(counts), counts), "clEnqueueReadBuffer(counters)");

  if (!launched_) {
    stats_.first_launch_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    launched_ = true;
  }
  cl_ulong t0 = 0, t1 = 0;
  stats_.kernel_ms = 0;
  if (done.getProfilingInfo(CL_PROFILING_COMMAND_START, &t0) == CL_SUCCESS &&
      done.getProfilingInfo(CL_PROFILING_COMMAND_END, &t1) == CL_SUCCESS)
    stats_.kernel_ms = double(t1 - t0) * 1e-6;
  stats_.pixels = n;
  stats_.background_pixels = size_t(counts[0]);
  if (counts[1] > 0)
    throw InputError("", "mat",
                     std::to_string(counts[1]) + " surface pixels have a material index outside [0, " +
                         std::to_string(stats_.materials) + ")");
}

}  // namespace clshade
