#include "light_culler.hpp"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <numbers>
#include <string>
#include <tuple>

#include "device_scene.hpp"
#include "layout.hpp"

namespace clshade::detail {

using namespace layout;

namespace {

// The planes' first capacity, in lights of each type.
constexpr std::size_t kMinLights = 16;

std::size_t padded(std::size_t n) { return (n + CULL_PAD - 1) / CULL_PAD * CULL_PAD; }

// Each group of CULL_PAD lights' sphere (CULL_GROUP_FLOATS) into `out`, from one type's planes
// (x, y, z `padded` apart; n real lights) and reaches: centred on the middle of its lights'
// positions' box, of radius the largest |Q - c| + reach (1 + 1e-5), in double and rounded up by
// 1e-6 of itself, so that a box the sphere misses (by cull.cl's group_misses) every light's own
// test misses too (the triangle inequality: a light's distance to the box is at least the
// centre's less |Q - c|). Padding lights (at FLT_MAX, reaching nothing) are not in it; a group
// of padding alone has radius -1 and misses every box.
void group_spheres(const float* planes, std::size_t padded, std::size_t n, const std::vector<double>& reach,
                   float* out) {
  for (std::size_t k0 = 0; k0 < padded; k0 += CULL_PAD, out += CULL_GROUP_FLOATS) {
    const std::size_t k1 = std::min(n, k0 + CULL_PAD);
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (std::size_t k = k0; k < k1; ++k)
      for (std::size_t c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], double(planes[c * padded + k]));
        hi[c] = std::max(hi[c], double(planes[c * padded + k]));
      }
    double centre[3], radius = k1 > k0 ? 0.0 : -1.0;
    for (std::size_t c = 0; c < 3; ++c) centre[c] = k1 > k0 ? 0.5 * (lo[c] + hi[c]) : 0.0;
    for (std::size_t k = k0; k < k1; ++k) {
      double d2 = 0;
      for (std::size_t c = 0; c < 3; ++c) {
        const double e = double(planes[c * padded + k]) - centre[c];
        d2 += e * e;
      }
      radius = std::max(radius, std::sqrt(d2) + reach[k] * (1 + 1e-5));  // an infinite reach: infinite
    }
    for (std::size_t c = 0; c < 3; ++c) out[c] = float(centre[c]);
    out[3] = std::isfinite(radius) && radius * (1 + 1e-6) < double(FLT_MAX) ? float(radius * (1 + 1e-6)) : FLT_MAX;
  }
}

}  // namespace

LightCuller::Kernels LightCuller::kernels(Context& context, const cl::Program& program) {
  Kernels k;
  cl_int err = CL_SUCCESS;
  k.bounds = cl::Kernel(program, "tile_bounds", &err);
  check(err, "clCreateKernel(tile_bounds)");
  k.lists = cl::Kernel(program, "tile_lights", &err);
  check(err, "clCreateKernel(tile_lights)");
  k.offsets = cl::Kernel(program, "tile_offsets", &err);
  check(err, "clCreateKernel(tile_offsets)");
  k.blocks = cl::Kernel(program, "block_marks", &err);
  check(err, "clCreateKernel(block_marks)");
  k.reach = cl::Kernel(program, "pixel_reach", &err);
  check(err, "clCreateKernel(pixel_reach)");
  const DeviceLimits& lim = context.limits();
  size_t group = 64, scan_group = CULL_SCAN_GROUP;
  for (const auto& [kernel, name] :
       {std::pair{&k.bounds, "tile_bounds"}, {&k.lists, "tile_lights"}, {&k.offsets, "tile_offsets"},
        {&k.blocks, "block_marks"}, {&k.reach, "pixel_reach"}}) {
    size_t m = 0;
    check(kernel->getWorkGroupInfo(context.device(), CL_KERNEL_WORK_GROUP_SIZE, &m),
          "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
    if (kernel == &k.offsets)
      scan_group = std::max<size_t>(1, std::min(scan_group, m));
    else
      group = std::max<size_t>(1, std::min(group, m));
    cl_ulong local = 0;
    check(kernel->getWorkGroupInfo(context.device(), CL_KERNEL_LOCAL_MEM_SIZE, &local),
          "clGetKernelWorkGroupInfo(CL_KERNEL_LOCAL_MEM_SIZE)");
    if (local > lim.local_mem_bytes)
      throw Error(std::string("kernel ") + name + " needs " + std::to_string(local) +
                  " bytes of local memory, more than the device's CL_DEVICE_LOCAL_MEM_SIZE of " +
                  std::to_string(lim.local_mem_bytes));
  }
  k.group = std::max<size_t>(1, std::min(group, lim.max_work_group_size));
  k.scan_group = std::max<size_t>(1, std::min(scan_group, lim.max_work_group_size));
  return k;
}

void LightCuller::reach_stats(SceneStats& s) const {
  s.lights_with_reach = reach_.lights_with_reach;
  s.reach_min = reach_.reach_min;
  s.reach_max = reach_.reach_max;
}

// The culling planes of kernels/cull.cl: per point light x, y, z (hi + lo in float: the
// culling slack covers its rounding) and 1/reach; per spot the same and its axis D, cos w and
// sin w. Each plane is padded to a multiple of CULL_PAD with lights that reach nothing
// (1/reach = FLT_MAX at infinity). Lights are taken in the records' order.
void LightCuller::upload_planes(const DeviceScene& scene) {
  settle(planes_, "clEnqueueWriteBuffer(culling planes)");
  // The cutoff's largest response of a lit material: R_c = kd_c T + ks_c (Renderer's
  // set_light_cutoff); infinite with a lit Cook-Torrance material.
  Vec3 response{0, 0, 0};
  for (const Material& m : scene.scene().materials) {
    if (!m.lit) continue;
    const double T = m.texture0 >= 0 || m.texture1 >= 0 ? double(scene.max_texel()) : 1.0;
    if (m.specular == SpecularModel::Custom) {
      // A custom model's declared bound B holds for kd, ks and texels within [0, 1]
      // (docs/CUSTOM-MODELS.md); scaled by the largest of them above 1. No bound: unbounded.
      const auto it = scene.scene().models.find(m.model);
      const double B = it != scene.scene().models.end() && it->second.bound ? *it->second.bound : INFINITY;
      for (size_t c = 0; c < 3; ++c)
        response[c] = std::max(response[c], B * std::max({1.0, T, m.kd[c], m.ks[c], m.kd[c] * T}));
      continue;
    }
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
    if (!(cutoff_ > 0)) return double(INFINITY);
    double M = 0;
    for (size_t c = 0; c < 3; ++c) M = std::max(M, l.intensity[c] * response[c]);
    if (!std::isfinite(M)) return double(INFINITY);
    const double K = M / cutoff_ * (1 + 1e-5);
    // falloff "gltf": f_att = 1 / max(d^2, 1e-4) is at most 1e4 (under eps everywhere where
    // 1e4 < 1 / K), and at most 1 / K from d = sqrt(K) on.
    if (l.falloff == Falloff::Gltf) return K < 1e-4 ? 0.0 : std::sqrt(K);
    const double c1 = l.attenuation[0], c2 = l.attenuation[1], c3 = l.attenuation[2];
    if (K <= 1 || c1 >= K) return 0.0;  // f_att <= 1: under eps at any distance
    if (c2 == 0 && c3 == 0) return double(INFINITY);
    return 2 * (K - c1) / (c2 + std::sqrt(c2 * c2 + 4 * c3 * (K - c1)));
  };
  reach_.lights_with_reach = 0;
  reach_.reach_min = INFINITY;
  reach_.reach_max = 0;
  // Per record, in the records' order (DeviceScene's space order).
  std::vector<double> point_reach, spot_reach;
  const std::vector<Light>& lights = scene.scene().lights;
  for (auto [sources, out] : {std::pair{&scene.point_sources(), &point_reach}, {&scene.spot_sources(), &spot_reach}})
    for (std::size_t i : *sources) {
      const Light& l = lights[i];
      const double reach = std::isfinite(l.range) ? l.range : budget_reach(l);
      if (std::isfinite(reach)) {
        ++reach_.lights_with_reach;
        reach_.reach_min = std::min(reach_.reach_min, reach);
        reach_.reach_max = std::max(reach_.reach_max, reach);
      }
      out->push_back(reach);
    }
  if (reach_.lights_with_reach == 0) reach_.reach_min = 0;
  // 1/reach as the kernel tests it: a range's own float 1/r (the window's, from the record); a
  // budget's rounded (its 1e-5 margin covers that); FLT_MAX for a reach of 0 or below float's
  // range; 0 for none.
  auto inverse = [](double reach, const float* record) {
    if (!std::isfinite(reach)) return 0.0f;
    if (record[LP_INV_RANGE] != 0.0f) return record[LP_INV_RANGE];
    return reach > 0 ? to_float_clamped(1.0 / reach) : FLT_MAX;
  };
  const size_t n_point = size_t(scene.n_point()), n_spot = size_t(scene.n_spot());
  const size_t pp = padded(n_point), ps = padded(n_spot);
  const std::vector<float>& points = scene.point_records();
  const std::vector<float>& spots = scene.spot_records();
  staging_.assign(CULL_POINT_PLANES * pp + CULL_SPOT_PLANES * ps + CULL_GROUP_FLOATS * (pp + ps) / CULL_PAD, 0.0f);
  for (size_t k = 0; k < pp; ++k) {
    const bool real = k < n_point;
    const float* l = real ? points.data() + k * POINT_STRIDE : nullptr;
    for (size_t c = 0; c < 3; ++c) staging_[c * pp + k] = real ? l[LP_POS_HI + c] + l[LP_POS_LO + c] : FLT_MAX;
    staging_[3 * pp + k] = real ? inverse(point_reach[k], l) : FLT_MAX;
  }
  float* sp = staging_.data() + CULL_POINT_PLANES * pp;
  for (size_t k = 0; k < ps; ++k) {
    const bool real = k < n_spot;
    const float* l = real ? spots.data() + k * SPOT_STRIDE : nullptr;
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
  float* spheres = sp + CULL_SPOT_PLANES * ps;
  group_spheres(staging_.data(), pp, n_point, point_reach, spheres);
  group_spheres(sp, ps, n_spot, spot_reach, spheres + CULL_GROUP_FLOATS * (pp / CULL_PAD));
  buffers_created_ += write_array(context_, planes_, staging_.data(), staging_.size() * sizeof(float),
                                  kMinLights * (CULL_POINT_PLANES + CULL_SPOT_PLANES) * sizeof(float),
                                  "clCreateBuffer(culling planes)");
}

void LightCuller::check_planes(const std::vector<Light>& lights) const {
  size_t point = 0, spot = 0;
  for (const Light& l : lights) {
    if (l.type == LightType::Directional) continue;
    ++(has_cone(l) ? spot : point);  // as upload_planes sorts them
  }
  const size_t max_alloc = context_.limits().max_alloc_bytes;
  const size_t planes = (padded(point) * CULL_POINT_PLANES + padded(spot) * CULL_SPOT_PLANES +
                         (padded(point) + padded(spot)) / CULL_PAD * CULL_GROUP_FLOATS) *
                        sizeof(float);
  if (planes > max_alloc)
    throw Error(std::to_string(point) + " point lights and " + std::to_string(spot) + " spots need " +
                std::to_string(planes) + " bytes of culling planes, more than the device's largest allocation "
                "(CL_DEVICE_MAX_MEM_ALLOC_SIZE) of " + std::to_string(max_alloc) + " bytes");
}

std::size_t LightCuller::band_bytes(std::size_t width, int n_point, int n_spot) {
  const size_t band_tiles = (width - 1) / CULL_TILE + 1;
  const size_t per_tile = std::max({size_t(CULL_LIST_INTS(size_t(n_point) + size_t(n_spot))) * sizeof(cl_int),
                                    CULL_BOX_FLOATS * sizeof(cl_float), CULL_HEAD_INTS * sizeof(cl_int)});
  return band_tiles * per_tile;
}

std::size_t LightCuller::list_limit_bytes(const DeviceLimits& limits) {
  return std::min(limits.max_alloc_bytes, size_t(INT_MAX) * sizeof(cl_int));
}

// The tiles' boxes and headers, and the marks of the count pass and of the blocks, for a slice
// of `tiles` tiles and `blocks` blocks.
void LightCuller::grow_tile_buffers(std::size_t tiles, std::size_t blocks, int n_point, int n_spot) {
  cl_int err = CL_SUCCESS;
  // Grown geometrically, but never past the device's largest allocation (the renderer's
  // slices keep a slice's buffers within it).
  const size_t max_alloc = context_.limits().max_alloc_bytes;
  if (tile_box_tiles_ < tiles) {
    const size_t box_bytes = CULL_BOX_FLOATS * sizeof(cl_float), head_bytes = CULL_HEAD_INTS * sizeof(cl_int);
    const size_t most = max_alloc / std::max(box_bytes, head_bytes) - 1;
    const size_t grown = std::max(tiles, std::min(2 * tile_box_tiles_, most));
    tile_box_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, grown * box_bytes, nullptr, &err);
    check(err, "clCreateBuffer(tile boxes)");
    // One header more: its first int is the scan's total.
    tile_heads_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, (grown + 1) * head_bytes, nullptr, &err);
    check(err, "clCreateBuffer(tile headers)");
    tile_box_tiles_ = grown;
    buffers_created_ += 2;
  }
  // The marks of the count pass and of the blocks: a bit per group of 16 lights and tile or block.
  const size_t words = std::max<size_t>(1, (padded(size_t(n_point)) / 16 + padded(size_t(n_spot)) / 16 + 31) / 32);
  for (auto [buffer, capacity, need, what] :
       {std::tuple{&tile_groups_, &tile_group_words_, tiles * words, "clCreateBuffer(tile light groups)"},
        {&block_groups_, &block_group_words_, blocks * words, "clCreateBuffer(block light groups)"}}) {
    if (*capacity >= need) continue;
    const size_t grown = std::max(need, std::min(2 * *capacity, max_alloc / sizeof(cl_uint)));
    *buffer = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, grown * sizeof(cl_uint), nullptr, &err);
    check(err, what);
    *capacity = grown;
    ++buffers_created_;
  }
}

namespace {
// Whether an event of `wait` (may be null) has not completed yet.
bool any_pending(const std::vector<cl::Event>* wait) {
  if (wait == nullptr) return false;
  for (const cl::Event& e : *wait) {
    cl_int status = CL_COMPLETE;
    check(e.getInfo(CL_EVENT_COMMAND_EXECUTION_STATUS, &status), "clGetEventInfo(CL_EVENT_COMMAND_EXECUTION_STATUS)");
    if (status != CL_COMPLETE) return true;
  }
  return false;
}
}  // namespace

LightCuller::Launch LightCuller::enqueue(const Slice& s, int n_point, int n_spot, const cl::Buffer& counters,
                                         const std::vector<cl::Event>* wait) {
  const cl::CommandQueue& q = context_.queue();
  const size_t tiles_x = (size_t(s.width) - 1) / CULL_TILE + 1, tiles_y = (size_t(s.rows) - 1) / CULL_TILE + 1;
  const size_t tiles = tiles_x * tiles_y;
  const size_t blocks = ((tiles_x - 1) / CULL_BLOCK + 1) * ((tiles_y - 1) / CULL_BLOCK + 1);
  grow_tile_buffers(tiles, blocks, n_point, n_spot);
  cl_int err = CL_SUCCESS;
  const FramePlacement& f = *s.placement;
  ArgBinder<BoundsArg, BA_COUNT> b(kernels_.bounds, "clSetKernelArg(tile_bounds)");
  b(BA_width, cl_int(s.width));
  b(BA_height, cl_int(s.rows));
  const BoundsArg plane_args[6] = {BA_px, BA_py, BA_pz, BA_nx, BA_ny, BA_nz};
  for (int k = 0; k < 6; ++k) b(plane_args[k], s.planes[k]);
  b(BA_bounds, tile_box_);
  b(BA_heads, tile_heads_);
  b(BA_eye_hi, f.eye_hi);
  b(BA_eye_lo, f.eye_lo);
  b(BA_recon_hi, f.recon_hi);
  b(BA_recon_lo, f.recon_lo);
  b(BA_row0, cl_int(s.row0));
  b(BA_frame_height, cl_int(s.frame_height));
  b.check_all();
  // Groups of kernels_.group tiles, set (as for the shading kernel) rather than left to a
  // runtime that may put thousands of work-items' private arrays on one thread's stack; the
  // global size is padded and the extra items return.
  const size_t group = kernels_.group;
  const size_t global = (tiles + group - 1) / group * group;
  Launch launch;
  launch.tiles = tiles;
  check(q.enqueueNDRangeKernel(kernels_.bounds, cl::NullRange, cl::NDRange(global), cl::NDRange(group), wait,
                               &launch.bounds),
        "clEnqueueNDRangeKernel(tile_bounds)");
  ArgBinder<BlockArg, KA_COUNT> k(kernels_.blocks, "clSetKernelArg(block_marks)");
  k(KA_tiles_x, cl_int(tiles_x));
  k(KA_tiles_y, cl_int(tiles_y));
  k(KA_bounds, tile_box_);
  k(KA_planes, planes_.buffer);
  k(KA_n_point, cl_int(n_point));
  k(KA_n_spot, cl_int(n_spot));
  k(KA_groups, block_groups_);
  k.check_all();
  // A frame has few blocks (135 at 960x540): groups of at most a sixteenth of them, so that
  // every compute unit gets some (in groups of 64 the two cores here took three groups, 2 to 1).
  const size_t block_group = std::max<size_t>(1, std::min(group, blocks / 16));
  const size_t block_global = (blocks + block_group - 1) / block_group * block_group;
  check(q.enqueueNDRangeKernel(kernels_.blocks, cl::NullRange, cl::NDRange(block_global), cl::NDRange(block_group)),
        "clEnqueueNDRangeKernel(block_marks)");
  ArgBinder<ListsArg, LA_COUNT> l(kernels_.lists, "clSetKernelArg(tile_lights)");
  l(LA_n_tiles, cl_int(tiles));
  l(LA_bounds, tile_box_);
  l(LA_planes, planes_.buffer);
  l(LA_n_point, cl_int(n_point));
  l(LA_n_spot, cl_int(n_spot));
  l(LA_eye_hi, f.eye_hi);
  l(LA_eye_lo, f.eye_lo);
  l(LA_fill, cl_int(0));
  l(LA_heads, tile_heads_);
  l(LA_groups, tile_groups_);
  l(LA_block_groups, block_groups_);
  l(LA_tiles_x, cl_int(tiles_x));
  // The count pass writes no entry: any valid buffer until the list buffer exists.
  l(LA_lists, tile_lists_() != nullptr ? tile_lists_ : counters);
  l(LA_counters, counters);
  l.check_all();
  check(q.enqueueNDRangeKernel(kernels_.lists, cl::NullRange, cl::NDRange(global), cl::NDRange(group)),
        "clEnqueueNDRangeKernel(tile_lights, count)");
  ArgBinder<ScanArg, CA_COUNT> c(kernels_.offsets, "clSetKernelArg(tile_offsets)");
  c(CA_n_tiles, cl_int(tiles));
  c(CA_heads, tile_heads_);
  c.check_all();
  const size_t scan = kernels_.scan_group;
  check(q.enqueueNDRangeKernel(kernels_.offsets, cl::NullRange, cl::NDRange(scan), cl::NDRange(scan)),
        "clEnqueueNDRangeKernel(tile_offsets)");
  // The fill needs a buffer of the total's size before it runs: the total is read back here,
  // blocking, so that the lists are complete when the shading kernel after them in the queue
  // runs and no frame is shaded twice. A frame that waits on an event not yet complete (a user
  // event its caller sets after enqueue() returns) would block here until that event, which may
  // never come: its lists get room for every light in every tile instead, where that fits the
  // device, and no total is read.
  const size_t limit = list_limit_bytes(context_.limits()) / sizeof(cl_int);
  const size_t worst = tiles * size_t(CULL_LIST_INTS(size_t(n_point) + size_t(n_spot)));
  size_t needed = worst;
  if (!(worst <= limit && any_pending(wait))) {
    check(q.enqueueReadBuffer(tile_heads_, CL_TRUE, tiles * CULL_HEAD_INTS * sizeof(cl_int), sizeof(cl_int), &total_),
          "clEnqueueReadBuffer(tile list total)");
    needed = size_t(std::max<cl_int>(total_, 0));
  }
  if (tile_list_ints_ < needed || tile_lists_() == nullptr) {
    // At least kMinLights entries a tile, as the planes hold kMinLights lights at first: a
    // scene of a few lights lists them all in every tile without growing the buffer.
    const size_t grown =
        std::max({needed, std::min(2 * tile_list_ints_, limit), std::min(tiles * CULL_LIST_INTS(kMinLights), limit)});
    tile_lists_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, grown * sizeof(cl_int), nullptr, &err);
    check(err, "clCreateBuffer(tile lists)");
    tile_list_ints_ = grown;
    ++buffers_created_;
  }
  l(LA_fill, cl_int(1));
  l(LA_lists, tile_lists_);
  check(q.enqueueNDRangeKernel(kernels_.lists, cl::NullRange, cl::NDRange(global), cl::NDRange(group), nullptr,
                               &launch.lists),
        "clEnqueueNDRangeKernel(tile_lights, fill)");
  return launch;
}

void LightCuller::enqueue_reach(const Slice& s, int n_point, int n_spot, const cl::Buffer& counters) {
  const size_t tiles_x = (size_t(s.width) - 1) / CULL_TILE + 1, tiles_y = (size_t(s.rows) - 1) / CULL_TILE + 1;
  const FramePlacement& f = *s.placement;
  ArgBinder<ReachArg, RA_COUNT> b(kernels_.reach, "clSetKernelArg(pixel_reach)");
  b(RA_width, cl_int(s.width));
  b(RA_height, cl_int(s.rows));
  const ReachArg plane_args[6] = {RA_px, RA_py, RA_pz, RA_nx, RA_ny, RA_nz};
  for (int k = 0; k < 6; ++k) b(plane_args[k], s.planes[k]);
  b(RA_eye_hi, f.eye_hi);
  b(RA_eye_lo, f.eye_lo);
  b(RA_recon_hi, f.recon_hi);
  b(RA_recon_lo, f.recon_lo);
  b(RA_row0, cl_int(s.row0));
  b(RA_frame_height, cl_int(s.frame_height));
  b(RA_heads, tile_heads_);
  b(RA_lists, tile_lists_);
  b(RA_planes, planes_.buffer);
  b(RA_n_point, cl_int(n_point));
  b(RA_n_spot, cl_int(n_spot));
  b(RA_counters, counters);
  b.check_all();
  const size_t group = kernels_.group, tiles = tiles_x * tiles_y;
  check(context_.queue().enqueueNDRangeKernel(kernels_.reach, cl::NullRange,
                                              cl::NDRange((tiles + group - 1) / group * group), cl::NDRange(group)),
        "clEnqueueNDRangeKernel(pixel_reach)");
}

void LightCuller::fold(const std::vector<cl_int>& lines, int n_point, int n_spot, const cl::Event& first,
                       const cl::Event& last, CullStats& out) {
  size_t listed = 0, fewest = 0, most = 0, pixels = 0;
  unsigned long long shaded = 0, reached = 0;
  out.surface_tiles = 0;
  for (int k = 0; k < COUNTER_LINES; ++k) {
    const cl_int* line = lines.data() + std::ptrdiff_t(k) * COUNTER_STRIDE;
    listed += size_t(line[C_LISTED]);
    out.surface_tiles += size_t(line[C_SURFACE_TILES]);
    fewest = std::max(fewest, size_t(line[C_FEWEST]));
    most = std::max(most, size_t(line[C_MOST]));
    pixels += size_t(line[C_SURFACE_PIXELS]);
    shaded += (static_cast<unsigned long long>(std::uint32_t(line[C_SHADED_HI])) << 16) +
              std::uint32_t(line[C_SHADED_LO]);
    reached += (static_cast<unsigned long long>(std::uint32_t(line[C_REACH_HI])) << 16) +
               std::uint32_t(line[C_REACH_LO]);
  }
  out.list_entries = listed;
  out.pixel_lights = shaded;
  out.pixel_lights_mean = pixels > 0 ? double(shaded) / double(pixels) : 0;
  if (out.reach_counted) {
    out.pixel_reach = reached;
    out.pixel_reach_mean = pixels > 0 ? double(reached) / double(pixels) : 0;
  }
  if (out.surface_tiles > 0) {
    const size_t all = size_t(n_point) + size_t(n_spot);
    out.tile_lights_min = size_t(C_FEWEST_BIAS) - fewest;
    out.tile_lights_max = most;
    out.tile_lights_mean = double(listed) / double(out.surface_tiles);
    out.culled_share = all > 0 ? 1 - out.tile_lights_mean / double(all) : 0;
  }
  cl_ulong b0 = 0, b1 = 0;
  if (first.getProfilingInfo(CL_PROFILING_COMMAND_START, &b0) == CL_SUCCESS &&
      last.getProfilingInfo(CL_PROFILING_COMMAND_END, &b1) == CL_SUCCESS)
    out.ms = double(b1 - b0) * 1e-6;
}

}  // namespace clshade::detail
