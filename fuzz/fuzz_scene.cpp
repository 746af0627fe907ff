// Fuzzes the scene parser (SPEC s.4): parse_scene() on arbitrary text, textures not loaded.
// Expected outcomes: a Scene, or a clshade::Error. A finding: any other exception, a crash, a
// leak or UB. A scene that parses must also write out (scene_to_json) and parse back to the same
// text: save_scene() promises that a scene it writes loads again.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string first;
  try {
    const clshade::Scene scene = clshade::parse_scene(text, "fuzz.json", "/fuzz", /*load_textures=*/false);
    first = clshade::scene_to_json(scene);
  } catch (const clshade::Error&) {
    return 0;  // bad input, reported as such
  }
  try {
    const clshade::Scene again = clshade::parse_scene(first, "fuzz-again.json", "/fuzz", false);
    if (clshade::scene_to_json(again) != first) {
      std::fprintf(stderr, "scene_to_json is not stable:\n%s\n", first.c_str());
      std::abort();
    }
  } catch (const clshade::Error& e) {
    std::fprintf(stderr, "a parsed scene does not parse back: %s\n%s\n", e.what(), first.c_str());
    std::abort();
  }
  return 0;
}
