#pragma once
// RGBA images (SPEC section 6), interleaved, row 0 the top row.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace clshade {

template <class T>
struct BasicImage {
  int width = 0;
  int height = 0;
  std::vector<T> rgba;  // width * height * 4

  BasicImage() = default;
  BasicImage(int w, int h) : width(w), height(h), rgba(std::size_t(w) * std::size_t(h) * 4, T(0)) {}
  std::size_t pixels() const { return std::size_t(width) * std::size_t(height); }
};
using Image = BasicImage<float>;    // what the kernels produce
using ImageD = BasicImage<double>;  // what the reference produces
// The kernels' other output formats (PixelFormat), as they store them:
using ImageHalf = BasicImage<std::uint16_t>;  // RGBA16F: IEEE binary16 bits (half_to_float, gbuffer.hpp)
using Image8 = BasicImage<std::uint8_t>;      // SRGBA8: R, G, B sRGB-encoded, A linear

// What the renderer writes per pixel (Renderer::shade, enqueue), all RGBA in this order:
//  - RGBA32F: float, 16 bytes: the kernel's values as computed (the default).
//  - RGBA16F: half, 8 bytes: each channel rounded to the nearest half, ties to even; values above
//    65504, the largest finite half, are clamped to 65504 (not rounded to infinity).
//  - SRGBA8: 8-bit, 4 bytes: colour sRGB-encoded and alpha linear, bit for bit what
//    write_image() puts in a PNG for the same float image (encode_srgb8 for R, G, B; alpha 0 or
//    255). Encoded on the device: a quarter of the float image's bytes cross the bus.
enum class PixelFormat { RGBA32F, RGBA16F, SRGBA8 };
std::size_t bytes_per_pixel(PixelFormat format);
const char* pixel_format_name(PixelFormat format);  // "float", "half", "srgb8"
bool parse_pixel_format(const std::string& name, PixelFormat* out);  // false for an unknown name

// The 8-bit value of SPEC s.6: clamp to [0, 1], sRGB-encode, round (NaN to 0). Defined in the
// core library: the PNG writer, the SRGBA8 output's thresholds (the renderer) and the error
// figures' 8-bit steps (compare.hpp) all encode with it.
int encode_srgb8(double linear);

enum class Encoding { SRGB, Raw };  // for 8-bit outputs: sRGB-encode after clamping, or clamp only

// Writes by extension: .exr linear float RGBA; .png .jpg .jpeg .tif .tiff 8-bit (clamped to
// [0, 1], sRGB-encoded unless Encoding::Raw). Written to a temporary name, then renamed.
// Throws Error on an unknown extension or a failed write.
void write_image(const Image& image, const std::string& path, Encoding encoding = Encoding::SRGB);
// The device-encoded formats as they are: 8-bit sRGB RGBA to .png .tif .tiff (.jpg .jpeg drop
// alpha), half RGBA to .exr. Throws Error for another extension or a failed write.
void write_image(const Image8& image, const std::string& path);
void write_image(const ImageHalf& image, const std::string& path);

// Reads an RGBA float image (any format OpenImageIO reads; RGB gets A = 1). Values are as
// stored: no colour decoding. Throws InputError.
ImageD read_image(const std::string& path);

ImageD to_double(const Image& image);
Image to_float(const ImageD& image);

}  // namespace clshade
