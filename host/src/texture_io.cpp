// Texture images (SPEC s.3): read with OpenImageIO, decoded to linear RGBA in double precision.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"
#include "input_file.hpp"

namespace clshade {

namespace {

// A texture larger than this is surely a mistake, and its texel count would overflow int math in
// the kernels' index arithmetic.
constexpr long long kMaxTexels = 1LL << 28;

// Reads every channel of the first subimage as double, value/max for unsigned integer formats.
// OpenImageIO's own integer-to-double conversion goes through a float scale and is off by an ulp
// for most values; dividing here makes an 8-bit k exactly k / 255.0, as SPEC's "raw" promises.
template <typename T>
std::vector<double> read_unsigned(OIIO::ImageInput& in, OIIO::TypeDesc type, std::size_t count,
                                  const std::string& path) {
  std::vector<T> raw(count);
  if (!in.read_image(0, 0, 0, in.spec().nchannels, type, raw.data()))
    throw InputError(path, "", "cannot read image: " + in.geterror());
  const double max = double(std::numeric_limits<T>::max());
  std::vector<double> values(count);
  for (std::size_t i = 0; i < count; ++i) values[i] = double(raw[i]) / max;
  return values;
}

std::vector<double> read_values(OIIO::ImageInput& in, std::size_t count, const std::string& path) {
  const OIIO::ImageSpec& spec = in.spec();
  // Per-channel formats are rare (some TIFF and EXR files); read them through double.
  if (spec.channelformats.empty()) {
    switch (spec.format.basetype) {
      case OIIO::TypeDesc::UINT8: return read_unsigned<std::uint8_t>(in, OIIO::TypeDesc::UINT8, count, path);
      case OIIO::TypeDesc::UINT16: return read_unsigned<std::uint16_t>(in, OIIO::TypeDesc::UINT16, count, path);
      case OIIO::TypeDesc::UINT32: return read_unsigned<std::uint32_t>(in, OIIO::TypeDesc::UINT32, count, path);
      default: break;
    }
  }
  // Half, float and double convert to double exactly; signed integers are OIIO-normalised.
  std::vector<double> values(count);
  if (!in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::DOUBLE, values.data()))
    throw InputError(path, "", "cannot read image: " + in.geterror());
  return values;
}

// Expands nc channels to RGBA: 1 gray, 2 gray + alpha, 3 RGB, 4 or more RGBA (the rest ignored).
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

void load_texture(Texture& texture, const std::string& resolved_path) {
  // PNG, TIFF and TGA store alpha unassociated, and OIIO would premultiply it on reading; SPEC
  // carries alpha alongside the colour (as WebGL does without UNPACK_PREMULTIPLY_ALPHA_WEBGL).
  // No image format's header fits in 8 bytes; 4 GiB is a 16k x 16k RGBA texture of 16-bit
  // channels, more than a texture buffer of float texels can hold anyway.
  detail::check_input_file(resolved_path, "texture", 8, 4096 * detail::kMiB);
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
  if (static_cast<long long>(spec.width) * spec.height > kMaxTexels)
    throw InputError(resolved_path, "", "image too large for a texture (" + std::to_string(spec.width) + "x" +
                                            std::to_string(spec.height) + ")");

  const std::size_t pixels = std::size_t(spec.width) * std::size_t(spec.height);
  const int nc = spec.nchannels;
  std::vector<double> values = read_values(*in, pixels * std::size_t(nc), resolved_path);
  in->close();

  // SPEC s.3: integer formats are sRGB-encoded unless the scene says otherwise; floats are linear.
  const ColorSpace space =
      texture.color_space.value_or(spec.format.is_floating_point() ? ColorSpace::Linear : ColorSpace::SRGB);

  std::vector<double> rgba(pixels * 4);
  expand_to_rgba(values, nc, pixels, rgba.data());
  for (std::size_t p = 0; p < pixels; ++p) {
    double* t = &rgba[p * 4];
    if (space == ColorSpace::SRGB)
      for (int c = 0; c < 3; ++c) t[c] = srgb_to_linear(t[c]);  // alpha is never encoded
    // A NaN or infinite texel would turn every pixel that samples it non-finite (SPEC s.2).
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(t[c]))
        throw InputError(resolved_path, "",
                         "texel (" + std::to_string(p % std::size_t(spec.width)) + ", " +
                             std::to_string(p / std::size_t(spec.width)) + ") is not finite");
  }

  texture.width = spec.width;
  texture.height = spec.height;
  texture.texels = std::move(rgba);
}

}  // namespace clshade
