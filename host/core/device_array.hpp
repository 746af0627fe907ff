#pragma once
// A device array of the scene's records, written from host staging memory, and the waits
// around that memory: the staging must stay unchanged until its write is done.
#include <cstddef>

#include "clshade/context.hpp"

namespace clshade::detail {

struct DeviceArray {
  cl::Buffer buffer;
  std::size_t capacity = 0;  // bytes
  cl::Event written;         // the last write from the staging memory
};

// Waits for a command; one that failed on the device is a CLError naming `what`.
void wait_for(const cl::Event& e, const char* what);
// Waits until an array's staging memory may change (its last write is done).
void settle(DeviceArray& a, const char* what);
// Writes `bytes` from `data` into the array's buffer, made again, twice as large or as needed
// (at least `min_bytes`, at most the device's largest allocation), where it is too small.
// Returns how many buffers it created (0 or 1).
std::size_t write_array(Context& context, DeviceArray& array, const void* data, std::size_t bytes,
                        std::size_t min_bytes, const char* what);

}  // namespace clshade::detail
