#include "device_array.hpp"

#include <algorithm>
#include <string>

#include "layout.hpp"

namespace clshade::detail {

void wait_for(const cl::Event& e, const char* what) {
  if (e() == nullptr) return;
  const cl_int err = e.wait();
  cl_int status = CL_COMPLETE;
  check(e.getInfo(CL_EVENT_COMMAND_EXECUTION_STATUS, &status), "clGetEventInfo(CL_EVENT_COMMAND_EXECUTION_STATUS)");
  if (status < 0) throw CLError(what, status, "failed on the device");
  check(err, "clWaitForEvents");
}

void settle(DeviceArray& a, const char* what) {
  const cl::Event e = std::move(a.written);
  a.written = cl::Event();
  wait_for(e, what);
}

std::size_t write_array(Context& context, DeviceArray& array, const void* data, std::size_t bytes,
                        std::size_t min_bytes, const char* what) {
  std::size_t created = 0;
  if (array.capacity < bytes || array.buffer() == nullptr) {
    const std::size_t max_alloc = context.limits().max_alloc_bytes;
    if (bytes > max_alloc)
      throw Error(std::string(what) + ": " + std::to_string(bytes) +
                  " bytes, more than the device's largest allocation (CL_DEVICE_MAX_MEM_ALLOC_SIZE) of " +
                  std::to_string(max_alloc) + " bytes");
    const std::size_t capacity = std::max(bytes, std::min({std::max(min_bytes, 2 * array.capacity), max_alloc}));
    cl_int err = CL_SUCCESS;
    cl::Buffer b(context.context(), CL_MEM_READ_ONLY, capacity, nullptr, &err);
    check(err, what);
    ++created;
    array.buffer = b;
    array.capacity = capacity;
  }
  if (bytes == 0) return created;
  check(context.queue().enqueueWriteBuffer(array.buffer, CL_FALSE, 0, bytes, data, nullptr, &array.written),
        "clEnqueueWriteBuffer(scene)");
  return created;
}

}  // namespace clshade::detail

namespace clshade::layout {

template <class Index, unsigned Count>
void ArgBinder<Index, Count>::check_all() const {
  for (unsigned i = 0; i < Count; ++i)
    if (!(set_ >> i & 1))
      throw Error(std::string(name_) + ": argument " + std::to_string(i) +
                  " of the kernel's parameter list (kernels/layout.h) was not set");
}
template class ArgBinder<ShadeArg, SA_COUNT>;
template class ArgBinder<BoundsArg, BA_COUNT>;
template class ArgBinder<ListsArg, LA_COUNT>;
template class ArgBinder<ScanArg, CA_COUNT>;
template class ArgBinder<BlockArg, KA_COUNT>;
template class ArgBinder<ReachArg, RA_COUNT>;

}  // namespace clshade::layout
