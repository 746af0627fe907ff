#pragma once
// A frame the caller holds on the device (DeviceGBuffer): the checks its buffers pass before a
// launch, and the sub-buffers a sliced frame is shaded through.
#include <cstddef>

#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/renderer.hpp"

namespace clshade::detail {

// Bytes a pixel of a device G-buffer's float plane: 4, 2 for half planes, 8 for a half RGBA target.
std::size_t plane_value_bytes(const KernelConfig& config);

// The frame's kInputPlanes input buffers into `planes` (frame_geometry.hpp's order, as the
// layout reads them: one target standing for each of its planes, uv0 for a null uv1 and for
// the tangent where no role reads it), after checking each against the frame's size, and the
// output's. Throws InputError naming the buffer.
// `tangents`: the frame reads the tangent planes (reads_tangents(), host_frame.hpp).
void check_device_gbuffer(const DeviceGBuffer& g, const cl::Buffer& rgba, PixelFormat format, const KernelConfig& config,
                          bool inverse_vp_set, bool tangents, cl::Buffer* planes);

// Rows [row0, row0 + rows) of a buffer of `width` * height values of `value` bytes.
cl::Buffer sub_rows(const cl::Buffer& parent, std::size_t width, std::size_t row0, std::size_t rows, std::size_t value,
                    const char* what);

}  // namespace clshade::detail
