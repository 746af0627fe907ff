// Texture sampling (SPEC s.3) in the kernels against reference_sample: texel boundaries (u exactly
// k / W and one float step either side), negative and large coordinates, non-finite ones, each
// wrap mode and filter, flip_y. An unlit material outputs T alone, so the image is the sample.
#include <cfloat>
#include <cmath>

#include "common.hpp"

namespace clshade::test {
namespace {

// A scene whose one material is unlit with texture t: the image is the texture's sample.
Scene sampling_scene(const Texture& t) {
  Scene s;
  s.textures.push_back(t);
  Material m;
  m.lit = false;
  m.texture0 = 0;
  s.materials.push_back(m);
  return s;
}

// Coordinates that stress the wrap and index rules, for a texture of `size` texels.
std::vector<float> hard_coordinates(int size, Random& r) {
  std::vector<float> c = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, 2.0f, -2.0f, 3.0f, 1e-30f, -1e-30f,
                          1e4f, -1e4f + 0.25f, 12345.678f, -7.5f, 0.999999f, 1.0000001f,
                          NAN, INFINITY, -INFINITY, FLT_MAX, -FLT_MAX, FLT_MIN};
  for (int k = -2 * size; k <= 2 * size; ++k) {
    const float edge = float(k) / float(size);  // texel boundary (rounded to float)
    c.push_back(edge);
    c.push_back(std::nextafter(edge, INFINITY));
    c.push_back(std::nextafter(edge, -INFINITY));
    c.push_back((float(k) + 0.5f) / float(size));  // texel centre: bilinear gives the texel
  }
  for (int i = 0; i < 64; ++i) c.push_back(float(r.uniform(-5, 5)));
  return c;
}

TEST(Texture, KernelSamplesAsReferenceAtHardCoordinates) {
  Random r("Texture");
  for (Filter f : {Filter::Nearest, Filter::Linear})
    for (Wrap w : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror})
      for (bool flip : {true, false}) {
        Texture t = random_texture(r, 5, 3);
        t.filter = f;
        t.wrap = w;
        t.flip_y = flip;
        const Scene s = sampling_scene(t);

        const std::vector<float> us = hard_coordinates(t.width, r), vs = hard_coordinates(t.height, r);
        GBuffer g(int(us.size()), int(vs.size()));
        for (int y = 0; y < g.height; ++y)
          for (int x = 0; x < g.width; ++x) {
            const size_t i = size_t(y) * size_t(g.width) + size_t(x);
            g.nz[i] = 1;
            g.u0[i] = us[size_t(x)];
            g.v0[i] = vs[size_t(y)];
          }
        Renderer renderer(context(), s);
        Image k(g.width, g.height);
        std::fill(k.rgba.begin(), k.rgba.end(), NAN);
        renderer.shade(g, k);
        size_t checked = 0;
        for (size_t i = 0; i < g.pixels(); ++i) {
          const auto ref = reference_sample(t, g.u0[i], g.v0[i]);
          for (int c = 0; c < 3; ++c) {
            const double got = k.rgba[4 * i + size_t(c)];
            // Nearest picks a texel: exactly that texel's float value. Bilinear blends four in
            // float32: weights and sums round at 6e-8 relative, texels are in [0, 1].
            const double tol = f == Filter::Nearest ? 0.0 : 4e-7;
            ASSERT_NEAR(got, double(float(ref[size_t(c)])), tol)
                << "filter " << int(f) << " wrap " << int(w) << " flip " << flip << " u " << g.u0[i] << " v "
                << g.v0[i] << " channel " << c;
            ++checked;
          }
        }
        EXPECT_EQ(checked, g.pixels() * 3);
      }
}

// A texture filled in code: no path needed, and its texels are taken as linear values as they
// stand, whatever color_space says (it describes a file's decoding): an unlit nearest sample is
// the texel's float, bit for bit, with color_space srgb as without. A texture with neither path
// nor texels, or texels of the wrong count, is refused naming the key.
TEST(Texture, FilledInCodeNeedsNoPathAndIsLinear) {
  Random r("TextureInCode");
  Texture t = random_texture(r, 4, 3);
  t.path.clear();
  t.filter = Filter::Nearest;
  t.flip_y = true;
  for (const std::optional<ColorSpace> cs : {std::optional<ColorSpace>(), std::optional(ColorSpace::SRGB)}) {
    t.color_space = cs;
    const Scene s = sampling_scene(t);
    GBuffer g(t.width, t.height);
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const size_t i = size_t(y) * size_t(g.width) + size_t(x);
        g.nz[i] = 1;
        g.u0[i] = (float(x) + 0.5f) / float(t.width);  // texel centres, row 0 the top (flip_y)
        g.v0[i] = 1 - (float(y) + 0.5f) / float(t.height);
      }
    Renderer renderer(context(), s);
    const Image k = renderer.shade(g);
    for (size_t i = 0; i < g.pixels(); ++i)
      for (size_t c = 0; c < 3; ++c)
        ASSERT_EQ(k.rgba[4 * i + c], float(t.texels[4 * i + c])) << "pixel " << i << " channel " << c;
    renderer.set_lights({});  // a later change checks the held scene, which has no texels
  }
  auto refused_key = [](const Scene& bad) {
    try {
      validate_scene(bad);
    } catch (const InputError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  Scene bad = sampling_scene(t);
  bad.textures[0].texels.clear();
  EXPECT_EQ(refused_key(bad), "textures[0].path");
  bad = sampling_scene(t);
  bad.textures[0].texels.pop_back();
  EXPECT_EQ(refused_key(bad), "textures[0]");
}

// Bilinear weights on a wide texture: in float32, u - floor(u) for negative u (and mirror's
// u - 2 floor(u / 2)) rounds by up to 6e-8, which a 4096-texel texture turns into 2.4e-4 of a
// weight; kernels/texture.cl recovers that rounding. Texels in [0, 1], so 4e-7 is a few float
// roundings of the blend.
TEST(Texture, BilinearWeightsStayExactOnWideTextures) {
  Random r("TextureWide");
  for (Wrap w : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror}) {
    Texture t = random_texture(r, 4096, 3);
    t.filter = Filter::Linear;
    t.wrap = w;
    const Scene s = sampling_scene(t);
    GBuffer g(257, 9);
    for (size_t i = 0; i < g.pixels(); ++i) {
      g.nz[i] = 1;
      g.u0[i] = float(r.uniform(-3, 3));
      g.v0[i] = float(r.uniform(-3, 3));
    }
    Image k(g.width, g.height);
    std::fill(k.rgba.begin(), k.rgba.end(), NAN);
    Renderer(context(), s).shade(g, k);
    double worst = 0;
    for (size_t i = 0; i < g.pixels(); ++i) {
      const auto ref = reference_sample(t, g.u0[i], g.v0[i]);
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(k.rgba[4 * i + size_t(c)] - ref[size_t(c)]));
    }
    EXPECT_LE(worst, 4e-7) << "wrap " << int(w);
    std::printf("[ texture  ] 4096 wide, wrap %d: max abs error %.3g\n", int(w), worst);
  }
}

// The same texel choices by hand, so that the reference itself is pinned down: a 4 x 2 texture
// whose texel (i, row) holds i + 10 row in red.
TEST(Texture, ReferenceNearestPicksTheTexelSpecSays) {
  Texture t;
  t.width = 4;
  t.height = 2;
  t.texels.resize(32);
  for (int row = 0; row < 2; ++row)
    for (int i = 0; i < 4; ++i) t.texels[size_t(4 * (row * 4 + i))] = i + 10 * row;
  auto red = [&](float u, float v) { return reference_sample(t, u, v)[0]; };
  t.flip_y = true;  // v in [0, 0.5) is the bottom row (row 1)
  EXPECT_EQ(red(0.0f, 0.0f), 10);
  EXPECT_EQ(red(0.25f, 0.0f), 11);  // exactly on the edge: the texel to the right
  EXPECT_EQ(red(std::nextafter(0.25f, 0.0f), 0.0f), 10);
  EXPECT_EQ(red(0.99f, 0.75f), 3);  // top row
  EXPECT_EQ(red(1.0f, 0.0f), 10);   // repeat: 1 wraps to 0
  EXPECT_EQ(red(-0.1f, 0.0f), 13);  // repeat: -0.1 -> 0.9
  EXPECT_EQ(red(NAN, INFINITY), 10);  // non-finite -> 0
  t.wrap = Wrap::Clamp;
  EXPECT_EQ(red(1.0f, 0.0f), 13);  // clamp: 1 stays 1 -> the last texel
  EXPECT_EQ(red(-5.0f, 0.0f), 10);
  t.wrap = Wrap::Mirror;
  EXPECT_EQ(red(1.1f, 0.0f), 13);  // mirror: 1.1 -> 0.9
  EXPECT_EQ(red(1.9f, 0.0f), 10);  // -> 0.1
  EXPECT_EQ(red(2.1f, 0.0f), 10);  // -> 0.1
  t.flip_y = false;
  t.wrap = Wrap::Repeat;
  EXPECT_EQ(red(0.0f, 0.0f), 0);  // v = 0 is the top row without flip
  EXPECT_EQ(red(0.0f, 0.75f), 10);
  t.filter = Filter::Linear;
  EXPECT_DOUBLE_EQ(red(0.125f, 0.25f), 0);     // a texel centre: that texel
  EXPECT_DOUBLE_EQ(red(0.25f, 0.25f), 0.5);    // midway between texels 0 and 1
  EXPECT_DOUBLE_EQ(red(0.0f, 0.25f), 1.5);     // repeat: between texel 3 and texel 0
  EXPECT_DOUBLE_EQ(red(0.125f, 0.5f), 5);      // midway between the rows
}

}  // namespace
}  // namespace clshade::test
