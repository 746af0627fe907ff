#pragma once
// The G-buffer of SPEC section 5 in host memory, structure of arrays: one plane per channel,
// width * height values each, row 0 the top row of the image.
//
// Position or depth (SPEC s.5): a G-buffer read from a file with a depth channel and no P has the
// `depth` plane and empty px, py, pz; positions_from_depth() fills them from the scene's camera.
// Every other G-buffer has positions, and `depth` empty unless positions_from_depth() made them.
//
// uv1 (SPEC s.5: absent, the same as uv0): empty u1 and v1 planes mean uv1 = uv0 wherever a
// G-buffer is read (renderer, reference, writer); add_uv1() gives them planes of their own.
//
// The tangent (SPEC s.5: absent, no tangent): empty tx, ty, tz, tw planes. add_tangents() gives
// all four (tw = +1, the bitangent's sign); a scene whose materials use a normal or bump map
// needs them (validate_gbuffer names T.X otherwise).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace clshade {

struct Scene;

struct GBuffer {
  int width = 0;
  int height = 0;
  std::vector<float> px, py, pz;  // world-space position; empty while only depth is known
  std::vector<float> nx, ny, nz;  // world-space normal; zero: no surface here
  std::vector<float> u0, v0;      // uv0
  std::vector<float> u1, v1;      // uv1; both empty: uv1 = uv0
  // World-space tangent along increasing u of uv0, and the bitangent's sign (T.W < 0: -1, else +1);
  // all four empty: no tangent.
  std::vector<float> tx, ty, tz, tw;
  std::vector<int32_t> material;  // material index
  // Distance from the eye along the camera's forward axis (SPEC s.5); empty: absent.
  std::vector<float> depth;

  GBuffer() = default;
  GBuffer(int w, int h) { resize(w, h); }
  // Zero-filled position, normal, uv0 and material planes; u1, v1, the tangent and `depth`
  // emptied (absent: uv1 is uv0, no tangent).
  void resize(int w, int h);
  // Zero-filled u1 and v1 planes of width * height values, for a caller that writes its own uv1.
  void add_uv1();
  // True when u1 and v1 hold planes of their own; false when they are empty (uv1 = uv0).
  bool has_uv1() const { return !u1.empty() || !v1.empty(); }
  // Zero tx, ty, tz and tw = +1 planes of width * height values, for a caller that writes tangents.
  void add_tangents();
  // True when the tangent planes are there (any of them: the checks want all four).
  bool has_tangents() const { return !tx.empty() || !ty.empty() || !tz.empty() || !tw.empty(); }
  std::size_t pixels() const { return std::size_t(width) * std::size_t(height); }
};

// SPEC s.1: a pixel whose N is zero or whose P or N holds a NaN or infinity is background. While
// only depth is known (px empty), SPEC s.5's rule stands for P's: a depth that is not finite or
// is at least 1e10 is background.
bool is_background(const GBuffer& g, std::size_t i);

// IEEE half precision (binary16), rounded to nearest even: what the half-gbuffer precision mode
// (Precision::HalfGBuffer) stores the position, normal and uv planes as. Magnitudes of 65520
// and above become infinite, below 2^-25 zero; NaN stays NaN.
std::uint16_t float_to_half(float f);
float half_to_float(std::uint16_t h);
// The G-buffer with its position, normal and uv planes rounded to half precision (material and
// depth unchanged, empty planes kept empty): the inputs the half-gbuffer mode's kernel sees, for
// comparing it with the reference on the same inputs.
GBuffer rounded_to_half(const GBuffer& g);

// The octahedral encoding of a normal in two channels (GBufferLayout::octahedral_normals;
// kernels/gbuffer.cl decodes it): the normal over its L1 length, its lower half folded onto the
// upper one across the octahedron's edges (a sign of +1 for a zero component). Computed in
// double and rounded to float once. A zero or non-finite normal (background) gives NaN, NaN.
std::array<float, 2> octahedral_encode(double x, double y, double z);
// The decoding, in double, not normalised (as the kernel's, which normalises after): the
// direction octahedral_encode encoded, to the pair's float rounding.
std::array<double, 3> octahedral_decode(float u, float v);
// The G-buffer with its normals encoded (nx, ny the pair, nz empty) and the reverse (nz
// filled; each decoded normal rounded to float): what an octahedral renderer reads, and the
// planar G-buffer the reference takes for it.
GBuffer with_octahedral_normals(const GBuffer& g);
GBuffer with_decoded_normals(const GBuffer& g);

// SPEC s.5: fills px, py, pz from `depth` with the scene's top-level camera and eye:
// P = E + Z r / (r . f), r the ray-caster's ray through the pixel's centre (camera.hpp), f the
// unit forward axis; computed in double and rounded to float once (camera.cpp explains the
// precision that leaves). A background depth gives a NaN position (background). Keeps `depth`,
// which the double reference then uses instead of the float positions. Throws InputError
// naming the scene's file and `camera` if the scene has none, or `depth` if the plane does not
// hold width * height values. Core library: no file I/O.
void positions_from_depth(const Scene& scene, GBuffer& g);

// Reads a G-buffer EXR (SPEC s.5), Blender's pass names included. `layer` chooses a view layer
// when the file has several; channels without a layer prefix belong to every layer, the layer's
// own channel of the same meaning winning. A file with a depth channel (`Z`, `<layer>.Depth.Z`)
// and no P gives `depth` and empty px, py, pz; with both, P is read and depth is not. A file
// without uv1 (no uv1.U) gives empty u1 and v1; one without T.X T.Y T.Z no tangent planes (with
// them but no T.W, tw = +1; with some but not all of the three, an error naming the missing one).
// Throws InputError naming the file and the channel.
GBuffer read_gbuffer(const std::string& path, const std::string& layer = "");

// Writes the G-buffer as a float EXR with the channel names of SPEC s.5 (whole or not at all):
// P.X P.Y P.Z when there are positions, Z when there is depth (at least one of them), uv1.U
// uv1.V when u1 and v1 are not empty (without them a reader takes uv1 = uv0 again), T.X T.Y T.Z
// T.W when the tangent planes are there.
void write_gbuffer(const GBuffer& gbuffer, const std::string& path);

// Checks that the planes have width * height values (px, py, pz may be empty when `depth` is
// there, if the scene has a camera to rebuild them; u1 and v1 may both be empty; the tangent
// planes all four or none, and present where the scene needs them: scene_needs_tangents(), key
// T.X) and that every surface pixel's material index names a material of the scene; `name` is
// used in messages. Throws InputError.
void validate_gbuffer(const GBuffer& gbuffer, const Scene& scene, const std::string& name);

// True when the G-buffer gives depth and no positions yet: positions_from_depth() is due.
inline bool needs_positions(const GBuffer& g) { return g.px.empty() && !g.depth.empty(); }

}  // namespace clshade
