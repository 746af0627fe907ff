// Writes the seed corpora of the file fuzzers (fuzz/corpus/gbuffer, fuzz/corpus/texture): tiny
// valid G-buffers, made with clshade's own write_gbuffer() and, for the Blender names, the half
// type and tiles, with OpenImageIO; tiny PNG, JPEG and EXR textures. Usage:
//   make_fuzz_seeds CORPUS_DIR      (CORPUS_DIR/gbuffer and CORPUS_DIR/texture must exist)
// The files are checked in; run it again only to change them.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "clshade/gbuffer.hpp"

namespace {

constexpr int kW = 4, kH = 3, kN = kW * kH;

// A 4x3 surface: P = (i, i + 0.25, -i), N = +z except one background pixel, uvs, mat = i % 3.
clshade::GBuffer surface() {
  clshade::GBuffer g(kW, kH);
  g.add_uv1();
  for (int i = 0; i < kN; ++i) {
    const auto k = std::size_t(i);
    g.px[k] = float(i);
    g.py[k] = float(i) + 0.25f;
    g.pz[k] = -float(i);
    g.nz[k] = i == 5 ? 0.0f : 1.0f;
    g.u0[k] = float(i) / 8;
    g.v0[k] = 1 - float(i) / 8;
    g.u1[k] = 2.0f + float(i);
    g.v1[k] = 3.0f + float(i);
    g.material[k] = i % 3;
  }
  return g;
}

bool write(const std::string& path, const std::string& format, const OIIO::ImageSpec& spec, const void* pixels,
           OIIO::TypeDesc type) {
  auto out = OIIO::ImageOutput::create(format);
  if (!out || !out->open(path, spec) || !out->write_image(type, pixels) || !out->close()) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), out ? out->geterror().c_str() : OIIO::geterror().c_str());
    return false;
  }
  return true;
}

// An EXR of the named channels from the surface's planes, as `type`, scanlines or 16x16 tiles.
bool write_channels(const std::string& path, const std::vector<std::string>& names,
                    const std::vector<const std::vector<float>*>& planes, OIIO::TypeDesc type, bool tiled) {
  OIIO::ImageSpec spec(kW, kH, int(names.size()), type);
  spec.channelnames = names;
  spec.alpha_channel = -1;
  if (tiled) spec.tile_width = spec.tile_height = 16;
  std::vector<float> data(std::size_t(kN) * names.size());
  for (std::size_t i = 0; i < std::size_t(kN); ++i)
    for (std::size_t c = 0; c < names.size(); ++c) data[i * names.size() + c] = (*planes[c])[i];
  return write(path, "openexr", spec, data.data(), OIIO::TypeDesc::FLOAT);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const std::string gdir = std::string(argv[1]) + "/gbuffer/", tdir = std::string(argv[1]) + "/texture/";
  bool ok = true;

  // G-buffers: clshade's own names, with positions; depth only; Blender's view-layer names.
  clshade::GBuffer g = surface();
  clshade::write_gbuffer(g, gdir + "surface.exr");
  clshade::GBuffer d = surface();
  d.depth.assign(std::size_t(kN), 4.0f);
  d.depth[7] = 1e10f;  // background by depth
  d.px.clear();
  d.py.clear();
  d.pz.clear();
  clshade::write_gbuffer(d, gdir + "depth.exr");
  std::vector<float> mat(g.pixels());
  for (std::size_t i = 0; i < mat.size(); ++i) mat[i] = float(g.material[i]);
  ok &= write_channels(gdir + "blender-half-tiled.exr",
                       {"ViewLayer.Position.X", "ViewLayer.Position.Y", "ViewLayer.Position.Z", "ViewLayer.Normal.X",
                        "ViewLayer.Normal.Y", "ViewLayer.Normal.Z", "ViewLayer.UV.U", "ViewLayer.UV.V",
                        "ViewLayer.IndexMA.X", "uv1.U", "uv1.V"},
                       {&g.px, &g.py, &g.pz, &g.nx, &g.ny, &g.nz, &g.u0, &g.v0, &mat, &g.u1, &g.v1},
                       OIIO::TypeDesc::HALF, true);

  // Textures: 8-bit RGBA and 16-bit grey PNG, an 8-bit RGB JPEG, a half RGBA EXR.
  std::vector<unsigned char> rgba8(4 * 4 * 4);
  for (std::size_t i = 0; i < rgba8.size(); ++i) rgba8[i] = static_cast<unsigned char>(i * 37 % 256);
  ok &= write(tdir + "rgba8.png", "png", OIIO::ImageSpec(4, 4, 4, OIIO::TypeDesc::UINT8), rgba8.data(),
              OIIO::TypeDesc::UINT8);
  std::vector<unsigned short> grey16(3 * 2);
  for (std::size_t i = 0; i < grey16.size(); ++i) grey16[i] = static_cast<unsigned short>(i * 12345);
  ok &= write(tdir + "grey16.png", "png", OIIO::ImageSpec(3, 2, 1, OIIO::TypeDesc::UINT16), grey16.data(),
              OIIO::TypeDesc::UINT16);
  std::vector<unsigned char> ga8(2 * 2 * 2, 200);
  ok &= write(tdir + "grey-alpha8.png", "png", OIIO::ImageSpec(2, 2, 2, OIIO::TypeDesc::UINT8), ga8.data(),
              OIIO::TypeDesc::UINT8);
  std::vector<unsigned char> rgb8(8 * 8 * 3);
  for (std::size_t i = 0; i < rgb8.size(); ++i) rgb8[i] = static_cast<unsigned char>(i * 11 % 256);
  ok &= write(tdir + "rgb8.jpg", "jpeg", OIIO::ImageSpec(8, 8, 3, OIIO::TypeDesc::UINT8), rgb8.data(),
              OIIO::TypeDesc::UINT8);
  std::vector<float> rgbaf(4 * 2 * 4);
  for (std::size_t i = 0; i < rgbaf.size(); ++i) rgbaf[i] = float(i) / 8;
  OIIO::ImageSpec half(4, 2, 4, OIIO::TypeDesc::HALF);
  ok &= write(tdir + "rgba-half.exr", "openexr", half, rgbaf.data(), OIIO::TypeDesc::FLOAT);
  return ok ? 0 : 1;
}
