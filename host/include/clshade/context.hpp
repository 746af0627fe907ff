#pragma once
// An OpenCL device, its context and queue, and the cache of programs built for it.
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "clshade/opencl.hpp"

namespace clshade {

struct DeviceInfo {
  std::string platform;
  std::string name;
  std::string type;  // "CPU", "GPU", "accelerator", "other"
  std::string version;
  unsigned compute_units = 0;
  unsigned preferred_float_width = 1;
  int index = -1;  // position in list_devices(); -1 for a device it does not list
};

// Limits a Context imposes on what it runs, each lower than or equal to the device's own. 0 means
// "the device's" (or the host's). Lowering them lets tests shade small frames in slices as a
// frame too large for the device would be (Renderer: docs/ROBUSTNESS.md, "Slicing").
struct ContextOptions {
  std::size_t max_alloc_bytes = 0;    // largest buffer: CL_DEVICE_MAX_MEM_ALLOC_SIZE
  std::size_t max_launch_pixels = 0;  // most pixels one shading launch takes: 2^31 - 65 (int indices)
  std::size_t max_host_bytes = 0;     // host memory a frame may need: the host's physical memory
  bool fp64 = true;                   // false: the device is taken as lacking cl_khr_fp64 (tests)
};

// The limits in force (ContextOptions applied) and what the device reports.
struct DeviceLimits {
  std::size_t max_alloc_bytes = 0;
  std::size_t max_launch_pixels = 0;
  std::size_t max_host_bytes = 0;
  std::size_t max_work_group_size = 0;  // CL_DEVICE_MAX_WORK_GROUP_SIZE
  std::size_t local_mem_bytes = 0;      // CL_DEVICE_LOCAL_MEM_SIZE
  std::size_t constant_bytes = 0;       // CL_DEVICE_MAX_CONSTANT_BUFFER_SIZE
  std::size_t base_align_bytes = 0;     // CL_DEVICE_MEM_BASE_ADDR_ALIGN, in bytes (sub-buffer origins)
  bool fp64 = false;                    // CL_DEVICE_DOUBLE_FP_CONFIG != 0: cl_khr_fp64 (the fp64 mode needs it)
};

// The most pixels a launch can index: the shade kernel's pixel indices are int, and its last
// work-group is padded by up to 64 items.
constexpr std::size_t kMaxLaunchPixels = std::size_t(2147483647) - 64;

// The host's physical memory in bytes (sysconf), 0 where it cannot be read.
std::size_t host_memory_bytes();

// Every device of every platform. An empty list if there is no platform at all.
std::vector<DeviceInfo> list_devices();

class Context {
 public:
  // Picks a device by `spec`: "" means the CLSHADE_DEVICE environment variable, and if that is
  // unset too, PoCL's CPU device (else the first device found). A spec is "PLATFORM:DEVICE" or
  // "DEVICE": case-insensitive substrings of the platform and device names ("pocl:", "nvidia",
  // "portable:cpu"). Throws Error: with no OpenCL platform, a message that says to install
  // pocl-opencl-icd; with no match, the list of devices.
  explicit Context(const std::string& spec = "", const ContextOptions& options = {});

  // Wraps a context, device and queue the caller owns. The queue should have profiling enabled
  // for kernel times to be reported (they are 0 otherwise).
  Context(cl::Context context, cl::Device device, cl::CommandQueue queue, const ContextOptions& options = {});

  const cl::Context& context() const { return context_; }
  const cl::Device& device() const { return device_; }
  const cl::CommandQueue& queue() const { return queue_; }
  const DeviceInfo& info() const { return info_; }
  bool is_cpu() const { return info_.type == "CPU"; }
  // The device's limits with the options applied (an option above the device's is ignored).
  const DeviceLimits& limits() const { return limits_; }

  // Where program() found a program: built from source now, this context's memory cache, the
  // on-disk cache of program binaries (CLSHADE_CACHE_DIR, else the user's cache folder), or built
  // from source through the driver's own cache, where our disk cache says it was built before
  // (PoCL's kernel cache; a build of well under a second unless that cache was cleared).
  enum class ProgramSource { Built, Memory, Disk, Driver };

  // The clshade program built with `options`, from the memory cache keyed by options (the device
  // is this context's), else the disk cache keyed by device, driver version, kernel source and
  // options, else built from source (and stored on disk: the binary, or where the driver caches
  // its own builds and binaries are not asked for, a marker). build_ms gets the time it took (0
  // for a memory hit). Thread-safe.
  // `custom_models` (KernelConfig::custom_source) takes the place of model.cl's marker in the
  // source; options carry its hash (CUSTOM_HASH), so the caches' keys tell models apart.
  cl::Program program(const std::string& options, double* build_ms = nullptr, ProgramSource* source = nullptr,
                      const std::string& custom_models = "");

  // Turns the on-disk program cache off (it is on unless CLSHADE_CACHE_DIR=off).
  void set_disk_cache(bool on) { disk_cache_ = on; }
  // Whether the disk cache holds binaries; by default it does unless the driver caches its own
  // builds (PoCL with its kernel cache on), where an entry is a marker and the driver's cache
  // holds the program.
  void set_disk_cache_binaries(bool on) { disk_binaries_ = on; }

 private:
  void init_limits(const ContextOptions& options);

  cl::Context context_;
  cl::Device device_;
  cl::CommandQueue queue_;
  DeviceInfo info_;
  DeviceLimits limits_;
  std::mutex cache_mutex_;
  std::map<std::string, cl::Program> programs_;
  bool disk_cache_ = true;
  bool disk_binaries_ = true;  // set from the driver in the constructors
};

}  // namespace clshade
