#include "frame_ring.hpp"

#include <string>

#include "device_array.hpp"
#include "layout.hpp"
#include "light_culler.hpp"

namespace clshade::detail {

using namespace layout;

FrameRing::FrameRing(Context& context) : context_(context), slots_(std::make_unique<std::array<Slot, kSlots>>()) {
  cl_int err = CL_SUCCESS;
  for (Slot& s : *slots_) {
    s.lines.assign(size_t(COUNTER_LINES) * COUNTER_STRIDE, 0);
    s.counters = cl::Buffer(context.context(), CL_MEM_READ_WRITE, s.lines.size() * sizeof(cl_int), nullptr, &err);
    check(err, "clCreateBuffer(counters)");
    ++buffers_created_;
  }
}

void FrameRing::wait_all() noexcept {
  // The reads into the slots must be done before that memory goes. Errors are dropped: nobody
  // is left to hear them.
  if (slots_)
    for (Slot& s : *slots_)
      if (s.pending && s.read() != nullptr) s.read.wait();
}

FrameRing::Slot& FrameRing::begin(int n_point, int n_spot, std::size_t materials) {
  Slot& slot = (*slots_)[launched_ % kSlots];
  if (launched_ - collected_ == kSlots) fold(slot);
  const cl_int zero = 0;
  check(context_.queue().enqueueFillBuffer(slot.counters, zero, 0, slot.lines.size() * sizeof(cl_int)),
        "clEnqueueFillBuffer(counters)");
  slot.result = FrameResult{};
  slot.cull = slot.cull_end = cl::Event();
  slot.kernels.clear();
  slot.host_images.clear();
  slot.image_read = cl::Event();
  slot.n_point = n_point;
  slot.n_spot = n_spot;
  slot.materials = materials;
  slot.start = std::chrono::steady_clock::now();
  return slot;
}

void FrameRing::end(Slot& slot, std::size_t pixels, bool first, bool sync) {
  cl::Event read;
  const cl_int read_err = context_.queue().enqueueReadBuffer(
      slot.counters, CL_FALSE, 0, slot.lines.size() * sizeof(cl_int), slot.lines.data(), nullptr, &read);
  slot.read = read;
  slot.result.number = size_t(++launched_);
  slot.result.pixels = pixels;
  slot.first = first;
  slot.sync = sync;
  slot.pending = true;
  slot.waited = false;
  if (read_err != CL_SUCCESS) {
    // The kernels were enqueued: wait for them so that the slot can be taken again.
    for (const cl::Event& k : slot.kernels) k.wait();
    slot.pending = false;
    ++collected_;
    check(read_err, "clEnqueueReadBuffer(counters)");
  }
}

void FrameRing::wait(Slot& slot) {
  if (slot.waited) return;
  try {
    for (const cl::Event& k : slot.kernels) wait_for(k, "clEnqueueNDRangeKernel(shade)");
    wait_for(slot.read, "clEnqueueReadBuffer(counters)");
    wait_for(slot.image_read, "clEnqueueReadBuffer(image)");
    // Mapping a CL_MEM_USE_HOST_PTR buffer makes the host memory current: no copy on PoCL.
    const cl::CommandQueue& q = context_.queue();
    for (const auto& [buffer, bytes] : slot.host_images) {
      cl_int err = CL_SUCCESS;
      cl::Event unmapped;
      void* mapped = q.enqueueMapBuffer(buffer, CL_TRUE, CL_MAP_READ, 0, bytes, nullptr, nullptr, &err);
      check(err, "clEnqueueMapBuffer(image)");
      check(q.enqueueUnmapMemObject(buffer, mapped, nullptr, &unmapped), "clEnqueueUnmapMemObject(image)");
      wait_for(unmapped, "clEnqueueUnmapMemObject(image)");
    }
  } catch (...) {
    slot.pending = false;
    ++collected_;
    throw;
  }
  slot.waited = true;
  slot.done = std::chrono::steady_clock::now();
}

// The oldest outstanding frame's counters and times; a bad material count is kept for
// collect() to report.
FrameResult FrameRing::fold(Slot& slot) {
  wait(slot);
  cl_int counts[2] = {0, 0};  // background pixels, bad material indices: the lines summed
  for (int k = 0; k < COUNTER_LINES; ++k) {
    counts[0] += slot.lines[std::size_t(k) * COUNTER_STRIDE + C_BACKGROUND];
    counts[1] += slot.lines[std::size_t(k) * COUNTER_STRIDE + C_BAD_MATERIAL];
  }
  slot.pending = false;
  ++collected_;
  FrameResult& r = slot.result;
  r.background_pixels = size_t(counts[0]);
  // From the first slice's kernel to the last one's; with culling, from the start of its first
  // kernel: the frame's device time is all of them.
  cl_ulong queued = 0, t0 = 0, t1 = 0, s0 = 0;
  const cl::Event& k0 = slot.kernels.front();
  const bool profiled = k0.getProfilingInfo(CL_PROFILING_COMMAND_QUEUED, &queued) == CL_SUCCESS &&
                        k0.getProfilingInfo(CL_PROFILING_COMMAND_START, &t0) == CL_SUCCESS &&
                        slot.kernels.back().getProfilingInfo(CL_PROFILING_COMMAND_END, &t1) == CL_SUCCESS;
  s0 = t0;
  if (profiled) {
    // The shading kernels alone: each slice's own span (a slice's culling runs between them).
    double shade = 0;
    for (const cl::Event& k : slot.kernels) {
      cl_ulong a = 0, b = 0;
      if (k.getProfilingInfo(CL_PROFILING_COMMAND_START, &a) == CL_SUCCESS &&
          k.getProfilingInfo(CL_PROFILING_COMMAND_END, &b) == CL_SUCCESS)
        shade += double(b - a) * 1e-6;
    }
    r.shade_ms = shade;
    cl_ulong c0 = 0;
    if (slot.cull() != nullptr && slot.cull.getProfilingInfo(CL_PROFILING_COMMAND_START, &c0) == CL_SUCCESS)
      s0 = std::min(s0, c0);
    r.device_ms = double(t1 - s0) * 1e-6;
  }
  if (slot.cull() != nullptr) LightCuller::fold(slot.lines, slot.n_point, slot.n_spot, slot.cull, slot.cull_end, r.cull);
  if (slot.first)
    first_launch_ms_ = slot.sync ? std::chrono::duration<double, std::milli>(slot.done - slot.start).count()
                       : profiled ? double(t1 - queued) * 1e-6
                                  : 0;
  if (counts[1] > 0) {
    if (bad_.frames == 0) {
      bad_.first_frame = r.number;
      bad_.first_pixels = size_t(counts[1]);
      bad_.first_materials = slot.materials;
      bad_.first_sync = slot.sync;
    }
    ++bad_.frames;
    bad_.pixels += size_t(counts[1]);
  }
  last_ = r;
  return r;
}

std::vector<FrameResult> FrameRing::collect() {
  std::vector<FrameResult> done;
  while (collected_ < launched_) done.push_back(fold((*slots_)[collected_ % kSlots]));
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
  return done;
}

}  // namespace clshade::detail
