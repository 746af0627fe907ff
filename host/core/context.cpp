#include "clshade/context.hpp"

#include "program_cache.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>

#include <unistd.h>

#include "custom_models.hpp"
#include "kernel_source.hpp"

namespace clshade {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\0' || std::isspace(static_cast<unsigned char>(s.back())))) s.pop_back();
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

std::vector<cl::Platform> platforms() {
  std::vector<cl::Platform> list;
  const cl_int err = cl::Platform::get(&list);
  if (err == CL_PLATFORM_NOT_FOUND_KHR || (err == CL_SUCCESS && list.empty()))
    throw Error(
        "no OpenCL platform found: install an OpenCL driver, e.g. PoCL's CPU device "
        "(apt-get install pocl-opencl-icd)");
  check(err, "clGetPlatformIDs");
  return list;
}

std::vector<cl::Device> devices_of(const cl::Platform& p) {
  std::vector<cl::Device> list;
  const cl_int err = p.getDevices(CL_DEVICE_TYPE_ALL, &list);
  if (err == CL_DEVICE_NOT_FOUND) return {};
  check(err, "clGetDeviceIDs");
  return list;
}

template <cl_int Name, class T>
T info(const cl::Device& d, const char* what) {
  T value{};
  check(d.getInfo(Name, &value), what);
  return value;
}

DeviceInfo describe(const cl::Platform& p, const cl::Device& d) {
  DeviceInfo di;
  std::string pname;
  check(p.getInfo(CL_PLATFORM_NAME, &pname), "clGetPlatformInfo(CL_PLATFORM_NAME)");
  di.platform = trim(pname);
  di.name = trim(info<CL_DEVICE_NAME, std::string>(d, "clGetDeviceInfo(CL_DEVICE_NAME)"));
  di.version = trim(info<CL_DEVICE_VERSION, std::string>(d, "clGetDeviceInfo(CL_DEVICE_VERSION)"));
  const auto type = info<CL_DEVICE_TYPE, cl_device_type>(d, "clGetDeviceInfo(CL_DEVICE_TYPE)");
  di.type = (type & CL_DEVICE_TYPE_CPU)           ? "CPU"
            : (type & CL_DEVICE_TYPE_GPU)         ? "GPU"
            : (type & CL_DEVICE_TYPE_ACCELERATOR) ? "accelerator"
                                                  : "other";
  di.compute_units = info<CL_DEVICE_MAX_COMPUTE_UNITS, cl_uint>(d, "clGetDeviceInfo(CL_DEVICE_MAX_COMPUTE_UNITS)");
  di.preferred_float_width = info<CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT, cl_uint>(
      d, "clGetDeviceInfo(CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT)");
  return di;
}

// "PLATFORM:DEVICE" or "DEVICE", case-insensitive substrings.
bool matches(const DeviceInfo& di, const std::string& spec) {
  const std::string s = lower(spec);
  const auto colon = s.find(':');
  const std::string want_platform = colon == std::string::npos ? "" : s.substr(0, colon);
  const std::string want_device = colon == std::string::npos ? s : s.substr(colon + 1);
  const std::string device_text = lower(di.name + " " + di.type);
  return lower(di.platform).find(want_platform) != std::string::npos &&
         device_text.find(want_device) != std::string::npos;
}

}  // namespace

std::size_t host_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return std::size_t(pages) * std::size_t(page);
}

void Context::init_limits(const ContextOptions& o) {
  auto lowered = [](std::size_t device, std::size_t option) { return option > 0 ? std::min(device, option) : device; };
  DeviceLimits& l = limits_;
  const auto alloc = clshade::info<CL_DEVICE_MAX_MEM_ALLOC_SIZE, cl_ulong>(device_, "clGetDeviceInfo(CL_DEVICE_MAX_MEM_ALLOC_SIZE)");
  l.max_alloc_bytes = lowered(std::size_t(alloc), o.max_alloc_bytes);
  l.max_launch_pixels = lowered(kMaxLaunchPixels, o.max_launch_pixels);
  const std::size_t host = host_memory_bytes();
  l.max_host_bytes = host > 0 ? lowered(host, o.max_host_bytes) : o.max_host_bytes;
  l.max_work_group_size =
      clshade::info<CL_DEVICE_MAX_WORK_GROUP_SIZE, size_t>(device_, "clGetDeviceInfo(CL_DEVICE_MAX_WORK_GROUP_SIZE)");
  l.local_mem_bytes = std::size_t(
      clshade::info<CL_DEVICE_LOCAL_MEM_SIZE, cl_ulong>(device_, "clGetDeviceInfo(CL_DEVICE_LOCAL_MEM_SIZE)"));
  l.constant_bytes = std::size_t(clshade::info<CL_DEVICE_MAX_CONSTANT_BUFFER_SIZE, cl_ulong>(
      device_, "clGetDeviceInfo(CL_DEVICE_MAX_CONSTANT_BUFFER_SIZE)"));
  l.base_align_bytes = std::max<std::size_t>(
      1, clshade::info<CL_DEVICE_MEM_BASE_ADDR_ALIGN, cl_uint>(device_, "clGetDeviceInfo(CL_DEVICE_MEM_BASE_ADDR_ALIGN)") / 8);
  l.fp64 = o.fp64 && clshade::info<CL_DEVICE_DOUBLE_FP_CONFIG, cl_device_fp_config>(
                        device_, "clGetDeviceInfo(CL_DEVICE_DOUBLE_FP_CONFIG)") != 0;
}

std::vector<DeviceInfo> list_devices() {
  std::vector<DeviceInfo> out;
  for (const auto& p : platforms())
    for (const auto& d : devices_of(p)) {
      out.push_back(describe(p, d));
      out.back().index = int(out.size()) - 1;
    }
  return out;
}

Context::Context(const std::string& spec_arg, const ContextOptions& options) {
  std::string spec = spec_arg;
  if (spec.empty()) {
    if (const char* env = std::getenv("CLSHADE_DEVICE")) spec = env;
  }
  struct Candidate {
    cl::Platform platform;
    cl::Device device;
    DeviceInfo info;
  };
  std::vector<Candidate> all;
  for (const auto& p : platforms())
    for (const auto& d : devices_of(p)) {
      all.push_back({p, d, describe(p, d)});
      all.back().info.index = int(all.size()) - 1;
    }
  if (all.empty()) throw Error("no OpenCL device found: install pocl-opencl-icd for PoCL's CPU device");

  const Candidate* chosen = nullptr;
  if (spec.empty()) {
    // Default: PoCL's CPU device, else the first device.
    for (const auto& c : all)
      if (c.info.type == "CPU" && lower(c.info.platform).find("portable computing language") != std::string::npos) {
        chosen = &c;
        break;
      }
    if (!chosen) chosen = &all.front();
  } else {
    for (const auto& c : all)
      if (matches(c.info, spec)) {
        chosen = &c;
        break;
      }
    if (!chosen) {
      std::string list;
      for (const auto& c : all) list += (list.empty() ? "" : "; ") + c.info.platform + ":" + c.info.name;
      throw Error("no OpenCL device matches \"" + spec + "\" (PLATFORM:DEVICE substrings); devices: " + list);
    }
  }
  device_ = chosen->device;
  info_ = chosen->info;
  cl_int err = CL_SUCCESS;
  context_ = cl::Context(device_, nullptr, nullptr, nullptr, &err);
  check(err, "clCreateContext");
  queue_ = cl::CommandQueue(context_, device_, CL_QUEUE_PROFILING_ENABLE, &err);
  check(err, "clCreateCommandQueue");
  init_limits(options);
  disk_binaries_ = !detail::driver_caches_builds(info_.platform);
}

Context::Context(cl::Context context, cl::Device device, cl::CommandQueue queue, const ContextOptions& options)
    : context_(std::move(context)), device_(std::move(device)), queue_(std::move(queue)) {
  cl_platform_id pid = nullptr;
  check(device_.getInfo(CL_DEVICE_PLATFORM, &pid), "clGetDeviceInfo(CL_DEVICE_PLATFORM)");
  info_ = describe(cl::Platform(pid, true), device_);
  init_limits(options);
  disk_binaries_ = !detail::driver_caches_builds(info_.platform);
}

cl::Program Context::program(const std::string& options, double* build_ms, ProgramSource* source,
                             const std::string& custom_models) {
  std::lock_guard<std::mutex> lock(cache_mutex_);
  if (build_ms) *build_ms = 0;
  if (source) *source = ProgramSource::Memory;
  // Options name the models by their hash; the memory key holds their text itself.
  const std::string memory_key = custom_models.empty() ? options : options + "\n" + custom_models;
  if (auto it = programs_.find(memory_key); it != programs_.end()) return it->second;

  const auto start = std::chrono::steady_clock::now();
  const std::string composed = detail::with_custom_models(detail::kernel_source(), custom_models);
  const std::string_view src = composed;
  // The disk cache's key: everything a binary depends on. The driver version covers a PoCL
  // upgrade; the source's hash covers a new clshade.
  std::string driver;
  device_.getInfo(CL_DRIVER_VERSION, &driver);
  const std::string key = info_.platform + "\n" + info_.name + "\n" + info_.version + "\n" + driver + "\n" +
                          std::to_string(detail::fnv1a(src.data(), src.size())) + "\n" + options;
  const std::string dir = disk_cache_ ? detail::program_cache_dir() : "";
  cl_int err = CL_SUCCESS;
  cl::Program program;
  bool from_disk = false;
  const std::optional<std::vector<unsigned char>> entry = detail::load_cached_binary(dir, key);
  const bool seen = entry && entry->empty();  // a marker: the driver's own cache holds this program
  if (entry && !seen) {
    std::vector<cl_int> status;
    cl::Program p(context_, std::vector<cl::Device>{device_}, cl::Program::Binaries{*entry}, &status, &err);
    // A binary the driver refuses (stale, corrupt) is rebuilt from source and replaced.
    if (err == CL_SUCCESS && p.build(std::vector<cl::Device>{device_}, options.c_str()) == CL_SUCCESS) {
      program = p;
      from_disk = true;
    }
  }
  if (!from_disk) {
    program = cl::Program(context_, std::string(src), false, &err);
    check(err, "clCreateProgramWithSource");
    err = program.build(std::vector<cl::Device>{device_}, options.c_str());
    if (err != CL_SUCCESS) {
      std::string log;
      program.getBuildInfo(device_, CL_PROGRAM_BUILD_LOG, &log);
      throw BuildError(err, options, log);
    }
    if (!dir.empty() && !disk_binaries_ && !seen) {
      detail::store_cached_binary(dir, key, {});
    } else if (!dir.empty() && disk_binaries_) {
      std::vector<std::vector<unsigned char>> binaries;
      if (program.getInfo(CL_PROGRAM_BINARIES, &binaries) == CL_SUCCESS && binaries.size() == 1)
        detail::store_cached_binary(dir, key, binaries[0]);
    }
  }
  if (source)
    *source = from_disk ? ProgramSource::Disk : seen && !disk_binaries_ ? ProgramSource::Driver : ProgramSource::Built;
  if (build_ms)
    *build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  programs_.emplace(memory_key, program);
  return program;
}

}  // namespace clshade
