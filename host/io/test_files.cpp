// File formats: G-buffer EXR (SPEC s.5), output images (SPEC s.6), and the error figures of
// SPEC s.2 that compare images.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "clshade/camera.hpp"
#include "clshade/compare.hpp"
#include "clshade/error.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/raycast.hpp"
#include "clshade/scene.hpp"

namespace fs = std::filesystem;
using namespace clshade;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// A fresh folder per test, removed afterwards.
class FilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("clshade-test-files-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

// Writes an EXR with the given channels, one plane (w * h floats) each, bypassing clshade.
void write_exr(const std::string& path, int w, int h, const std::vector<std::string>& names,
               const std::vector<std::vector<float>>& planes, OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT,
               bool tiled = false) {
  int nch = int(names.size());
  OIIO::ImageSpec spec(w, h, nch, type);
  spec.channelnames = names;
  spec.alpha_channel = -1;
  if (tiled) spec.tile_width = spec.tile_height = 16;
  std::vector<float> data(std::size_t(w) * std::size_t(h) * std::size_t(nch));
  for (std::size_t i = 0; i < std::size_t(w) * std::size_t(h); ++i)
    for (int c = 0; c < nch; ++c) data[i * std::size_t(nch) + std::size_t(c)] = planes[std::size_t(c)][i];
  auto out = OIIO::ImageOutput::create("openexr");
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, data.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

// A small surface G-buffer's channels: pixel i has P = (i, i + 0.25, -i), N = (0, 0, 1),
// uv0 = (i / 8, 1 - i / 8), uv1 = (2 + i, 3 + i), mat = i % 3. Values exact in half too.
struct Channels {
  std::vector<std::string> names;
  std::vector<std::vector<float>> planes;
  void add(const std::string& name, std::vector<float> plane) {
    names.push_back(name);
    planes.push_back(std::move(plane));
  }
};

std::vector<float> plane_of(int n, float (*f)(int)) {
  std::vector<float> p(std::size_t(n), 0.0f);
  for (int i = 0; i < n; ++i) p[std::size_t(i)] = f(i);
  return p;
}

constexpr int kW = 4, kH = 3, kN = kW * kH;

Channels standard_channels(const std::string& prefix = "") {
  Channels c;
  c.add(prefix + "P.X", plane_of(kN, [](int i) { return float(i); }));
  c.add(prefix + "P.Y", plane_of(kN, [](int i) { return float(i) + 0.25f; }));
  c.add(prefix + "P.Z", plane_of(kN, [](int i) { return -float(i); }));
  c.add(prefix + "N.X", plane_of(kN, [](int) { return 0.0f; }));
  c.add(prefix + "N.Y", plane_of(kN, [](int) { return 0.0f; }));
  c.add(prefix + "N.Z", plane_of(kN, [](int) { return 1.0f; }));
  c.add(prefix + "uv0.U", plane_of(kN, [](int i) { return float(i) / 8; }));
  c.add(prefix + "uv0.V", plane_of(kN, [](int i) { return 1 - float(i) / 8; }));
  c.add(prefix + "uv1.U", plane_of(kN, [](int i) { return 2.0f + float(i); }));
  c.add(prefix + "uv1.V", plane_of(kN, [](int i) { return 3.0f + float(i); }));
  c.add(prefix + "mat", plane_of(kN, [](int i) { return float(i % 3); }));
  return c;
}

Channels without(Channels c, const std::vector<std::string>& drop) {
  Channels r;
  for (std::size_t k = 0; k < c.names.size(); ++k)
    if (std::find(drop.begin(), drop.end(), c.names[k]) == drop.end()) r.add(c.names[k], c.planes[k]);
  return r;
}

void expect_standard(const GBuffer& g, bool has_uv0 = true, bool has_uv1 = true, bool has_mat = true) {
  ASSERT_EQ(g.width, kW);
  ASSERT_EQ(g.height, kH);
  if (!has_uv1) {  // empty planes: uv1 = uv0
    EXPECT_TRUE(g.u1.empty());
    EXPECT_TRUE(g.v1.empty());
  }
  for (int i = 0; i < kN; ++i) {
    std::size_t k = std::size_t(i);
    EXPECT_EQ(g.px[k], float(i));
    EXPECT_EQ(g.py[k], float(i) + 0.25f);
    EXPECT_EQ(g.pz[k], -float(i));
    EXPECT_EQ(g.nx[k], 0.0f);
    EXPECT_EQ(g.ny[k], 0.0f);
    EXPECT_EQ(g.nz[k], 1.0f);
    float u0 = has_uv0 ? float(i) / 8 : 0.0f, v0 = has_uv0 ? 1 - float(i) / 8 : 0.0f;
    EXPECT_EQ(g.u0[k], u0);
    EXPECT_EQ(g.v0[k], v0);
    if (has_uv1) {
      EXPECT_EQ(g.u1[k], 2.0f + float(i));
      EXPECT_EQ(g.v1[k], 3.0f + float(i));
    }
    EXPECT_EQ(g.material[k], has_mat ? i % 3 : 0);
  }
}

Scene scene_with_materials(std::size_t n) {
  Scene s;
  s.materials.resize(n);
  return s;
}

// Expects `f` to throw InputError whose message holds every one of `parts`.
template <class F>
void expect_input_error(F f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// G-buffer

TEST_F(FilesTest, GBufferRoundTripIsBitExact) {
  unsigned seed = std::random_device{}();
  std::cout << "GBufferRoundTripIsBitExact seed " << seed << "\n";
  RecordProperty("seed", std::to_string(seed));
  std::mt19937 rng(seed);
  // Any finite float bit pattern (denormals and -0 included), so the test sees every exponent.
  auto any_finite = [&]() {
    for (;;) {
      float f = std::bit_cast<float>(uint32_t(rng()));
      if (std::isfinite(f)) return f;
    }
  };
  int w = 1 + int(rng() % 70), h = 1 + int(rng() % 50);
  GBuffer g(w, h);
  g.add_uv1();
  std::uniform_int_distribution<int32_t> mat(-(1 << 24), 1 << 24);  // exact as float
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    for (std::vector<float>* p : {&g.px, &g.py, &g.pz, &g.nx, &g.ny, &g.nz, &g.u0, &g.v0, &g.u1, &g.v1})
      (*p)[i] = any_finite();
    g.material[i] = mat(rng);
    if (rng() % 5 == 0) {  // background: the reader stores material 0 there
      g.nx[i] = g.ny[i] = g.nz[i] = 0.0f;
      g.material[i] = 0;
    }
  }
  std::string file = path("g.exr");
  write_gbuffer(g, file);
  EXPECT_EQ(listing(), std::vector<std::string>{"g.exr"});  // no temporary left behind
  GBuffer r = read_gbuffer(file);
  ASSERT_EQ(r.width, w);
  ASSERT_EQ(r.height, h);
  auto same_bits = [](const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
  };
  EXPECT_TRUE(same_bits(g.px, r.px));
  EXPECT_TRUE(same_bits(g.py, r.py));
  EXPECT_TRUE(same_bits(g.pz, r.pz));
  EXPECT_TRUE(same_bits(g.nx, r.nx));
  EXPECT_TRUE(same_bits(g.ny, r.ny));
  EXPECT_TRUE(same_bits(g.nz, r.nz));
  EXPECT_TRUE(same_bits(g.u0, r.u0));
  EXPECT_TRUE(same_bits(g.v0, r.v0));
  EXPECT_TRUE(same_bits(g.u1, r.u1));
  EXPECT_TRUE(same_bits(g.v1, r.v1));
  EXPECT_EQ(g.material, r.material);

  // The file holds exactly SPEC s.5's channel names.
  auto in = OIIO::ImageInput::open(file);
  ASSERT_TRUE(in);
  std::vector<std::string> names = in->spec().channelnames;
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z", "mat", "uv0.U", "uv0.V",
                                             "uv1.U", "uv1.V"}));
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::FLOAT);
}

TEST_F(FilesTest, GBufferWithoutUv1IsWrittenAndReadWithoutIt) {
  GBuffer g(3, 2);
  g.nz.assign(6, 1.0f);
  g.u0 = {0.5f, 1, 2, 3, 4, 5};
  g.v0 = {6, 7, 8, 9, 10, 11};
  ASSERT_FALSE(g.has_uv1());
  std::string file = path("g.exr");
  write_gbuffer(g, file);
  auto in = OIIO::ImageInput::open(file);
  ASSERT_TRUE(in);
  std::vector<std::string> names = in->spec().channelnames;
  in->close();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z", "mat", "uv0.U", "uv0.V"}));
  const GBuffer r = read_gbuffer(file);
  EXPECT_EQ(r.u0, g.u0);
  EXPECT_EQ(r.v0, g.v0);
  EXPECT_TRUE(r.u1.empty());
  EXPECT_TRUE(r.v1.empty());
  EXPECT_FALSE(r.has_uv1());
}

TEST_F(FilesTest, WriteGBufferOverwritesAndFailsCleanly) {
  GBuffer g(2, 2);
  g.nz.assign(4, 1.0f);
  std::string file = path("g.exr");
  write_gbuffer(g, file);
  g.px[3] = 7.0f;
  write_gbuffer(g, file);  // replaces the old file
  EXPECT_EQ(read_gbuffer(file).px[3], 7.0f);
  EXPECT_EQ(listing(), std::vector<std::string>{"g.exr"});

  EXPECT_THROW(write_gbuffer(g, path("missing/g.exr")), Error);
  EXPECT_FALSE(fs::exists(path("missing")));
  GBuffer bad = g;
  bad.ny.pop_back();
  EXPECT_THROW(write_gbuffer(bad, path("bad.exr")), InputError);
  EXPECT_EQ(listing(), std::vector<std::string>{"g.exr"});
}

struct GoldenCase {
  const char* name;
  int width, height;
  std::size_t background;  // counted here once with OIIO's Python bindings
  int max_material;
};

TEST(GoldenGBuffer, ReadsBothCases) {
  for (GoldenCase c : {GoldenCase{"lecture", 48, 32, 1119, 1}, GoldenCase{"many7", 64, 36, 448, 3}}) {
    SCOPED_TRACE(c.name);
    std::string dir = std::string(CLSHADE_GOLDEN_DIR) + "/" + c.name;
    GBuffer g = read_gbuffer(dir + "/gbuffer.exr");
    ASSERT_EQ(g.width, c.width);
    ASSERT_EQ(g.height, c.height);
    std::size_t background = 0;
    int max_material = -1;
    for (std::size_t i = 0; i < g.pixels(); ++i) {
      if (is_background(g, i)) {
        ++background;
        EXPECT_EQ(g.material[i], 0);
      } else {
        EXPECT_GE(g.material[i], 0);
        max_material = std::max(max_material, int(g.material[i]));
      }
    }
    EXPECT_EQ(background, c.background);
    EXPECT_EQ(max_material, c.max_material);
    std::ifstream scene_file(dir + "/scene.json");
    nlohmann::json scene = nlohmann::json::parse(scene_file);
    EXPECT_NO_THROW(validate_gbuffer(g, scene_with_materials(scene["materials"].size()), c.name));
    EXPECT_THROW(validate_gbuffer(g, scene_with_materials(std::size_t(c.max_material)), c.name), InputError);
  }
  // Two pixels read with Python as a second opinion (centre of each image; row 0 at the top).
  GBuffer l = read_gbuffer(std::string(CLSHADE_GOLDEN_DIR) + "/lecture/gbuffer.exr");
  std::size_t i = 16 * 48 + 24;
  EXPECT_EQ(l.nx[i], 1.0f);
  EXPECT_EQ(l.px[i], 1.0f);
  EXPECT_FLOAT_EQ(l.py[i], 0.24628727f);
  EXPECT_FLOAT_EQ(l.pz[i], 0.5630155f);
  EXPECT_FLOAT_EQ(l.u0[i], 0.7815078f);
  EXPECT_FLOAT_EQ(l.v1[i], 1.2462872f);
  EXPECT_TRUE(is_background(l, 0));
  GBuffer m = read_gbuffer(std::string(CLSHADE_GOLDEN_DIR) + "/many7/gbuffer.exr");
  i = 18 * 64 + 32;
  EXPECT_EQ(m.ny[i], 1.0f);
  EXPECT_FLOAT_EQ(m.px[i], 0.16784799f);
  EXPECT_FLOAT_EQ(m.pz[i], -1.3648165f);
  EXPECT_FLOAT_EQ(m.v0[i], -0.6824083f);
  EXPECT_TRUE(is_background(m, 0));
  EXPECT_FALSE(is_background(m, m.pixels() - 1));
}

TEST_F(FilesTest, ChannelsInAnyOrder) {
  Channels c = standard_channels();
  Channels shuffled;
  for (int k : {10, 3, 8, 0, 5, 1, 9, 7, 2, 6, 4}) shuffled.add(c.names[std::size_t(k)], c.planes[std::size_t(k)]);
  shuffled.add("Z", plane_of(kN, [](int) { return 9.0f; }));  // other channels are ignored
  shuffled.add("extra.R", plane_of(kN, [](int) { return 9.0f; }));
  write_exr(path("g.exr"), kW, kH, shuffled.names, shuffled.planes);
  expect_standard(read_gbuffer(path("g.exr")));
}

TEST_F(FilesTest, HalfAndTiledChannels) {
  Channels c = standard_channels();
  write_exr(path("half.exr"), kW, kH, c.names, c.planes, OIIO::TypeDesc::HALF);
  expect_standard(read_gbuffer(path("half.exr")));
  write_exr(path("tiled.exr"), kW, kH, c.names, c.planes, OIIO::TypeDesc::FLOAT, true);
  expect_standard(read_gbuffer(path("tiled.exr")));
}

TEST_F(FilesTest, AbsentChannelsTakeTheirDefaults) {
  Channels c = standard_channels();
  Channels no_uv1 = without(c, {"uv1.U", "uv1.V"});
  write_exr(path("a.exr"), kW, kH, no_uv1.names, no_uv1.planes);
  expect_standard(read_gbuffer(path("a.exr")), true, false, true);

  Channels no_uv0_mat = without(c, {"uv0.U", "uv0.V", "uv1.U", "uv1.V", "mat"});
  write_exr(path("b.exr"), kW, kH, no_uv0_mat.names, no_uv0_mat.planes);
  expect_standard(read_gbuffer(path("b.exr")), false, false, false);

  // uv0 absent but uv1 present: uv0 = 0, uv1 as stored.
  Channels only_uv1 = without(c, {"uv0.U", "uv0.V"});
  write_exr(path("c.exr"), kW, kH, only_uv1.names, only_uv1.planes);
  GBuffer g = read_gbuffer(path("c.exr"));
  EXPECT_EQ(g.u0[5], 0.0f);
  EXPECT_EQ(g.u1[5], 7.0f);
}

TEST_F(FilesTest, MissingRequiredChannelIsNamed) {
  Channels c = standard_channels();
  for (const char* name : {"P.X", "N.Z"}) {
    Channels d = without(c, {name});
    write_exr(path("g.exr"), kW, kH, d.names, d.planes);
    try {
      read_gbuffer(path("g.exr"));
      ADD_FAILURE() << "no error for a missing " << name;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), name);
      EXPECT_EQ(e.file(), path("g.exr"));
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  Channels no_p = without(c, {"P.X", "P.Y", "P.Z"});
  write_exr(path("g.exr"), kW, kH, no_p.names, no_p.planes);
  expect_input_error([&] { read_gbuffer(path("g.exr")); }, {"P.X"});
  expect_input_error([&] { read_gbuffer(path("nothing.exr")); }, {path("nothing.exr")});
}

// SPEC s.5's tangent: T.X T.Y T.Z together, T.W absent +1; some but not all of the three is an
// error naming the missing one; a scene with a normal or bump map needs T.X.
TEST_F(FilesTest, TangentChannels) {
  Channels c = standard_channels();
  c.add("T.X", plane_of(kN, [](int i) { return float(i) + 0.5f; }));
  c.add("T.Y", plane_of(kN, [](int) { return -2.0f; }));
  c.add("T.Z", plane_of(kN, [](int i) { return float(i % 5); }));
  write_exr(path("t.exr"), kW, kH, c.names, c.planes);
  GBuffer g = read_gbuffer(path("t.exr"));
  ASSERT_TRUE(g.has_tangents());
  ASSERT_EQ(g.tw.size(), g.pixels());
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    EXPECT_EQ(g.tx[i], float(i) + 0.5f);
    EXPECT_EQ(g.ty[i], -2.0f);
    EXPECT_EQ(g.tz[i], float(i % 5));
    EXPECT_EQ(g.tw[i], 1.0f) << "T.W absent: +1";
  }
  Channels w = c;
  w.add("T.W", plane_of(kN, [](int i) { return i % 2 ? -1.0f : 1.0f; }));
  write_exr(path("tw.exr"), kW, kH, w.names, w.planes, OIIO::TypeDesc::HALF);
  g = read_gbuffer(path("tw.exr"));
  for (std::size_t i = 0; i < g.pixels(); ++i) EXPECT_EQ(g.tw[i], i % 2 ? -1.0f : 1.0f);
  // Written back and read again: the same planes.
  write_gbuffer(g, path("back.exr"));
  const GBuffer back = read_gbuffer(path("back.exr"));
  EXPECT_EQ(back.tx, g.tx);
  EXPECT_EQ(back.tw, g.tw);
  // Some but not all of T.X T.Y T.Z: the missing one named.
  for (const char* missing : {"T.X", "T.Y", "T.Z"}) {
    Channels d = without(c, {missing});
    write_exr(path("m.exr"), kW, kH, d.names, d.planes);
    expect_input_error([&] { read_gbuffer(path("m.exr")); }, {missing, path("m.exr")});
  }
  // No tangent: none read (T.W alone means nothing), and a normal-mapped scene names T.X.
  Channels none = without(w, {"T.X", "T.Y", "T.Z"});
  write_exr(path("n.exr"), kW, kH, none.names, none.planes);
  g = read_gbuffer(path("n.exr"));
  EXPECT_FALSE(g.has_tangents());
  Scene s;
  s.materials.resize(3);
  Texture t;
  t.path = "code";
  t.width = t.height = 1;
  t.texels = {0.5, 0.5, 1, 1};
  t.color_space = ColorSpace::Raw;
  s.textures.push_back(t);
  s.materials[2].normal_map.texture = 0;
  expect_input_error([&] { validate_gbuffer(g, s, path("n.exr")); }, {"T.X", "materials[2]", "normal_map"});
  s.materials[2].normal_map.texture = -1;
  s.materials[1].bump_map.texture = 0;
  s.materials[1].lit = false;  // SPEC: lit or not
  expect_input_error([&] { validate_gbuffer(g, s, path("n.exr")); }, {"T.X", "bump_map"});
  EXPECT_NO_THROW(validate_gbuffer(read_gbuffer(path("t.exr")), s, path("t.exr")));
}

Channels blender_layer(const std::string& layer, float offset) {
  Channels c;
  auto add = [&](const std::string& pass, float base) {
    c.add(layer + "." + pass, plane_of(kN, [](int i) { return float(i); }));
    for (float& v : c.planes.back()) v = v + base + offset;
  };
  add("Combined.R", 0);  // ignored
  add("Position.X", 0);
  add("Position.Y", 100);
  add("Position.Z", 200);
  add("Normal.X", 1);
  add("Normal.Y", 1);
  add("Normal.Z", 1);
  add("UV.U", 300);
  add("UV.V", 400);
  c.add(layer + ".UV.A", plane_of(kN, [](int) { return 1.0f; }));
  c.add(layer + ".IndexMA.X", plane_of(kN, [](int i) { return float(i % 2); }));
  return c;
}

void expect_blender(const GBuffer& g, float offset) {
  ASSERT_EQ(g.pixels(), std::size_t(kN));
  for (int i = 0; i < kN; ++i) {
    std::size_t k = std::size_t(i);
    EXPECT_EQ(g.px[k], float(i) + offset);
    EXPECT_EQ(g.py[k], float(i) + 100 + offset);
    EXPECT_EQ(g.pz[k], float(i) + 200 + offset);
    EXPECT_EQ(g.nx[k], float(i) + 1 + offset);
    EXPECT_EQ(g.u0[k], float(i) + 300 + offset);
    EXPECT_EQ(g.v0[k], float(i) + 400 + offset);
    EXPECT_TRUE(g.u1.empty());  // Blender writes one UV set: uv1 = uv0
    EXPECT_TRUE(g.v1.empty());
    EXPECT_EQ(g.material[k], i % 2);
  }
}

TEST_F(FilesTest, BlenderPassNames) {
  for (const char* layer : {"ViewLayer", "ViewLayer.001"}) {
    SCOPED_TRACE(layer);
    Channels c = blender_layer(layer, 0);
    write_exr(path("b.exr"), kW, kH, c.names, c.planes);
    expect_blender(read_gbuffer(path("b.exr")), 0);
    expect_blender(read_gbuffer(path("b.exr"), layer), 0);
    expect_input_error([&] { read_gbuffer(path("b.exr"), "Other"); }, {"Other", layer});
  }
  // A missing pass is named the Blender way.
  Channels c = without(blender_layer("ViewLayer.001", 0), {"ViewLayer.001.Normal.Y"});
  write_exr(path("m.exr"), kW, kH, c.names, c.planes);
  expect_input_error([&] { read_gbuffer(path("m.exr")); }, {"ViewLayer.001.Normal.Y"});
}

TEST_F(FilesTest, SeveralLayersNeedAChoice) {
  Channels c = blender_layer("ViewLayer", 0);
  Channels b = blender_layer("ViewLayer.001", 1000);
  for (std::size_t k = 0; k < b.names.size(); ++k) c.add(b.names[k], b.planes[k]);
  write_exr(path("two.exr"), kW, kH, c.names, c.planes);
  expect_input_error([&] { read_gbuffer(path("two.exr")); }, {"\"ViewLayer\"", "\"ViewLayer.001\"", "layer"});
  expect_blender(read_gbuffer(path("two.exr"), "ViewLayer"), 0);
  expect_blender(read_gbuffer(path("two.exr"), "ViewLayer.001"), 1000);
  expect_input_error([&] { read_gbuffer(path("two.exr"), "ViewLayer.002"); }, {"ViewLayer.002"});
}

TEST_F(FilesTest, MaterialRoundsHalvesAwayFromZero) {
  Channels c = standard_channels();
  std::vector<float>& mat = c.planes.back();
  const float values[] = {1.5f, 2.49f, -0.5f, 2.5f, 0.49f, 3.0f, -1.5f, 0.5f};
  const int expected[] = {2, 2, -1, 3, 0, 3, -2, 1};
  for (int k = 0; k < 8; ++k) mat[std::size_t(k)] = values[k];
  write_exr(path("g.exr"), kW, kH, c.names, c.planes);
  GBuffer g = read_gbuffer(path("g.exr"));
  for (int k = 0; k < 8; ++k) EXPECT_EQ(g.material[std::size_t(k)], expected[k]) << values[k];
  // -0.5 became -1 at pixel (2, 0); the first pixel in order that fails is reported.
  expect_input_error([&] { validate_gbuffer(g, scene_with_materials(4), "g.exr"); },
                     {"g.exr", "mat", "pixel (2, 0) has material index -1; the scene has 4 materials"});
}

TEST_F(FilesTest, NonFiniteMaterialOnlyMattersOnSurfaces) {
  Channels c = standard_channels();
  std::vector<float>& mat = c.planes.back();
  mat[1] = kNaN;                                    // pixel (1, 0): made background below
  c.planes[5][1] = 0.0f;                            // N.Z: no surface there
  mat[6] = 3e9f;                                    // pixel (2, 1): out of int32 range
  write_exr(path("g.exr"), kW, kH, c.names, c.planes);
  expect_input_error([&] { read_gbuffer(path("g.exr")); }, {"mat", "pixel (2, 1)"});
  mat[6] = kInf;
  write_exr(path("g.exr"), kW, kH, c.names, c.planes);
  expect_input_error([&] { read_gbuffer(path("g.exr")); }, {"mat", "pixel (2, 1)"});
  mat[6] = 0.0f;
  write_exr(path("g.exr"), kW, kH, c.names, c.planes);
  GBuffer g = read_gbuffer(path("g.exr"));
  EXPECT_EQ(g.material[1], 0);
  EXPECT_TRUE(is_background(g, 1));
}

// ---------------------------------------------------------------------------------------------
// SPEC s.5: channels without a layer prefix belong to every layer; the layer's own channel of the
// same meaning wins (docs/DECISIONS.md: that makes a layer's IndexMA.X beat a plain mat).

namespace {

std::vector<float> mat_plane() { return plane_of(kN, [](int i) { return float(i % 3); }); }

}  // namespace

TEST_F(FilesTest, UnprefixedChannelsBelongToEveryLayer) {
  // Blender's passes without IndexMA, and a plain mat and uv1 written beside them by another tool.
  Channels c = without(blender_layer("ViewLayer", 0), {"ViewLayer.IndexMA.X"});
  c.add("mat", mat_plane());
  c.add("uv1.U", plane_of(kN, [](int i) { return 7.0f + float(i); }));
  c.add("uv1.V", plane_of(kN, [](int i) { return 8.0f + float(i); }));
  write_exr(path("b.exr"), kW, kH, c.names, c.planes);
  for (const char* layer : {"", "ViewLayer"}) {
    SCOPED_TRACE(std::string("layer \"") + layer + "\"");
    GBuffer g = read_gbuffer(path("b.exr"), layer);
    for (int i = 0; i < kN; ++i) {
      std::size_t k = std::size_t(i);
      EXPECT_EQ(g.material[k], i % 3);           // the plain mat is read
      EXPECT_EQ(g.px[k], float(i));              // the layer's Position
      EXPECT_EQ(g.u0[k], float(i) + 300);        // the layer's UV as uv0
      EXPECT_EQ(g.u1[k], 7.0f + float(i));       // the plain uv1, not uv0
      EXPECT_EQ(g.v1[k], 8.0f + float(i));
    }
  }
  // Two view layers share the plain mat; one still has to be chosen.
  Channels two = without(blender_layer("ViewLayer.001", 1000), {"ViewLayer.001.IndexMA.X"});
  for (std::size_t k = 0; k < c.names.size(); ++k) two.add(c.names[k], c.planes[k]);
  write_exr(path("two.exr"), kW, kH, two.names, two.planes);
  expect_input_error([&] { read_gbuffer(path("two.exr")); }, {"\"ViewLayer\"", "\"ViewLayer.001\"", "layer"});
  for (const char* layer : {"ViewLayer", "ViewLayer.001"}) {
    GBuffer g = read_gbuffer(path("two.exr"), layer);
    EXPECT_EQ(g.material[5], 2) << layer;
    EXPECT_EQ(g.px[5], layer == std::string("ViewLayer") ? 5.0f : 1005.0f);
  }
  // Plain normals count for a layer that has none of its own.
  Channels n = without(blender_layer("ViewLayer", 0), {"ViewLayer.Normal.X", "ViewLayer.Normal.Y", "ViewLayer.Normal.Z"});
  n.add("N.X", plane_of(kN, [](int) { return 0.0f; }));
  n.add("N.Y", plane_of(kN, [](int) { return 2.0f; }));
  n.add("N.Z", plane_of(kN, [](int) { return 0.0f; }));
  write_exr(path("n.exr"), kW, kH, n.names, n.planes);
  EXPECT_EQ(read_gbuffer(path("n.exr")).ny[3], 2.0f);
}

TEST_F(FilesTest, LayersOwnChannelWinsOverUnprefixed) {
  // The layer has IndexMA.X (i % 2); a plain mat (i % 3) is beside it: the layer's wins.
  Channels c = blender_layer("ViewLayer", 0);
  c.add("mat", mat_plane());
  c.add("P.X", plane_of(kN, [](int) { return -5.0f; }));
  c.add("P.Y", plane_of(kN, [](int) { return -5.0f; }));
  c.add("P.Z", plane_of(kN, [](int) { return -5.0f; }));
  c.add("uv0.U", plane_of(kN, [](int) { return -5.0f; }));
  c.add("uv0.V", plane_of(kN, [](int) { return -5.0f; }));
  write_exr(path("b.exr"), kW, kH, c.names, c.planes);
  expect_blender(read_gbuffer(path("b.exr")), 0);  // materials i % 2, the layer's P and UV
  expect_blender(read_gbuffer(path("b.exr"), "ViewLayer"), 0);

  // A meaning is taken whole from the layer: its two normal components do not borrow a plain N.Z.
  Channels half = without(blender_layer("ViewLayer", 0), {"ViewLayer.Normal.Z"});
  half.add("N.Z", plane_of(kN, [](int) { return 1.0f; }));
  write_exr(path("h.exr"), kW, kH, half.names, half.planes);
  expect_input_error([&] { read_gbuffer(path("h.exr")); }, {"ViewLayer.Normal.Z", "missing"});

  // A file without layers is read as before: its plain mat beats its plain IndexMA.X.
  Channels plain = standard_channels();
  plain.add("IndexMA.X", plane_of(kN, [](int) { return 2.0f; }));
  write_exr(path("p.exr"), kW, kH, plain.names, plain.planes);
  expect_standard(read_gbuffer(path("p.exr")));
}

// ---------------------------------------------------------------------------------------------
// SPEC s.5: position from depth.

namespace {

constexpr double kUnitRoundoff = 0x1p-24;  // float32's relative rounding to nearest

Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm3(const Vec3& a) { return std::sqrt(dot3(a, a)); }

// A ray-cast scene for the depth tests, moved by `offset`: a sphere, a box, a plane seen at a
// grazing angle toward the horizon, and sky (background) above it.
Scene depth_scene(const Vec3& offset, int w = 64, int h = 48) {
  Scene s;
  s.eye = add(offset, {2.5, 1.5, 6});
  s.materials.resize(3);
  Geometry geo;
  geo.width = w;
  geo.height = h;
  geo.camera.fov_deg = 50;
  geo.camera.target = add(offset, {0, 0.5, 0});
  Object sphere;
  sphere.center = add(offset, {0.8, 0, 0});
  sphere.radius = 1;
  sphere.material = 1;
  Object box;
  box.type = ObjectType::Box;
  box.min = add(offset, {-2, -1, -1.5});
  box.max = add(offset, {-0.5, 1.2, 0.5});
  box.material = 2;
  Object plane;
  plane.type = ObjectType::Plane;
  plane.point = add(offset, {0, -1, 0});
  plane.normal = {0, 1, 0};
  geo.objects = {sphere, box, plane};
  s.geometry = geo;
  return s;
}

// The scene of a depth G-buffer file: the ray-caster's camera as the top-level camera.
Scene depth_file_scene(const Scene& raycast_scene, const std::string& gbuffer) {
  Scene s = raycast_scene;
  s.camera = s.geometry->camera;
  s.geometry.reset();
  s.gbuffer = gbuffer;
  s.source = "depth-scene.json";
  return s;
}

// SPEC s.5's depth of a ray-cast G-buffer: Z = (P - E) . f from its float positions, in double,
// rounded to float; `background` where nothing was hit (Blender writes 1e10 there).
std::vector<float> depth_of(const Scene& s, const GBuffer& g, float background) {
  const CameraFrame cam = camera_frame(s.eye, s.geometry->camera, g.width, g.height, "", "camera");
  std::vector<float> z(g.pixels());
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    const Vec3 d{double(g.px[i]) - s.eye[0], double(g.py[i]) - s.eye[1], double(g.pz[i]) - s.eye[2]};
    z[i] = is_background(g, i) ? background : float(dot3(d, cam.forward));
  }
  return z;
}

// The G-buffer with depth instead of positions.
GBuffer depth_only(const GBuffer& g, std::vector<float> depth) {
  GBuffer d = g;
  d.px.clear();
  d.py.clear();
  d.pz.clear();
  d.depth = std::move(depth);
  return d;
}

std::vector<std::string> sorted_channels(const std::string& file) {
  auto in = OIIO::ImageInput::open(file);
  if (!in) return {};
  std::vector<std::string> names = in->spec().channelnames;
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

// (a) A depth-only EXR made from a ray-cast G-buffer gives back the ray-caster's positions.
//
// The bound, per component k, from the float positions P_f the depth was made from (SPEC s.5's
// ray r, unit forward f): rounding P to P_f moves it by e, |e_k| <= u |P_k| with u = 2^-24, and
// off its ray; Z = (P_f - E).f rounded to float adds u |P - E|; the rebuilt P is then
// P + ((e.f) / (r.f) + dZ / (r.f)) r, rounded to float once more. So
//   |P'_k - P_f,k| <= u (|P| / (r.f) + |P - E| + 2 |P_k|)
// (times 1.001 for the double evaluation). Beside it positions_from_depth() itself is checked
// against the same formula in long double: one rounding to float, at most half an ulp.
TEST_F(FilesTest, PositionsFromDepthReproduceTheRayCaster) {
  for (const Vec3& offset : {Vec3{0, 0, 0}, Vec3{1e5, -2e5, 3e5}}) {
    SCOPED_TRACE("offset " + std::to_string(offset[0]));
    const Scene s = depth_scene(offset);
    const GBuffer ray = raycast(s);
    const GBuffer d = depth_only(ray, depth_of(s, ray, 1e10f));
    write_gbuffer(d, path("depth.exr"));
    EXPECT_EQ(sorted_channels(path("depth.exr")),  // no uv1: the ray-caster's is uv0 (empty planes); its tangent
              (std::vector<std::string>{"N.X", "N.Y", "N.Z", "T.W", "T.X", "T.Y", "T.Z", "Z", "mat", "uv0.U", "uv0.V"}));

    GBuffer g = read_gbuffer(path("depth.exr"));
    ASSERT_TRUE(needs_positions(g));
    EXPECT_TRUE(g.px.empty() && g.py.empty() && g.pz.empty());
    EXPECT_EQ(g.depth, d.depth);  // float depth: bit exact through the file
    EXPECT_EQ(g.material, ray.material);
    std::size_t background = 0, surface = 0;
    for (std::size_t i = 0; i < g.pixels(); ++i) {
      EXPECT_EQ(is_background(g, i), is_background(ray, i)) << i;
      background += is_background(ray, i);
    }
    const Scene ds = depth_file_scene(s, path("depth.exr"));
    EXPECT_NO_THROW(validate_gbuffer(g, ds, path("depth.exr")));
    positions_from_depth(ds, g);
    EXPECT_FALSE(needs_positions(g));
    EXPECT_EQ(g.depth, d.depth);  // kept, for the reference

    const CameraFrame cam = camera_frame(ds.eye, *ds.camera, g.width, g.height, "", "camera");
    double worst_ratio = 0, worst_ulps = 0, worst_rounding_ulps = 0, worst_rel = 0;
    for (int y = 0; y < g.height; ++y) {
      for (int x = 0; x < g.width; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(g.width) + std::size_t(x);
        if (is_background(ray, i)) {
          EXPECT_TRUE(std::isnan(g.px[i]) && std::isnan(g.py[i]) && std::isnan(g.pz[i])) << i;
          EXPECT_TRUE(is_background(g, i));
          continue;
        }
        ++surface;
        const Vec3 r = cam.ray(x, y);
        const double rf = dot3(r, cam.forward);
        const Vec3 P{ray.px[i], ray.py[i], ray.pz[i]};
        const Vec3 PE{P[0] - s.eye[0], P[1] - s.eye[1], P[2] - s.eye[2]};
        const float got[3] = {g.px[i], g.py[i], g.pz[i]};
        const long double scale = (long double)g.depth[i] / ((long double)r[0] * cam.forward[0] +
                                                              (long double)r[1] * cam.forward[1] +
                                                              (long double)r[2] * cam.forward[2]);
        for (int k = 0; k < 3; ++k) {
          const double err = std::abs(double(got[k]) - P[k]);
          const double bound = kUnitRoundoff * (norm3(P) / rf + norm3(PE) + 2 * std::abs(P[k])) * 1.001;
          const float size = float(std::max(norm3(P), norm3(PE)));
          const double ulp = std::nextafter(size, INFINITY) - size;  // of the larger of |P|, |P - E|
          worst_ratio = std::max(worst_ratio, err / bound);
          worst_ulps = std::max(worst_ulps, err / ulp);
          worst_rel = std::max(worst_rel, err / double(size));
          // One rounding to float of E + Z r / (r.f): half an ulp, plus the double evaluation's 1e-15.
          const long double exact = (long double)s.eye[k] + scale * (long double)r[k];
          const double once = double(std::abs((long double)got[k] - exact));
          const double half_ulp = kUnitRoundoff * double(std::abs(exact));
          EXPECT_LE(once, half_ulp + 1e-15 * (norm3(s.eye) + norm3(PE))) << "pixel " << i << " component " << k;
          const double ulp_exact = std::nextafter(std::abs(float(exact)), INFINITY) - std::abs(float(exact));
          worst_rounding_ulps = std::max(worst_rounding_ulps, once / ulp_exact);
        }
      }
    }
    EXPECT_LE(worst_ratio, 1.0);
    EXPECT_GT(background, 0u);  // both kinds of pixel are there
    EXPECT_GT(surface, g.pixels() / 2);
    std::printf("[ depth    ] offset %g: %zu surface pixels; rebuilt vs ray-cast P: max %.3g of max(|P|, |P - E|) "
                "(%.3g ulp of it), worst error / bound %.3g; rounding of E + Z r / (r.f): max %.3g ulp\n",
                offset[0], surface, worst_rel, worst_ulps, worst_ratio, worst_rounding_ulps);
  }
}

// (c) Blender's <layer>.Depth.Z and plain Z name the same thing.
TEST_F(FilesTest, DepthChannelNames) {
  const Scene s = depth_scene({0, 0, 0}, 16, 12);
  const GBuffer ray = raycast(s);
  const std::vector<float> z = depth_of(s, ray, 1e10f);
  const int w = ray.width, h = ray.height;
  auto mat = [&] {
    std::vector<float> m(ray.pixels());
    for (std::size_t i = 0; i < m.size(); ++i) m[i] = float(ray.material[i]);
    return m;
  };
  const Scene ds = depth_file_scene(s, "");
  GBuffer from_z = read_gbuffer((write_gbuffer(depth_only(ray, z), path("z.exr")), path("z.exr")));
  positions_from_depth(ds, from_z);
  for (const char* layer : {"ViewLayer", "ViewLayer.001"}) {
    SCOPED_TRACE(layer);
    const std::string L = layer;
    std::vector<float> nan_mat = mat();
    for (std::size_t i = 0; i < nan_mat.size(); ++i)
      if (is_background(ray, i)) nan_mat[i] = kNaN;  // Blender leaves garbage on the background
    write_exr(path("b.exr"), w, h,
              {L + ".Combined.R", L + ".Depth.Z", L + ".Normal.X", L + ".Normal.Y", L + ".Normal.Z", L + ".UV.U",
               L + ".UV.V", L + ".IndexMA.X"},
              {ray.nx, z, ray.nx, ray.ny, ray.nz, ray.u0, ray.v0, nan_mat});
    for (const char* choice : {"", layer}) {
      GBuffer g = read_gbuffer(path("b.exr"), choice);
      ASSERT_TRUE(needs_positions(g));
      EXPECT_EQ(g.depth, z);
      EXPECT_EQ(g.material, ray.material);
      positions_from_depth(ds, g);
      for (std::size_t i = 0; i < g.pixels(); ++i) {
        if (is_background(ray, i)) continue;
        EXPECT_EQ(g.px[i], from_z.px[i]);
        EXPECT_EQ(g.py[i], from_z.py[i]);
        EXPECT_EQ(g.pz[i], from_z.pz[i]);
      }
    }
  }
  // A half-float depth is read too (as float).
  write_exr(path("half.exr"), w, h, {"Z", "N.X", "N.Y", "N.Z"}, {z, ray.nx, ray.ny, ray.nz}, OIIO::TypeDesc::HALF);
  GBuffer half = read_gbuffer(path("half.exr"));
  ASSERT_TRUE(needs_positions(half));
  for (std::size_t i = 0; i < half.pixels(); ++i)
    if (!is_background(ray, i)) {
      EXPECT_NEAR(half.depth[i], z[i], 1e-3 * z[i]);
    }
}

// (d) P wins over depth; depth's background rule; what is an error.
TEST_F(FilesTest, DepthWithPositionAndErrors) {
  // Both P and Z: P is read, depth is not.
  Channels c = standard_channels();
  c.add("Z", plane_of(kN, [](int) { return 3.0f; }));
  write_exr(path("pz.exr"), kW, kH, c.names, c.planes);
  GBuffer g = read_gbuffer(path("pz.exr"));
  expect_standard(g);
  EXPECT_TRUE(g.depth.empty());
  EXPECT_FALSE(needs_positions(g));
  // The same for Blender's names, and for a layer's depth beside plain P (the file has both).
  Channels b = blender_layer("ViewLayer", 0);
  b.add("ViewLayer.Depth.Z", plane_of(kN, [](int) { return 3.0f; }));
  write_exr(path("bz.exr"), kW, kH, b.names, b.planes);
  g = read_gbuffer(path("bz.exr"));
  expect_blender(g, 0);
  EXPECT_TRUE(g.depth.empty());
  Channels lz = without(blender_layer("ViewLayer", 0),
                        {"ViewLayer.Position.X", "ViewLayer.Position.Y", "ViewLayer.Position.Z"});
  lz.add("ViewLayer.Depth.Z", plane_of(kN, [](int) { return 3.0f; }));
  lz.add("P.X", plane_of(kN, [](int i) { return float(i); }));
  lz.add("P.Y", plane_of(kN, [](int i) { return float(i) + 100; }));
  lz.add("P.Z", plane_of(kN, [](int i) { return float(i) + 200; }));
  write_exr(path("lz.exr"), kW, kH, lz.names, lz.planes);
  g = read_gbuffer(path("lz.exr"));
  expect_blender(g, 0);
  EXPECT_TRUE(g.depth.empty());
  // write_gbuffer writes both when both are there; reading back uses P.
  GBuffer both(2, 1);
  both.nz.assign(2, 1.0f);
  both.px = {1.0f, 2.0f};
  both.depth = {7.0f, 8.0f};
  write_gbuffer(both, path("both.exr"));
  EXPECT_EQ(sorted_channels(path("both.exr")),  // no uv1: its planes are empty
            (std::vector<std::string>{"N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z", "Z", "mat", "uv0.U", "uv0.V"}));
  g = read_gbuffer(path("both.exr"));
  EXPECT_EQ(g.px, both.px);
  EXPECT_TRUE(g.depth.empty());

  // Depth's background: not finite, or at least 1e10. Material values there are not read.
  Channels d = without(standard_channels(), {"P.X", "P.Y", "P.Z"});
  const float depths[kN] = {1, kNaN, kInf, -kInf, 1e10f, 2e10f, 9.99e9f, 0.5f, 1e-3f, 4, 5, 6};
  d.add("Z", plane_of(kN, [](int) { return 0.0f; }));
  for (int i = 0; i < kN; ++i) d.planes.back()[std::size_t(i)] = depths[i];
  for (int i : {1, 2, 3, 4, 5}) d.planes[7][std::size_t(i)] = kNaN;  // "mat" is index 7 after dropping P
  ASSERT_EQ(d.names[7], "mat");
  write_exr(path("d.exr"), kW, kH, d.names, d.planes);
  g = read_gbuffer(path("d.exr"));
  ASSERT_TRUE(needs_positions(g));
  for (int i = 0; i < kN; ++i) EXPECT_EQ(is_background(g, std::size_t(i)), i >= 1 && i <= 5) << i;
  Scene cam = scene_with_materials(3);
  cam.source = "scene.json";
  cam.eye = {0, 0, 5};
  cam.camera = Camera{};
  EXPECT_NO_THROW(validate_gbuffer(g, cam, "d.exr"));
  positions_from_depth(cam, g);
  for (int i = 0; i < kN; ++i) {
    EXPECT_EQ(std::isnan(g.px[std::size_t(i)]), i >= 1 && i <= 5) << i;
    EXPECT_EQ(is_background(g, std::size_t(i)), i >= 1 && i <= 5) << i;
  }

  // Depth without a scene camera: one line naming the scene file, the key and the G-buffer file.
  g = read_gbuffer(path("d.exr"));
  Scene no_cam = cam;
  no_cam.camera.reset();
  try {
    validate_gbuffer(g, no_cam, "d.exr");
    ADD_FAILURE() << "depth without a camera was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.key(), "camera") << what;
    EXPECT_EQ(e.file(), "scene.json") << what;
    EXPECT_NE(what.find("d.exr"), std::string::npos) << what;
    EXPECT_NE(what.find("depth"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  expect_input_error([&] { positions_from_depth(no_cam, g); }, {"scene.json", "camera"});
  // A depth plane of the wrong size.
  GBuffer short_depth = g;
  short_depth.depth.pop_back();
  expect_input_error([&] { validate_gbuffer(short_depth, cam, "d.exr"); }, {"d.exr"});
  expect_input_error([&] { positions_from_depth(cam, short_depth); }, {"depth"});

  // Half a position beside a depth is a broken P, not a depth file.
  Channels partial = without(standard_channels(), {"P.Y"});
  partial.add("Z", plane_of(kN, [](int) { return 3.0f; }));
  write_exr(path("partial.exr"), kW, kH, partial.names, partial.planes);
  expect_input_error([&] { read_gbuffer(path("partial.exr")); }, {"P.Y", "missing"});
  // Neither position nor depth.
  Channels none = without(standard_channels(), {"P.X", "P.Y", "P.Z"});
  write_exr(path("none.exr"), kW, kH, none.names, none.planes);
  expect_input_error([&] { read_gbuffer(path("none.exr")); }, {"P.X", "depth"});
}

TEST(GBuffer, ResizeEmptiesDepth) {
  GBuffer g(2, 2);
  EXPECT_TRUE(g.depth.empty());
  g.depth.assign(4, 1.0f);
  g.resize(3, 1);
  EXPECT_TRUE(g.depth.empty());
  EXPECT_EQ(g.px.size(), 3u);
  EXPECT_FALSE(needs_positions(g));
}

TEST(GBuffer, BackgroundPixels) {
  GBuffer g(6, 1);
  EXPECT_EQ(g.px.size(), 6u);
  EXPECT_EQ(g.material.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_TRUE(is_background(g, i));  // zero-filled: zero normal
    g.nz[i] = 1.0f;
  }
  g.ny[0] = 1e-30f;
  g.nz[0] = 0.0f;  // tiny but not zero: a surface
  g.px[1] = kNaN;
  g.nx[2] = kInf;
  g.pz[3] = -kInf;
  g.ny[4] = kNaN;
  EXPECT_FALSE(is_background(g, 0));
  EXPECT_TRUE(is_background(g, 1));
  EXPECT_TRUE(is_background(g, 2));
  EXPECT_TRUE(is_background(g, 3));
  EXPECT_TRUE(is_background(g, 4));
  EXPECT_FALSE(is_background(g, 5));
}

TEST(GBuffer, ValidateRejectsOutOfRangeMaterialsAndBadPlanes) {
  GBuffer g(3, 2);
  g.nz.assign(6, 1.0f);
  g.material = {0, 1, 2, 0, 1, 2};
  EXPECT_NO_THROW(validate_gbuffer(g, scene_with_materials(3), "x.exr"));
  g.material[4] = 3;
  expect_input_error([&] { validate_gbuffer(g, scene_with_materials(3), "x.exr"); },
                     {"x.exr", "mat", "pixel (1, 1) has material index 3; the scene has 3 materials"});
  g.nz[4] = 0.0f;  // background: its index does not matter
  EXPECT_NO_THROW(validate_gbuffer(g, scene_with_materials(3), "x.exr"));
  g.add_uv1();  // planes of its own; both empty (uv1 = uv0) passed above
  EXPECT_NO_THROW(validate_gbuffer(g, scene_with_materials(3), "x.exr"));
  g.u1.pop_back();
  expect_input_error([&] { validate_gbuffer(g, scene_with_materials(3), "x.exr"); }, {"x.exr", "uv1.U"});
  g.u1.clear();  // v1 alone
  expect_input_error([&] { validate_gbuffer(g, scene_with_materials(3), "x.exr"); }, {"x.exr", "uv1.U"});
}

// ---------------------------------------------------------------------------------------------
// Output images

Image test_image(int w, int h) {
  Image img(w, h);
  for (std::size_t i = 0; i < img.pixels(); ++i) {
    float t = float(i) / float(img.pixels());
    img.rgba[i * 4 + 0] = t;
    img.rgba[i * 4 + 1] = 1.0f - t;
    img.rgba[i * 4 + 2] = 0.5f * t + 0.2f;
    img.rgba[i * 4 + 3] = i % 3 == 0 ? 0.0f : 1.0f;
  }
  // The edges of the 8-bit encoding: negative, above one, NaN, infinity.
  img.rgba[0] = -0.5f;
  img.rgba[1] = 7.0f;
  img.rgba[2] = kNaN;
  img.rgba[4] = kInf;
  img.rgba[5] = 0.0031308f;
  img.rgba[6] = 1e-6f;
  return img;
}

TEST_F(FilesTest, ExrRoundTripIsExact) {
  Image img = test_image(9, 5);
  img.rgba[2] = 1e30f;  // HDR, stored as it is
  img.rgba[8] = -3.0f;
  write_image(img, path("o.exr"));
  write_image(img, path("O.EXR"));  // extensions are case-insensitive
  for (const char* name : {"o.exr", "O.EXR"}) {
    ImageD back = read_image(path(name));
    ASSERT_EQ(back.width, 9);
    ASSERT_EQ(back.height, 5);
    for (std::size_t k = 0; k < img.rgba.size(); ++k) EXPECT_EQ(back.rgba[k], double(img.rgba[k])) << k;
  }
  EXPECT_EQ(listing(), (std::vector<std::string>{"O.EXR", "o.exr"}));
  auto in = OIIO::ImageInput::open(path("o.exr"));
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().nchannels, 4);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::FLOAT);
}

// The bytes an 8-bit output must hold for a linear value (alpha never sRGB-encoded).
int expected_byte(float v, bool srgb) {
  if (srgb) return encode_srgb8(v);
  if (!(v > 0)) return 0;
  return v >= 1 ? 255 : int(std::lround(double(v) * 255));
}

// read_image gives byte b as exactly b / 255.0.
long byte_of(double v) {
  EXPECT_EQ(v, std::round(v * 255.0) / 255.0);  // read_image divides in double
  return std::lround(v * 255.0);
}

void expect_8bit(const Image& img, const ImageD& back, bool srgb, bool alpha) {
  ASSERT_EQ(back.width, img.width);
  ASSERT_EQ(back.height, img.height);
  for (std::size_t i = 0; i < img.pixels(); ++i) {
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(byte_of(back.rgba[i * 4 + std::size_t(c)]), expected_byte(img.rgba[i * 4 + std::size_t(c)], srgb))
          << "pixel " << i << " channel " << c;
    EXPECT_EQ(byte_of(back.rgba[i * 4 + 3]), alpha ? expected_byte(img.rgba[i * 4 + 3], false) : 255) << i;
  }
}

TEST_F(FilesTest, PngAndTiffHoldTheEncodedBytes) {
  Image img = test_image(16, 8);
  write_image(img, path("o.png"));
  expect_8bit(img, read_image(path("o.png")), true, true);
  write_image(img, path("raw.png"), Encoding::Raw);
  expect_8bit(img, read_image(path("raw.png")), false, true);
  write_image(img, path("o.tif"));
  expect_8bit(img, read_image(path("o.tif")), true, true);
  write_image(img, path("o.TIFF"), Encoding::Raw);
  expect_8bit(img, read_image(path("o.TIFF")), false, true);
  // Spot checks of encode_srgb8 itself.
  EXPECT_EQ(encode_srgb8(0.0), 0);
  EXPECT_EQ(encode_srgb8(1.0), 255);
  EXPECT_EQ(encode_srgb8(0.5), 188);  // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354 -> 187.5..
  EXPECT_EQ(encode_srgb8(0.0031308), 10);  // 12.92 * 0.0031308 * 255 = 10.31
  EXPECT_EQ(encode_srgb8(std::nan("")), 0);
  EXPECT_EQ(encode_srgb8(-1.0), 0);
  EXPECT_EQ(encode_srgb8(1e30), 255);
  EXPECT_EQ(listing(), (std::vector<std::string>{"o.TIFF", "o.png", "o.tif", "raw.png"}));
}

TEST_F(FilesTest, JpegLoads) {
  Image img(32, 16);
  for (std::size_t i = 0; i < img.pixels(); ++i)
    for (int c = 0; c < 4; ++c) img.rgba[i * 4 + std::size_t(c)] = 0.25f;  // flat: JPEG keeps it closely
  for (const char* name : {"o.jpg", "o.JPEG"}) {
    write_image(img, path(name));
    ImageD back = read_image(path(name));
    ASSERT_EQ(back.width, 32);
    ASSERT_EQ(back.height, 16);
    auto in = OIIO::ImageInput::open(path(name));
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().nchannels, 3);  // JPEG has no alpha
    for (std::size_t i = 0; i < back.pixels(); ++i) {
      EXPECT_NEAR(back.rgba[i * 4] * 255, encode_srgb8(0.25), 2.0);
      EXPECT_EQ(back.rgba[i * 4 + 3], 1.0);  // RGB gets A = 1
    }
  }
}

TEST_F(FilesTest, ReadImageReplicatesGrey) {
  OIIO::ImageSpec spec(2, 1, 1, OIIO::TypeDesc::UINT8);
  const uint8_t bytes[2] = {0, 51};
  auto out = OIIO::ImageOutput::create(path("grey.png"));
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path("grey.png"), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, bytes));
  ASSERT_TRUE(out->close());
  ImageD g = read_image(path("grey.png"));
  const double expected[8] = {0, 0, 0, 1, 0.2, 0.2, 0.2, 1};
  ASSERT_EQ(g.rgba.size(), 8u);
  for (int k = 0; k < 8; ++k) EXPECT_DOUBLE_EQ(g.rgba[std::size_t(k)], expected[k]) << k;
  EXPECT_THROW(read_image(path("none.png")), InputError);
}

TEST_F(FilesTest, FailedWritesLeaveNothing) {
  Image img = test_image(4, 4);
  try {
    write_image(img, path("o.bmp"));
    ADD_FAILURE() << "no error for .bmp";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find(path("o.bmp")), std::string::npos) << m;
    EXPECT_NE(m.find(".png"), std::string::npos) << m;
    EXPECT_NE(m.find(".exr"), std::string::npos) << m;
  }
  EXPECT_THROW(write_image(img, path("noextension")), Error);
  for (const char* name : {"missing/o.exr", "missing/o.png", "missing/o.jpg"})
    EXPECT_THROW(write_image(img, path(name)), Error) << name;
  EXPECT_TRUE(listing().empty());
}

// The same image gives the same bytes at any time: no time of writing in the files (OIIO's
// EXR and TIFF writers stamp one, at a second's resolution, unless told otherwise).
TEST_F(FilesTest, SameImageSameBytesAnotherSecond) {
  const Image img = test_image(4, 4);
  GBuffer g(3, 2);
  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  write_image(img, path("1.exr"));
  write_image(img, path("1.tif"));
  write_gbuffer(g, path("g1.exr"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  write_image(img, path("2.exr"));
  write_image(img, path("2.tif"));
  write_gbuffer(g, path("g2.exr"));
  EXPECT_EQ(bytes(path("1.exr")), bytes(path("2.exr")));
  EXPECT_EQ(bytes(path("1.tif")), bytes(path("2.tif")));
  EXPECT_EQ(bytes(path("g1.exr")), bytes(path("g2.exr")));
  EXPECT_FALSE(bytes(path("1.exr")).empty());
}

TEST(ImageConversion, DoubleAndFloat) {
  Image f(2, 1);
  f.rgba = {0.1f, 2, 3, 1, -4, 5, 6, 0};
  ImageD d = to_double(f);
  EXPECT_EQ(d.width, 2);
  EXPECT_EQ(d.rgba[0], double(0.1f));
  Image back = to_float(d);
  EXPECT_EQ(back.width, 2);
  EXPECT_EQ(back.height, 1);
  EXPECT_EQ(back.rgba, f.rgba);
}

// ---------------------------------------------------------------------------------------------
// Error figures

TEST(CompareImages, IdenticalImages) {
  ImageD a = to_double(test_image(5, 4));
  a.rgba[2] = 0.3;  // the reference is finite
  a.rgba[4] = 0.6;
  ErrorStats s = compare_images(a, a);
  EXPECT_EQ(s.pixels, 20u);
  EXPECT_EQ(s.max_abs, 0);
  EXPECT_EQ(s.max_rel, 0);
  EXPECT_EQ(s.rmse, 0);
  EXPECT_TRUE(std::isinf(s.psnr) && s.psnr > 0);
  EXPECT_EQ(s.srgb8_differ, 0u);
  EXPECT_EQ(s.srgb8_max_steps, 0);
  EXPECT_EQ(s.alpha_differ, 0u);
  EXPECT_EQ(s.nonfinite, 0u);
  nlohmann::json j = nlohmann::json::parse(s.to_json());
  EXPECT_TRUE(j["psnr"].is_null());
  EXPECT_EQ(j["psnr_infinite"], true);
  EXPECT_EQ(j["rmse"], 0.0);
  EXPECT_NE(s.to_text().find("inf"), std::string::npos);
}

TEST(CompareImages, KnownDifferences) {
  // 2x2 reference of mid-grey, surfaces everywhere.
  ImageD ref(2, 2), test(2, 2);
  for (std::size_t i = 0; i < 4; ++i)
    for (int c = 0; c < 4; ++c) ref.rgba[i * 4 + std::size_t(c)] = c == 3 ? 1.0 : 0.5;
  test = ref;
  test.rgba[1 * 4 + 0] = 0.5 + 0.02;   // pixel (1, 0), R: +0.02
  test.rgba[3 * 4 + 2] = 0.5 - 0.1;    // pixel (1, 1), B: -0.1
  test.rgba[2 * 4 + 3] = 0.0;          // pixel (0, 1): alpha flips
  test.rgba[0 * 4 + 3] = 1.2;          // pixel (0, 0): alpha differs by 0.2 only
  ErrorStats s = compare_images(ref, test, 0.25);
  EXPECT_EQ(s.width, 2);
  EXPECT_NEAR(s.max_abs, 0.1, 1e-15);
  EXPECT_EQ(s.worst_pixel, 3u);
  EXPECT_NEAR(s.max_rel, 0.1 / 0.5, 1e-15);
  double rmse = std::sqrt((0.02 * 0.02 + 0.1 * 0.1) / 12.0);
  EXPECT_NEAR(s.rmse, rmse, 1e-15);
  EXPECT_NEAR(s.psnr, 20 * std::log10(1 / rmse), 1e-12);
  // 8-bit: 0.5 -> 188; 0.52 -> 1.055 * 0.52^(1/2.4) - 0.055 = 0.7484 -> 190.8 -> 191 (3 steps);
  // 0.4 -> 0.6653 -> 169.7 -> 170 (18 steps).
  EXPECT_EQ(encode_srgb8(0.5), 188);
  EXPECT_EQ(encode_srgb8(0.52), 191);
  EXPECT_EQ(encode_srgb8(0.4), 170);
  EXPECT_EQ(s.srgb8_differ, 2u);
  EXPECT_EQ(s.srgb8_max_steps, 18);
  EXPECT_EQ(s.srgb8_steps_hist[0], 0u);
  EXPECT_EQ(s.srgb8_steps_hist[1], 0u);
  EXPECT_EQ(s.srgb8_steps_hist[2], 1u);
  EXPECT_EQ(s.srgb8_steps_hist[3], 1u);
  EXPECT_EQ(s.alpha_differ, 1u);
  EXPECT_EQ(s.nonfinite, 0u);
  EXPECT_NE(s.to_text().find("at pixel (1, 1)"), std::string::npos) << s.to_text();

  // The relative error ignores channels at or below the floor.
  ImageD dark = ref, dark_test = ref;
  dark.rgba[0] = 1e-4;
  dark_test.rgba[0] = 2e-4;
  ErrorStats d = compare_images(dark, dark_test, 1e-3);
  EXPECT_EQ(d.max_rel, 0);
  EXPECT_NEAR(d.max_abs, 1e-4, 1e-18);
  EXPECT_EQ(d.srgb8_differ, 1u);  // 1e-4 -> 0.33 -> 0; 2e-4 -> 0.66 -> 1
  EXPECT_EQ(d.srgb8_steps_hist[0], 1u);

  nlohmann::json j = nlohmann::json::parse(s.to_json());
  EXPECT_EQ(j["srgb8_differ"], 2);
  EXPECT_EQ(j["alpha_differ"], 1);
  EXPECT_EQ(j["worst_pixel"], 3);
  EXPECT_EQ(j["srgb8_steps_hist"], (nlohmann::json{0, 0, 1, 1}));
  EXPECT_NEAR(j["psnr"].get<double>(), s.psnr, 1e-9);
}

TEST(CompareImages, NonFiniteTestValues) {
  ImageD ref(3, 1), test(3, 1);
  test.rgba[0] = std::nan("");
  test.rgba[5] = std::numeric_limits<double>::infinity();
  ErrorStats s = compare_images(ref, test);
  EXPECT_EQ(s.nonfinite, 2u);
  EXPECT_TRUE(std::isinf(s.max_abs));
  EXPECT_EQ(s.worst_pixel, 0u);
  EXPECT_TRUE(std::isinf(s.rmse));
  EXPECT_FALSE(std::isinf(s.psnr) && s.psnr > 0);
  EXPECT_EQ(s.srgb8_differ, 1u);  // NaN encodes as 0 like the reference; inf as 255
  nlohmann::json j = nlohmann::json::parse(s.to_json());
  EXPECT_EQ(j["psnr_infinite"], false);
  EXPECT_EQ(j["nonfinite"], 2);
}

TEST(CompareImages, SizesMustMatch) {
  EXPECT_THROW(compare_images(ImageD(2, 2), ImageD(2, 3)), Error);
}

// ---------------------------------------------------------------------------------------------
// Hostile files: what the fuzzers found (docs/ROBUSTNESS.md). Each gets one InputError naming
// the file, and none makes the reader allocate what a lying header claims.

namespace {

std::string file_bytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void put_bytes(const std::string& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// Overwrites the little-endian int32 `index` of an EXR attribute's value.
void patch_attribute(std::string& exr, const std::string& name_and_type, int index, int32_t value) {
  const std::size_t at = exr.find(name_and_type);
  ASSERT_NE(at, std::string::npos) << name_and_type;
  const std::size_t v = at + name_and_type.size() + 4 + 4 * std::size_t(index);
  for (int b = 0; b < 4; ++b) exr[v + std::size_t(b)] = char((uint32_t(value) >> (8 * b)) & 0xff);
}

template <class F>
void expect_input_error_key(F f, const std::string& key, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

}  // namespace

TEST_F(FilesTest, ExrAttributeLargerThanTheFileIsRefused) {
  // fuzz_gbuffer: OpenEXR 3.1 allocated an opaque attribute's claimed size (1.8 GB) before
  // reading it; 63 bytes of file.
  std::string bytes("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
  bytes += std::string("capD\0string\0", 12) + std::string("\xff\xff\xff\x70", 4) + "2026";
  put_bytes(path("g.exr"), bytes);
  expect_input_error_key([&] { read_gbuffer(path("g.exr")); }, "capD", {path("g.exr"), "claims 1895825407 bytes"});
  Texture t;
  expect_input_error_key([&] { load_texture(t, path("g.exr")); }, "capD", {"malformed EXR header"});
  expect_input_error_key([&] { read_image(path("g.exr")); }, "capD", {"malformed EXR header"});
}

TEST_F(FilesTest, ExrHeaderClaimingAHugeFrameIsRefused) {
  GBuffer g(4, 3);
  write_gbuffer(g, path("ok.exr"));
  const std::string ok = file_bytes(path("ok.exr"));
  // fuzz_gbuffer: a data window 2.6 million pixels wide made OpenEXR allocate 1.8 GB of line
  // buffers while opening the file.
  std::string wide = ok;
  patch_attribute(wide, std::string("dataWindow\0box2i\0", 17), 2, 0x280000);
  put_bytes(path("wide.exr"), wide);
  expect_input_error_key([&] { read_gbuffer(path("wide.exr")); }, "dataWindow", {"2621441x3", "65536"});
  std::string overflow = ok;  // xmax - xmin + 1 overflows an int
  patch_attribute(overflow, std::string("dataWindow\0box2i\0", 17), 0, std::numeric_limits<int32_t>::min());
  patch_attribute(overflow, std::string("dataWindow\0box2i\0", 17), 2, std::numeric_limits<int32_t>::max());
  put_bytes(path("overflow.exr"), overflow);
  expect_input_error_key([&] { read_gbuffer(path("overflow.exr")); }, "dataWindow", {"4294967296x3"});
  // A frame within the limits whose pixels are not in the file: the first missing band fails
  // (before, the whole 4 x 65536 frame's planes were allocated first).
  std::string tall = ok;
  patch_attribute(tall, std::string("dataWindow\0box2i\0", 17), 3, 65535);
  put_bytes(path("tall.exr"), tall);
  expect_input_error([&] { read_gbuffer(path("tall.exr")); }, {path("tall.exr")});
}

TEST_F(FilesTest, GBufferMustBeAnExr) {
  Image img = test_image(4, 3);
  write_image(img, path("g.png"));
  expect_input_error([&] { read_gbuffer(path("g.png")); }, {path("g.png"), "not an OpenEXR file"});
  put_bytes(path("g.exr"), "\x76\x2f\x31");  // the magic number cut short: 8 bytes needed anyway
  expect_input_error([&] { read_gbuffer(path("g.exr")); }, {path("g.exr")});
}

TEST_F(FilesTest, TruncatedPngTextureIsRefusedBeforeLibpng) {
  // fuzz_texture: a PNG that ends inside IDAT leaked in OpenImageIO 2.4's libpng read callback
  // (a std::string skipped by libpng's longjmp); now refused before OpenImageIO opens it.
  Image img = test_image(16, 8);
  write_image(img, path("t.png"));
  const std::string whole = file_bytes(path("t.png"));
  Texture t;
  load_texture(t, path("t.png"));
  EXPECT_EQ(t.width, 16);
  put_bytes(path("cut.png"), whole.substr(0, whole.size() - 20));
  expect_input_error_key([&] { load_texture(t, path("cut.png")); }, "IDAT", {path("cut.png"), "truncated PNG"});
  put_bytes(path("noend.png"), whole.substr(0, whole.size() - 12));  // IEND dropped
  expect_input_error_key([&] { load_texture(t, path("noend.png")); }, "IEND", {"without an IEND chunk"});
}

TEST_F(FilesTest, LargeFilesReadInSeveralBandsAsInOne) {
  // 11 float channels of 1024 x 400 pixels: 18 MB, more than one 16 MiB band.
  const int w = 1024, h = 400;
  GBuffer g(w, h);
  g.add_uv1();
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    g.px[i] = float(i);
    g.py[i] = float(i % 977);
    g.pz[i] = -float(i / 3);
    g.nz[i] = i % 7 == 0 ? 0.0f : 1.0f;
    g.u0[i] = float(i % 1024) / 1024;
    g.v0[i] = float(i / 1024) / 400;
    g.u1[i] = 2.0f;
    g.v1[i] = float(i % 5);
    g.material[i] = g.nz[i] == 0.0f ? 0 : int32_t(i % 9);
  }
  write_gbuffer(g, path("g.exr"));
  Channels c;
  for (auto [name, plane] : {std::pair<const char*, std::vector<float>*>{"P.X", &g.px}, {"P.Y", &g.py},
                             {"P.Z", &g.pz}, {"N.X", &g.nx}, {"N.Y", &g.ny}, {"N.Z", &g.nz}, {"uv0.U", &g.u0},
                             {"uv0.V", &g.v0}, {"uv1.U", &g.u1}, {"uv1.V", &g.v1}})
    c.add(name, *plane);
  std::vector<float> mat(g.pixels());
  for (std::size_t i = 0; i < mat.size(); ++i) mat[i] = float(g.material[i]);
  c.add("mat", mat);
  write_exr(path("tiled.exr"), w, h, c.names, c.planes, OIIO::TypeDesc::FLOAT, true);
  for (const char* name : {"g.exr", "tiled.exr"}) {
    GBuffer r = read_gbuffer(path(name));
    ASSERT_EQ(r.width, w);
    ASSERT_EQ(r.height, h);
    EXPECT_EQ(r.px, g.px) << name;
    EXPECT_EQ(r.py, g.py) << name;
    EXPECT_EQ(r.pz, g.pz) << name;
    EXPECT_EQ(r.nz, g.nz) << name;
    EXPECT_EQ(r.u0, g.u0) << name;
    EXPECT_EQ(r.v0, g.v0) << name;
    EXPECT_EQ(r.u1, g.u1) << name;
    EXPECT_EQ(r.v1, g.v1) << name;
    EXPECT_EQ(r.material, g.material) << name;
  }
  // A texture of 1024 x 600 RGBA doubles: 19 MB of texels, two bands.
  Image img = test_image(1024, 600);
  write_image(img, path("t.png"), Encoding::Raw);
  Texture t;
  t.color_space = ColorSpace::Raw;
  load_texture(t, path("t.png"));
  ASSERT_EQ(t.width, 1024);
  ASSERT_EQ(t.height, 600);
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // as load_texture() reads
  auto in = OIIO::ImageInput::open(path("t.png"), &config);
  ASSERT_TRUE(in);
  std::vector<uint8_t> raw(std::size_t(1024) * 600 * std::size_t(in->spec().nchannels));
  ASSERT_TRUE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::UINT8, raw.data()));
  const std::size_t nc = std::size_t(in->spec().nchannels);
  for (std::size_t p = 0; p < t.texels.size() / 4; p += 997)
    for (std::size_t k = 0; k < std::min<std::size_t>(nc, 4); ++k)
      ASSERT_EQ(t.texels[p * 4 + k], double(raw[p * nc + k]) / 255.0) << p;
}
