#pragma once
// What the module's three sources share: the G-buffer dict as the renderer sees it, the image
// arrays, and the scene's overrides through the library's own parser.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/scene.hpp"
#include "clshade/sequence.hpp"

namespace clshade::python {

namespace py = pybind11;

// A G-buffer dict checked against SPEC s.5's planes: its size, and for each plane the float (or
// int32) values it starts at with the distance between neighbouring values of one plane (1 for
// a planar array, the channel count for an interleaved one). The arrays stay referenced here,
// so the pointers outlive a call that releases the GIL.
struct FrameArrays {
  int width = 0, height = 0;
  // px, py, pz, nx, ny, nz, u0, v0, u1, v1, depth, tx, ty, tz, tw; null where absent (position
  // with depth, uv1, depth, the tangent; tw alone where the tangent has three channels).
  std::array<const float*, 15> plane{};
  std::array<std::size_t, 15> stride{};
  const std::int32_t* material = nullptr;
  bool has_position = false, has_depth = false, has_uv1 = false, has_tangent = false;
  bool planar = true;  // every float plane is a plane of its own (no copy needed)
  std::vector<py::object> keep;

  std::size_t pixels() const { return std::size_t(width) * std::size_t(height); }
};
enum Plane { PX, PY, PZ, NX, NY, NZ, U0, V0, U1, V1, DEPTH, TX, TY, TZ, TW };

// Checks the dict (keys, dtypes, shapes, contiguity, sizes); throws InputError naming the key.
FrameArrays frame_arrays(const py::dict& d);
// The frame copied into `g`'s planes (resized; position or depth as given, uv1 and the tangent
// only if given; a three-channel tangent's w +1, as a file without T.W).
void copy_to_gbuffer(const FrameArrays& f, GBuffer& g);
// A host G-buffer as a dict of planar arrays (copies): position (3, H, W) or depth (H, W),
// normal (3, H, W), uv0 (2, H, W), uv1 where it has planes of its own, tangent (4, H, W) where
// it has one, material (H, W).
py::dict gbuffer_dict(const GBuffer& g);

// An (H, W, 4) array of the format's dtype: `out` checked (named `key`; writeable where asked)
// and returned where given, else a new one.
py::array image_array(PixelFormat format, int width, int height, const py::object& out, const char* key = "out",
                      bool writeable = true);
// An (H, W, 4) array of floats (float16, float32, float64) or uint8 (taken as a PNG's values,
// v / 255) as the double image compare_images() takes; `key` names it in messages.
ImageD image_from_array(const py::object& obj, const std::string& key);

// The scene with some of its top-level keys replaced (eye, camera, ambient, background, lights,
// materials), read by the library's scene parser from the scene's own JSON with those keys
// replaced: the same checks and messages as a scene file. Its textures are the scene's (texels
// kept, nothing read again); its gbuffer path and source stay.
Scene with_overrides(const Scene& scene, const py::dict& overrides);

// What apply_frame() sent, as a dict (sequence.cpp).
py::dict frame_change_dict(const FrameChange& c);

// json.loads of a JSON text.
py::object from_json(const std::string& text);

}  // namespace clshade::python
