// The per-frame API: one Renderer over many frames whose lights, eye and colours change, checked
// against the double reference each frame (common.hpp's bound); no rebuild and no new buffer
// unless the change needs one; rebuilds when the variant changes; the asynchronous path, its
// counters and its errors; the queue it refuses.
#include <CL/opencl.hpp>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <thread>

#include "common.hpp"

namespace clshade::test {
namespace {

std::string options(const Scene& s, Variant v = Variant::Specialised) {
  return kernel_config(s, context(), v).build_options();
}

// New values for the planes of `g`, written into its existing memory (as a frame loop that
// keeps one G-buffer does): the renderer's buffers over that memory must see them.
void refill(Random& r, GBuffer& g, int n_materials) {
  const GBuffer fresh = random_gbuffer(r, g.width, g.height, n_materials);
  auto copy = [](const auto& from, auto& to) { std::copy(from.begin(), from.end(), to.begin()); };
  copy(fresh.px, g.px), copy(fresh.py, g.py), copy(fresh.pz, g.pz);
  copy(fresh.nx, g.nx), copy(fresh.ny, g.ny), copy(fresh.nz, g.nz);
  copy(fresh.u0, g.u0), copy(fresh.v0, g.v0), copy(fresh.u1, g.u1), copy(fresh.v1, g.v1);
  copy(fresh.material, g.material);
}

void move_light(Random& r, Light& l) {
  for (double& c : l.position) c += r.uniform(-0.7, 0.7);
  l.intensity = r.vec(0, 1.2);
  if (l.type != LightType::Point) l.direction = r.unit();
}

// The next frame's state: every light moved and re-coloured, the eye moved, new ambient,
// background and material colours, and the light count brought towards `lights` by cloning
// lights already there or removing lights whose removal leaves the variant as it is.
void next_frame(Random& r, Scene& s, size_t lights) {
  for (Light& l : s.lights) move_light(r, l);
  for (double& c : s.eye) c += r.uniform(-0.5, 0.5);
  s.ambient = r.vec(0, 0.3);
  s.background = r.vec(0, 1);
  for (Material& m : s.materials) {
    m.ka = r.vec(0, 1);
    m.kd = r.vec(0, 1);
    m.ks = r.vec(0.01, 1);  // stays non-zero: a zero ks would drop the material's specular model
    m.f0 = r.vec(0.02, 0.9);
    m.mix = r.uniform(0, 1);
  }
  const std::string before = options(s);
  while (s.lights.size() > lights) {
    std::vector<size_t> removable;
    for (size_t i = 0; i < s.lights.size(); ++i) {
      Scene t = s;
      t.lights.erase(t.lights.begin() + std::ptrdiff_t(i));
      if (options(t) == before) removable.push_back(i);
    }
    if (removable.empty()) break;
    s.lights.erase(s.lights.begin() + std::ptrdiff_t(removable[size_t(r.integer(0, int(removable.size()) - 1))]));
  }
  while (s.lights.size() < lights) {
    Light l = s.lights[size_t(r.integer(0, int(s.lights.size()) - 1))];
    move_light(r, l);
    s.lights.push_back(l);
  }
}

// A G-buffer on the device, as a caller that rasterises there holds it.
struct DeviceCopy {
  DeviceGBuffer d;
  explicit DeviceCopy(const GBuffer& g) {
    d = upload_gbuffer(g);
  }
};

size_t background_count(const GBuffer& g) {
  size_t n = 0;
  for (size_t i = 0; i < g.pixels(); ++i) n += is_background(g, i);
  return n;
}

// Six frames of a random scene: lights moved, re-coloured, their count going up and down, the
// eye moved, material colours changed, new G-buffer values in the same memory. Each frame
// agrees with the reference; nothing is rebuilt and no buffer made after the first frame (16
// lights of a type fit the first buffers), and the textures, unchanged, are not sent again.
TEST(FrameLoop, MovingLightsEyeAndColoursAgreeWithoutRebuildOrNewBuffers) {
  Random r("FrameLoop");
  Scene s = random_scene(r, 6, 4, 3);
  GBuffer g = random_gbuffer(r, 61, 29, 4);
  Image image;
  const std::string variant = options(s);
  Renderer renderer(context(), s);
  expect_agreement(renderer, s, g, image, "frame 0");
  const FrameStats first = renderer.stats();
  EXPECT_EQ(first.lifetime.rebuilds, 0u);
  EXPECT_EQ(first.lifetime.texture_uploads, 1u);
  EXPECT_EQ(first.lifetime.frames, 1u);

  const size_t counts[] = {9, 3, 1, 7, 12, 4};
  for (size_t f = 0; f < std::size(counts); ++f) {
    next_frame(r, s, counts[f]);
    ASSERT_EQ(options(s), variant) << "the test's own changes must keep the variant";
    refill(r, g, 4);
    renderer.update(s);
    const std::string what = "frame " + std::to_string(f + 1) + " (" + std::to_string(s.lights.size()) + " lights)";
    EXPECT_FALSE(renderer.stats().lifetime.rebuilt) << what;
    expect_agreement(renderer, s, g, image, what);
    const FrameStats& st = renderer.stats();
    EXPECT_EQ(st.lifetime.rebuilds, 0u) << what;
    EXPECT_EQ(st.lifetime.buffers_created, first.lifetime.buffers_created) << what;
    EXPECT_EQ(st.lifetime.texture_uploads, 1u) << what;
    EXPECT_EQ(st.scene.lights, s.lights.size()) << what;
    EXPECT_EQ(st.kernel.build_options, variant) << what;
    EXPECT_EQ(st.lifetime.frames, f + 2) << what;
  }
}

// Far from the origin the eye and the lights are sent as float pairs (hi + lo) and their low
// parts matter: lights moving by fractions at 1e5 from the origin, frame after frame, agree.
// (GCC 12.2 once dropped the low parts of y and z in the renderer's upload.)
TEST(FrameLoop, FarFromOriginLowPartsKept) {
  Random r("FrameFar");
  const double o = 1e5;
  Scene s;
  Material m;
  m.kd = {0.6, 0.5, 0.4};
  m.ks = {0.5, 0.6, 0.7};
  m.shininess = 24.5;
  m.specular = SpecularModel::BlinnPhong;
  s.materials = {m};
  s.ambient = {0.05, 0.05, 0.05};
  s.eye = {o + 0.37, o + 1.29, o + 6.13};
  for (int i = 0; i < 3; ++i) {
    Light l;
    l.position = {o + r.uniform(-3, 3), o + r.uniform(-3, 3), o + r.uniform(1, 4)};
    l.attenuation = {1, 0.1, 0.02};
    s.lights.push_back(l);
  }
  GBuffer g = random_gbuffer(r, 33, 9, 1);
  for (size_t i = 0; i < g.pixels(); ++i) {
    g.px[i] = float(o + double(g.px[i]));
    g.py[i] = float(o + double(g.py[i]));
    g.pz[i] = float(o + double(g.pz[i]));
  }
  Image image;
  Renderer renderer(context(), s);
  for (int f = 0; f < 4; ++f) {
    if (f) {
      for (Light& l : s.lights)
        for (double& c : l.position) c += r.uniform(-0.3, 0.3);
      for (double& c : s.eye) c += r.uniform(-0.3, 0.3);
      if (f % 2) {
        renderer.update(s);
      } else {
        renderer.set_eye(s.eye);
        renderer.set_lights(s.lights);
      }
    }
    expect_agreement(renderer, s, g, image, "1e5 from the origin, frame " + std::to_string(f));
  }
}

// Lights added one at a time, 1 to 100 point lights: the light buffer grows geometrically
// (a handful of new buffers, not one per light), with no rebuild, and the frames still agree.
TEST(FrameLoop, LightBuffersGrowGeometrically) {
  Random r("FrameGrowth");
  Scene s = random_scene(r, 0, 2, 1);
  Light l;
  l.attenuation = {1, 0.05, 0.01};
  l.position = {1, 2, 3};
  s.lights = {l};
  const GBuffer g = random_gbuffer(r, 37, 23, 2);
  Image image;
  Renderer renderer(context(), s);
  expect_agreement(renderer, s, g, image, "1 light");
  const size_t before = renderer.stats().lifetime.buffers_created;
  for (int n = 2; n <= 100; ++n) {
    l.position = r.vec(-4, 4);
    l.intensity = r.vec(0, 0.05);
    s.lights.push_back(l);
    if (n % 2)
      renderer.update(s);
    else
      renderer.set_lights(s.lights);
    EXPECT_FALSE(renderer.stats().lifetime.rebuilt) << n << " lights";
    if (n == 17 || n == 33 || n == 65 || n == 100)
      expect_agreement(renderer, s, g, image, std::to_string(n) + " lights");
  }
  const size_t grown = renderer.stats().lifetime.buffers_created - before;
  std::printf("[ growth   ] 1 to 100 point lights: %zu new buffers\n", grown);
  EXPECT_GE(grown, 1u);
  EXPECT_LE(grown, 7u);  // log2(100): doubling
  EXPECT_EQ(renderer.stats().lifetime.rebuilds, 0u);
}

// A change that alters the variant rebuilds, and FrameStats says so; frame-state changes after
// it do not. The general variant never rebuilds.
TEST(FrameLoop, VariantChangesRebuild) {
  Random r("FrameRebuild");
  Scene s = random_scene(r, 4, 3, 2);
  for (Material& m : s.materials) {
    m.specular = r.chance(0.5) ? SpecularModel::Phong : SpecularModel::BlinnPhong;
    m.ks = r.vec(0.1, 1);
    m.lit = true;
    m.shininess = 10.5;  // not an integer: the run-time power
  }
  for (Light& l : s.lights)
    if (l.type == LightType::Spot) l.type = LightType::Point;
  const GBuffer g = random_gbuffer(r, 41, 19, 3);
  Image image, general_image;
  Renderer renderer(context(), s);
  Renderer general(context(), s, Variant::General);
  EXPECT_EQ(general.variant(), Variant::General);
  const std::string base = renderer.stats().kernel.build_options;
  EXPECT_NE(base.find("-DHAS_COOK_TORRANCE=0"), std::string::npos) << base;

  struct Step {
    std::string what;
    bool rebuilds;
    std::function<void(Scene&)> change;
  };
  const std::vector<Step> steps = {
      {"Cook-Torrance appears", true, [](Scene& t) { t.materials[0].specular = SpecularModel::CookTorrance; }},
      {"the eye moves", false, [](Scene& t) { t.eye[0] += 0.3; }},
      {"an integer shininess (a constant loop)", true, [](Scene& t) { t.materials[1].shininess = 17; }},
      {"another integer shininess", true, [](Scene& t) { t.materials[1].shininess = 18; }},
      {"colours change", false, [](Scene& t) { t.materials[2].kd = {0.2, 0.9, 0.1}; }},
      {"a spot light appears", true,
       [](Scene& t) {
         Light spot;
         spot.type = LightType::Spot;
         spot.position = {0, 0, 4};
         spot.direction = {0, 0, -1};
         spot.cutoff_deg = 30;
         spot.exponent = 4;
         t.lights.push_back(spot);
       }},
      {"the spot moves", false, [](Scene& t) { t.lights.back().position = {0.5, 0, 4}; }},
  };
  size_t rebuilds = 0;
  for (const Step& step : steps) {
    const std::string old_options = options(s);
    step.change(s);
    renderer.update(s);
    EXPECT_EQ(renderer.stats().lifetime.rebuilt, step.rebuilds) << step.what;
    EXPECT_EQ(options(s) != old_options, step.rebuilds) << step.what << ": the test's expectation";
    rebuilds += step.rebuilds;
    EXPECT_EQ(renderer.stats().lifetime.rebuilds, rebuilds) << step.what;
    EXPECT_EQ(renderer.stats().kernel.build_options, options(s)) << step.what;
    expect_agreement(renderer, s, g, image, step.what);

    general.update(s);
    EXPECT_FALSE(general.stats().lifetime.rebuilt) << step.what;
    expect_agreement(general, s, g, general_image, step.what + " (general variant)");
  }
  EXPECT_NE(renderer.stats().kernel.build_options.find("-DHAS_COOK_TORRANCE=1"), std::string::npos);
  EXPECT_EQ(general.stats().lifetime.rebuilds, 0u);

  // set_lights() rebuilds as update() would: the spot goes.
  s.lights.pop_back();
  renderer.set_lights(s.lights);
  EXPECT_TRUE(renderer.stats().lifetime.rebuilt);
  EXPECT_EQ(renderer.stats().kernel.build_options, options(s));
  expect_agreement(renderer, s, g, image, "the spot gone (set_lights)");
}

// Textures are compared by value: the same textures again are not uploaded; a changed texel is.
TEST(FrameLoop, TexturesUploadedOnlyWhenTheyChange) {
  Random r("FrameTextures");
  Scene s = random_scene(r, 3, 3, 2);
  for (Material& m : s.materials) {
    m.texture0 = 0;
    m.texture1 = 1;
    m.lit = true;
  }
  const GBuffer g = random_gbuffer(r, 29, 17, 3);
  Image image;
  Renderer renderer(context(), s);
  Scene copy = s;  // other memory, same values
  copy.textures[0].path = "elsewhere.png";  // not uploaded, not compared
  renderer.update(copy);
  EXPECT_EQ(renderer.stats().lifetime.texture_uploads, 1u);
  for (double& v : s.textures[1].texels) v = 1 - v;
  renderer.update(s);
  EXPECT_EQ(renderer.stats().lifetime.texture_uploads, 2u);
  EXPECT_FALSE(renderer.stats().lifetime.rebuilt);
  expect_agreement(renderer, s, g, image, "new texels");
  s.textures[0].flip_y = !s.textures[0].flip_y;  // a flag of the texture info, not of the variant
  renderer.update(s);
  EXPECT_EQ(renderer.stats().lifetime.texture_uploads, 3u);
  expect_agreement(renderer, s, g, image, "flipped");
}

// An explicit config pins lanes and variant: frame-state changes keep it, a variant change
// rebuilds with the same lanes.
TEST(FrameLoop, ExplicitConfigKeepsLanes) {
  Random r("FrameExplicit");
  Scene s = random_scene(r, 4, 2, 1);
  for (Material& m : s.materials) {
    m.specular = SpecularModel::Phong;
    m.ks = {0.5, 0.5, 0.5};
    m.lit = true;
  }
  const GBuffer g = random_gbuffer(r, 33, 13, 2);
  KernelConfig config = kernel_config(s, context());
  config.lanes = config.lanes == 4 ? 8 : 4;
  Image image;
  Renderer renderer(context(), s, config);
  next_frame(r, s, 6);
  renderer.update(s);
  EXPECT_FALSE(renderer.stats().lifetime.rebuilt);
  EXPECT_EQ(renderer.config().lanes, config.lanes);
  expect_agreement(renderer, s, g, image, "explicit config, frame state changed");
  s.materials[0].specular = SpecularModel::CookTorrance;
  renderer.update(s);
  EXPECT_TRUE(renderer.stats().lifetime.rebuilt);
  EXPECT_EQ(renderer.config().lanes, config.lanes);
  EXPECT_EQ(renderer.stats().kernel.lanes, config.lanes);
  expect_agreement(renderer, s, g, image, "explicit config, Cook-Torrance");
}

// The packets a work-item takes (kernels/entry.cl) are a schedule choice: 1, 5 and 32 give the
// same image, bit for bit, and the same background count, on a frame of 103 x 37 pixels whose
// 239 packets of 16 (477 of 8, 953 of 4) are a multiple of neither 5 nor 32. The image is
// poisoned with NaN first, so a packet the kernel skipped differs. 0 and kMaxPacketsPerItem + 1
// are refused.
TEST(FrameLoop, PacketsPerItemGiveTheSameImage) {
  Random r("FramePacketsPerItem");
  const Scene s = random_scene(r, 6, 4, 2);
  const GBuffer g = random_gbuffer(r, 103, 37, 4);
  ASSERT_GT(background_count(g), 0u);
  std::vector<float> first;
  for (int per_item : {1, 5, 32}) {
    KernelConfig config = kernel_config(s, context());
    config.packets_per_item = per_item;
    Renderer renderer(context(), s, config);
    Image image(g.width, g.height);
    std::fill(image.rgba.begin(), image.rgba.end(), std::numeric_limits<float>::quiet_NaN());
    renderer.shade(g, image);
    EXPECT_EQ(renderer.stats().frame.background_pixels, background_count(g)) << per_item << " packets per item";
    if (first.empty()) {
      first = image.rgba;
      expect_within_bound(s, g, image, "1 packet per item");
    } else {
      EXPECT_EQ(std::memcmp(first.data(), image.rgba.data(), first.size() * sizeof(float)), 0)
          << per_item << " packets per item";
    }
  }
  for (int bad : {0, kMaxPacketsPerItem + 1}) {
    KernelConfig config = kernel_config(s, context());
    config.packets_per_item = bad;
    EXPECT_THROW(Renderer(context(), s, config), Error) << bad;
  }
}

// set_eye() and set_lights() give what update() gives, bit for bit, and validate.
TEST(FrameLoop, SettersMatchUpdate) {
  Random r("FrameSetters");
  const Scene first = random_scene(r, 5, 3, 2);
  const GBuffer g = random_gbuffer(r, 31, 11, 3);
  Renderer a(context(), first), b(context(), first);
  Scene s = first;
  next_frame(r, s, 5);  // the same count: the lights only move
  // b gets the new eye and lights only: a gets the first frame's colours with them.
  Scene t = s;
  t.materials = first.materials;
  t.ambient = first.ambient;
  t.background = first.background;
  a.update(t);
  b.set_eye(s.eye);
  b.set_lights(s.lights);
  EXPECT_FALSE(b.stats().lifetime.rebuilt);
  const Image ia = a.shade(g), ib = b.shade(g);
  for (size_t i = 0; i < ia.rgba.size(); ++i) ASSERT_EQ(ia.rgba[i], ib.rgba[i]) << "value " << i;
  EXPECT_THROW(b.set_eye({0, NAN, 0}), InputError);
  std::vector<Light> bad = s.lights;
  bad[0].intensity[1] = INFINITY;
  EXPECT_THROW(b.set_lights(bad), InputError);
  const Image again = b.shade(g);
  for (size_t i = 0; i < ia.rgba.size(); ++i) ASSERT_EQ(again.rgba[i], ib.rgba[i]) << "value " << i;
}

// An invalid scene is refused and changes nothing.
TEST(FrameLoop, InvalidUpdateChangesNothing) {
  Random r("FrameInvalid");
  const Scene s = random_scene(r, 3, 2, 1);
  const GBuffer g = random_gbuffer(r, 23, 9, 2);
  Renderer renderer(context(), s);
  const Image before = renderer.shade(g);
  Scene bad = s;
  bad.lights[0].intensity = {0, 0, NAN};  // checked for every light type
  bad.eye = {9, 9, 9};
  EXPECT_THROW(renderer.update(bad), InputError);
  const Image after = renderer.shade(g);
  for (size_t i = 0; i < before.rgba.size(); ++i) ASSERT_EQ(before.rgba[i], after.rgba[i]) << "value " << i;
}

// The wrappers over host memory are kept while the G-buffer and image stay where they are; a
// G-buffer elsewhere gets new ones (11 planes), the image's is kept.
TEST(FrameLoop, HostWrappersKeyedByAddress) {
  if (!context().is_cpu()) GTEST_SKIP() << "host memory is used in place on a CPU device only";
  Random r("FrameWrappers");
  const Scene s = random_scene(r, 2, 2, 1);
  const GBuffer g = random_gbuffer(r, 19, 7, 2), h = random_gbuffer(r, 19, 7, 2);
  Renderer renderer(context(), s);
  Image image;
  renderer.shade(g, image);
  const size_t made = renderer.stats().lifetime.buffers_created;
  renderer.shade(g, image);
  EXPECT_EQ(renderer.stats().lifetime.buffers_created, made);
  renderer.shade(h, image);
  EXPECT_EQ(renderer.stats().lifetime.buffers_created, made + 11);
}

// Device buffers made once per size when host memory is copied (other devices, or
// CLSHADE_HOST_BUFFERS=copy): same images as in place, bit for bit; a larger G-buffer makes new
// ones, a smaller one does not.
TEST(FrameLoop, CopiedHostBuffersReused) {
  Random r("FrameCopy");
  Scene s = random_scene(r, 4, 3, 2);
  GBuffer g = random_gbuffer(r, 27, 15, 3);
  ::setenv("CLSHADE_HOST_BUFFERS", "copy", 1);
  Renderer copied(context(), s);
  ::unsetenv("CLSHADE_HOST_BUFFERS");
  Renderer in_place(context(), s);
  Image a, b;
  size_t made = 0;
  for (int f = 0; f < 4; ++f) {
    if (f) {
      next_frame(r, s, 4);
      refill(r, g, 3);
      copied.update(s);
      in_place.update(s);
    }
    copied.shade(g, a);
    in_place.shade(g, b);
    for (size_t i = 0; i < a.rgba.size(); ++i) ASSERT_EQ(a.rgba[i], b.rgba[i]) << "frame " << f << " value " << i;
    if (f == 0) made = copied.stats().lifetime.buffers_created;
    EXPECT_EQ(copied.stats().lifetime.buffers_created, made) << "frame " << f;
  }
  const GBuffer small = random_gbuffer(r, 10, 10, 3);
  copied.shade(small);
  EXPECT_EQ(copied.stats().lifetime.buffers_created, made);
  // A larger frame: 11 planes and the image, and where lights are culled by range the tiles'
  // boxes, counts and lists, which grow with the tile count (6 tiles here, 2 before).
  const GBuffer large = random_gbuffer(r, 40, 20, 3);
  copied.shade(large, a);
  const size_t grown = 12 + (copied.stats().frame.cull.culled ? 3 : 0);
  EXPECT_EQ(copied.stats().lifetime.buffers_created, made + grown);
  copied.shade(large, a);
  EXPECT_EQ(copied.stats().lifetime.buffers_created, made + grown);
}

// Frames enqueued back to back, each after an update(), overlap on the queue; each shades with
// the scene it was enqueued with, and gives the same image as shade() of that scene, bit for
// bit. A frame waits for the events it is given.
TEST(FrameAsync, SameAsShade) {
  Random r("FrameAsync");
  Scene s = random_scene(r, 5, 3, 2);
  const GBuffer g = random_gbuffer(r, 45, 17, 3);
  const DeviceCopy dev(g);
  Renderer renderer(context(), s);
  std::vector<Scene> scenes;
  std::vector<cl::Buffer> outs;
  std::vector<cl::Event> events;
  for (size_t k = 0; k < 3; ++k) {
    if (k) next_frame(r, s, 3 + 2 * k);
    scenes.push_back(s);
    renderer.update(s);
    outs.push_back(poisoned_output(g.pixels()));
    events.push_back(renderer.enqueue(dev.d, outs.back()));
  }
  EXPECT_EQ(renderer.outstanding(), 3u);
  // Each frame collected has its own statistics, in launch order.
  const std::vector<FrameResult> done = renderer.collect();
  EXPECT_EQ(renderer.outstanding(), 0u);
  ASSERT_EQ(done.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(done[k].number, k + 1);
    EXPECT_EQ(done[k].background_pixels, background_count(g)) << "frame " << k;
    EXPECT_EQ(done[k].pixels, g.pixels()) << "frame " << k;
    EXPECT_EQ(done[k].slices, 1u) << "frame " << k;
  }
  const FrameStats& st = renderer.stats();
  EXPECT_EQ(st.frame.number, 3u);
  EXPECT_EQ(st.lifetime.frames, 3u);
  EXPECT_TRUE(renderer.collect().empty());
  for (size_t k = 0; k < 3; ++k) {
    cl_int status = 0;
    ASSERT_EQ(events[k].getInfo(CL_EVENT_COMMAND_EXECUTION_STATUS, &status), CL_SUCCESS);
    EXPECT_EQ(status, CL_COMPLETE);
    renderer.update(scenes[k]);
    const Image expect = renderer.shade(g);
    const std::vector<float> got = read_back(outs[k], g.pixels());
    for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expect.rgba[i]) << "frame " << k << " value " << i;
  }

  // The wait list: the frame does not run before the user event completes.
  cl_int err = CL_SUCCESS;
  cl::UserEvent gate(context().context(), &err);
  ASSERT_EQ(err, CL_SUCCESS);
  const cl::Buffer out = poisoned_output(g.pixels());
  const cl::Event e = renderer.enqueue(dev.d, out, {gate});
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  cl_int status = 0;
  ASSERT_EQ(e.getInfo(CL_EVENT_COMMAND_EXECUTION_STATUS, &status), CL_SUCCESS);
  EXPECT_NE(status, CL_COMPLETE);
  ASSERT_EQ(gate.setStatus(CL_COMPLETE), CL_SUCCESS);
  renderer.collect();
  const Image expect = renderer.shade(g);
  const std::vector<float> got = read_back(out, g.pixels());
  for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expect.rgba[i]) << "gated frame, value " << i;

  // A renderer destroyed with frames outstanding waits for them.
  {
    Renderer brief(context(), s);
    brief.enqueue(dev.d, out);
    brief.enqueue(dev.d, out);
  }
  EXPECT_EQ(context().queue().finish(), CL_SUCCESS);
}

// Host memory through the ring: an animation of eight frames over two G-buffers and two images
// taken in turn, two frames in flight, each image equal bit for bit to shade()'s of the same frame
// and each frame's statistics its own; after the first round no buffer is made. In every output
// format, and on the copied path (CLSHADE_HOST_BUFFERS=copy) as well as in place.
template <class Img>
void host_animation(bool copy) {
  Random r(copy ? "HostRingCopied" : "HostRing");
  Scene s = random_scene(r, 6, 3, 2);
  const GBuffer gs[2] = {random_gbuffer(r, 37, 19, 3), random_gbuffer(r, 37, 19, 3)};
  if (copy) setenv("CLSHADE_HOST_BUFFERS", "copy", 1);
  Renderer ring(context(), s), plain(context(), s);
  if (copy) unsetenv("CLSHADE_HOST_BUFFERS");
  Img images[2];
  std::vector<Scene> scenes;
  size_t made = 0;
  constexpr size_t kSlots = Renderer::kFramesInFlight;
  for (size_t k = 0; k < 2 * kSlots; ++k) {
    if (k) next_frame(r, s, 6);
    scenes.push_back(s);
    ring.update(s);
    ring.enqueue(gs[k % 2], images[k % 2]);
    if (k % 2 == 0) continue;
    // Two frames in flight, then both collected before their memory is given again.
    EXPECT_EQ(ring.outstanding(), 2u);
    const std::vector<FrameResult> done = ring.collect();
    ASSERT_EQ(done.size(), 2u) << "frame " << k;
    for (size_t j = 0; j < 2; ++j) {
      const size_t f = k - 1 + j;
      plain.update(scenes[f]);
      Img expect;
      plain.shade(gs[j], expect);
      ASSERT_EQ(images[j].rgba, expect.rgba) << "frame " << f;
      EXPECT_EQ(done[j].number, f + 1);
      EXPECT_EQ(done[j].background_pixels, background_count(gs[j])) << "frame " << f;
      // Poisoned: a frame that does not write its image shows.
      for (auto& v : images[j].rgba) v = std::numeric_limits<typename decltype(images[0].rgba)::value_type>::max();
    }
    // Each of the ring's slots makes its buffers once: steady from the second round.
    if (k == kSlots - 1) {
      made = ring.stats().lifetime.buffers_created;
    } else if (k > kSlots - 1) {
      EXPECT_EQ(ring.stats().lifetime.buffers_created, made) << "frame " << k;
    }
  }
}
TEST(FrameAsync, HostMemoryRingSameAsShade) {
  host_animation<Image>(false);
  host_animation<ImageHalf>(false);
  host_animation<Image8>(false);
  host_animation<Image>(true);
}

// More frames than the ring holds, each with its own G-buffer, two with material indices out of
// range: enqueue() never throws for them; collect() throws once, naming the first bad frame and
// the totals, and the renderer goes on; the background count is the last frame's. A bad async
// frame also stops the next synchronous shade().
TEST(FrameAsync, CountersOfOverlappingFramesAndDeviceErrors) {
  Random r("FrameAsyncErrors");
  const Scene s = random_scene(r, 3, 3, 1);
  Renderer renderer(context(), s);
  const size_t frames = Renderer::kFramesInFlight + 3;
  std::vector<GBuffer> gs;
  std::vector<size_t> bad(frames, 0);
  for (size_t k = 0; k < frames; ++k) {
    gs.push_back(random_gbuffer(r, 20 + int(k), 9, 3));
    if (k == 2 || k == 5) {
      for (size_t i = 0; i < gs.back().pixels(); ++i)
        if (!is_background(gs.back(), i) && r.chance(0.1)) {
          gs.back().material[i] = k == 2 ? 3 : -1;
          ++bad[k];
        }
      ASSERT_GT(bad[k], 0u);
    }
  }
  std::vector<DeviceCopy> devs;
  for (const GBuffer& g : gs) devs.emplace_back(g);
  const cl::Buffer out = poisoned_output(gs.back().pixels());
  const size_t before = renderer.stats().lifetime.frames;
  for (size_t k = 0; k < frames; ++k) EXPECT_NO_THROW(renderer.enqueue(devs[k].d, out)) << "frame " << k;
  EXPECT_LE(renderer.outstanding(), Renderer::kFramesInFlight);
  try {
    renderer.collect();
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.key(), "mat");
    EXPECT_NE(m.find("frame " + std::to_string(before + 3) + ": " + std::to_string(bad[2]) + " surface pixels"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("material index outside [0, 3)"), std::string::npos) << m;
    EXPECT_NE(m.find("2 frames had such pixels, " + std::to_string(bad[2] + bad[5]) + " in all"), std::string::npos)
        << m;
  }
  EXPECT_EQ(renderer.outstanding(), 0u);
  EXPECT_NO_THROW(renderer.collect());
  EXPECT_EQ(renderer.stats().frame.background_pixels, background_count(gs.back()));
  EXPECT_EQ(renderer.stats().frame.pixels, gs.back().pixels());

  // Every frame's own counts: one frame at a time.
  for (size_t k = 0; k < frames; ++k) {
    renderer.enqueue(devs[k].d, out);
    if (bad[k]) {
      EXPECT_THROW(renderer.collect(), InputError) << "frame " << k;
    } else {
      EXPECT_NO_THROW(renderer.collect()) << "frame " << k;
    }
    EXPECT_EQ(renderer.stats().frame.background_pixels, background_count(gs[k])) << "frame " << k;
  }

  // The next synchronous shade() collects first, and throws the async frame's error.
  renderer.enqueue(devs[2].d, out);
  EXPECT_THROW(renderer.shade(gs[0]), InputError);
  EXPECT_NO_THROW(renderer.shade(gs[0]));
  renderer.enqueue(devs[5].d, out);
  cl::Buffer out0 = poisoned_output(gs[0].pixels());
  EXPECT_THROW(renderer.shade(devs[0].d, out0), InputError);
  EXPECT_NO_THROW(renderer.shade(devs[0].d, out0));

  // Wrong arguments throw from enqueue() itself.
  DeviceGBuffer short_one = devs[0].d;
  short_one.height += 1;
  EXPECT_THROW(renderer.enqueue(short_one, out0), InputError);
  DeviceGBuffer missing = devs[0].d;
  missing.nz = cl::Buffer();
  EXPECT_THROW(renderer.enqueue(missing, out0), InputError);
  EXPECT_EQ(renderer.outstanding(), 0u);
}

// An out-of-order queue is refused, with the property named.
TEST(FrameQueue, OutOfOrderQueueRefused) {
  cl_int err = CL_SUCCESS;
  cl::CommandQueue q(context().context(), context().device(), CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE, &err);
  if (err != CL_SUCCESS) GTEST_SKIP() << "the device cannot make an out-of-order queue: " << cl_error_name(err);
  Context mine(context().context(), context().device(), q);
  Random r("FrameQueue");
  const Scene s = random_scene(r, 1, 1, 0);
  try {
    Renderer renderer(mine, s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CL_QUEUE_PROPERTIES"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace clshade::test
