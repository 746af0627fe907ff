// Fuzzes the texture loader (SPEC s.3): load_texture() on arbitrary bytes (PNG, JPEG, EXR...).
// The input goes to a file whose extension matches its magic number (.png, .jpg, .exr; anything
// else .png), one file per extension, made once per process. OpenImageIO's fallback to every
// other reader when the extension's one refuses a file (LibRaw, FFmpeg, DICOM...) is switched off
// here (try_all_readers = 0): it made a run 20 times slower and fuzzes libraries clshade does not
// choose; clshade's own code and the PNG, JPEG and OpenEXR readers are what this target covers.
// The colour space varies with the input's length so that the sRGB, linear and raw decodings
// and the file-format default are all reached. Expected: a Texture, or a clshade::Error.
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"
#include "fuzz_file.hpp"

namespace {

const char* suffix_of(const uint8_t* data, size_t size) {
  if (size >= 4 && std::memcmp(data, "\x76\x2f\x31\x01", 4) == 0) return ".exr";
  if (size >= 3 && std::memcmp(data, "\xff\xd8\xff", 3) == 0) return ".jpg";
  return ".png";
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  OIIO::attribute("try_all_readers", 0);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* suffix = suffix_of(data, size);
  // One file per extension: input_path() keeps its name per call site, hence three.
  const std::string& path = suffix[1] == 'e'   ? clshade_fuzz::write_input<0>(".exr", data, size)
                            : suffix[1] == 'j' ? clshade_fuzz::write_input<1>(".jpg", data, size)
                                               : clshade_fuzz::write_input<2>(".png", data, size);
  clshade::Texture t;
  t.path = "fuzz" + std::string(suffix);
  switch (size % 4) {
    case 0: t.color_space = std::nullopt; break;
    case 1: t.color_space = clshade::ColorSpace::SRGB; break;
    case 2: t.color_space = clshade::ColorSpace::Linear; break;
    default: t.color_space = clshade::ColorSpace::Raw; break;
  }
  try {
    clshade::load_texture(t, path);
  } catch (const clshade::Error&) {
  }
  return 0;
}
