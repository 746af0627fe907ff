// Output images (SPEC section 6) and reading images back for comparison.
#include "clshade/image.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "clshade/error.hpp"
#include "input_file.hpp"
#include "write_whole.hpp"

namespace clshade {

namespace {

// The formats write_image knows, by lower-case extension.
struct OutputFormat {
  const char* oiio_name;  // the writer, named because the temporary file has no useful extension
  bool float_rgba;        // EXR: linear float RGBA; else 8-bit
  int channels;           // 8-bit: 4 (RGBA) or 3 (JPEG has no alpha)
};

bool output_format(const std::string& path, OutputFormat& f) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".exr") f = {"openexr", true, 4};
  else if (ext == ".png") f = {"png", false, 4};
  else if (ext == ".jpg" || ext == ".jpeg") f = {"jpeg", false, 3};
  else if (ext == ".tif" || ext == ".tiff") f = {"tiff", false, 4};
  else return false;
  return true;
}

// 8-bit without colour encoding: --encode raw, and alpha always (alpha is never sRGB).
// NaN lands on 0 as in encode_srgb8.
int encode_raw8(double v) {
  if (!(v > 0.0)) return 0;
  if (v >= 1.0) return 255;
  return int(std::lround(v * 255.0));
}

// All channels of subimage 0 as double, values as stored: integer formats as value / type
// maximum, computed here in double (OIIO's own conversion goes through float, so 8-bit b
// would not come back as exactly b / 255.0).
std::vector<double> read_pixels(OIIO::ImageInput& in, const std::string& path) {
  const OIIO::ImageSpec& spec = in.spec();
  std::size_t n = std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels);
  std::vector<double> data(n);
  bool ok;
  if (spec.format == OIIO::TypeDesc::UINT8) {
    std::vector<uint8_t> raw(n);
    ok = in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, raw.data());
    for (std::size_t k = 0; k < n; ++k) data[k] = double(raw[k]) / 255.0;
  } else if (spec.format == OIIO::TypeDesc::UINT16) {
    std::vector<uint16_t> raw(n);
    ok = in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT16, raw.data());
    for (std::size_t k = 0; k < n; ++k) data[k] = double(raw[k]) / 65535.0;
  } else {
    ok = in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::DOUBLE, data.data());
  }
  if (!ok) throw InputError(path, "", "cannot read the pixels: " + in.geterror());
  return data;
}

}  // namespace

void write_image(const Image& image, const std::string& path, Encoding encoding) {
  OutputFormat f;
  if (!output_format(path, f))
    throw Error("cannot write " + path + ": unknown image extension; supported: .exr .png .jpg .jpeg .tif .tiff");
  if (image.width <= 0 || image.height <= 0 || image.rgba.size() != image.pixels() * 4)
    throw Error("cannot write " + path + ": the image is empty or its pixel data does not match its size");

  std::size_t n = image.pixels();
  if (f.float_rgba) {
    OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::FLOAT);
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "Linear");
    detail::write_image_whole(path, f.oiio_name, spec, image.rgba.data());
    return;
  }
  std::vector<uint8_t> bytes(n * std::size_t(f.channels));
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &image.rgba[i * 4];
    uint8_t* b = &bytes[i * std::size_t(f.channels)];
    for (int c = 0; c < 3; ++c) b[c] = uint8_t(encoding == Encoding::Raw ? encode_raw8(p[c]) : encode_srgb8(p[c]));
    if (f.channels == 4) b[3] = uint8_t(encode_raw8(p[3]));
  }
  OIIO::ImageSpec spec(image.width, image.height, f.channels, OIIO::TypeDesc::UINT8);
  // Our colour is not premultiplied by alpha (a background pixel keeps its colour with A = 0):
  // without this OIIO's PNG and TIFF writers would divide by alpha.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  // Tells readers (and OIIO's PNG writer, which then writes an sRGB chunk) what the bytes are.
  if (encoding == Encoding::SRGB) spec.attribute("oiio:ColorSpace", "sRGB");
  detail::write_image_whole(path, f.oiio_name, spec, bytes.data());
}

void write_image(const Image8& image, const std::string& path) {
  OutputFormat f;
  if (!output_format(path, f) || f.float_rgba)
    throw Error("cannot write " + path + ": 8-bit sRGB pixels go to .png .jpg .jpeg .tif or .tiff");
  if (image.width <= 0 || image.height <= 0 || image.rgba.size() != image.pixels() * 4)
    throw Error("cannot write " + path + ": the image is empty or its pixel data does not match its size");
  std::vector<uint8_t> rgb;
  const uint8_t* data = image.rgba.data();
  if (f.channels == 3) {
    rgb.resize(image.pixels() * 3);
    for (std::size_t i = 0; i < image.pixels(); ++i)
      for (std::size_t c = 0; c < 3; ++c) rgb[3 * i + c] = image.rgba[4 * i + c];
    data = rgb.data();
  }
  OIIO::ImageSpec spec(image.width, image.height, f.channels, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);  // as write_image(Image) says
  spec.attribute("oiio:ColorSpace", "sRGB");
  detail::write_image_whole(path, f.oiio_name, spec, data);
}

void write_image(const ImageHalf& image, const std::string& path) {
  OutputFormat f;
  if (!output_format(path, f) || !f.float_rgba) throw Error("cannot write " + path + ": half pixels go to .exr");
  if (image.width <= 0 || image.height <= 0 || image.rgba.size() != image.pixels() * 4)
    throw Error("cannot write " + path + ": the image is empty or its pixel data does not match its size");
  OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::HALF);
  spec.attribute("compression", "zip");
  spec.attribute("oiio:ColorSpace", "Linear");
  detail::write_image_whole(path, f.oiio_name, spec, image.rgba.data());
}

ImageD read_image(const std::string& path) {
  // Values as stored: OIIO would otherwise premultiply unassociated alpha (PNG, some TIFFs).
  detail::check_input_file(path, "image", 8, 65536 * detail::kMiB);
  detail::check_image_structure(path, "image");
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) throw InputError(path, "", "cannot read the image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.deep || spec.depth > 1) throw InputError(path, "", "deep and volume images are not supported");
  int nch = spec.nchannels;
  ImageD image(spec.width, spec.height);
  std::vector<double> data = read_pixels(*in, path);
  in->close();

  // One channel is grey, two grey and alpha; from three on R G B, then alpha where the file
  // says (OIIO puts R G B A first when they exist).
  int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : (nch == 2 ? 1 : nch >= 4 ? 3 : -1);
  for (std::size_t i = 0; i < image.pixels(); ++i) {
    const double* s = &data[i * std::size_t(nch)];
    double* d = &image.rgba[i * 4];
    for (int c = 0; c < 3; ++c) d[c] = nch >= 3 ? s[c] : s[0];
    d[3] = alpha >= 0 && alpha < nch ? s[alpha] : 1.0;
  }
  return image;
}

}  // namespace clshade
