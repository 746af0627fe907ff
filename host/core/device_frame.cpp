#include "device_frame.hpp"

#include <string>
#include <utility>

#include "frame_geometry.hpp"

namespace clshade::detail {

std::size_t plane_value_bytes(const KernelConfig& config) {
  return config.layout.interleaved_half ? 8 : config.precision == Precision::HalfGBuffer ? 2 : 4;
}

void check_device_gbuffer(const DeviceGBuffer& g, const cl::Buffer& rgba, PixelFormat format, const KernelConfig& config,
                          bool inverse_vp_set, bool tangents, cl::Buffer* planes) {
  if (g.width <= 0 || g.height <= 0) throw InputError("", "gbuffer", "width and height must be at least 1");
  const size_t n = size_t(g.width) * size_t(g.height);
  const bool own_uv1 = g.u1() != nullptr && g.v1() != nullptr;
  if (tangents) {
    const std::pair<const cl::Buffer*, const char*> t[] = {{&g.tx, "T.X"}, {&g.ty, "T.Y"}, {&g.tz, "T.Z"}, {&g.tw, "T.W"}};
    for (const auto& [b, name] : t)
      if ((*b)() == nullptr)
        throw InputError("", name,
                         "the device G-buffer's tangent plane is null: the scene's normal or bump maps read the "
                         "tangent (tx, ty, tz, tw)");
  }
  cl::Buffer list[kInputPlanes] = {g.px, g.py, g.pz, g.nx, g.ny, g.nz, g.u0, g.v0,
                                   own_uv1 ? g.u1 : g.u0, own_uv1 ? g.v1 : g.v0,
                                   tangents ? g.tx : g.u0, tangents ? g.ty : g.u0, tangents ? g.tz : g.u0,
                                   tangents ? g.tw : g.u0, g.material};
  const GBufferLayout& layout = config.layout;
  if (layout.interleaved_half) {
    // Three targets (GBufferLayout): each passed for each of its planes, the kernel taking its
    // channel (kernels/gbuffer.cl).
    for (int k = 0; k < 10; ++k) list[k] = k < 3 ? g.px : k < 6 ? g.nx : g.u0;
  } else if (layout.octahedral_normals) {
    list[5] = g.nx;  // nz is not read
  }
  if (layout.position != GBufferLayout::Position::Planes) list[1] = list[2] = g.px;  // px holds the depth
  if (layout.position == GBufferLayout::Position::DepthNDC && !inverse_vp_set)
    throw InputError("", "inverse_view_projection", "not set: call set_inverse_view_projection() before the first frame");
  // The kernel trusts these sizes: a short buffer would be read or written out of bounds.
  auto bytes = [](const cl::Buffer& b, const char* what) {
    size_t size = 0;
    check(b.getInfo(CL_MEM_SIZE, &size), what);
    return size;
  };
  // Four bytes a value, but for the half-gbuffer mode's ten half planes and the interleaved
  // targets' four halves a pixel.
  const size_t value_bytes = plane_value_bytes(config);
  for (int k = 0; k < kInputPlanes; ++k) {
    const cl::Buffer& b = list[k];
    if (b() == nullptr)
      throw InputError("", "gbuffer",
                       layout.interleaved_half ? "a device G-buffer target (px, nx, u0) or the material plane is null"
                                               : "a device G-buffer plane is null (only uv1 may be, and nz with octahedral normals)");
    if (bytes(b, "clGetMemObjectInfo(G-buffer plane)") < n * (k == kMaterialPlane ? 4 : value_bytes))
      throw InputError("", "gbuffer",
                       layout.interleaved_half ? "a device G-buffer target holds fewer than width * height half RGBA pixels"
                                               : "a device G-buffer plane holds fewer than width * height values");
    planes[k] = b;
  }
  if (rgba() == nullptr || bytes(rgba, "clGetMemObjectInfo(image)") < n * bytes_per_pixel(format))
    throw InputError("", "rgba",
                     std::string("the output buffer holds fewer than width * height pixels of ") +
                         std::to_string(bytes_per_pixel(format)) + " bytes (" + pixel_format_name(format) + " RGBA)");
}

cl::Buffer sub_rows(const cl::Buffer& parent, std::size_t width, std::size_t row0, std::size_t rows, std::size_t value,
                    const char* what) {
  const cl_buffer_region r{row0 * width * value, rows * width * value};
  cl_int err = CL_SUCCESS;
  cl::Buffer whole = parent;
  cl::Buffer b = whole.createSubBuffer(0, CL_BUFFER_CREATE_TYPE_REGION, &r, &err);
  check(err, what);
  return b;
}

}  // namespace clshade::detail
