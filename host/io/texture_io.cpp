// Texture images (SPEC s.3): read with OpenImageIO, decoded to linear RGBA in double precision.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"
#include "image_rows.hpp"
#include "input_file.hpp"

namespace clshade {

namespace {

// A texture larger than this is surely a mistake, and its texel count would overflow int math in
// the kernels' index arithmetic.
constexpr long long kMaxTexels = 1LL << 28;
// Nor is a side longer than this; it also keeps one row of the bands below small.
constexpr int kMaxSide = 65536;

// Reads rows [y0, y1) of channels [0, nc) as double, value/max for unsigned integer formats.
// OpenImageIO's own integer-to-double conversion goes through a float scale and is off by an ulp
// for most values; dividing here makes an 8-bit k exactly k / 255.0, as SPEC's "raw" promises.
template <typename T>
void read_unsigned(OIIO::ImageInput& in, const OIIO::TypeDesc& type, int y0, int y1, int nc, std::vector<double>& values,
                   const std::string& path) {
  std::vector<T> raw(values.size());
  if (!detail::read_rows(in, y0, y1, 0, nc, type, raw.data()))
    throw InputError(path, "", "cannot read image: " + in.geterror());
  const double max = double(std::numeric_limits<T>::max());
  for (std::size_t i = 0; i < raw.size(); ++i) values[i] = double(raw[i]) / max;
}

// Rows [y0, y1) of channels [0, nc) as double, values.size() of them.
void read_values(OIIO::ImageInput& in, int y0, int y1, int nc, std::vector<double>& values, const std::string& path) {
  const OIIO::ImageSpec& spec = in.spec();
  // Per-channel formats are rare (some TIFF and EXR files); read them through double.
  if (spec.channelformats.empty()) {
    switch (spec.format.basetype) {
      case OIIO::TypeDesc::UINT8: return read_unsigned<std::uint8_t>(in, OIIO::TypeDesc::UINT8, y0, y1, nc, values, path);
      case OIIO::TypeDesc::UINT16:
        return read_unsigned<std::uint16_t>(in, OIIO::TypeDesc::UINT16, y0, y1, nc, values, path);
      case OIIO::TypeDesc::UINT32:
        return read_unsigned<std::uint32_t>(in, OIIO::TypeDesc::UINT32, y0, y1, nc, values, path);
      default: break;
    }
  }
  // Half, float and double convert to double exactly; signed integers are OIIO-normalised.
  if (!detail::read_rows(in, y0, y1, 0, nc, OIIO::TypeDesc::DOUBLE, values.data()))
    throw InputError(path, "", "cannot read image: " + in.geterror());
}

// Expands nc channels to RGBA: 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA.
void expand_to_rgba(const std::vector<double>& values, int nc, std::size_t pixels, double* rgba) {
  for (std::size_t p = 0; p < pixels; ++p) {
    const double* v = &values[p * std::size_t(nc)];
    double* t = &rgba[p * 4];
    if (nc <= 2) {
      t[0] = t[1] = t[2] = v[0];
      t[3] = nc == 2 ? v[1] : 1.0;
    } else {
      t[0] = v[0];
      t[1] = v[1];
      t[2] = v[2];
      t[3] = nc >= 4 ? v[3] : 1.0;
    }
  }
}

}  // namespace

void load_texture(Texture& texture, const std::string& resolved_path) { load_texture(texture, resolved_path, nullptr); }

void load_texture(Texture& texture, const std::string& resolved_path, ColorSpace* resolved) {
  // PNG, TIFF and TGA store alpha unassociated, and OIIO would premultiply it on reading; SPEC
  // carries alpha alongside the colour (as WebGL does without UNPACK_PREMULTIPLY_ALPHA_WEBGL).
  // No image format's header fits in 8 bytes; 4 GiB is a 16k x 16k RGBA texture of 16-bit
  // channels, more than a texture buffer of float texels can hold anyway.
  detail::check_input_file(resolved_path, "texture", 8, 4096 * detail::kMiB);
  detail::check_image_structure(resolved_path, "texture");
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(resolved_path, &config);
  if (!in) {
    std::string why = OIIO::geterror();
    throw InputError(resolved_path, "", why.empty() ? "cannot open image" : why);
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1)
    throw InputError(resolved_path, "", "image has no pixels or no channels");
  if (spec.depth > 1) throw InputError(resolved_path, "", "volume images are not supported as textures");
  if (static_cast<long long>(spec.width) * spec.height > kMaxTexels || spec.width > kMaxSide || spec.height > kMaxSide)
    throw InputError(resolved_path, "", "image too large for a texture (" + std::to_string(spec.width) + "x" +
                                            std::to_string(spec.height) + ")");

  const std::size_t width = std::size_t(spec.width), pixels = width * std::size_t(spec.height);
  // Channels past the fourth are ignored (expand_to_rgba), so they are not read either.
  const int nc = std::min(spec.nchannels, 4);

  // SPEC s.3: integer formats are sRGB-encoded unless the scene says otherwise; floats are linear.
  const ColorSpace space =
      texture.color_space.value_or(spec.format.is_floating_point() ? ColorSpace::Linear : ColorSpace::SRGB);
  if (resolved) *resolved = space;

  // In bands of rows (image_rows.hpp): the texels grow with what the file really holds.
  std::vector<double> rgba, values;
  const int band = detail::band_rows(spec, width * std::size_t(nc) * sizeof(double));
  for (int y0 = 0; y0 < spec.height; y0 += band) {
    const int y1 = std::min(spec.height, y0 + band);
    const std::size_t n = std::size_t(y1 - y0) * width, first = rgba.size() / 4;
    values.resize(n * std::size_t(nc));
    read_values(*in, y0, y1, nc, values, resolved_path);
    // Grown by doubling, but never past the image: no more than the texels' own size at the end.
    if (rgba.size() + n * 4 > rgba.capacity())
      rgba.reserve(std::min(pixels * 4, std::max(rgba.size() + n * 4, 2 * rgba.capacity())));
    rgba.resize(rgba.size() + n * 4);
    expand_to_rgba(values, nc, n, &rgba[first * 4]);
    for (std::size_t p = first; p < first + n; ++p) {
      double* t = &rgba[p * 4];
      if (space == ColorSpace::SRGB)
        for (int c = 0; c < 3; ++c) t[c] = srgb_to_linear(t[c]);  // alpha is never encoded
      // A NaN or infinite texel would turn every pixel that samples it non-finite (SPEC s.2).
      for (int c = 0; c < 4; ++c)
        if (!std::isfinite(t[c]))
          throw InputError(resolved_path, "",
                           "texel (" + std::to_string(p % width) + ", " + std::to_string(p / width) + ") is not finite");
    }
  }
  in->close();

  texture.width = spec.width;
  texture.height = spec.height;
  texture.texels = std::move(rgba);
}

}  // namespace clshade
