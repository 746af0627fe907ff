// Fuzzes the G-buffer reader (SPEC s.5): read_gbuffer() on arbitrary bytes in a ".exr" file
// (OpenImageIO falls back to its other readers when the OpenEXR one refuses), then the checks a
// render makes on what it read: validate_gbuffer() against a scene of 3 materials with a camera,
// and positions_from_depth() for a depth-only file. Expected: a GBuffer, or a clshade::Error.
#include <cstdint>
#include <string>

#include "clshade/error.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/scene.hpp"
#include "fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = clshade_fuzz::write_input(".exr", data, size);
  static const clshade::Scene scene = [] {
    clshade::Scene s;
    s.source = "fuzz.json";
    s.eye = {0, 0, 5};
    s.materials.resize(3);
    s.camera = clshade::Camera{};
    return s;
  }();
  try {
    clshade::GBuffer g = clshade::read_gbuffer(path);
    clshade::validate_gbuffer(g, scene, path);
    if (clshade::needs_positions(g)) clshade::positions_from_depth(scene, g);
  } catch (const clshade::Error&) {
  }
  return 0;
}
