// Image conversions and SPEC s.6's 8-bit encoding (image.hpp; the encoding used by image_io.cpp's
// writer and by compare.cpp), in the core library: no OpenImageIO.
#include <algorithm>
#include <cmath>

#include "clshade/image.hpp"
#include "clshade/scene.hpp"

namespace clshade {

namespace layout {
#include "layout.h"  // the output formats' pixel sizes, as the kernels write them
}  // namespace layout

int encode_srgb8(double linear) {
  // Written so that NaN lands on 0 (no comparison with NaN is true), +inf on 255.
  if (!(linear > 0.0)) return 0;
  if (linear >= 1.0) return 255;
  return int(std::lround(linear_to_srgb(linear) * 255.0));
}

std::size_t bytes_per_pixel(PixelFormat format) {
  return format == PixelFormat::SRGBA8    ? layout::OUT_SRGB8_BYTES
         : format == PixelFormat::RGBA16F ? layout::OUT_HALF4_BYTES
                                          : layout::OUT_FLOAT4_BYTES;
}

const char* pixel_format_name(PixelFormat format) {
  return format == PixelFormat::SRGBA8 ? "srgb8" : format == PixelFormat::RGBA16F ? "half" : "float";
}

bool parse_pixel_format(const std::string& name, PixelFormat* out) {
  for (PixelFormat f : {PixelFormat::RGBA32F, PixelFormat::RGBA16F, PixelFormat::SRGBA8})
    if (name == pixel_format_name(f)) {
      *out = f;
      return true;
    }
  return false;
}

ImageD to_double(const Image& image) {
  ImageD d;
  d.width = image.width;
  d.height = image.height;
  d.rgba.assign(image.rgba.begin(), image.rgba.end());
  return d;
}

Image to_float(const ImageD& image) {
  Image f;
  f.width = image.width;
  f.height = image.height;
  f.rgba.resize(image.rgba.size());
  std::transform(image.rgba.begin(), image.rgba.end(), f.rgba.begin(), [](double v) { return float(v); });
  return f;
}

}  // namespace clshade
