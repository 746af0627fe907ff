#pragma once
// An OpenCL device, its context and queue, and the cache of programs built for it.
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

// Every device of every platform. An empty list if there is no platform at all.
std::vector<DeviceInfo> list_devices();

class Context {
 public:
  // Picks a device by `spec`: "" means the CLSHADE_DEVICE environment variable, and if that is
  // unset too, PoCL's CPU device (else the first device found). A spec is "PLATFORM:DEVICE" or
  // "DEVICE": case-insensitive substrings of the platform and device names ("pocl:", "nvidia",
  // "portable:cpu"). Throws Error: with no OpenCL platform, a message that says to install
  // pocl-opencl-icd; with no match, the list of devices.
  explicit Context(const std::string& spec = "");

  // Wraps a context, device and queue the caller owns. The queue should have profiling enabled
  // for kernel times to be reported (they are 0 otherwise).
  Context(cl::Context context, cl::Device device, cl::CommandQueue queue);

  const cl::Context& context() const { return context_; }
  const cl::Device& device() const { return device_; }
  const cl::CommandQueue& queue() const { return queue_; }
  const DeviceInfo& info() const { return info_; }
  bool is_cpu() const { return info_.type == "CPU"; }

  // Where program() found a program: built from source now, this context's memory cache, or the
  // on-disk cache of program binaries (CLSHADE_CACHE_DIR, else the user's cache folder).
  enum class ProgramSource { Built, Memory, Disk };

  // The clshade program built with `options`, from the memory cache keyed by options (the device
  // is this context's), else the disk cache keyed by device, driver version, kernel source and
  // options, else built from source (and stored on disk). build_ms gets the time it took (0 for
  // a memory hit). Thread-safe.
  cl::Program program(const std::string& options, double* build_ms = nullptr, ProgramSource* source = nullptr);

  // Turns the on-disk program cache off (it is on unless CLSHADE_CACHE_DIR=off).
  void set_disk_cache(bool on) { disk_cache_ = on; }

 private:
  void init_info();

  cl::Context context_;
  cl::Device device_;
  cl::CommandQueue queue_;
  DeviceInfo info_;
  std::mutex cache_mutex_;
  std::map<std::string, cl::Program> programs_;
  bool disk_cache_ = true;
};

}  // namespace clshade
