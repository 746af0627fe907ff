#include "clshade/renderer.hpp"

#include <algorithm>
#include <iterator>
#include <numeric>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <numbers>

#include "clshade/camera.hpp"
#include "clshade/compare.hpp"
#include "scene_check.hpp"

namespace clshade {
namespace {

// The scene arrays' records, the counter lines and the culling tile, as the kernels read them:
// one definition, kernels/layout.h (compiled here as C++ and there as OpenCL C).
namespace layout {
#include "layout.h"
}  // namespace layout
using namespace layout;
constexpr int kCullTile = CULL_TILE;
// Light culling (kernels/cull.cl): the longest tile list.
// The lists' buffer holds kMaxTileLights per tile for each of point lights and spots whatever
// the light count, so that a frame with more lights allocates nothing (32 MiB at 1080p, where
// the scene has both); a tile reached by more takes every light of that type.
constexpr std::size_t kMaxTileLights = 512;
// The first capacity of the scene's arrays, in elements: a scene may gain this many lights of a
// type, or materials, before a buffer is made again (then capacities double).
constexpr std::size_t kMinLights = 16, kMinMaterials = 8;

// A double as hi + lo floats: hi = fl(x), lo = fl(x - hi). The kernel forms Q - P as
// (hi - P) + lo, close to the double difference where P is near Q.
// Not inlined: GCC 12.2 at -O3 vectorised three inlined calls (the x, y, z of a position) and
// computed lo as x - x = 0 for y and z, dropping their low parts (docs/DECISIONS.md).
[[gnu::noinline]] void split(double x, float& hi, float& lo) {
  hi = float(x);
  lo = float(x - double(hi));
}

float to_float_clamped(double x) { return float(std::clamp(x, -double(FLT_MAX), double(FLT_MAX))); }

// An exponent in (0, 2 FLT_MIN) would become 0 or a subnormal that the device flushes to 0 (or
// whose half, Blinn-Phong's s / 2, is one), and the kernel would then take 0^0 = 1 where SPEC
// gives 0^s = 0. 2 FLT_MIN changes x^s by less than float's rounding for any x the kernel can
// hold (|ln x| < 104, so |s ln x| < 3e-36).
float exponent_to_float(double s) {
  return s > 0 && s < 2 * double(FLT_MIN) ? 2 * FLT_MIN : to_float_clamped(s);
}

// A new record of `stride` zeros at the end of `out`: its fields are written by name.
float* new_record(std::vector<float>& out, int stride) {
  out.resize(out.size() + size_t(stride), 0.0f);
  return out.data() + (out.size() - size_t(stride));
}

// The fields a point light and a spot share (LP_ in layout.h). The position relative to
// `origin`, in double before the split (renderer.hpp, origin()).
void write_position_and_attenuation(float* r, const Light& l, const Vec3& origin) {
  for (int k = 0; k < 3; ++k) {
    split(l.position[size_t(k)] - origin[size_t(k)], r[LP_POS_HI + k], r[LP_POS_LO + k]);
    r[LP_IP + k] = to_float_clamped(l.intensity[size_t(k)]);
    r[LP_ATT + k] = to_float_clamped(l.attenuation[size_t(k)]);
  }
  // Constant attenuation (c2 = c3 = 0) is one number per light, computed here in double.
  const bool constant = l.attenuation[1] == 0 && l.attenuation[2] == 0;
  const double c1 = l.attenuation[0];
  r[LP_F_CONST] = float(c1 == 0 ? 1.0 : std::min(1.0 / c1, 1.0));
  r[LP_IS_CONST] = constant ? 1.0f : 0.0f;
  // The range window's 1 / r and 1 / r^2 (0 without a range: the window is then exactly 1).
  // Clamped to float's largest: a range below 3e-39 then still reaches d = 0 and nothing beyond.
  const double inv_r = std::isfinite(l.range) ? 1.0 / l.range : 0.0;
  r[LP_INV_RANGE] = to_float_clamped(inv_r);
  r[LP_INV_RANGE2] = to_float_clamped(inv_r * inv_r);
}

Vec3 unit(const Vec3& v) {
  const double m = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  const Vec3 s{v[0] / m, v[1] / m, v[2] / m};
  const double l = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  return {s[0] / l, s[1] / l, s[2] / l};
}

cl_int4 texture_info(const Texture& t, int offset) {
  const int flags = (t.filter == Filter::Linear ? TEX_LINEAR : 0) |
                    ((t.wrap == Wrap::Clamp ? TEX_CLAMP : t.wrap == Wrap::Mirror ? TEX_MIRROR : TEX_REPEAT) << TEX_WRAP_SHIFT) |
                    (t.flip_y ? TEX_FLIP_Y : 0);
  return cl_int4{{t.width, t.height, offset, flags}};
}

// Waits for a command; one that failed on the device is a CLError naming `what`.
void wait_for(const cl::Event& e, const char* what) {
  if (e() == nullptr) return;
  const cl_int err = e.wait();
  cl_int status = CL_COMPLETE;
  check(e.getInfo(CL_EVENT_COMMAND_EXECUTION_STATUS, &status), "clGetEventInfo(CL_EVENT_COMMAND_EXECUTION_STATUS)");
  if (status < 0) throw CLError(what, status, "failed on the device");
  check(err, "clWaitForEvents");
}

// Waits until an array's staging memory may change (its last write is done).
template <class Array>
void settle(Array& a, const char* what) {
  const cl::Event e = std::move(a.written);
  a.written = cl::Event();
  wait_for(e, what);
}

// The SRGBA8 output's thresholds (kernels/output.cl): t[k] for k = 1 .. 255 is the least float
// that the host's encoder (encode_srgb8, the PNG writer's) takes to k or more, found by bisection
// over the floats in [0, 1], which order as their bits: encode(lo) < k <= encode(hi) throughout.
// t[0] = -infinity and t[256] = +infinity bound the kernel's correction steps.
std::vector<float> srgb8_thresholds() {
  std::vector<float> t(257);
  t[0] = -INFINITY;
  t[256] = INFINITY;
  for (int k = 1; k <= 255; ++k) {
    std::uint32_t lo = 0, hi = std::bit_cast<std::uint32_t>(1.0f);
    while (hi - lo > 1) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      (encode_srgb8(double(std::bit_cast<float>(mid))) >= k ? hi : lo) = mid;
    }
    t[size_t(k)] = std::bit_cast<float>(hi);
  }
  return t;
}

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

}  // namespace

Renderer::Renderer(Context& context, const Scene& scene) : Renderer(context, scene, Variant::Specialised) {}

Renderer::Renderer(Context& context, const Scene& scene, Variant variant)
    : Renderer(context, scene, kernel_config(scene, context, variant)) {}

Renderer::Renderer(Context& context, const Scene& scene, const KernelConfig& config)
    : context_(context), config_(config), lanes_(config.lanes) {
  cl_command_queue_properties props = 0;
  check(context.queue().getInfo(CL_QUEUE_PROPERTIES, &props), "clGetCommandQueueInfo(CL_QUEUE_PROPERTIES)");
  if (props & CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE)
    throw Error(
        "Renderer: the context's command queue has CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE set in its "
        "CL_QUEUE_PROPERTIES; clshade orders its uploads, launches and read-backs by the queue and needs an "
        "in-order queue (make the Context with a queue created without that property)");
  validate_scene(scene);
  check_layout(scene);
  check_lights(scene.lights);
  const char* host_buffers = std::getenv("CLSHADE_HOST_BUFFERS");
  in_place_ = context.is_cpu() && !(host_buffers && std::string(host_buffers) == "copy");
  stats_.device = context.info().platform + ": " + context.info().name;
  use_config(config_);

  cl_int err = CL_SUCCESS;
  {
    static const std::vector<float> table = srgb8_thresholds();
    srgb_table_ = cl::Buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, table.size() * sizeof(float),
                             const_cast<float*>(table.data()), &err);
    check(err, "clCreateBuffer(sRGB thresholds)");
    ++stats_.buffers_created;
  }
  slots_ = std::make_unique<std::array<Slot, kFramesInFlight>>();
  for (Slot& s : *slots_) {
    s.lines.assign(size_t(COUNTER_LINES) * COUNTER_STRIDE, 0);
    s.counters = cl::Buffer(context.context(), CL_MEM_READ_WRITE, s.lines.size() * sizeof(cl_int), nullptr, &err);
    check(err, "clCreateBuffer(counters)");
    ++stats_.buffers_created;
  }
  scene_.materials = scene.materials;
  set_frame_constants(scene);  // first: the eye is the lights' origin where P comes from depth
  upload_lights(scene.lights);
  upload_materials(scene.materials);
  upload_textures(scene.textures, true);
  upload_cull_planes();
}

Renderer::Renderer(Renderer&&) noexcept = default;

Renderer::~Renderer() { wait_all(); }

void Renderer::wait_all() noexcept {
  // The reads into the slots and the writes from the staging memory must be done before that
  // memory goes. Errors are dropped: nobody is left to hear them.
  if (slots_)
    for (Slot& s : *slots_)
      if (s.pending && s.read() != nullptr) s.read.wait();
  for (Array* a : {&point_lights_, &directional_lights_, &spot_lights_, &materials_, &texture_info_, &texels_,
                   &cull_lights_})
    if (a->written() != nullptr) a->written.wait();
}

// The program and kernel for `config`, and the statistics that describe them.
void Renderer::use_config(const KernelConfig& config) {
  // A configuration made by hand may ask for fp64 on a device without it (kernel_config() checks
  // too): refused here with the reason rather than as the build's failure.
  if (std::string why; !precision_supported(context_, config.precision, &why)) throw Error(why);
  if (config.packets_per_item < 1 || config.packets_per_item > kMaxPacketsPerItem)
    throw Error("KernelConfig::packets_per_item " + std::to_string(config.packets_per_item) + ": expected 1 to " +
                std::to_string(kMaxPacketsPerItem));
  const std::string options = config.build_options();
  double build_ms = 0;
  Context::ProgramSource source = Context::ProgramSource::Built;
  cl::Program program = context_.program(options, &build_ms, &source);
  cl_int err = CL_SUCCESS;
  cl::Kernel kernel(program, "shade", &err);
  check(err, "clCreateKernel(shade)");
  cl::Kernel tile_bounds(program, "tile_bounds", &err);
  check(err, "clCreateKernel(tile_bounds)");
  cl::Kernel tile_lights(program, "tile_lights", &err);
  check(err, "clCreateKernel(tile_lights)");
  size_t cull_group = 64;
  for (const cl::Kernel* k : {&tile_bounds, &tile_lights}) {
    size_t m = 0;
    check(k->getWorkGroupInfo(context_.device(), CL_KERNEL_WORK_GROUP_SIZE, &m),
          "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
    cull_group = std::max<size_t>(1, std::min(cull_group, m));
  }
  size_t max_group = 0;
  check(kernel.getWorkGroupInfo(context_.device(), CL_KERNEL_WORK_GROUP_SIZE, &max_group),
        "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
  // Device limits, checked rather than assumed: the group sizes are the smaller of the host's
  // choice, the kernel's CL_KERNEL_WORK_GROUP_SIZE and the device's CL_DEVICE_MAX_WORK_GROUP_SIZE;
  // the kernels declare no __local or __constant memory, but a compiler may still take local
  // memory for a kernel (CL_KERNEL_LOCAL_MEM_SIZE), which must fit the device's.
  const DeviceLimits& lim = context_.limits();
  max_group = std::min(max_group, lim.max_work_group_size);
  cull_group = std::max<size_t>(1, std::min(cull_group, lim.max_work_group_size));
  for (const auto& [k, name] : {std::pair{&kernel, "shade"}, {&tile_bounds, "tile_bounds"}, {&tile_lights, "tile_lights"}}) {
    cl_ulong local = 0;
    check(k->getWorkGroupInfo(context_.device(), CL_KERNEL_LOCAL_MEM_SIZE, &local),
          "clGetKernelWorkGroupInfo(CL_KERNEL_LOCAL_MEM_SIZE)");
    if (local > lim.local_mem_bytes)
      throw Error(std::string("kernel ") + name + " needs " + std::to_string(local) +
                  " bytes of local memory, more than the device's CL_DEVICE_LOCAL_MEM_SIZE of " +
                  std::to_string(lim.local_mem_bytes));
  }
  // Nothing has changed yet: a failure above leaves the renderer as it was.
  kernel_ = kernel;
  tile_bounds_ = tile_bounds;
  tile_lights_ = tile_lights;
  cull_group_ = cull_group;
  config_ = config;
  // On a CPU a group is the unit one thread takes: 32 packets a group, as one work-item of 32
  // packets (kernels/entry.cl) or as 32 items of one.
  const size_t cpu_group = std::max<size_t>(1, 32 / size_t(config_.packets_per_item));
  work_group_size_ = std::max<size_t>(1, std::min<size_t>(context_.is_cpu() ? cpu_group : 64, max_group));
  launched_ = false;
  stats_.lanes = config_.lanes;
  stats_.work_group_size = work_group_size_;
  stats_.max_alloc_bytes = lim.max_alloc_bytes;
  stats_.max_launch_pixels = lim.max_launch_pixels;
  stats_.fp64 = lim.fp64;
  stats_.build_options = options;
  stats_.build_ms = build_ms;
  stats_.program_source = source == Context::ProgramSource::Built    ? "built"
                          : source == Context::ProgramSource::Memory ? "memory cache"
                                                                     : "disk cache";
}

KernelConfig Renderer::derive(const Scene& scene) const {
  KernelConfig c = kernel_config(scene, context_, config_.variant, config_.precision);
  c.lanes = lanes_;
  c.packets_per_item = config_.packets_per_item;
  c.layout = config_.layout;
  return c;
}

void Renderer::adopt_config(const Scene& scene) {
  KernelConfig c = derive(scene);
  if (c.build_options() != stats_.build_options) {
    use_config(c);  // a BuildError leaves the renderer as it was
    stats_.rebuilt = true;
    ++stats_.rebuilds;
  } else {
    // Same kernel; the materials' loop numbers (case_of) may still differ.
    config_ = std::move(c);
    stats_.rebuilt = false;
  }
}

// The scene's arrays are buffers: each must fit the device's largest allocation. Checked before
// anything changes. The lights' message names the count and the most the device holds.
void Renderer::check_lights(const std::vector<Light>& lights) const {
  size_t point = 0, directional = 0, spot = 0;
  for (const Light& l : lights)
    ++(l.type == LightType::Directional                   ? directional
       : l.type == LightType::Point || l.cutoff_deg == 180 ? point
                                                          : spot);
  const size_t max_alloc = context_.limits().max_alloc_bytes;
  auto fits = [&](size_t count, size_t stride, const char* what) {
    const size_t each = stride * sizeof(float);
    if (count * each > max_alloc)
      throw Error(std::to_string(count) + " " + what + " need " + std::to_string(count * each) +
                  " bytes, more than the device's largest allocation (CL_DEVICE_MAX_MEM_ALLOC_SIZE) of " +
                  std::to_string(max_alloc) + " bytes: at most " + std::to_string(max_alloc / each) + " per launch");
  };
  fits(point, POINT_STRIDE, "point lights");
  fits(directional, DIRECTIONAL_STRIDE, "directional lights");
  fits(spot, SPOT_STRIDE, "spot lights");
  // The culling planes hold both, padded to 16 each: 4 floats a point light, 9 a spot.
  const size_t planes = ((point + 15) / 16 * 16 * 4 + (spot + 15) / 16 * 16 * 9) * sizeof(float);
  if (planes > max_alloc)
    throw Error(std::to_string(point) + " point lights and " + std::to_string(spot) + " spots need " +
                std::to_string(planes) + " bytes of culling planes, more than the device's largest allocation "
                "(CL_DEVICE_MAX_MEM_ALLOC_SIZE) of " + std::to_string(max_alloc) + " bytes");
}

void Renderer::update(const Scene& scene) {
  validate_scene(scene);
  check_layout(scene);
  check_lights(scene.lights);
  adopt_config(scene);
  scene_.materials = scene.materials;
  set_frame_constants(scene);
  upload_lights(scene.lights);
  upload_materials(scene.materials);
  upload_textures(scene.textures, false);
  upload_cull_planes();
}

// What the renderer's G-buffer layout needs (GBufferLayout): a camera for position from depth,
// and float position planes in the modes that read positions otherwise. Checked before anything
// changes.
void Renderer::check_layout(const Scene& scene) const {
  const GBufferLayout& l = config_.layout;
  if (config_.precision == Precision::Fp64 && !(l == GBufferLayout{}))
    throw Error("GBufferLayout: the fp64 mode reads float position, normal and uv planes only");
  if (l.position == GBufferLayout::Position::Planes) return;
  if (l.interleaved_half || config_.precision == Precision::HalfGBuffer)
    throw Error("GBufferLayout: position from depth needs float planes, not half ones (interleaved targets or "
                "the half-gbuffer mode)");
  if (l.position == GBufferLayout::Position::Depth) {
    if (!scene.camera)
      throw InputError(scene.source, "camera",
                       "missing: the renderer rebuilds P from depth (GBufferLayout::Position::Depth), which needs "
                       "the scene's top-level \"camera\" (SPEC s.5)");
    (void)camera_frame(scene.eye, *scene.camera, 1, 1, scene.source, "camera");  // its own checks
  }
}

void Renderer::set_inverse_view_projection(const std::array<double, 16>& m) {
  for (double v : m)
    if (!std::isfinite(v)) throw InputError(scene_.source, "inverse_view_projection", "expected 16 finite numbers");
  inverse_vp_ = m;
  inverse_vp_set_ = true;
}

void Renderer::set_eye(const Vec3& eye) {
  for (double v : eye)
    if (!std::isfinite(v)) throw InputError(scene_.source, "eye", "expected 3 finite numbers");
  scene_.eye = eye;
  for (int k = 0; k < 3; ++k) split(eye[size_t(k)], eye_hi_[k], eye_lo_[k]);
  if (config_.layout.position != GBufferLayout::Position::Planes) {
    // The lights are held relative to the eye (origin()): written again, into the same buffers.
    upload_lights(scene_.lights);
    upload_cull_planes();
  }
}

void Renderer::set_lights(const std::vector<Light>& lights) {
  // scene_ holds everything but the texels, which check_fields does not look at.
  Scene s = scene_;
  s.lights = lights;
  detail::check_fields(s, s.source);
  check_lights(lights);
  const std::vector<int> old_cases = config_.case_of;
  adopt_config(s);
  upload_lights(lights);
  // A rebuild that replaced a hand-made config may number the materials' loops otherwise.
  if (config_.case_of != old_cases) upload_materials(scene_.materials);
  upload_cull_planes();
}

void Renderer::set_light_cutoff(double eps) {
  if (!(eps >= 0 && std::isfinite(eps)))
    throw InputError("", "light cutoff", "expected a finite number >= 0 (linear output units), got " + std::to_string(eps));
  light_cutoff_ = eps;
  upload_cull_planes();
}

// The culling planes of kernels/cull.cl: per point light x, y, z (hi + lo in float: the
// culling slack covers its rounding) and 1/reach; per spot the same and its axis D, cos w and
// sin w. Each plane is padded to a multiple of 16 with lights that reach nothing (1/reach =
// FLT_MAX at infinity). Lights are taken in upload_lights()' order.
void Renderer::upload_cull_planes() {
  settle(cull_lights_, "clEnqueueWriteBuffer(culling planes)");
  // The cutoff's largest response of a lit material: R_c = kd_c T + ks_c (module comment in
  // renderer.hpp); infinite with a lit Cook-Torrance material.
  Vec3 response{0, 0, 0};
  for (const Material& m : scene_.materials) {
    if (!m.lit) continue;
    const double T = m.texture0 >= 0 || m.texture1 >= 0 ? double(max_texel_) : 1.0;
    for (size_t c = 0; c < 3; ++c) {
      const double spec = m.specular == SpecularModel::CookTorrance ? INFINITY
                          : m.specular == SpecularModel::None      ? 0.0
                                                                   : m.ks[c];
      response[c] = std::max(response[c], m.kd[c] * T + spec);
    }
  }
  // The reach beyond which f_att(d) M < eps, M = max_c Ip_c R_c: c1 + c2 d + c3 d^2 >= K = M / eps
  // (times 1 + 1e-5, for the kernel's float rounding of f_att), solved without cancellation.
  // 0: the light stays below eps everywhere; infinite: no finite reach.
  auto budget_reach = [&](const Light& l) {
    if (!(light_cutoff_ > 0)) return double(INFINITY);
    double M = 0;
    for (size_t c = 0; c < 3; ++c) M = std::max(M, l.intensity[c] * response[c]);
    if (!std::isfinite(M)) return double(INFINITY);
    const double K = M / light_cutoff_ * (1 + 1e-5);
    const double c1 = l.attenuation[0], c2 = l.attenuation[1], c3 = l.attenuation[2];
    if (K <= 1 || c1 >= K) return 0.0;  // f_att <= 1: under eps at any distance
    if (c2 == 0 && c3 == 0) return double(INFINITY);
    return 2 * (K - c1) / (c2 + std::sqrt(c2 * c2 + 4 * c3 * (K - c1)));
  };
  stats_.lights_with_reach = 0;
  stats_.reach_min = INFINITY;
  stats_.reach_max = 0;
  std::vector<double> point_reach, spot_reach;
  for (const Light& l : scene_.lights) {
    if (l.type == LightType::Directional) continue;
    const double reach = std::isfinite(l.range) ? l.range : budget_reach(l);
    if (std::isfinite(reach)) {
      ++stats_.lights_with_reach;
      stats_.reach_min = std::min(stats_.reach_min, reach);
      stats_.reach_max = std::max(stats_.reach_max, reach);
    }
    (l.type == LightType::Point || l.cutoff_deg == 180 ? point_reach : spot_reach).push_back(reach);
  }
  if (stats_.lights_with_reach == 0) stats_.reach_min = 0;
  any_reach_ = stats_.lights_with_reach > 0;
  // 1/reach as the kernel tests it: a range's own float 1/r (the window's, from the record); a
  // budget's rounded (its 1e-5 margin covers that); FLT_MAX for a reach of 0 or below float's
  // range; 0 for none.
  auto inverse = [](double reach, const float* record) {
    if (!std::isfinite(reach)) return 0.0f;
    if (record[LP_INV_RANGE] != 0.0f) return record[LP_INV_RANGE];
    return reach > 0 ? to_float_clamped(1.0 / reach) : FLT_MAX;
  };
  const size_t pp = (size_t(n_point_) + 15) / 16 * 16, ps = (size_t(n_spot_) + 15) / 16 * 16;
  cull_staging_.assign(CULL_POINT_PLANES * pp + CULL_SPOT_PLANES * ps, 0.0f);
  for (size_t k = 0; k < pp; ++k) {
    const bool real = k < size_t(n_point_);
    const float* l = real ? point_staging_.data() + k * POINT_STRIDE : nullptr;
    for (size_t c = 0; c < 3; ++c) cull_staging_[c * pp + k] = real ? l[LP_POS_HI + c] + l[LP_POS_LO + c] : FLT_MAX;
    cull_staging_[3 * pp + k] = real ? inverse(point_reach[k], l) : FLT_MAX;
  }
  float* sp = cull_staging_.data() + CULL_POINT_PLANES * pp;
  for (size_t k = 0; k < ps; ++k) {
    const bool real = k < size_t(n_spot_);
    const float* l = real ? spot_staging_.data() + k * SPOT_STRIDE : nullptr;
    for (size_t c = 0; c < 3; ++c) sp[c * ps + k] = real ? l[LP_POS_HI + c] + l[LP_POS_LO + c] : FLT_MAX;
    sp[3 * ps + k] = real ? inverse(spot_reach[k], l) : FLT_MAX;
    for (size_t c = 0; c < 3; ++c) sp[(4 + c) * ps + k] = real ? l[LS_DIR + c] : 0.0f;
    // The cone widened by the kernel's rounding of t = |L + D|^2 / 2 (shade.cl: L's and D's
    // components within a few ulp, so t within 2e-7 of 1 - cos): a spot whose cone the test
    // leaves out has t > t_cut at every pixel. w = 2 asin(sqrt(t' / 2)); 180 degrees from t' >= 2.
    const double t = real ? double(l[LS_T_CUT]) * (1 + 1e-5) + 2e-6 : 0.0;
    const double w = t >= 2 ? std::numbers::pi : 2 * std::asin(std::sqrt(t / 2));
    sp[7 * ps + k] = real ? float(std::cos(w)) : 1.0f;
    sp[8 * ps + k] = real ? float(std::sin(w)) : 0.0f;
  }
  write(cull_lights_, cull_staging_.data(), cull_staging_.size() * sizeof(float), kMinLights * (CULL_POINT_PLANES + CULL_SPOT_PLANES) * sizeof(float),
        "clCreateBuffer(culling planes)");
}

void Renderer::set_frame_constants(const Scene& scene) {
  scene_.eye = scene.eye;
  scene_.ambient = scene.ambient;
  scene_.background = scene.background;
  scene_.source = scene.source;
  scene_.camera = scene.camera;
  for (int k = 0; k < 3; ++k) {
    split(scene.eye[size_t(k)], eye_hi_[k], eye_lo_[k]);
    ambient_[k] = to_float_clamped(scene.ambient[size_t(k)]);
    background_[k] = to_float_clamped(scene.background[size_t(k)]);
  }
}

// Writes `bytes` from `data` (staging memory that stays unchanged until array.written is done)
// into the array's buffer, made again, twice as large or as needed, if it is too small.
void Renderer::write(Array& array, const void* data, std::size_t bytes, std::size_t min_bytes, const char* what) {
  if (array.capacity < bytes || array.buffer() == nullptr) {
    // Grown geometrically, but within the device's largest allocation.
    const std::size_t max_alloc = context_.limits().max_alloc_bytes;
    if (bytes > max_alloc)
      throw Error(std::string(what) + ": " + std::to_string(bytes) +
                  " bytes, more than the device's largest allocation (CL_DEVICE_MAX_MEM_ALLOC_SIZE) of " +
                  std::to_string(max_alloc) + " bytes");
    const std::size_t capacity = std::max(bytes, std::min({std::max(min_bytes, 2 * array.capacity), max_alloc}));
    cl_int err = CL_SUCCESS;
    cl::Buffer b(context_.context(), CL_MEM_READ_ONLY, capacity, nullptr, &err);
    check(err, what);
    ++stats_.buffers_created;
    array.buffer = b;
    array.capacity = capacity;
  }
  if (bytes == 0) return;
  check(context_.queue().enqueueWriteBuffer(array.buffer, CL_FALSE, 0, bytes, data, nullptr, &array.written),
        "clEnqueueWriteBuffer(scene)");
}

void Renderer::upload_lights(const std::vector<Light>& lights) {
  settle(point_lights_, "clEnqueueWriteBuffer(point lights)");
  settle(directional_lights_, "clEnqueueWriteBuffer(directional lights)");
  settle(spot_lights_, "clEnqueueWriteBuffer(spot lights)");
  // Sorted by type so the kernel's loops have no branch on it.
  std::vector<float>& points = point_staging_, &directionals = directional_staging_, &spots = spot_staging_;
  points.clear();
  directionals.clear();
  spots.clear();
  for (const Light& l : lights) {
    if (l.type == LightType::Directional) {
      float* r = new_record(directionals, DIRECTIONAL_STRIDE);
      const Vec3 L = unit(l.direction);  // L = -D / |D|
      for (int k = 0; k < 3; ++k) {
        r[LD_L + k] = float(-L[size_t(k)]);
        r[LD_IP + k] = to_float_clamped(l.intensity[size_t(k)]);
      }
    } else if (l.type == LightType::Point || l.cutoff_deg == 180) {
      // SPEC: a spot with cutoff 180 has factor 1 whatever its exponent: a point light.
      write_position_and_attenuation(new_record(points, POINT_STRIDE), l, origin());
    } else {
      float* r = new_record(spots, SPOT_STRIDE);
      write_position_and_attenuation(r, l, origin());
      const Vec3 D = unit(l.direction);
      for (int k = 0; k < 3; ++k) r[LS_DIR + k] = float(D[size_t(k)]);
      // 1 - cos(cutoff) as 2 sin^2(cutoff / 2): no cancellation for narrow cones.
      const double half = l.cutoff_deg * std::numbers::pi / 360.0;
      r[LS_T_CUT] = float(2.0 * std::sin(half) * std::sin(half));
      r[LS_EXPONENT] = exponent_to_float(l.exponent);
    }
  }
  n_point_ = int(points.size() / POINT_STRIDE);
  n_directional_ = int(directionals.size() / DIRECTIONAL_STRIDE);
  n_spot_ = int(spots.size() / SPOT_STRIDE);
  write(point_lights_, points.data(), points.size() * sizeof(float), kMinLights * POINT_STRIDE * sizeof(float),
        "clCreateBuffer(point lights)");
  write(directional_lights_, directionals.data(), directionals.size() * sizeof(float),
        kMinLights * DIRECTIONAL_STRIDE * sizeof(float), "clCreateBuffer(directional lights)");
  write(spot_lights_, spots.data(), spots.size() * sizeof(float), kMinLights * SPOT_STRIDE * sizeof(float),
        "clCreateBuffer(spot lights)");
  scene_.lights = lights;
  stats_.lights = lights.size();
}

void Renderer::upload_materials(const std::vector<Material>& list) {
  settle(materials_, "clEnqueueWriteBuffer(materials)");
  std::vector<float>& materials = material_staging_;
  materials.clear();
  for (size_t k = 0; k < list.size(); ++k) {
    const Material& m = list[k];
    float* r = new_record(materials, MAT_STRIDE);
    for (int c = 0; c < 3; ++c) {
      r[M_KA + c] = to_float_clamped(m.ka[size_t(c)]);
      r[M_KD + c] = to_float_clamped(m.kd[size_t(c)]);
      r[M_KS + c] = to_float_clamped(m.ks[size_t(c)]);
      r[M_F0 + c] = float(m.f0[size_t(c)]);
    }
    r[M_S] = exponent_to_float(m.shininess);
    r[M_MODEL] = float(kernel_model_id(m));
    r[M_TEX0] = float(m.texture0);
    r[M_TEX1] = float(m.texture1);
    // The weight of the second slot: mix with two textures, 1 with texture1 alone, else 0.
    r[M_MIX] = float((m.texture0 >= 0 && m.texture1 >= 0) ? m.mix : (m.texture1 >= 0 ? 1.0 : 0.0));
    r[M_LIT] = m.lit ? 1.0f : 0.0f;
    const double m2 = m.roughness * m.roughness;
    r[M_INV_M2] = to_float_clamped(1.0 / m2);
    r[M_CT_NORM] = to_float_clamped(1.0 / (std::numbers::pi * m2));
    // The loop compiled for this material's constant shininess (0: the run-time one).
    r[M_CASE] = float(k < config_.case_of.size() ? config_.case_of[k] : 0);
  }
  write(materials_, materials.data(), materials.size() * sizeof(float),
        kMinMaterials * MAT_STRIDE * sizeof(float), "clCreateBuffer(materials)");
  stats_.materials = list.size();
}

// All textures in one buffer of float4 texels; tex_info[k] = (width, height, offset, flags).
// Written only if what would be written differs from what is there (or `force`).
void Renderer::upload_textures(const std::vector<Texture>& textures, bool force) {
  scene_.textures.resize(textures.size());
  for (size_t k = 0; k < textures.size(); ++k) {
    Texture& mine = scene_.textures[k];
    const Texture& t = textures[k];
    mine.path = t.path;
    mine.filter = t.filter;
    mine.wrap = t.wrap;
    mine.flip_y = t.flip_y;
    mine.color_space = t.color_space;
    mine.width = t.width;
    mine.height = t.height;  // texels not kept: texel_staging_ holds them as uploaded
  }
  if (!force) {
    bool same = textures.size() == info_staging_.size();
    size_t offset = 0;
    for (size_t k = 0; same && k < textures.size(); ++k) {
      const cl_int4 want = texture_info(textures[k], int(offset)), have = info_staging_[k];
      same = std::equal(std::begin(want.s), std::end(want.s), std::begin(have.s));
      offset += size_t(textures[k].width) * size_t(textures[k].height);
    }
    same = same && offset == texel_staging_.size();
    offset = 0;
    for (size_t k = 0; same && k < textures.size(); ++k) {
      const std::vector<double>& v = textures[k].texels;
      for (size_t i = 0; same && i < v.size(); i += 4, ++offset)
        for (int c = 0; c < 4; ++c) same = same && same_bits(float(v[i + size_t(c)]), texel_staging_[offset].s[c]);
    }
    if (same) return;
  }
  settle(texture_info_, "clEnqueueWriteBuffer(texture info)");
  settle(texels_, "clEnqueueWriteBuffer(texels)");
  info_staging_.clear();
  texel_staging_.clear();
  max_texel_ = 0;
  for (const Texture& t : textures) {
    for (size_t i = 0; i < t.texels.size(); i += 4)
      for (size_t c = 0; c < 3; ++c) max_texel_ = std::max(max_texel_, std::fabs(to_float_clamped(t.texels[i + c])));
    info_staging_.push_back(texture_info(t, int(texel_staging_.size())));
    for (size_t i = 0; i < t.texels.size(); i += 4)
      texel_staging_.push_back(cl_float4{{float(t.texels[i]), float(t.texels[i + 1]), float(t.texels[i + 2]),
                                          float(t.texels[i + 3])}});
  }
  write(texture_info_, info_staging_.data(), info_staging_.size() * sizeof(cl_int4), sizeof(cl_int4),
        "clCreateBuffer(texture info)");
  write(texels_, texel_staging_.data(), texel_staging_.size() * sizeof(cl_float4), sizeof(cl_float4),
        "clCreateBuffer(texels)");
  ++stats_.texture_uploads;
}

Image Renderer::shade(const GBuffer& gbuffer) {
  Image image;
  shade(gbuffer, image);
  return image;
}

// Plane k of a host G-buffer (10: material, 11: the image) of slice `slice` as a device buffer.
// In place: a CL_MEM_USE_HOST_PTR buffer over the caller's memory (the slice's rows of it), made
// again when its address or size changes. Otherwise a device buffer, made again when a larger
// one is needed (the copied path uses slice 0's for every slice).
const cl::Buffer& Renderer::host_plane(std::size_t slice, int k, const void* ptr, std::size_t bytes,
                                       cl_mem_flags access) {
  if (host_planes_.size() <= slice) host_planes_.resize(slice + 1);
  HostPlane& p = host_planes_[slice][size_t(k)];
  const bool keep = in_place_ ? p.ptr == ptr && p.bytes == bytes : p.bytes >= bytes;
  if (keep && p.buffer() != nullptr) return p.buffer;
  cl_int err = CL_SUCCESS;
  cl::Buffer b = in_place_ ? cl::Buffer(context_.context(), access | CL_MEM_USE_HOST_PTR, bytes,
                                        const_cast<void*>(ptr), &err)
                           : cl::Buffer(context_.context(), access, bytes, nullptr, &err);
  check(err, k == 11 ? "clCreateBuffer(image)" : "clCreateBuffer(G-buffer plane)");
  ++stats_.buffers_created;
  p.buffer = b;
  p.ptr = ptr;
  p.bytes = bytes;
  return p.buffer;
}

// Rows per launch of a width x height frame: all of them where the frame fits one launch's
// pixels (ContextOptions::max_launch_pixels, at most kMaxLaunchPixels), the device's largest
// allocation for the image's bytes where the renderer makes the frame's buffers (its bytes a
// pixel given, else 0), and for the culling lists of its tiles; else the most rows that fit, a
// multiple of `quantum` (itself a multiple of the culling tile's 16 rows).
int Renderer::slice_rows(int width, int height, std::size_t quantum, std::size_t own_image_bytes_per_pixel) const {
  const DeviceLimits& lim = context_.limits();
  const size_t w = size_t(width);
  size_t pixels = std::min(lim.max_launch_pixels, kMaxLaunchPixels);
  const size_t bpp = own_image_bytes_per_pixel;
  if (bpp > 0) pixels = std::min(pixels, lim.max_alloc_bytes / bpp);
  size_t rows = pixels / w;
  size_t band_bytes = 0;  // the culling buffers of one band of kCullTile rows
  if (will_cull()) {
    const size_t band_tiles = (w - 1) / kCullTile + 1;
    const size_t per_tile = std::max(size_t((n_point_ > 0) + (n_spot_ > 0)) * kMaxTileLights * sizeof(cl_int),
                                     6 * sizeof(cl_float));
    band_bytes = band_tiles * per_tile;
    rows = std::min(rows, lim.max_alloc_bytes / band_bytes * size_t(kCullTile));
  }
  if (rows >= size_t(height)) return height;
  rows = rows / quantum * quantum;
  if (rows == 0)
    throw Error("a frame " + std::to_string(width) + " pixels wide cannot be sliced: its smallest slice of " +
                std::to_string(quantum) + " rows has " + std::to_string(quantum * w) + " pixels (a launch takes " +
                std::to_string(lim.max_launch_pixels) + ") and needs " +
                std::to_string(quantum * w * bpp) + " bytes of image and " +
                std::to_string(quantum / kCullTile * band_bytes) +
                " of culling lists per buffer (CL_DEVICE_MAX_MEM_ALLOC_SIZE " + std::to_string(lim.max_alloc_bytes) +
                ")");
  return int(rows);
}

// The ten float planes the kernel reads from a host G-buffer, in its argument order, as the
// layout gives them: where a plane is not read (nz with octahedral normals, py and pz with
// position from depth) another plane of the same size stands in, and px is the depth plane.
std::array<const std::vector<float>*, 10> Renderer::host_float_planes(const GBuffer& g) const {
  std::array<const std::vector<float>*, 10> planes = {&g.px, &g.py, &g.pz, &g.nx, &g.ny, &g.nz, &g.u0, &g.v0, &g.u1, &g.v1};
  if (config_.layout.octahedral_normals) planes[5] = &g.nx;
  if (config_.layout.position != GBufferLayout::Position::Planes) planes[0] = planes[1] = planes[2] = &g.depth;
  return planes;
}

// The host frame's checks, before anything is allocated or written: its planes, and the host
// memory it needs (its planes, the caller's; its image; in the half-gbuffer mode, the half planes).
void Renderer::check_host_frame(const GBuffer& g, PixelFormat format) const {
  const size_t n = g.pixels();
  if (config_.layout.interleaved_half)
    throw InputError("", "gbuffer",
                     "this renderer's layout is interleaved half RGBA targets, which only a DeviceGBuffer holds");
  const std::array<const std::vector<float>*, 10> planes = host_float_planes(g);
  if (config_.layout.position != GBufferLayout::Position::Planes && g.depth.size() != n)
    throw InputError("", "depth",
                     "the renderer rebuilds P from depth: the G-buffer's depth plane must hold width * height values");
  if (config_.layout.position == GBufferLayout::Position::DepthNDC && !inverse_vp_set_)
    throw InputError("", "inverse_view_projection", "not set: call set_inverse_view_projection() before the first frame");
  for (auto* p : planes)
    if (p->size() != n) throw InputError("", "gbuffer", "a plane does not hold width * height values");
  if (g.material.size() != n) throw InputError("", "gbuffer", "the material plane does not hold width * height values");
  if (n == 0) throw InputError("", "gbuffer", "an empty G-buffer (width and height must be at least 1)");
  const bool half = config_.precision == Precision::HalfGBuffer;
  const size_t limit = context_.limits().max_host_bytes;
  const size_t gbuffer_bytes = n * (10 * sizeof(float) + sizeof(int32_t) + g.depth.size() / n * sizeof(float));
  const size_t image_bytes = n * bytes_per_pixel(format), half_bytes = half ? n * 10 * sizeof(std::uint16_t) : 0;
  const size_t need = gbuffer_bytes + image_bytes + half_bytes;
  if (limit > 0 && need > limit)
    throw InputError("", "gbuffer",
                     "a " + std::to_string(g.width) + " x " + std::to_string(g.height) + " frame needs " +
                         std::to_string(need) + " bytes of host memory (G-buffer " + std::to_string(gbuffer_bytes) +
                         ", image " + std::to_string(image_bytes) +
                         (half ? ", half planes " + std::to_string(half_bytes) : std::string()) +
                         "), more than the host's " + std::to_string(limit));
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
  check_host_frame(g, PixelFormat::RGBA32F);
  fit_image(image, g.width, g.height);
  shade_host(g, image.rgba.data(), PixelFormat::RGBA32F);
}

void Renderer::shade(const GBuffer& g, ImageHalf& image) {
  collect();
  check_host_frame(g, PixelFormat::RGBA16F);
  fit_image(image, g.width, g.height);
  shade_host(g, image.rgba.data(), PixelFormat::RGBA16F);
}

void Renderer::shade(const GBuffer& g, Image8& image) {
  collect();
  check_host_frame(g, PixelFormat::SRGBA8);
  fit_image(image, g.width, g.height);
  shade_host(g, image.rgba.data(), PixelFormat::SRGBA8);
}

// A checked host frame into `image`, width * height pixels of `format`.
void Renderer::shade_host(const GBuffer& g, void* image, PixelFormat format) {
  const size_t n = g.pixels();
  const size_t bpp = bytes_per_pixel(format);
  const std::array<const std::vector<float>*, 10> planes = host_float_planes(g);
  const bool half = config_.precision == Precision::HalfGBuffer;
  frame_height_ = g.height;
  const int rows = slice_rows(g.width, g.height, kCullTile, bpp);
  const size_t slices = (size_t(g.height) + size_t(rows) - 1) / size_t(rows);

  const cl::CommandQueue& q = context_.queue();
  // The half-gbuffer mode: the float planes rounded to half into the renderer's own staging,
  // kept from frame to frame (used in place on a CPU device like the caller's planes).
  if (half)
    for (int k = 0; k < 10; ++k) {
      std::vector<std::uint16_t>& h = half_planes_[size_t(k)];
      h.resize(n);
      const std::vector<float>& f = *planes[k];
      for (size_t i = 0; i < n; ++i) h[i] = float_to_half(f[i]);
    }
  if (host_planes_.size() < (in_place_ ? slices : 1)) host_planes_.resize(in_place_ ? slices : 1);
  const size_t w = size_t(g.width);
  cl::Event image_read;  // the copied path's last read of the image
  try {
    Slot& slot = begin_frame(rows, slices);
    for (size_t s = 0; s < slices; ++s) {
      const size_t row0 = s * size_t(rows), h = std::min(size_t(rows), size_t(g.height) - row0);
      const size_t first = row0 * w, m = h * w;
      const size_t slot_index = in_place_ ? s : 0;
      cl::Buffer in[11];
      for (int k = 0; k < 11; ++k) {
        const size_t value = k == 10 ? sizeof(int32_t) : half ? sizeof(std::uint16_t) : sizeof(float);
        const char* base = k == 10 ? reinterpret_cast<const char*>(g.material.data())
                           : half  ? reinterpret_cast<const char*>(half_planes_[size_t(k)].data())
                                   : reinterpret_cast<const char*>(planes[k]->data());
        const void* data = base + first * value;
        const size_t bytes = m * value;
        in[k] = host_plane(slot_index, k, data, bytes, CL_MEM_READ_ONLY);
        // The caller's memory may hold a new frame. In place this write's source is the buffer's
        // own host memory: OpenCL's way to say the host changed it (a no-op on PoCL's CPU device,
        // which uses that memory itself). Otherwise it is the copy of the slice to the device.
        check(q.enqueueWriteBuffer(in[k], CL_FALSE, 0, bytes, data), "clEnqueueWriteBuffer(G-buffer plane)");
      }
      char* out_data = static_cast<char*>(image) + first * bpp;
      const cl::Buffer& out = host_plane(slot_index, 11, out_data, m * bpp, CL_MEM_WRITE_ONLY);
      launch_slice(slot, g.width, int(h), int(row0), in, out, format, nullptr);
      // Copied: the slice's rows back before the next slice's kernel writes the buffer (the
      // queue is in order).
      if (!in_place_)
        check(q.enqueueReadBuffer(out, CL_FALSE, 0, m * bpp, out_data, nullptr, &image_read),
              "clEnqueueReadBuffer(image)");
    }
    end_frame(slot, n, true);
    wait_read(slot);
    wait_for(image_read, "clEnqueueReadBuffer(image)");
  } catch (...) {
    // The writes above may still read the caller's memory, and reads write it: not after this returns.
    context_.queue().finish();
    throw;
  }
  if (in_place_) {
    // Mapping a CL_MEM_USE_HOST_PTR buffer makes the host memory current: no copy on PoCL.
    for (size_t s = 0; s < slices; ++s) {
      const HostPlane& p = host_planes_[s][11];
      cl_int err = CL_SUCCESS;
      cl::Event unmapped;
      void* mapped = q.enqueueMapBuffer(p.buffer, CL_TRUE, CL_MAP_READ, 0, p.bytes, nullptr, nullptr, &err);
      check(err, "clEnqueueMapBuffer(image)");
      check(q.enqueueUnmapMemObject(p.buffer, mapped, nullptr, &unmapped), "clEnqueueUnmapMemObject(image)");
      wait_for(unmapped, "clEnqueueUnmapMemObject(image)");
    }
  }
  collect();
}

void Renderer::check_device_gbuffer(const DeviceGBuffer& g, const cl::Buffer& rgba, PixelFormat format,
                                    cl::Buffer* planes) const {
  if (g.width <= 0 || g.height <= 0) throw InputError("", "gbuffer", "width and height must be at least 1");
  const size_t n = size_t(g.width) * size_t(g.height);
  const bool own_uv1 = g.u1() != nullptr && g.v1() != nullptr;
  cl::Buffer list[11] = {g.px, g.py, g.pz, g.nx, g.ny, g.nz, g.u0, g.v0,
                         own_uv1 ? g.u1 : g.u0, own_uv1 ? g.v1 : g.v0, g.material};
  const GBufferLayout& layout = config_.layout;
  if (layout.interleaved_half) {
    // Three targets (GBufferLayout): each passed for each of its planes, the kernel taking its
    // channel (kernels/gbuffer.cl).
    for (int k = 0; k < 10; ++k) list[k] = k < 3 ? g.px : k < 6 ? g.nx : g.u0;
  } else if (layout.octahedral_normals) {
    list[5] = g.nx;  // nz is not read
  }
  if (layout.position != GBufferLayout::Position::Planes) list[1] = list[2] = g.px;  // px holds the depth
  if (layout.position == GBufferLayout::Position::DepthNDC && !inverse_vp_set_)
    throw InputError("", "inverse_view_projection", "not set: call set_inverse_view_projection() before the first frame");
  // The kernel trusts these sizes: a short buffer would be read or written out of bounds.
  auto bytes = [](const cl::Buffer& b, const char* what) {
    size_t size = 0;
    check(b.getInfo(CL_MEM_SIZE, &size), what);
    return size;
  };
  // Four bytes a value, but for the half-gbuffer mode's ten half planes and the interleaved
  // targets' four halves a pixel.
  const size_t value_bytes = plane_value_bytes();
  for (int k = 0; k < 11; ++k) {
    const cl::Buffer& b = list[k];
    if (b() == nullptr)
      throw InputError("", "gbuffer",
                       layout.interleaved_half ? "a device G-buffer target (px, nx, u0) or the material plane is null"
                                               : "a device G-buffer plane is null (only uv1 may be, and nz with octahedral normals)");
    if (bytes(b, "clGetMemObjectInfo(G-buffer plane)") < n * (k == 10 ? 4 : value_bytes))
      throw InputError("", "gbuffer",
                       layout.interleaved_half ? "a device G-buffer target holds fewer than width * height half RGBA pixels"
                                               : "a device G-buffer plane holds fewer than width * height values");
    planes[k] = b;
  }
  if (rgba() == nullptr || bytes(rgba, "clGetMemObjectInfo(image)") < n * bytes_per_pixel(format))
    throw InputError("", "rgba",
                     std::string("the output buffer holds fewer than width * height pixels of ") +
                         std::to_string(bytes_per_pixel(format)) + " bytes (" + pixel_format_name(format) + " RGBA)");
}

void Renderer::shade(const DeviceGBuffer& g, const cl::Buffer& rgba, PixelFormat format) {
  collect();
  cl::Buffer planes[11];
  check_device_gbuffer(g, rgba, format, planes);
  wait_read(launch_device(g, planes, rgba, format, nullptr, true));
  collect();
}

cl::Event Renderer::enqueue(const DeviceGBuffer& g, const cl::Buffer& rgba, const std::vector<cl::Event>& wait,
                            PixelFormat format) {
  cl::Buffer planes[11];
  check_device_gbuffer(g, rgba, format, planes);
  return launch_device(g, planes, rgba, format, &wait, false).kernel;
}

// A frame of the caller's device buffers: one launch where it fits, else slices over
// sub-buffers whose origins (row0 * width * bytes a value, for 2-, 4- and 16-byte values) are
// multiples of CL_DEVICE_MEM_BASE_ADDR_ALIGN, as clCreateSubBuffer requires.
Renderer::Slot& Renderer::launch_device(const DeviceGBuffer& g, const cl::Buffer* planes, const cl::Buffer& rgba,
                                        PixelFormat format, const std::vector<cl::Event>* wait, bool sync) {
  const size_t w = size_t(g.width), n = w * size_t(g.height);
  const size_t value_bytes = plane_value_bytes();
  const size_t align = context_.limits().base_align_bytes;
  size_t quantum = kCullTile;
  for (size_t v : {value_bytes, sizeof(cl_int), bytes_per_pixel(format)})
    quantum = std::lcm(quantum, align / std::gcd(align, w * v));
  const int rows = slice_rows(g.width, g.height, quantum, 0);
  const size_t slices = (size_t(g.height) + size_t(rows) - 1) / size_t(rows);
  Slot& slot = begin_frame(rows, slices);
  frame_height_ = g.height;
  if (slices == 1) {
    launch_slice(slot, g.width, g.height, 0, planes, rgba, format, wait);
  } else {
    for (size_t s = 0; s < slices; ++s) {
      const size_t row0 = s * size_t(rows), h = std::min(size_t(rows), size_t(g.height) - row0);
      cl::Buffer sub[11], out;
      auto region = [&](const cl::Buffer& parent, size_t value, const char* what) {
        const cl_buffer_region r{row0 * w * value, h * w * value};
        cl_int err = CL_SUCCESS;
        cl::Buffer whole = parent;
        cl::Buffer b = whole.createSubBuffer(0, CL_BUFFER_CREATE_TYPE_REGION, &r, &err);
        check(err, what);
        ++stats_.buffers_created;
        return b;
      };
      for (int k = 0; k < 11; ++k)
        sub[k] = region(planes[k], k == 10 ? sizeof(cl_int) : value_bytes, "clCreateSubBuffer(G-buffer plane)");
      out = region(rgba, bytes_per_pixel(format), "clCreateSubBuffer(image)");
      launch_slice(slot, g.width, int(h), int(row0), sub, out, format, s == 0 ? wait : nullptr);
    }
  }
  end_frame(slot, n, sync);
  return slot;
}

// A frame's first step: its slot (a full ring's oldest frame folded first), its counters zeroed
// (every slice adds to them) and the statistics that launch_slice() adds to.
Renderer::Slot& Renderer::begin_frame(int rows, std::size_t slices) {
  Slot& slot = (*slots_)[launched_frames_ % kFramesInFlight];
  if (launched_frames_ - collected_frames_ == kFramesInFlight) fold(slot);
  const cl_int zero = 0;
  check(context_.queue().enqueueFillBuffer(slot.counters, zero, 0, slot.lines.size() * sizeof(cl_int)),
        "clEnqueueFillBuffer(counters)");
  const bool cull = will_cull();
  stats_.culled = cull;
  stats_.tiles = 0;
  stats_.tile_capacity = cull ? std::min<size_t>(size_t(n_point_), kMaxTileLights) : 0;
  stats_.spot_tile_capacity = cull ? std::min<size_t>(size_t(n_spot_), kMaxTileLights) : 0;
  stats_.slices = slices;
  stats_.slice_rows = rows;
  slot.cull = slot.cull_end = cl::Event();
  slot.kernels.clear();
  slot.n_point = n_point_;
  slot.n_spot = n_spot_;
  slot.start = std::chrono::steady_clock::now();
  return slot;
}

// One launch over `rows` rows (the planes and image given from the slice's first row): the
// culling kernels where the frame is culled, then the shading kernel. Slices are whole bands
// of culling tiles (but for the last), so each slice's tiles are the frame's.
void Renderer::launch_slice(Slot& slot, int width, int rows, int row0, const cl::Buffer* planes, const cl::Buffer& rgba,
                            PixelFormat format, const std::vector<cl::Event>* wait) {
  const size_t n = size_t(width) * size_t(rows);
  const cl::CommandQueue& q = context_.queue();

  // Position from depth (kernels/gbuffer.cl): the ray's r = C + x A + y B for the whole frame's
  // size, or the inverse view-projection as float pairs; zeros for position planes.
  cl_float16 recon_hi{}, recon_lo{};
  if (config_.layout.position == GBufferLayout::Position::Depth) {
    const CameraFrame cam = camera_frame(scene_.eye, *scene_.camera, width, frame_height_, scene_.source, "camera");
    // sx = (2 (x + 0.5) / W - 1) half_w = ax x + bx, sy = (1 - 2 (y + 0.5) / H) half_h = ay y + by
    // (camera.cpp's ray), and r / (r . f) = f + sx right + sy up: right and up are unit and
    // perpendicular to f. In double, each coefficient rounded to float once.
    const double W = width, H = frame_height_;
    const double ax = 2 * cam.half_w / W, bx = (1 / W - 1) * cam.half_w;
    const double ay = -2 * cam.half_h / H, by = (1 - 1 / H) * cam.half_h;
    for (size_t k = 0; k < 3; ++k) {
      recon_hi.s[k] = float(cam.forward[k] + bx * cam.right[k] + by * cam.up[k]);
      recon_hi.s[4 + k] = float(ax * cam.right[k]);
      recon_hi.s[8 + k] = float(ay * cam.up[k]);
    }
  } else if (config_.layout.position == GBufferLayout::Position::DepthNDC) {
    // The eye's translation folded in, in double: rows 0-2 minus E times row 3 give P - E
    // (origin()).
    std::array<double, 16> m = inverse_vp_;
    for (size_t i = 0; i < 3; ++i)
      for (size_t j = 0; j < 4; ++j) m[4 * i + j] -= scene_.eye[i] * inverse_vp_[12 + j];
    for (size_t k = 0; k < 16; ++k) split(m[k], recon_hi.s[k], recon_lo.s[k]);
  }
  // The eye in the kernel's coordinates: at their origin where P comes from depth.
  const bool eye_origin = config_.layout.position != GBufferLayout::Position::Planes;
  const cl_float4 eye_hi = eye_origin ? cl_float4{} : cl_float4{{eye_hi_[0], eye_hi_[1], eye_hi_[2], 0}};
  const cl_float4 eye_lo = eye_origin ? cl_float4{} : cl_float4{{eye_lo_[0], eye_lo_[1], eye_lo_[2], 0}};

  // Light culling: per tile, the box of its positions, then the point lights and spots that
  // reach it (kernels/cull.cl), both on the device ahead of the shading kernel in the in-order
  // queue.
  const bool cull = stats_.culled;
  const size_t tiles = size_t((width - 1) / kCullTile + 1) * size_t((rows - 1) / kCullTile + 1);
  const size_t cap_point = stats_.tile_capacity, cap_spot = stats_.spot_tile_capacity;
  const size_t list_ints = tiles * ((n_point_ > 0 ? kMaxTileLights : 0) + (n_spot_ > 0 ? kMaxTileLights : 0));
  if (cull) stats_.tiles += tiles;
  const std::vector<cl::Event>* shade_wait = wait && !wait->empty() ? wait : nullptr;
  if (cull) {
    cl_int err = CL_SUCCESS;
    // Grown geometrically, but never past the device's largest allocation (slice_rows() keeps
    // a slice's lists within it).
    const size_t max_alloc = context_.limits().max_alloc_bytes;
    if (tile_box_tiles_ < tiles) {
      const size_t grown = std::max(tiles, std::min(2 * tile_box_tiles_, max_alloc / (6 * sizeof(cl_float))));
      tile_box_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, grown * 6 * sizeof(cl_float), nullptr, &err);
      check(err, "clCreateBuffer(tile boxes)");
      tile_counts_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, grown * 2 * sizeof(cl_int), nullptr, &err);
      check(err, "clCreateBuffer(tile counts)");
      tile_box_tiles_ = grown;
      stats_.buffers_created += 2;
    }
    if (tile_list_ints_ < list_ints) {
      const size_t grown = std::max(list_ints, std::min(2 * tile_list_ints_, max_alloc / sizeof(cl_int)));
      tile_lists_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, grown * sizeof(cl_int), nullptr, &err);
      check(err, "clCreateBuffer(tile lists)");
      tile_list_ints_ = grown;
      ++stats_.buffers_created;
    }
    cl_uint b = 0;
    auto barg = [&](const auto& value) { check(tile_bounds_.setArg(b++, value), "clSetKernelArg(tile_bounds)"); };
    barg(cl_int(width));
    barg(cl_int(rows));
    for (int k = 0; k < 6; ++k) barg(planes[k]);
    barg(tile_box_);
    barg(eye_hi);
    barg(eye_lo);
    barg(recon_hi);
    barg(recon_lo);
    barg(cl_int(row0));
    barg(cl_int(frame_height_));
    // Groups of 64 tiles, set (as for the shading kernel) rather than left to a runtime that
    // may put thousands of work-items' private arrays on one thread's stack; the global size
    // is padded and the extra items return.
    const size_t cull_global = (tiles + cull_group_ - 1) / cull_group_ * cull_group_;
    cl::Event bounds, lists;
    check(q.enqueueNDRangeKernel(tile_bounds_, cl::NullRange, cl::NDRange(cull_global), cl::NDRange(cull_group_),
                                 shade_wait, &bounds),
          "clEnqueueNDRangeKernel(tile_bounds)");
    cl_uint c = 0;
    auto carg = [&](const auto& value) { check(tile_lights_.setArg(c++, value), "clSetKernelArg(tile_lights)"); };
    carg(cl_int(tiles));
    carg(tile_box_);
    carg(cull_lights_.buffer);
    carg(cl_int(n_point_));
    carg(cl_int(n_spot_));
    carg(cl_int(cap_point));
    carg(cl_int(cap_spot));
    carg(tile_counts_);
    carg(tile_lists_);
    carg(slot.counters);
    check(q.enqueueNDRangeKernel(tile_lights_, cl::NullRange, cl::NDRange(cull_global), cl::NDRange(cull_group_),
                                 nullptr, &lists),
          "clEnqueueNDRangeKernel(tile_lights)");
    if (slot.cull() == nullptr) slot.cull = bounds;
    slot.cull_end = lists;
    shade_wait = nullptr;  // the in-order queue runs the shading after both
  }

  cl_uint a = 0;
  auto arg = [&](const auto& value) { check(kernel_.setArg(a++, value), "clSetKernelArg"); };
  arg(cl_int(n));
  for (int k = 0; k < 11; ++k) arg(planes[k]);
  arg(rgba);
  arg(point_lights_.buffer);
  arg(cl_int(n_point_));
  arg(directional_lights_.buffer);
  arg(cl_int(n_directional_));
  arg(spot_lights_.buffer);
  arg(cl_int(n_spot_));
  arg(materials_.buffer);
  arg(cl_int(stats_.materials));
  arg(texture_info_.buffer);
  arg(texels_.buffer);
  arg(eye_hi);
  arg(eye_lo);
  arg(cl_float4{{ambient_[0], ambient_[1], ambient_[2], 0}});
  arg(cl_float4{{background_[0], background_[1], background_[2], 0}});
  arg(slot.counters);
  arg(cl_int(width));
  arg(cl_int(cull));
  arg(cull ? tile_counts_ : slot.counters);  // unread when not culled: any valid buffer
  arg(cull ? tile_lists_ : slot.counters);
  arg(cl_int(cull ? cap_point + cap_spot : 0));
  arg(cl_int(cull ? cap_point : 0));
  arg(cl_int(format == PixelFormat::SRGBA8 ? OUT_SRGB8 : format == PixelFormat::RGBA16F ? OUT_HALF4 : OUT_FLOAT4));
  arg(srgb_table_);
  arg(recon_hi);
  arg(recon_lo);
  arg(cl_int(row0));
  arg(cl_int(frame_height_));

  // The work-group size is set, not left to the runtime: PoCL's CPU device otherwise picks up to
  // thousands of work-items per group and keeps their private arrays (the packet's lane
  // buffers, about 2 KiB) on one thread's stack, which overflowed at 641 x 479 pixels. Each
  // work-item takes packets_per_item packets of LANES pixels; the global size is padded, and
  // packets past the frame's last return at once.
  const size_t packets = (n + size_t(config_.lanes) - 1) / size_t(config_.lanes);
  const size_t per_item = size_t(config_.packets_per_item);  // 1 or more (use_config)
  const size_t items = (packets + per_item - 1) / per_item;
  const size_t local = std::min(work_group_size_, items);
  const size_t global = (items + local - 1) / local * local;
  cl::Event kernel;
  check(q.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(global), cl::NDRange(local), shade_wait, &kernel),
        "clEnqueueNDRangeKernel(shade)");
  slot.kernels.push_back(kernel);
  slot.kernel = kernel;
}

// A frame's last step: the counters read back (non-blocking, into the slot, which lives on the
// heap until the destructor has waited for this read) and the frame counted as launched.
void Renderer::end_frame(Slot& slot, std::size_t pixels, bool sync) {
  cl::Event read;
  const cl_int read_err =
      context_.queue().enqueueReadBuffer(slot.counters, CL_FALSE, 0, slot.lines.size() * sizeof(cl_int), slot.lines.data(),
                                         nullptr, &read);
  slot.read = read;
  slot.frame = size_t(++launched_frames_);
  slot.pixels = pixels;
  slot.materials = stats_.materials;
  slot.first = !launched_;
  slot.sync = sync;
  slot.pending = true;
  slot.waited = false;
  launched_ = true;
  stats_.frames = slot.frame;
  if (read_err != CL_SUCCESS) {
    // The kernels were enqueued: wait for them so that the slot can be taken again.
    for (const cl::Event& k : slot.kernels) k.wait();
    slot.pending = false;
    ++collected_frames_;
    check(read_err, "clEnqueueReadBuffer(counters)");
  }
}

// Waits for a frame's kernel and counters. A frame that failed on the device is collected (it
// will give nothing more) and its CLError thrown.
void Renderer::wait_read(Slot& slot) {
  if (slot.waited) return;
  try {
    for (const cl::Event& k : slot.kernels) wait_for(k, "clEnqueueNDRangeKernel(shade)");
    wait_for(slot.read, "clEnqueueReadBuffer(counters)");
  } catch (...) {
    slot.pending = false;
    ++collected_frames_;
    throw;
  }
  slot.waited = true;
  slot.done = std::chrono::steady_clock::now();
}

// Reads the oldest outstanding frame's counters into the statistics; a bad material count is
// kept for collect() to report.
void Renderer::fold(Slot& slot) {
  wait_read(slot);
  slot.counts[0] = slot.counts[1] = 0;
  for (int k = 0; k < COUNTER_LINES; ++k) {
    slot.counts[0] += slot.lines[std::size_t(k) * COUNTER_STRIDE + C_BACKGROUND];
    slot.counts[1] += slot.lines[std::size_t(k) * COUNTER_STRIDE + C_BAD_MATERIAL];
  }
  slot.pending = false;
  ++collected_frames_;
  stats_.pixels = slot.pixels;
  stats_.background_pixels = size_t(slot.counts[0]);
  cl_ulong queued = 0, t0 = 0, t1 = 0;
  stats_.kernel_ms = 0;
  // From the first slice's kernel to the last one's.
  const cl::Event& k0 = slot.kernels.front();
  const bool profiled = k0.getProfilingInfo(CL_PROFILING_COMMAND_QUEUED, &queued) == CL_SUCCESS &&
                        k0.getProfilingInfo(CL_PROFILING_COMMAND_START, &t0) == CL_SUCCESS &&
                        slot.kernel.getProfilingInfo(CL_PROFILING_COMMAND_END, &t1) == CL_SUCCESS;
  // With culling, from the start of its first kernel: the frame's device time is all three.
  cl_ulong c0 = 0;
  if (profiled && slot.cull() != nullptr && slot.cull.getProfilingInfo(CL_PROFILING_COMMAND_START, &c0) == CL_SUCCESS)
    t0 = std::min(t0, c0);
  if (profiled) stats_.kernel_ms = double(t1 - t0) * 1e-6;
  // The culling kernels' statistics (kernels/cull.cl: slots 2-7 of each counter line).
  stats_.surface_tiles = stats_.tile_lights_min = stats_.tile_lights_max = 0;
  stats_.tile_lights_mean = stats_.culled_share = stats_.cull_ms = 0;
  if (slot.cull() != nullptr) {
    size_t listed = 0, overflow_point = 0, overflow_spot = 0, fewest = 0, most = 0;
    for (int k = 0; k < COUNTER_LINES; ++k) {
      const cl_int* line = slot.lines.data() + std::ptrdiff_t(k) * COUNTER_STRIDE;
      listed += size_t(line[C_LISTED]);
      stats_.surface_tiles += size_t(line[C_SURFACE_TILES]);
      overflow_point += size_t(line[C_POINT_FULL]);
      overflow_spot += size_t(line[C_SPOT_FULL]);
      fewest = std::max(fewest, size_t(line[C_FEWEST]));
      most = std::max(most, size_t(line[C_MOST]));
    }
    if (stats_.surface_tiles > 0) {
      const size_t all = size_t(slot.n_point) + size_t(slot.n_spot);
      stats_.tile_lights_min = (size_t(1) << 30) - fewest;
      stats_.tile_lights_max = most;
      stats_.tile_lights_mean =
          double(listed + overflow_point * size_t(slot.n_point) + overflow_spot * size_t(slot.n_spot)) /
          double(stats_.surface_tiles);
      stats_.culled_share = all > 0 ? 1 - stats_.tile_lights_mean / double(all) : 0;
    }
    cl_ulong b0 = 0, b1 = 0;
    if (slot.cull.getProfilingInfo(CL_PROFILING_COMMAND_START, &b0) == CL_SUCCESS &&
        slot.cull_end.getProfilingInfo(CL_PROFILING_COMMAND_END, &b1) == CL_SUCCESS)
      stats_.cull_ms = double(b1 - b0) * 1e-6;
  }
  if (slot.first)
    stats_.first_launch_ms = slot.sync ? std::chrono::duration<double, std::milli>(slot.done - slot.start).count()
                             : profiled ? double(t1 - queued) * 1e-6
                                        : 0;
  if (slot.counts[1] > 0) {
    if (bad_.frames == 0) {
      bad_.first_frame = slot.frame;
      bad_.first_pixels = size_t(slot.counts[1]);
      bad_.first_materials = slot.materials;
      bad_.first_sync = slot.sync;
    }
    ++bad_.frames;
    bad_.pixels += size_t(slot.counts[1]);
  }
}

const FrameStats& Renderer::collect() {
  while (collected_frames_ < launched_frames_) fold((*slots_)[collected_frames_ % kFramesInFlight]);
  if (bad_.frames > 0) {
    const Bad b = bad_;
    bad_ = {};
    std::string what = std::to_string(b.first_pixels) + " surface pixels have a material index outside [0, " +
                       std::to_string(b.first_materials) + ")";
    if (!b.first_sync || b.frames > 1) what = "frame " + std::to_string(b.first_frame) + ": " + what;
    if (b.frames > 1)
      what += " (" + std::to_string(b.frames) + " frames had such pixels, " + std::to_string(b.pixels) + " in all)";
    throw InputError("", "mat", what);
  }
  return stats_;
}

}  // namespace clshade
