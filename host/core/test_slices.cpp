// Frames of any size (docs/ROBUSTNESS.md, "Slicing and device limits"): with the context's limits
// lowered (ContextOptions), small frames are shaded in slices of whole rows, and give the same
// bytes as one launch, with lights, textures, culling on and off, in place and copied, host and
// device G-buffers, the asynchronous path; the counters add up over the slices. A frame too
// large for the host is refused before anything is allocated; the device's limits on lights and
// slice sizes are errors that name the limit and the value.
#include <CL/opencl.hpp>

#include <cstdlib>
#include <cstring>

#include "common.hpp"

namespace clshade::test {
namespace {

// A Context over the test context's device and queue with lowered limits: buffers made on one
// are usable on the other.
Context limited(const ContextOptions& o) { return Context(context().context(), context().device(), context().queue(), o); }

// Most point and spot lights reach only so far, so tiles keep some and drop others (culled
// frames); small textures, so that the scene's arrays fit a lowered allocation limit.
Scene culled_scene(Random& r, int n_lights) {
  Scene s = random_scene(r, n_lights, 4, 0);
  for (int k = 0; k < 2; ++k) s.textures.push_back(random_texture(r, r.integer(2, 8), r.integer(2, 8)));
  for (Material& m : s.materials) {
    m.texture0 = r.chance(0.7) ? r.integer(0, 1) : -1;
    m.texture1 = r.chance(0.5) ? r.integer(0, 1) : -1;
  }
  for (Light& l : s.lights)
    if (l.type != LightType::Directional && r.chance(0.85)) l.range = r.uniform(0.2, 3.0);
  return s;
}

size_t background_count(const GBuffer& g) {
  size_t n = 0;
  for (size_t i = 0; i < g.pixels(); ++i) n += is_background(g, i);
  return n;
}

void expect_same_bytes(const std::vector<float>& a, const std::vector<float>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0) {
      FAIL() << what << ": value " << i << " (pixel " << i / 4 << ") differs: " << a[i] << " against " << b[i];
    }
}

// The frame's counters, which must add up over the slices to the unsliced frame's.
void expect_same_counters(const FrameStats& sliced, const FrameStats& whole, const std::string& what) {
  EXPECT_EQ(sliced.frame.pixels, whole.frame.pixels) << what;
  EXPECT_EQ(sliced.frame.background_pixels, whole.frame.background_pixels) << what;
  EXPECT_EQ(sliced.frame.cull.culled, whole.frame.cull.culled) << what;
  EXPECT_EQ(sliced.frame.cull.tiles, whole.frame.cull.tiles) << what;
  EXPECT_EQ(sliced.frame.cull.surface_tiles, whole.frame.cull.surface_tiles) << what;
  EXPECT_EQ(sliced.frame.cull.tile_lights_min, whole.frame.cull.tile_lights_min) << what;
  EXPECT_EQ(sliced.frame.cull.tile_lights_max, whole.frame.cull.tile_lights_max) << what;
  EXPECT_EQ(sliced.frame.cull.tile_lights_mean, whole.frame.cull.tile_lights_mean) << what;
  EXPECT_EQ(sliced.frame.cull.culled_share, whole.frame.cull.culled_share) << what;
}

// A 100 x 70 frame in slices of 16 rows (16, 16, 16, 16, 6), by the launch's pixel limit and by
// the allocation limit (the image's 16 bytes a pixel, and the culling lists of a band of tiles),
// in place and copied, culling on and off, frame after frame: the bytes of one launch.
TEST(Slices, HostFrameSameBytesAsOneLaunch) {
  Random r("SlicesHost");
  const int W = 100, H = 70;
  Scene s = culled_scene(r, 12);
  GBuffer g = random_gbuffer(r, W, H, 4);
  Context by_pixels = limited({.max_launch_pixels = size_t(W) * 16 + 99});
  // 32 rows of image a buffer; where the frame is culled, as many bands of 16 rows as their
  // lists (7 tiles of 2 or 4 KiB) fit, if fewer.
  Context by_bytes = limited({.max_alloc_bytes = size_t(W) * 32 * 16});
  for (const bool copy : {false, true}) {
    if (copy) ::setenv("CLSHADE_HOST_BUFFERS", "copy", 1);
    Renderer whole(context(), s), sliced(by_pixels, s), sliced_bytes(by_bytes, s);
    ::unsetenv("CLSHADE_HOST_BUFFERS");
    for (const bool cull : {true, false}) {
      whole.set_culling(cull);
      sliced.set_culling(cull);
      sliced_bytes.set_culling(cull);
      const std::string what = std::string(copy ? "copied" : "in place") + (cull ? ", culled" : ", not culled");
      Image a, b, c;
      whole.shade(g, a);
      sliced.shade(g, b);
      sliced_bytes.shade(g, c);
      EXPECT_EQ(whole.stats().frame.slices, 1u) << what;
      EXPECT_EQ(whole.stats().frame.slice_rows, H) << what;
      EXPECT_EQ(sliced.stats().frame.slices, 5u) << what;
      EXPECT_EQ(sliced.stats().frame.slice_rows, 16) << what;
      EXPECT_GT(sliced_bytes.stats().frame.slices, 1u) << what;
      EXPECT_EQ(sliced_bytes.stats().frame.slice_rows % 16, 0) << what;
      if (!cull) {
        EXPECT_EQ(sliced_bytes.stats().frame.slice_rows, 32) << what;
      }
      EXPECT_EQ(whole.stats().frame.cull.culled, cull) << what;
      expect_same_bytes(b.rgba, a.rgba, what + ", sliced by pixels");
      expect_same_bytes(c.rgba, a.rgba, what + ", sliced by bytes");
      expect_same_counters(sliced.stats(), whole.stats(), what);
      expect_same_counters(sliced_bytes.stats(), whole.stats(), what);
      EXPECT_EQ(sliced.stats().frame.background_pixels, background_count(g)) << what;
      EXPECT_EQ(sliced.stats().frame.pixels, g.pixels()) << what;
      // A steady frame loop makes no buffer, sliced or not.
      const size_t made = sliced.stats().lifetime.buffers_created;
      sliced.shade(g, b);
      EXPECT_EQ(sliced.stats().lifetime.buffers_created, made) << what;
      expect_same_bytes(b.rgba, a.rgba, what + ", second frame");
    }
  }
}

// The half-gbuffer mode's half planes are sliced like the caller's float planes.
TEST(Slices, HalfGBufferSameBytesAsOneLaunch) {
  Random r("SlicesHalf");
  const Scene s = culled_scene(r, 6);
  const GBuffer g = random_gbuffer(r, 64, 50, 4);
  Context sliced_ctx = limited({.max_launch_pixels = 64 * 16});
  Renderer whole(context(), s, kernel_config(s, context(), Variant::Specialised, Precision::HalfGBuffer));
  Renderer sliced(sliced_ctx, s, kernel_config(s, sliced_ctx, Variant::Specialised, Precision::HalfGBuffer));
  Image a, b;
  whole.shade(g, a);
  sliced.shade(g, b);
  EXPECT_EQ(sliced.stats().frame.slices, 4u);
  expect_same_bytes(b.rgba, a.rgba, "half-gbuffer");
  expect_same_counters(sliced.stats(), whole.stats(), "half-gbuffer");
}

// Device G-buffers, shade() and enqueue(): slices over sub-buffers of the caller's, the same
// bytes as one launch; the asynchronous frames' counters add up likewise.
TEST(Slices, DeviceFrameSameBytesAsOneLaunch) {
  Random r("SlicesDevice");
  const int W = 128, H = 70;
  const Scene s = culled_scene(r, 10);
  const GBuffer g = random_gbuffer(r, W, H, 4);
  const DeviceGBuffer d = upload_gbuffer(g);
  Context sliced_ctx = limited({.max_launch_pixels = size_t(W) * 20});
  Renderer whole(context(), s), sliced(sliced_ctx, s);
  for (const bool cull : {true, false}) {
    whole.set_culling(cull);
    sliced.set_culling(cull);
    const std::string what = cull ? "culled" : "not culled";
    const cl::Buffer a = poisoned_output(g.pixels()), b = poisoned_output(g.pixels()), c = poisoned_output(g.pixels());
    whole.shade(d, a);
    const FrameStats expect = whole.stats();
    sliced.shade(d, b);
    EXPECT_GT(sliced.stats().frame.slices, 1u) << what;
    EXPECT_EQ(sliced.stats().frame.slice_rows % 16, 0) << what;
    const std::vector<float> want = read_back(a, g.pixels());
    expect_same_bytes(read_back(b, g.pixels()), want, what + ", shade()");
    expect_same_counters(sliced.stats(), expect, what);
    // Asynchronous: two frames in flight, each sliced.
    const cl::Buffer e = poisoned_output(g.pixels());
    sliced.enqueue(d, c);
    sliced.enqueue(d, e);
    EXPECT_EQ(sliced.outstanding(), 2u);
    EXPECT_EQ(sliced.collect().size(), 2u);
    const FrameStats& st = sliced.stats();
    expect_same_counters(st, expect, what + ", enqueue()");
    expect_same_bytes(read_back(c, g.pixels()), want, what + ", enqueue()");
    expect_same_bytes(read_back(e, g.pixels()), want, what + ", second enqueue()");
  }
}

// A frame whose G-buffer and image need more than the host's memory (lowered here) is refused
// with the bytes it needs, before anything is allocated or enqueued: the image is not resized,
// no buffer is made, no frame launched.
TEST(Slices, TooLargeForHostRefusedBeforeAllocating) {
  Random r("SlicesHost");
  const Scene s = culled_scene(r, 4);
  const GBuffer g = random_gbuffer(r, 100, 70, 4);
  const size_t need = g.pixels() * (44 + 16);
  Context small = limited({.max_host_bytes = need - 1});
  Renderer renderer(small, s);
  const size_t made = renderer.stats().lifetime.buffers_created;
  Image image;
  try {
    renderer.shade(g, image);
    FAIL() << "a frame over the host's memory was shaded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "gbuffer");
    EXPECT_NE(std::string(e.what()).find(std::to_string(need) + " bytes of host memory"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(need - 1)), std::string::npos) << e.what();
  }
  EXPECT_TRUE(image.rgba.empty());
  EXPECT_EQ(renderer.stats().lifetime.buffers_created, made);
  EXPECT_EQ(renderer.stats().lifetime.frames, 0u);
  // With enough, the same renderer shades it.
  Context enough = limited({.max_host_bytes = need});
  Renderer fits(enough, s);
  fits.shade(g, image);
  EXPECT_EQ(fits.stats().frame.pixels, g.pixels());
}

// A G-buffer larger than the host's memory is refused by resize() before it allocates (where
// the host has less than the 189 GB that 65536 x 65536 pixels take).
TEST(Slices, GBufferLargerThanHostRefused) {
  const size_t need = size_t(65536) * 65536 * 44;
  if (host_memory_bytes() == 0 || host_memory_bytes() >= need) GTEST_SKIP() << "the host holds " << need << " bytes";
  GBuffer g(3, 2);
  try {
    g.resize(65536, 65536);
    FAIL() << "resize() allocated " << need << " bytes";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(need)), std::string::npos) << e.what();
  }
  EXPECT_EQ(g.width, 3);
  EXPECT_EQ(g.px.size(), 6u);
}

// More lights than the device's largest allocation holds: an Error naming the count, the bytes
// and the limit, at construction and from update() / set_lights(), which change nothing.
TEST(Slices, LightsBeyondTheAllocationLimitRefused) {
  Random r("SlicesLights");
  Scene s = culled_scene(r, 0);
  Light l;
  l.type = LightType::Point;
  l.position = {0, 0, 3};
  l.intensity = {1, 1, 1};
  s.lights.assign(100, l);  // 100 point lights: 6400 bytes
  Context small = limited({.max_alloc_bytes = 4096});
  try {
    Renderer renderer(small, s);
    FAIL() << "100 point lights fit 4096 bytes";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("100 point lights need 6400 bytes"), std::string::npos) << m;
    EXPECT_NE(m.find("CL_DEVICE_MAX_MEM_ALLOC_SIZE) of 4096"), std::string::npos) << m;
    EXPECT_NE(m.find("at most 64 per launch"), std::string::npos) << m;
  }
  s.lights.resize(64);
  Renderer renderer(small, s);
  std::vector<Light> more(65, l);
  EXPECT_THROW(renderer.set_lights(more), Error);
  s.lights = more;
  EXPECT_THROW(renderer.update(s), Error);
  EXPECT_EQ(renderer.stats().scene.lights, 64u);
  const GBuffer g = random_gbuffer(r, 8, 8, 4);  // 1 KiB of image: one launch within 4096 bytes
  EXPECT_NO_THROW(renderer.shade(g));
}

// A scene array beyond the largest allocation (a texture's texels here): an Error naming the
// buffer, its bytes and the limit.
TEST(Slices, TexelsBeyondTheAllocationLimitRefused) {
  Random r("SlicesTexels");
  Scene s = culled_scene(r, 2);
  s.textures[0] = random_texture(r, 64, 64);  // 65536 bytes of float4 texels
  Context small = limited({.max_alloc_bytes = 16384});
  try {
    Renderer renderer(small, s);
    FAIL() << "65536 bytes of texels fit 16384";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("texels"), std::string::npos) << m;
    EXPECT_NE(m.find("CL_DEVICE_MAX_MEM_ALLOC_SIZE) of 16384"), std::string::npos) << m;
  }
}

// A frame so wide that its smallest slice (16 rows) exceeds a launch's pixels: an Error that
// names the slice's pixels and the limit.
TEST(Slices, TooWideToSliceRefused) {
  Random r("SlicesWide");
  const Scene s = culled_scene(r, 3);
  const GBuffer g = random_gbuffer(r, 100, 40, 4);
  Context small = limited({.max_launch_pixels = 1000});
  Renderer renderer(small, s);
  try {
    renderer.shade(g);
    FAIL() << "16 rows of 100 pixels fit a launch of 1000";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("16 rows has 1600 pixels (a launch takes 1000)"), std::string::npos) << m;
  }
  EXPECT_EQ(renderer.stats().lifetime.frames, 0u);
}

// The limits are the device's unless lowered, and a lowered one never raises them; the
// work-group size is within the device's and the kernel's; fp64 is reported.
TEST(Slices, LimitsCheckedAndReported) {
  const DeviceLimits& d = context().limits();
  EXPECT_GT(d.max_alloc_bytes, 0u);
  EXPECT_EQ(d.max_launch_pixels, kMaxLaunchPixels);
  EXPECT_GT(d.max_work_group_size, 0u);
  EXPECT_GE(d.base_align_bytes, 1u);
  Context raised = limited({.max_alloc_bytes = d.max_alloc_bytes * 2, .max_launch_pixels = kMaxLaunchPixels * 2});
  EXPECT_EQ(raised.limits().max_alloc_bytes, d.max_alloc_bytes);
  EXPECT_EQ(raised.limits().max_launch_pixels, kMaxLaunchPixels);
  Random r("SlicesLimits");
  const Scene s = culled_scene(r, 2);
  Renderer renderer(context(), s);
  EXPECT_GE(renderer.stats().kernel.work_group_size, 1u);
  EXPECT_LE(renderer.stats().kernel.work_group_size, d.max_work_group_size);
  EXPECT_EQ(renderer.stats().limits.fp64, d.fp64);
  EXPECT_EQ(renderer.stats().limits.max_alloc_bytes, d.max_alloc_bytes);
}

}  // namespace
}  // namespace clshade::test
