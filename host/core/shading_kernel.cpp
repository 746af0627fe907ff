#include "shading_kernel.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "clshade/error.hpp"
#include "device_scene.hpp"
#include "layout.hpp"

namespace clshade::detail {

using namespace layout;

namespace {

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

// The specular models whose loops the variant holds.
std::vector<std::string> models_kept(const KernelConfig& c) {
  std::vector<std::string> m;
  if (c.phong) m.emplace_back("phong");
  if (c.blinn_phong) m.emplace_back("blinn-phong");
  if (c.cook_torrance) m.emplace_back("cook-torrance");
  for (const std::string& name : c.custom_models) m.push_back("custom:" + name);
  m.emplace_back("none");
  return m;
}

// A build that failed in a user's model file (custom_models.cpp's #line names it) is that
// file's error: an InputError naming the file and the line, with the compiler's message.
void throw_model_error(const KernelConfig& config, const BuildError& e) {
  static const std::string tag = "#line 1 \"";
  for (std::size_t at = config.custom_source.find(tag); at != std::string::npos;
       at = config.custom_source.find(tag, at + 1)) {
    const std::size_t begin = at + tag.size(), end = config.custom_source.find("\"\n", begin);
    if (end == std::string::npos) break;
    const std::string file = config.custom_source.substr(begin, end - begin);
    const std::size_t hit = e.log().find(file + ":");
    if (hit == std::string::npos) continue;
    std::size_t eol = e.log().find('\n', hit);
    if (eol == std::string::npos) eol = e.log().size();
    const std::string where = e.log().substr(hit + file.size() + 1, eol - hit - file.size() - 1);  // "12:5: error: ..."
    const std::size_t colon = where.find(':');
    const std::string line = where.substr(0, colon);
    std::string message = colon == std::string::npos ? where : where.substr(colon + 1);
    if (const std::size_t col = message.find(": "); col != std::string::npos && col < 6) message = message.substr(col + 2);
    throw InputError(file, "line " + line, "the model does not compile: " + message);
  }
}

}  // namespace

ShadingKernel::ShadingKernel(Context& context) : context_(context) {
  static const std::vector<float> table = srgb8_thresholds();
  cl_int err = CL_SUCCESS;
  srgb_table_ = cl::Buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, table.size() * sizeof(float),
                           const_cast<float*>(table.data()), &err);
  check(err, "clCreateBuffer(sRGB thresholds)");
  ++buffers_created_;
}

ShadingKernel::Built ShadingKernel::build(Context& context, const KernelConfig& config) {
  // A configuration made by hand may ask for fp64 on a device without it (kernel_config() checks
  // too): refused here with the reason rather than as the build's failure.
  if (std::string why; !precision_supported(context, config.precision, &why)) throw Error(why);
  if (config.packets_per_item < 1 || config.packets_per_item > kMaxPacketsPerItem)
    throw Error("KernelConfig::packets_per_item " + std::to_string(config.packets_per_item) + ": expected 1 to " +
                std::to_string(kMaxPacketsPerItem));
  Built b;
  b.config = config;
  b.stats.build_options = config.build_options();
  Context::ProgramSource source = Context::ProgramSource::Built;
  cl::Program program;
  try {
    program = context.program(b.stats.build_options, &b.stats.build_ms, &source, config.custom_source);
  } catch (const BuildError& e) {
    throw_model_error(config, e);
    throw;
  }
  b.stats.program_source = source == Context::ProgramSource::Built    ? "built"
                           : source == Context::ProgramSource::Memory ? "memory cache"
                           : source == Context::ProgramSource::Driver ? "driver cache"
                                                                      : "disk cache";
  cl_int err = CL_SUCCESS;
  b.kernel = cl::Kernel(program, "shade", &err);
  check(err, "clCreateKernel(shade)");
  b.cull = LightCuller::kernels(context, program);
  // Device limits, checked rather than assumed: the group size is the smaller of the host's
  // choice, the kernel's CL_KERNEL_WORK_GROUP_SIZE and the device's CL_DEVICE_MAX_WORK_GROUP_SIZE;
  // the kernels declare no __local or __constant memory, but a compiler may still take local
  // memory for a kernel (CL_KERNEL_LOCAL_MEM_SIZE), which must fit the device's.
  const DeviceLimits& lim = context.limits();
  size_t max_group = 0;
  check(b.kernel.getWorkGroupInfo(context.device(), CL_KERNEL_WORK_GROUP_SIZE, &max_group),
        "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
  max_group = std::min(max_group, lim.max_work_group_size);
  cl_ulong local = 0;
  check(b.kernel.getWorkGroupInfo(context.device(), CL_KERNEL_LOCAL_MEM_SIZE, &local),
        "clGetKernelWorkGroupInfo(CL_KERNEL_LOCAL_MEM_SIZE)");
  if (local > lim.local_mem_bytes)
    throw Error("kernel shade needs " + std::to_string(local) +
                " bytes of local memory, more than the device's CL_DEVICE_LOCAL_MEM_SIZE of " +
                std::to_string(lim.local_mem_bytes));
  // On a CPU a group is the unit one thread takes: 32 packets a group, as one work-item of 32
  // packets (kernels/entry.cl) or as 32 items of one.
  const size_t cpu_group = std::max<size_t>(1, 32 / size_t(config.packets_per_item));
  b.work_group_size = std::max<size_t>(1, std::min<size_t>(context.is_cpu() ? cpu_group : 64, max_group));
  b.stats.lanes = config.lanes;
  b.stats.work_group_size = b.work_group_size;
  b.stats.models = models_kept(config);
  return b;
}

void ShadingKernel::adopt(Built built) {
  config_ = std::move(built.config);
  kernel_ = std::move(built.kernel);
  work_group_size_ = built.work_group_size;
  stats_ = std::move(built.stats);
  launched_ = false;
}

cl::Event ShadingKernel::enqueue(const Slice& s, const DeviceScene& scene, const Lists* lists,
                                 const cl::Buffer& counters, PixelFormat format, const std::vector<cl::Event>* wait) {
  const size_t n = size_t(s.width) * size_t(s.rows);
  const FramePlacement& f = *s.placement;
  ArgBinder<ShadeArg, SA_COUNT> arg(kernel_, "clSetKernelArg(shade)");
  arg(SA_n_pixels, cl_int(n));
  const ShadeArg planes[kInputPlanes] = {SA_px, SA_py, SA_pz, SA_nx, SA_ny, SA_nz, SA_u0, SA_v0,
                                         SA_u1, SA_v1, SA_tx, SA_ty, SA_tz, SA_tw, SA_mat};
  for (int k = 0; k < kInputPlanes; ++k) arg(planes[k], s.planes[k]);
  arg(SA_out, s.out);
  arg(SA_point_lights, scene.point_lights());
  arg(SA_n_point_all, cl_int(scene.n_point()));
  arg(SA_directional_lights, scene.directional_lights());
  arg(SA_n_directional, cl_int(scene.n_directional()));
  arg(SA_spot_lights, scene.spot_lights());
  arg(SA_n_spot_all, cl_int(scene.n_spot()));
  arg(SA_materials, scene.materials());
  arg(SA_n_materials, cl_int(scene.scene().materials.size()));
  arg(SA_tex_info, scene.texture_info());
  arg(SA_texels, scene.texels());
  arg(SA_eye_hi, f.eye_hi);
  arg(SA_eye_lo, f.eye_lo);
  arg(SA_ambient, scene.ambient());
  arg(SA_background, scene.background());
  arg(SA_counters, counters);
  arg(SA_width, cl_int(s.width));
  arg(SA_culled, cl_int(lists != nullptr));
  // Unread where the frame is not culled: any valid buffer.
  arg(SA_tile_heads, lists ? *lists->heads : counters);
  arg(SA_tile_lists, lists ? *lists->lists : counters);
  arg(SA_out_format,
      cl_int(format == PixelFormat::SRGBA8 ? OUT_SRGB8 : format == PixelFormat::RGBA16F ? OUT_HALF4 : OUT_FLOAT4));
  arg(SA_srgb_table, srgb_table_);
  arg(SA_recon_hi, f.recon_hi);
  arg(SA_recon_lo, f.recon_lo);
  arg(SA_row0, cl_int(s.row0));
  arg(SA_frame_height, cl_int(s.frame_height));
  arg.check_all();

  // The work-group size is set, not left to the runtime: PoCL's CPU device otherwise picks up to
  // thousands of work-items per group and keeps their private arrays (the packet's lane
  // buffers, about 2 KiB) on one thread's stack, which overflowed at 641 x 479 pixels. Each
  // work-item takes packets_per_item packets of LANES pixels; the global size is padded, and
  // packets past the frame's last return at once.
  const size_t packets = (n + size_t(config_.lanes) - 1) / size_t(config_.lanes);
  const size_t per_item = size_t(config_.packets_per_item);  // 1 or more (build())
  const size_t items = (packets + per_item - 1) / per_item;
  const size_t local = std::min(work_group_size_, items);
  const size_t global = (items + local - 1) / local * local;
  cl::Event kernel;
  check(context_.queue().enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(global), cl::NDRange(local), wait,
                                              &kernel),
        "clEnqueueNDRangeKernel(shade)");
  launched_ = true;
  return kernel;
}

}  // namespace clshade::detail
