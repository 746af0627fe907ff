#include "host_frame.hpp"

#include <cstdlib>
#include <string>


namespace clshade::detail {

HostFrame::HostFrame(Context& context) : context_(context) {
  const char* host_buffers = std::getenv("CLSHADE_HOST_BUFFERS");
  in_place_ = context.is_cpu() && !(host_buffers && std::string(host_buffers) == "copy");
}

bool reads_tangents(const KernelConfig& config, const Scene& scene) {
  if (!config.tangents()) return false;
  for (const Material& m : scene.materials)
    if (m.lit && m.needs_tangent()) return true;
  return false;
}

std::array<const std::vector<float>*, kFloatPlanes> host_float_planes(const GBuffer& g, const KernelConfig& config,
                                                                     bool tangents) {
  const GBufferLayout& layout = config.layout;
  std::array<const std::vector<float>*, kFloatPlanes> planes = {&g.px, &g.py, &g.pz, &g.nx, &g.ny, &g.nz, &g.u0,
                                                                &g.v0, &g.u1, &g.v1, &g.tx, &g.ty, &g.tz, &g.tw};
  // Empty u1 and v1 mean uv1 = uv0 (SPEC s.5): the kernel reads uv0's planes for them.
  if (g.u1.empty() && g.v1.empty()) planes[8] = &g.u0, planes[9] = &g.v0;
  // The tangent is read only where a role needs it.
  if (!tangents)
    for (int k = kFirstTangentPlane; k < kMaterialPlane; ++k) planes[size_t(k)] = &g.u0;
  if (layout.octahedral_normals) planes[5] = &g.nx;
  if (layout.position != GBufferLayout::Position::Planes) planes[0] = planes[1] = planes[2] = &g.depth;
  return planes;
}

void HostFrame::check_frame(const GBuffer& g, PixelFormat format, const KernelConfig& config, bool inverse_vp_set,
                            bool tangents) const {
  const size_t n = g.pixels();
  if (config.layout.interleaved_half)
    throw InputError("", "gbuffer",
                     "this renderer's layout is interleaved half RGBA targets, which only a DeviceGBuffer holds");
  if (tangents && !g.has_tangents())
    throw InputError("", "T.X",
                     "the G-buffer has no tangent planes (tx, ty, tz, tw), which the scene's normal or bump maps "
                     "read (GBuffer::add_tangents)");
  const std::array<const std::vector<float>*, kFloatPlanes> planes = host_float_planes(g, config, tangents);
  if (config.layout.position != GBufferLayout::Position::Planes && g.depth.size() != n)
    throw InputError("", "depth",
                     "the renderer rebuilds P from depth: the G-buffer's depth plane must hold width * height values");
  if (config.layout.position == GBufferLayout::Position::DepthNDC && !inverse_vp_set)
    throw InputError("", "inverse_view_projection", "not set: call set_inverse_view_projection() before the first frame");
  // Each plane by its name, as GBuffer calls it.
  const std::pair<const std::vector<float>*, const char*> named[] = {
      {&g.px, "px"}, {&g.py, "py"}, {&g.pz, "pz"}, {&g.nx, "nx"}, {&g.ny, "ny"}, {&g.nz, "nz"},
      {&g.u0, "u0"}, {&g.v0, "v0"}, {&g.u1, "u1"}, {&g.v1, "v1"}, {&g.tx, "tx"}, {&g.ty, "ty"},
      {&g.tz, "tz"}, {&g.tw, "tw"}, {&g.depth, "depth"}};
  for (const std::vector<float>* p : planes)
    if (p->size() != n)
      for (const auto& [plane, name] : named)
        if (plane == p)
          throw InputError("", std::string("gbuffer.") + name,
                           "holds " + std::to_string(p->size()) + " values, expected width * height = " +
                               std::to_string(g.width) + " x " + std::to_string(g.height) + " = " + std::to_string(n) +
                               (p == &g.u1 || p == &g.v1 ? " (or u1 and v1 both empty: uv1 = uv0)" : ""));
  if (g.material.size() != n)
    throw InputError("", "gbuffer.material",
                     "holds " + std::to_string(g.material.size()) + " values, expected width * height = " +
                         std::to_string(g.width) + " x " + std::to_string(g.height) + " = " + std::to_string(n));
  if (n == 0) throw InputError("", "gbuffer", "an empty G-buffer (width and height must be at least 1)");
  const bool half = config.precision == Precision::HalfGBuffer;
  const size_t limit = context_.limits().max_host_bytes;
  const size_t float_planes = tangents ? kFloatPlanes : kFirstTangentPlane;
  const size_t gbuffer_bytes = n * (float_planes * sizeof(float) + sizeof(int32_t) + g.depth.size() / n * sizeof(float));
  const size_t image_bytes = n * bytes_per_pixel(format), half_bytes = half ? n * float_planes * sizeof(std::uint16_t) : 0;
  const size_t need = gbuffer_bytes + image_bytes + half_bytes;
  if (limit > 0 && need > limit)
    throw InputError("", "gbuffer",
                     "a " + std::to_string(g.width) + " x " + std::to_string(g.height) + " frame needs " +
                         std::to_string(need) + " bytes of host memory (G-buffer " + std::to_string(gbuffer_bytes) +
                         ", image " + std::to_string(image_bytes) +
                         (half ? ", half planes " + std::to_string(half_bytes) : std::string()) +
                         "), more than the host's " + std::to_string(limit));
}

void HostFrame::stage(std::size_t set, const GBuffer& g, const KernelConfig& config, bool tangents) {
  if (config.precision != Precision::HalfGBuffer) return;
  if (half_planes_.size() <= set) half_planes_.resize(set + 1);
  // Kept from frame to frame (used in place on a CPU device like the caller's planes).
  const std::array<const std::vector<float>*, kFloatPlanes> planes = host_float_planes(g, config, tangents);
  const size_t n = g.pixels();
  for (int k = 0; k < (tangents ? kFloatPlanes : kFirstTangentPlane); ++k) {
    std::vector<std::uint16_t>& h = half_planes_[set][size_t(k)];
    h.resize(n);
    const std::vector<float>& f = *planes[size_t(k)];
    for (size_t i = 0; i < n; ++i) h[i] = float_to_half(f[i]);
  }
}

// Plane k of slice `slice` as a device buffer. In place: a CL_MEM_USE_HOST_PTR buffer over the
// caller's memory (the slice's rows of it), made again when its address or size changes.
// Otherwise a device buffer, made again when a larger one is needed.
const cl::Buffer& HostFrame::plane(std::size_t set, std::size_t slice, int k, const void* ptr, std::size_t bytes,
                                   cl_mem_flags access) {
  if (planes_.size() <= set) planes_.resize(set + 1);
  if (planes_[set].size() <= slice) planes_[set].resize(slice + 1);
  Plane& p = planes_[set][slice][size_t(k)];
  const bool keep = in_place_ ? p.ptr == ptr && p.bytes == bytes : p.bytes >= bytes;
  if (keep && p.buffer() != nullptr) return p.buffer;
  cl_int err = CL_SUCCESS;
  cl::Buffer b = in_place_ ? cl::Buffer(context_.context(), access | CL_MEM_USE_HOST_PTR, bytes,
                                        const_cast<void*>(ptr), &err)
                           : cl::Buffer(context_.context(), access, bytes, nullptr, &err);
  check(err, k == kImage ? "clCreateBuffer(image)" : "clCreateBuffer(G-buffer plane)");
  ++buffers_created_;
  p.buffer = b;
  p.ptr = ptr;
  p.bytes = bytes;
  return p.buffer;
}

HostFrame::Buffers HostFrame::slice(std::size_t set, const GBuffer& g, const KernelConfig& config, bool tangents,
                                    std::size_t s, int rows, void* image, std::size_t bpp) {
  const std::array<const std::vector<float>*, kFloatPlanes> planes = host_float_planes(g, config, tangents);
  const bool half = config.precision == Precision::HalfGBuffer;
  const size_t w = size_t(g.width);
  const size_t row0 = s * size_t(rows), h = std::min(size_t(rows), size_t(g.height) - row0);
  const size_t first = row0 * w, m = h * w;
  const size_t slot = in_place_ ? s : 0;
  Buffers b;
  const cl::CommandQueue& q = context_.queue();
  for (int k = 0; k < kInputPlanes; ++k) {
    // The tangent's stand-ins, where no role reads it, are uv0's buffer: nothing made or written.
    if (k >= kFirstTangentPlane && k < kMaterialPlane && !tangents) {
      b.in[k] = b.in[kU0Plane];
      continue;
    }
    const size_t value = k == kMaterialPlane ? sizeof(int32_t) : half ? sizeof(std::uint16_t) : sizeof(float);
    const char* base = k == kMaterialPlane ? reinterpret_cast<const char*>(g.material.data())
                       : half  ? reinterpret_cast<const char*>(half_planes_[set][size_t(k)].data())
                               : reinterpret_cast<const char*>(planes[size_t(k)]->data());
    const void* data = base + first * value;
    const size_t bytes = m * value;
    b.in[k] = plane(set, slot, k, data, bytes, CL_MEM_READ_ONLY);
    // The caller's memory may hold a new frame. In place this write's source is the buffer's
    // own host memory: OpenCL's way to say the host changed it (a no-op on PoCL's CPU device,
    // which uses that memory itself). Otherwise it is the copy of the slice to the device.
    check(q.enqueueWriteBuffer(b.in[k], CL_FALSE, 0, bytes, data), "clEnqueueWriteBuffer(G-buffer plane)");
  }
  b.out = plane(set, slot, kImage, static_cast<char*>(image) + first * bpp, m * bpp, CL_MEM_WRITE_ONLY);
  return b;
}

cl::Event HostFrame::read_back(std::size_t set, const GBuffer& g, std::size_t s, int rows, void* image,
                               std::size_t bpp) {
  if (in_place_) return cl::Event();
  // The slice's rows back before the next slice's kernel writes the buffer (the queue is in
  // order).
  const size_t w = size_t(g.width);
  const size_t row0 = s * size_t(rows), h = std::min(size_t(rows), size_t(g.height) - row0);
  cl::Event read;
  check(context_.queue().enqueueReadBuffer(planes_[set][0][kImage].buffer, CL_FALSE, 0, h * w * bpp,
                                           static_cast<char*>(image) + row0 * w * bpp, nullptr, &read),
        "clEnqueueReadBuffer(image)");
  return read;
}

}  // namespace clshade::detail
