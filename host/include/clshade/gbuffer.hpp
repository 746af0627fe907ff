#pragma once
// The G-buffer of SPEC section 5 in host memory, structure of arrays: one plane per channel,
// width * height values each, row 0 the top row of the image.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace clshade {

struct Scene;

struct GBuffer {
  int width = 0;
  int height = 0;
  std::vector<float> px, py, pz;  // world-space position
  std::vector<float> nx, ny, nz;  // world-space normal; zero: no surface here
  std::vector<float> u0, v0;      // uv0
  std::vector<float> u1, v1;      // uv1
  std::vector<int32_t> material;  // material index

  GBuffer() = default;
  GBuffer(int w, int h) { resize(w, h); }
  void resize(int w, int h);  // zero-filled planes
  std::size_t pixels() const { return std::size_t(width) * std::size_t(height); }
};

// SPEC s.1: a pixel whose N is zero or whose P or N holds a NaN or infinity is background.
bool is_background(const GBuffer& g, std::size_t i);

// Reads a G-buffer EXR (SPEC s.5), Blender's pass names included. `layer` chooses a view layer
// when the file has several. Throws InputError naming the file and the channel.
GBuffer read_gbuffer(const std::string& path, const std::string& layer = "");

// Writes the G-buffer as a float EXR with the channel names of SPEC s.5 (whole or not at all).
void write_gbuffer(const GBuffer& gbuffer, const std::string& path);

// Checks that the planes have width * height values and that every surface pixel's material
// index names a material of the scene; `name` is used in messages. Throws InputError.
void validate_gbuffer(const GBuffer& gbuffer, const Scene& scene, const std::string& name);

}  // namespace clshade
