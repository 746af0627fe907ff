// The kernels' output formats (PixelFormat, image.hpp): half RGBA and 8-bit sRGB RGBA, encoded on
// the device. Neither has a tolerance: each is a function of the float image, checked bit for bit
// against the host's own encoders (float_to_half with the 65504 clamp; encode_srgb8 and the
// alpha rule of write_image), on random scenes (seed printed) and on colours placed exactly at
// every sRGB code's boundary.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "common.hpp"

namespace clshade::test {
namespace {

std::uint16_t expected_half(float v) { return float_to_half(v > 65504.0f ? 65504.0f : v); }

// write_image's 8-bit bytes for one float pixel (image_io.cpp): sRGB colour, linear alpha.
std::uint8_t expected_alpha8(float a) { return a > 0 ? (a >= 1 ? 255 : std::uint8_t(std::lround(a * 255.0))) : 0; }

void expect_half_matches(const Image& f, const ImageHalf& h, const std::string& what) {
  ASSERT_EQ(h.rgba.size(), f.rgba.size()) << what;
  size_t wrong = 0, first = 0;
  for (size_t i = 0; i < f.rgba.size(); ++i)
    if (h.rgba[i] != expected_half(f.rgba[i]) && wrong++ == 0) first = i;
  EXPECT_EQ(wrong, 0u) << what << ": first at value " << first << ": float " << f.rgba[first] << " half bits "
                       << h.rgba[first] << " expected " << expected_half(f.rgba[first]);
}

void expect_srgb8_matches(const Image& f, const Image8& b, const std::string& what) {
  ASSERT_EQ(b.rgba.size(), f.rgba.size()) << what;
  size_t wrong = 0, first = 0;
  for (size_t i = 0; i < f.rgba.size(); ++i) {
    const std::uint8_t e = i % 4 == 3 ? expected_alpha8(f.rgba[i]) : std::uint8_t(encode_srgb8(f.rgba[i]));
    if (b.rgba[i] != e && wrong++ == 0) first = i;
  }
  EXPECT_EQ(wrong, 0u) << what << ": first at value " << first << ": float " << f.rgba[first] << " byte "
                       << int(b.rgba[first]);
}

// Random scenes of every feature, with lights bright enough that some pixels pass 65504: the
// three formats from one renderer, each frame poisoned first.
TEST(Output, HalfAndSrgb8AreTheFloatImageEncoded) {
  Random r("Output.HalfAndSrgb8AreTheFloatImageEncoded");
  for (int trial = 0; trial < 3; ++trial) {
    Scene s = random_scene(r, 6);
    // A bright point light over the surfaces, so that some channels pass 65504 whatever the
    // random lights are (a random spot or a light behind the surfaces left none: seed
    // 11682802814273455975).
    Light& bright = s.lights[0];
    bright.type = LightType::Point;
    bright.position = {0, 0, 4};
    bright.intensity = {2e5, 1e5, 7e4};
    bright.attenuation = {1, 0, 0};
    bright.range = INFINITY;
    // And one pixel under it that it lights at full strength, whatever the random materials
    // and G-buffer are (seed 14334112841831529009 left no channel above 65504 without it):
    // material 0 lit, untextured, kd = 1; pixel 0 at the origin facing the light.
    Material& m0 = s.materials[0];
    m0.lit = true;
    m0.kd = {1, 1, 1};
    m0.texture0 = m0.texture1 = -1;
    GBuffer g = random_gbuffer(r, 37, 23, 4);
    g.px[0] = g.py[0] = g.pz[0] = 0;
    g.nx[0] = g.ny[0] = 0;
    g.nz[0] = 1;
    g.material[0] = 0;
    Renderer renderer(context(), s);
    Image f;
    renderer.shade(g, f);
    ImageHalf h(g.width, g.height);
    std::fill(h.rgba.begin(), h.rgba.end(), std::uint16_t(0x7e01));  // a NaN payload the kernel never writes
    renderer.shade(g, h);
    Image8 b(g.width, g.height);
    std::fill(b.rgba.begin(), b.rgba.end(), std::uint8_t(77));
    renderer.shade(g, b);
    expect_half_matches(f, h, "trial " + std::to_string(trial));
    expect_srgb8_matches(f, b, "trial " + std::to_string(trial));
    const bool clamped = std::any_of(f.rgba.begin(), f.rgba.end(), [](float v) { return v > 65504.0f; });
    EXPECT_TRUE(clamped) << "no value above 65504: the clamp was not exercised";
  }
}

// Colours at every code boundary of the sRGB encoding, where a device curve a few ulp off would
// pick the other code: an unlit material outputs its texel T exactly (nearest filter, uv at the
// texel centres), so the float image holds exactly these values. For each code k the boundary
// is where the exact curve crosses k - 0.5 (found here in double from the inverse curve, not by
// the renderer's bisection), and the floats up to 4 ulp either side of it are taken.
TEST(Output, Srgb8ExactAtEveryCodeBoundary) {
  std::vector<float> values = {0.0f, -0.0f, -1.0f, 1e-30f, 1e-45f, 1.0f, 1.5f, 1e30f, INFINITY, 0.0031308f};
  for (int k = 1; k <= 255; ++k) {
    const double s = (k - 0.5) / 255.0;
    const double x = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
    float v = float(x);
    for (int step = 0; step < 4; ++step) v = std::nextafter(v, 0.0f);
    for (int step = 0; step < 9; ++step, v = std::nextafter(v, 2.0f)) values.push_back(v);
  }
  const int W = 64, H = int((values.size() + 63) / 64);
  Scene s;
  Texture t;
  t.path = "boundaries";
  t.width = W;
  t.height = H;
  t.filter = Filter::Nearest;
  t.wrap = Wrap::Clamp;
  t.flip_y = false;  // row 0 at v = 0
  t.texels.assign(size_t(W) * size_t(H) * 4, 0.5);
  for (size_t i = 0; i < values.size(); ++i) {
    // Infinity is not a valid texel (the scene check refuses it): that value goes as a colour of a
    // lit pixel below instead.
    const double v = std::isfinite(values[i]) ? values[i] : 0.25;
    t.texels[4 * i] = t.texels[4 * i + 1] = t.texels[4 * i + 2] = v;
  }
  s.textures.push_back(t);
  Material m;
  m.lit = false;
  m.texture0 = 0;
  s.materials.push_back(m);
  GBuffer g(W, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * size_t(W) + size_t(x);
      g.nz[i] = 1;
      g.u0[i] = float((x + 0.5) / W);
      g.v0[i] = float((y + 0.5) / H);
    }
  Renderer renderer(context(), s);
  Image f;
  renderer.shade(g, f);
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) {
      ASSERT_EQ(f.rgba[4 * i], values[i]) << "texel " << i << " not output as given";
    }
  }
  Image8 b;
  renderer.shade(g, b);
  expect_srgb8_matches(f, b, "code boundaries");
}

// The device G-buffer paths take the format too: shade() and enqueue() into buffers of 8 and 4
// bytes a pixel give the host path's bytes; a buffer too small for the format is refused, naming
// the bytes a pixel, before anything is enqueued.
TEST(Output, DeviceBuffersInEachFormat) {
  Random r("Output.DeviceBuffersInEachFormat");
  const Scene s = random_scene(r, 5);
  const GBuffer g = random_gbuffer(r, 29, 17, 4);
  Renderer renderer(context(), s);
  ImageHalf h;
  Image8 b;
  renderer.shade(g, h);
  renderer.shade(g, b);
  const DeviceGBuffer d = upload_gbuffer(g);
  const size_t n = g.pixels();
  cl_int err = CL_SUCCESS;
  cl::Buffer out_half(context().context(), CL_MEM_READ_WRITE, n * 8, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  cl::Buffer out8(context().context(), CL_MEM_READ_WRITE, n * 4, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  const cl_uchar poison = 0xA5;
  ASSERT_EQ(context().queue().enqueueFillBuffer(out_half, poison, 0, n * 8), CL_SUCCESS);
  ASSERT_EQ(context().queue().enqueueFillBuffer(out8, poison, 0, n * 4), CL_SUCCESS);
  renderer.shade(d, out_half, PixelFormat::RGBA16F);
  cl::Event e = renderer.enqueue(d, out8, {}, PixelFormat::SRGBA8);
  ASSERT_EQ(e.wait(), CL_SUCCESS);
  renderer.collect();
  std::vector<std::uint16_t> hh(n * 4);
  std::vector<std::uint8_t> bb(n * 4);
  ASSERT_EQ(context().queue().enqueueReadBuffer(out_half, CL_TRUE, 0, n * 8, hh.data()), CL_SUCCESS);
  ASSERT_EQ(context().queue().enqueueReadBuffer(out8, CL_TRUE, 0, n * 4, bb.data()), CL_SUCCESS);
  EXPECT_TRUE(hh == h.rgba) << "device half image differs from the host path's";
  EXPECT_TRUE(bb == b.rgba) << "device sRGB8 image differs from the host path's";

  // An 8-bit buffer is too small for half pixels.
  try {
    renderer.shade(d, out8, PixelFormat::RGBA16F);
    ADD_FAILURE() << "a buffer of 4 bytes a pixel was taken for half RGBA";
  } catch (const InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("8 bytes"), std::string::npos) << ex.what();
  }
}

// Sliced frames (the device's launch limit lowered) in the 4- and 8-byte formats: the slices'
// image offsets scale with the format's bytes a pixel; the same bytes as one launch.
TEST(Output, SlicedFramesInEachFormat) {
  Random r("Output.SlicedFramesInEachFormat");
  const Scene s = random_scene(r, 4);
  const int W = 40, H = 70;
  const GBuffer g = random_gbuffer(r, W, H, 4);
  Renderer whole(context(), s);
  ImageHalf h1;
  Image8 b1;
  whole.shade(g, h1);
  whole.shade(g, b1);
  ContextOptions o;
  o.max_launch_pixels = size_t(W) * 16;  // slices of 16 rows
  Context sliced_ctx(context().context(), context().device(), context().queue(), o);
  Renderer sliced(sliced_ctx, s);
  ImageHalf h2;
  Image8 b2;
  sliced.shade(g, h2);
  EXPECT_GT(sliced.stats().frame.slices, 1u);
  sliced.shade(g, b2);
  EXPECT_TRUE(h1.rgba == h2.rgba) << "sliced half image differs";
  EXPECT_TRUE(b1.rgba == b2.rgba) << "sliced sRGB8 image differs";
}

// set_opaque_background: background pixels get alpha 1 in every format and both variants, and
// nothing else changes (colours, surface pixels), bit for bit against the default frame; off
// again, alpha is 0 again.
TEST(Output, OpaqueBackgroundOnlySetsItsAlpha) {
  Random r("Output.OpaqueBackground");
  const Scene s = random_scene(r, 5);
  const GBuffer g = random_gbuffer(r, 53, 21, int(s.materials.size()));
  size_t background = 0;
  for (size_t i = 0; i < g.pixels(); ++i) background += is_background(g, i);
  ASSERT_GT(background, 0u) << "the random G-buffer has no background pixel";
  for (const Variant v : {Variant::Specialised, Variant::General}) {
    Renderer plain(context(), s, v), opaque(context(), s, v);
    opaque.set_opaque_background(true);
    EXPECT_TRUE(opaque.opaque_background());
    const Image a = plain.shade(g), b = opaque.shade(g);
    ImageHalf ah, bh;
    Image8 a8, b8;
    plain.shade(g, ah);
    opaque.shade(g, bh);
    plain.shade(g, a8);
    opaque.shade(g, b8);
    for (size_t i = 0; i < g.pixels(); ++i) {
      const bool bg = is_background(g, i);
      for (size_t c = 0; c < 4; ++c) {
        const size_t k = 4 * i + c;
        if (c == 3 && bg) {
          ASSERT_EQ(a.rgba[k], 0.0f) << "pixel " << i;
          ASSERT_EQ(b.rgba[k], 1.0f) << "pixel " << i;
          ASSERT_EQ(bh.rgba[k], float_to_half(1.0f)) << "pixel " << i;
          ASSERT_EQ(b8.rgba[k], 255) << "pixel " << i;
        } else {
          ASSERT_EQ(std::memcmp(&a.rgba[k], &b.rgba[k], sizeof(float)), 0) << "pixel " << i << " channel " << c;
          ASSERT_EQ(ah.rgba[k], bh.rgba[k]) << "pixel " << i << " channel " << c;
          ASSERT_EQ(a8.rgba[k], b8.rgba[k]) << "pixel " << i << " channel " << c;
        }
      }
    }
    opaque.set_opaque_background(false);
    EXPECT_EQ(opaque.shade(g).rgba, a.rgba);
  }
}

TEST(Output, FormatNamesRoundTrip) {
  for (PixelFormat f : {PixelFormat::RGBA32F, PixelFormat::RGBA16F, PixelFormat::SRGBA8}) {
    PixelFormat p = PixelFormat::RGBA32F;
    ASSERT_TRUE(parse_pixel_format(pixel_format_name(f), &p));
    EXPECT_EQ(p, f);
  }
  PixelFormat p = PixelFormat::RGBA16F;
  EXPECT_FALSE(parse_pixel_format("rgba8", &p));
  EXPECT_EQ(p, PixelFormat::RGBA16F);
  EXPECT_EQ(bytes_per_pixel(PixelFormat::SRGBA8), 4u);
  EXPECT_EQ(bytes_per_pixel(PixelFormat::RGBA16F), 8u);
  EXPECT_EQ(bytes_per_pixel(PixelFormat::RGBA32F), 16u);
}

}  // namespace
}  // namespace clshade::test
