#pragma once
// RGBA images (SPEC section 6), interleaved, row 0 the top row.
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

enum class Encoding { SRGB, Raw };  // for 8-bit outputs: sRGB-encode after clamping, or clamp only

// Writes by extension: .exr linear float RGBA; .png .jpg .jpeg .tif .tiff 8-bit (clamped to
// [0, 1], sRGB-encoded unless Encoding::Raw). Written to a temporary name, then renamed.
// Throws Error on an unknown extension or a failed write.
void write_image(const Image& image, const std::string& path, Encoding encoding = Encoding::SRGB);

// Reads an RGBA float image (any format OpenImageIO reads; RGB gets A = 1). Values are as
// stored: no colour decoding. Throws InputError.
ImageD read_image(const std::string& path);

ImageD to_double(const Image& image);
Image to_float(const ImageD& image);

}  // namespace clshade
