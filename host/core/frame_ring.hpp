#pragma once
// The frames in flight: a ring of slots, each with its frame's counters on the device and their
// host copy, the events of its kernels and read-back, and what the frame's statistics need
// once it completes. Frames are folded in launch order; bad material indices are kept until
// collect() has waited for every outstanding frame, then thrown once.
#include <array>
#include <chrono>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/frame_stats.hpp"

namespace clshade::detail {

class FrameRing {
 public:
  static constexpr std::size_t kSlots = 4;

  struct Slot {
    // Lines of ints, one per group of work-groups, so that the device's threads do not fight
    // over one cache line with atomic adds (their layout: kernels/layout.h, COUNTER_LINES).
    cl::Buffer counters;
    std::vector<cl_int> lines;       // sized once, at construction
    cl::Event read;                  // the counters' read-back
    std::vector<cl::Event> kernels;  // every slice's shading kernel, first to last
    cl::Event cull, cull_end;        // the first and last culling kernels of a culled frame
    int n_point = 0, n_spot = 0;     // the frame's light counts, for the tile statistics
    std::size_t materials = 0;
    // A host frame's image: its buffers over host memory (made current by a map and unmap once
    // the kernels are done), or the copied path's last read-back into it.
    std::vector<std::pair<cl::Buffer, std::size_t>> host_images;
    cl::Event image_read;
    FrameResult result;              // filled as the frame is launched, completed by its fold
    bool pending = false;            // launched, not yet collected
    bool waited = false;             // its kernels and read are done
    bool first = false, sync = false;
    std::chrono::steady_clock::time_point start, done;
  };

  explicit FrameRing(Context& context);
  ~FrameRing() { wait_all(); }
  FrameRing(FrameRing&&) = delete;

  // A frame's first step: its slot (a full ring's oldest frame folded first) with its counters
  // zeroed, its result's launch fields reset.
  Slot& begin(int n_point, int n_spot, std::size_t materials);
  // Its last step: the counters read back (non-blocking, into the slot, which lives on the heap
  // until the destructor has waited for this read) and the frame counted as launched. `first`:
  // the first launch of the kernel in use.
  void end(Slot& slot, std::size_t pixels, bool first, bool sync);
  // Waits for a frame's kernels and counters, and makes a host frame's image current. A frame
  // that failed on the device is collected (it gives nothing more) and its CLError thrown.
  void wait(Slot& slot);
  // Waits for every outstanding frame and returns their results, oldest first; throws
  // InputError (key "mat") once all are folded where some had bad material indices.
  std::vector<FrameResult> collect();
  // The latest frame folded (by collect(), or by begin() taking a full ring's oldest slot).
  const FrameResult& last() const { return last_; }
  // The first launch of the kernel in use, as of the last such frame folded (KernelStats).
  double first_launch_ms() const { return first_launch_ms_; }

  const Slot& slot(std::size_t k) const { return (*slots_)[k]; }
  std::size_t launched() const { return std::size_t(launched_); }
  std::size_t outstanding() const { return std::size_t(launched_ - collected_); }
  std::size_t buffers_created() const { return buffers_created_; }
  void wait_all() noexcept;

 private:
  struct Bad {
    std::size_t frames = 0, pixels = 0, first_frame = 0, first_pixels = 0, first_materials = 0;
    bool first_sync = false;
  };
  FrameResult fold(Slot& slot);

  Context& context_;
  std::unique_ptr<std::array<Slot, kSlots>> slots_;  // on the heap: reads land there
  unsigned long long launched_ = 0, collected_ = 0;
  Bad bad_;
  FrameResult last_;
  double first_launch_ms_ = 0;
  std::size_t buffers_created_ = 0;
};

}  // namespace clshade::detail
