// Light culling's lists (kernels/cull.cl, host/core/light_culler.cpp): variable-length lists
// with no cap (a tile reached by every light, one reached by none), the list buffer growing
// between frames and staying once it fits, the rows' segments (a light inside a slanted row's
// box but away from the row), and the depth cells (a near surface before a far one inside a
// tile, lights whose depth interval ends at a cell's boundary). Every culled image is
// compared byte for byte with the same frame shaded with culling off.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "common.hpp"

namespace clshade::test {
namespace {

Scene floor_scene(Vec3 eye) {
  Scene s;
  s.eye = eye;
  s.ambient = {0.1, 0.12, 0.08};
  s.background = {0.2, 0.3, 0.4};
  Material m;
  m.kd = {0.6, 0.5, 0.4};
  m.ks = {0.5, 0.6, 0.7};
  m.ka = {0.3, 0.3, 0.3};
  m.shininess = 32;
  m.specular = SpecularModel::Phong;
  s.materials.push_back(m);
  return s;
}

Light ranged(Vec3 p, double range, double intensity = 1) {
  Light l;
  l.position = p;
  l.attenuation = {1, 0.1, 0.02};
  l.intensity = {intensity, 0.8 * intensity, 0.6 * intensity};
  l.range = range;
  return l;
}

// Pixel (x, y) at position(x, y), normal +z, material 0.
template <class F>
GBuffer gbuffer(int w, int h, F position) {
  GBuffer g(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      const Vec3 p = position(x, y);
      g.px[i] = float(p[0]);
      g.py[i] = float(p[1]);
      g.pz[i] = float(p[2]);
      g.nx[i] = g.ny[i] = 0;
      g.nz[i] = 1;
      g.u0[i] = float((x + 0.5) / w);
      g.v0[i] = float((y + 0.5) / h);
      g.material[i] = 0;
    }
  return g;
}

GBuffer floor_gbuffer(int w, int h, double step) {
  return gbuffer(w, h, [&](int x, int y) { return Vec3{step * x, step * y, 0}; });
}

Image shade_poisoned(Renderer& renderer, const GBuffer& g) {
  Image image(g.width, g.height);
  std::fill(image.rgba.begin(), image.rgba.end(), std::nanf(""));
  renderer.shade(g, image);
  return image;
}

// The frame culled by `culled` equals it shaded with culling off, byte for byte; `a` (if
// given) the culled image, kept by the caller so that its buffer stays the same.
void expect_same_as_unculled(Renderer& culled, const Scene& s, const GBuffer& g, const std::string& what,
                             Image* kept = nullptr) {
  Renderer plain(context(), s, kernel_config(s, context()));
  plain.set_culling(false);
  Image own(g.width, g.height);
  Image& a = kept ? *kept : own;
  std::fill(a.rgba.begin(), a.rgba.end(), std::nanf(""));
  culled.shade(g, a);
  const Image b = shade_poisoned(plain, g);
  ASSERT_TRUE(culled.stats().frame.cull.culled) << what;
  EXPECT_EQ(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)), 0) << what;
}

// The bytes of a tile list of n entries: an index and a 16-bit row mark each (kernels/layout.h).
size_t list_bytes(size_t n) { return (n + (n + 1) / 2) * sizeof(cl_int); }

// Two tiles of a floor, the second 10 units from the first: 700 lights just above the first
// (more than any fixed list length short of the light count) all reach every pixel of it (at
// most 0.46 from them, range 0.8), none reaches the second. The first tile's list holds every
// light, for every row, the second's none.
TEST(CullLists, EveryLightInOneTileNoneInTheOther) {
  Random r("CullListsAll");
  Scene s = floor_scene({1.6, 0.8, 6});
  for (int i = 0; i < 700; ++i)
    s.lights.push_back(ranged({r.uniform(0.05, 0.25), r.uniform(0.05, 0.25), r.uniform(0.05, 0.3)}, 0.8));
  const GBuffer g =
      gbuffer(32, 16, [](int x, int y) { return x < 16 ? Vec3{0.02 * x, 0.02 * y, 0} : Vec3{10 + 0.1 * x, 0.1 * y, 0}; });
  Renderer culled(context(), s, kernel_config(s, context()));
  expect_same_as_unculled(culled, s, g, "700 lights");
  const CullStats& c = culled.stats().frame.cull;
  EXPECT_EQ(c.surface_tiles, 2u);
  EXPECT_EQ(c.tile_lights_max, 700u);
  EXPECT_EQ(c.tile_lights_min, 0u);
  EXPECT_EQ(c.list_entries, 700u);
  EXPECT_DOUBLE_EQ(c.pixel_lights_mean, 350.0);
  EXPECT_EQ(c.pixel_lights, 700u * 256u);
  EXPECT_GE(c.list_bytes, list_bytes(700));
  EXPECT_LE(c.list_bytes, 2 * list_bytes(700));
}

// Row marks: a tile whose 16 rows lie 1 unit apart, each reached by its own 4 lights alone
// (range 0.35; a light is within 0.27 of its row's pixels and 0.9 or more from any other row's).
// The tile's list holds all 64 lights, each marked for its one row: 16 pixel-lights each. Then
// frames 16, 10 and 6 pixels wide, whose packets of 16 pixels span one, two and three rows of
// the tile and take the lights of each.
TEST(CullLists, RowMarks) {
  Random r("CullListsRows");
  Scene s = floor_scene({0.1, 8, 6});
  for (int i = 0; i < 64; ++i)
    s.lights.push_back(ranged({r.uniform(0, 0.15), (i % 16) + r.uniform(-0.1, 0.1), r.uniform(0.05, 0.2)}, 0.35));
  for (int w : {16, 10, 6}) {
    const GBuffer g = gbuffer(w, 16, [](int x, int y) { return Vec3{0.01 * x, 1.0 * y, 0}; });
    Renderer culled(context(), s, kernel_config(s, context()));
    culled.set_cull_efficiency(true);
    expect_same_as_unculled(culled, s, g, "rows, width " + std::to_string(w));
    const CullStats& c = culled.stats().frame.cull;
    EXPECT_EQ(c.list_entries, 64u);
    EXPECT_EQ(c.pixel_lights, 64u * size_t(w)) << "width " << w;
    // Each light reaches the w pixels of its row: the marks are exact here.
    EXPECT_TRUE(c.reach_counted);
    EXPECT_EQ(c.pixel_reach, 64u * size_t(w)) << "width " << w;
  }
}

// Row segments: each row of a tile runs diagonally, pixel x of row y at (0.1 x, 3 y + 0.1 x, 0),
// so that its box is a 1.5 x 1.5 square of which the row is the diagonal. Each row has a light on
// its diagonal (reaching pixels 6-9, range 0.3) and one in the box's far corner, 0.05 above the
// row's plane and 0.71 from the diagonal (reaching none). The box holds both; the row's segment
// leaves the second out: 16 pixel-lights a row, where the box alone gives 32.
TEST(CullLists, RowSegmentsLeaveOutWhatARowsBoxHolds) {
  Scene s = floor_scene({0.75, 24, 10});
  for (int y = 0; y < 16; ++y) {
    s.lights.push_back(ranged({0.75, 3.0 * y + 0.75, 0.05}, 0.3));
    s.lights.push_back(ranged({1.2, 3.0 * y + 0.2, 0.05}, 0.3));
  }
  const GBuffer g = gbuffer(16, 16, [](int x, int y) { return Vec3{0.1 * x, 3.0 * y + 0.1 * x, 0}; });
  Renderer culled(context(), s, kernel_config(s, context()));
  culled.set_cull_efficiency(true);
  expect_same_as_unculled(culled, s, g, "diagonal rows");
  const CullStats& c = culled.stats().frame.cull;
  EXPECT_TRUE(c.reach_counted);
  EXPECT_EQ(c.pixel_reach, 16u * 4u);
  EXPECT_EQ(c.pixel_lights, 16u * 16u);
}

// A row whose segment's length overflows float: pixel x of the row at ((x - 8) 3.7e37, 0, 0),
// from -3e38 to 2.6e38, and a light of range 0.3 just above pixel 8, at the origin. The row's
// B - A is infinite; the segment test must keep the light (its distance from the segment is not
// a number there), as the box does.
TEST(CullLists, RowSegmentLongerThanFloat) {
  Scene s = floor_scene({0, -2, 5});
  s.lights.push_back(ranged({0, 0, 0.05}, 0.3));
  const GBuffer g = gbuffer(16, 1, [](int x, int) { return Vec3{(x - 8) * 3.7e37, 0, 0}; });
  Renderer culled(context(), s, kernel_config(s, context()));
  Image a(g.width, g.height);
  expect_same_as_unculled(culled, s, g, "a row longer than float", &a);
  const float* px = &a.rgba[8 * 4];
  EXPECT_GT(px[0], 0.3f * 0.1f * 1.5f) << px[0];  // the light is in the pixel
}

// A packet that runs past a row's end: in a frame 23 pixels wide (two tile columns, the second
// 7 wide), the packet of pixels 32-47 starts at x = 9 of row 1 and ends at x = 1 of row 2, both
// in the first tile column, and holds x = 16-22 of row 1 in the second. Every pixel but those is
// 100 units away; a light of range 0.5 reaches pixel (20, 1) alone. The packet takes every light
// (neither tile's list is all of its pixels'), so that pixel gets the light as with culling off.
// Taking the first tile's list, as the test of the packet's first and last pixels alone did, left
// it out (a random scene of 1000 lights on a 23 x 11 frame, CLSHADE_TEST_SEED=4753941343044865843,
// KernelRandom.CombinationsAgreeWithReference, found it).
TEST(CullLists, PacketAcrossARowEnd) {
  Scene s = floor_scene({20, 1, 5});
  s.lights.push_back(ranged({20, 1, 0.2}, 0.5));
  s.lights.push_back(ranged({100, 100, 0.2}, 0.5));  // reaches the far pixels' tile alone
  const GBuffer g = gbuffer(23, 3, [](int x, int y) {
    return x == 20 && y == 1 ? Vec3{20, 1, 0} : Vec3{100 + 0.01 * x, 100 + 0.01 * y, 0};
  });
  Renderer culled(context(), s, kernel_config(s, context()));
  Image a(g.width, g.height);
  expect_same_as_unculled(culled, s, g, "a packet across a row end", &a);
  // The light is in the pixel's value (more than the ambient term ka Ia alone).
  const float* px = &a.rgba[(1 * 23 + 20) * 4];
  EXPECT_GT(px[0], 0.3f * 0.1f * 1.5f) << px[0];
}

// The list buffer is sized by the first frame's lists, grows (once, within twice the entries)
// for a frame that needs more, and stays: frames whose lists fit allocate nothing, whether they
// need fewer entries or as many again.
TEST(CullLists, GrowBetweenFramesAndStay) {
  Random r("CullListsGrow");
  Scene s = floor_scene({3.2, 1.6, 8});
  for (int i = 0; i < 300; ++i)
    s.lights.push_back(ranged({r.uniform(0, 6.4), r.uniform(0, 3.2), r.uniform(0.05, 0.4)}, 0.5));
  // One G-buffer whose contents change and one image: the renderer keeps its host frame's
  // buffers by address.
  const GBuffer small = floor_gbuffer(64, 32, 0.01), large = floor_gbuffer(64, 32, 0.1);
  GBuffer g = small;
  Image image(g.width, g.height);
  Renderer culled(context(), s, kernel_config(s, context()));
  // Frames enough for the frame ring's slots to be made (their counters are buffers too).
  for (int k = 0; k < 4; ++k) expect_same_as_unculled(culled, s, g, "small", &image);
  const CullStats first = culled.stats().frame.cull;
  const size_t made = culled.stats().lifetime.buffers_created;
  g = large;
  expect_same_as_unculled(culled, s, g, "large", &image);
  const CullStats grown = culled.stats().frame.cull;
  ASSERT_GT(list_bytes(grown.list_entries), first.list_bytes) << "the large frame must need more than the first";
  EXPECT_EQ(culled.stats().lifetime.buffers_created, made + 1);  // the list buffer alone
  EXPECT_GE(grown.list_bytes, list_bytes(grown.list_entries));
  EXPECT_LE(grown.list_bytes, 2 * list_bytes(grown.list_entries));
  for (const GBuffer* next : {&small, &large, &small}) {
    g = *next;
    expect_same_as_unculled(culled, s, g, next == &small ? "small again" : "large again", &image);
    EXPECT_EQ(culled.stats().lifetime.buffers_created, made + 1);
    EXPECT_EQ(culled.stats().frame.cull.list_bytes, grown.list_bytes);
  }
  EXPECT_EQ(culled.stats().frame.cull.list_entries, first.list_entries);
}

// Depth edges inside a tile: a checkerboard of near pixels (z = 2) and far ones (z = -8) seen
// from z = 10, so that every tile's box spans both. Lights near either surface reach it; lights
// between them (z in [-4.5, -1.5], range 1) reach neither, and the depth cells leave them out
// although the box holds them.
TEST(CullLists, DepthEdgeInsideATile) {
  Random r("CullListsEdge");
  Scene s = floor_scene({0, 0, 10});
  const int near_far = 40, between = 120;
  for (int i = 0; i < near_far; ++i) s.lights.push_back(ranged({r.uniform(-1.6, 1.6), r.uniform(-1.6, 1.6), 2.3}, 1));
  for (int i = 0; i < near_far; ++i) s.lights.push_back(ranged({r.uniform(-1.6, 1.6), r.uniform(-1.6, 1.6), -7.7}, 1));
  for (int i = 0; i < between; ++i)
    s.lights.push_back(ranged({r.uniform(-1.6, 1.6), r.uniform(-1.6, 1.6), r.uniform(-4.5, -1.5)}, 1));
  const GBuffer g = gbuffer(32, 32, [](int x, int y) {
    return Vec3{-1.6 + 0.1 * x, -1.6 + 0.1 * y, (x + y) % 2 ? -8.0 : 2.0};
  });
  Renderer culled(context(), s, kernel_config(s, context()));
  culled.set_cull_efficiency(true);
  expect_same_as_unculled(culled, s, g, "depth edge");
  const CullStats& c = culled.stats().frame.cull;
  EXPECT_EQ(c.surface_tiles, 4u);
  // The statistics pass's lights that reach each pixel, against a count in double (no light
  // lies within float's rounding of its range from a pixel: positions are uniform at random).
  size_t reach = 0;
  for (size_t i = 0; i < g.pixels(); ++i)
    for (const Light& l : s.lights) {
      const double dx = l.position[0] - g.px[i], dy = l.position[1] - g.py[i], dz = l.position[2] - g.pz[i];
      reach += dx * dx + dy * dy + dz * dz < l.range * l.range;
    }
  EXPECT_EQ(c.pixel_reach, reach);
  EXPECT_LE(c.pixel_reach, c.pixel_lights);
  EXPECT_GT(c.tile_lights_min, 0u);
  EXPECT_LE(c.tile_lights_max, size_t(2 * near_far)) << "lights between the surfaces were listed";
}

// Lights whose depth interval ends at a cell's boundary: a tile whose rows lie at distances
// 10 + 0.4 j from the eye (two rows each, j = 0 .. 6, the last two at 13.2: cells of 0.1, each
// row on a boundary, three cells of four empty); lights on the ray from the eye through a pixel, just in
// front of it or behind it at their reach times 1 + f, f from -1e-6 to 1e-6, bright enough that
// a light just inside its reach moves the pixel. Every light whose window is not exactly 0 at
// some pixel is kept: the image is the same bit for bit; lights in the empty cells are not.
TEST(CullLists, LightsAtADepthCellBoundary) {
  Random r("CullListsCells");
  Scene s = floor_scene({0, 0, 0});
  auto distance = [](int y) { return y >= 14 ? 13.2 : 10 + 0.4 * (y / 2); };
  auto position = [&](int x, int y) {
    const Vec3 dir{0.002 * (x - 7.5), 0.002 * (y - 7.5), -1};
    const double n = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + 1), d = distance(y);
    return Vec3{dir[0] * d / n, dir[1] * d / n, -d / n};
  };
  const GBuffer g = gbuffer(16, 16, position);
  const double fractions[] = {-1e-6, -1e-7, 0, 1e-7, 1e-6};
  for (int i = 0; i < 60; ++i) {
    const int x = r.integer(0, 15), y = r.integer(0, 15);
    const size_t k = size_t(y) * 16 + size_t(x);
    const Vec3 p{double(g.px[k]), double(g.py[k]), double(g.pz[k])};
    const double d = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    const double range = r.uniform(0.05, 0.25), t = range * (1 + fractions[r.integer(0, 4)]);
    const double scale = (d + (r.chance(0.5) ? t : -t)) / d;
    s.lights.push_back(ranged({p[0] * scale, p[1] * scale, p[2] * scale}, range, 1e9));
  }
  // And lights inside the empty cells (two cells from any row, whichever side of its boundary
  // a row's rounding puts it), within the box but reaching no pixel: left out.
  const size_t at_boundaries = s.lights.size();
  for (int k = 0; k < 14; k += 2) {
    const Vec3 p = position(7, k);
    const double d = distance(k), scale = (d + 0.2) / d;
    s.lights.push_back(ranged({p[0] * scale, p[1] * scale, p[2] * scale}, 0.02, 1e9));
  }
  Renderer culled(context(), s, kernel_config(s, context()));
  expect_same_as_unculled(culled, s, g, "cell boundaries");
  EXPECT_EQ(culled.stats().frame.cull.tile_lights_max, at_boundaries);
}

}  // namespace
}  // namespace clshade::test
