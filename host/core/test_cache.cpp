// The program caches: in memory per context, on disk per device, driver, kernel source and
// options (CLSHADE_CACHE_DIR), holding binaries, or markers where the driver caches its builds
// (PoCL). A corrupt or truncated entry is rebuilt, never trusted, and the image from a cached
// binary is the image from a fresh build, bit for bit.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "clshade/clshade.hpp"
#include "common.hpp"

namespace clshade::test {
namespace {

namespace fs = std::filesystem;

struct CacheDir {
  fs::path path;
  CacheDir() {
    path = fs::temp_directory_path() / ("clshade-cache-test-" + std::to_string(seed()) + "-" +
                                        std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    fs::remove_all(path);
    ::setenv("CLSHADE_CACHE_DIR", path.c_str(), 1);
  }
  ~CacheDir() {
    ::unsetenv("CLSHADE_CACHE_DIR");
    fs::remove_all(path);
  }
  std::vector<fs::path> entries() const {
    std::vector<fs::path> out;
    if (fs::exists(path))
      for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path());
    return out;
  }
};

Scene cache_scene() {
  Random r("ProgramCache");
  return random_scene(r, 3, 2, 1);
}

Image shade_with(Context& c, const Scene& s, const GBuffer& g, FrameStats* stats) {
  Renderer renderer(c, s);
  Image img = renderer.shade(g);
  *stats = renderer.stats();
  return img;
}

TEST(ProgramCache, DiskEntryIsReusedAndGivesTheSameImage) {
  CacheDir dir;
  const Scene s = cache_scene();
  Random r("ProgramCacheG");
  const GBuffer g = random_gbuffer(r, 40, 7, 2);
  FrameStats first, again, second;
  Context a;
  a.set_disk_cache_binaries(true);
  const Image img1 = shade_with(a, s, g, &first);
  EXPECT_EQ(first.kernel.program_source, "built");
  ASSERT_EQ(dir.entries().size(), 1u);
  shade_with(a, s, g, &again);  // the same context: its memory cache
  EXPECT_EQ(again.kernel.program_source, "memory cache");
  EXPECT_EQ(again.kernel.build_ms, 0);
  Context b;  // a new context (as a new process would have): the disk cache
  b.set_disk_cache_binaries(true);
  const Image img2 = shade_with(b, s, g, &second);
  EXPECT_EQ(second.kernel.program_source, "disk cache");
  ASSERT_EQ(img1.rgba.size(), img2.rgba.size());
  for (size_t i = 0; i < img1.rgba.size(); ++i) ASSERT_EQ(img1.rgba[i], img2.rgba[i]) << "value " << i;
  // Other options (another packet width) are another entry.
  KernelConfig c = kernel_config(s, b);
  c.lanes = c.lanes == 4 ? 8 : 4;
  Renderer other(b, s, c);
  EXPECT_EQ(other.stats().kernel.program_source, "built");
  EXPECT_EQ(dir.entries().size(), 2u);
}

TEST(ProgramCache, CorruptOrTruncatedEntryIsRebuilt) {
  CacheDir dir;
  const Scene s = cache_scene();
  Random r("ProgramCacheG");
  const GBuffer g = random_gbuffer(r, 40, 7, 2);
  FrameStats st;
  Context a;
  a.set_disk_cache_binaries(true);
  const Image want = shade_with(a, s, g, &st);
  ASSERT_EQ(dir.entries().size(), 1u);
  const fs::path entry = dir.entries()[0];
  const auto size = fs::file_size(entry);
  for (int damage = 0; damage < 3; ++damage) {
    if (damage == 0) {
      std::fstream f(entry, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(std::streamoff(size / 2));
      f.write("corrupt!", 8);  // inside the binary: the checksum no longer matches
    } else if (damage == 1) {
      fs::resize_file(entry, size / 3);  // truncated
    } else {
      std::ofstream(entry, std::ios::binary | std::ios::trunc) << "not a clshade entry";
    }
    Context c;
    c.set_disk_cache_binaries(true);
    const Image got = shade_with(c, s, g, &st);
    EXPECT_EQ(st.kernel.program_source, "built") << "damage " << damage;
    for (size_t i = 0; i < want.rgba.size(); ++i) ASSERT_EQ(want.rgba[i], got.rgba[i]) << "damage " << damage;
    EXPECT_EQ(fs::file_size(entry), size) << "the rebuilt entry replaces the damaged one";
    Context d;
    d.set_disk_cache_binaries(true);
    shade_with(d, s, g, &st);
    EXPECT_EQ(st.kernel.program_source, "disk cache") << "damage " << damage;
  }
}

// PoCL caches its own builds: there an entry is a marker (no binary; asking PoCL for one would
// compile every kernel of the program once more), and a new context builds from source through
// PoCL's cache and says so. POCL_KERNEL_CACHE=0 turns PoCL's cache off and ours holds binaries.
TEST(ProgramCache, MarkerWhereTheDriverCachesItsBuilds) {
  Context probe;
  if (probe.info().platform.find("Portable Computing Language") == std::string::npos)
    GTEST_SKIP() << "not PoCL: " << probe.info().platform;
  CacheDir dir;
  const Scene s = cache_scene();
  Random r("ProgramCacheG");
  const GBuffer g = random_gbuffer(r, 40, 7, 2);
  FrameStats first, second;
  Context a;
  const Image img1 = shade_with(a, s, g, &first);
  EXPECT_EQ(first.kernel.program_source, "built");
  ASSERT_EQ(dir.entries().size(), 1u);
  EXPECT_LT(fs::file_size(dir.entries()[0]), 4096u) << "a marker holds the key and no binary";
  Context b;
  const Image img2 = shade_with(b, s, g, &second);
  EXPECT_EQ(second.kernel.program_source, "driver cache");
  ASSERT_EQ(img1.rgba.size(), img2.rgba.size());
  for (size_t i = 0; i < img1.rgba.size(); ++i) ASSERT_EQ(img1.rgba[i], img2.rgba[i]) << "value " << i;
  // POCL_KERNEL_CACHE=0 (read here when a context is made) makes ours hold the binary: the
  // marker is replaced by an entry with it.
  ::setenv("POCL_KERNEL_CACHE", "0", 1);
  Context c;
  FrameStats third;
  shade_with(c, s, g, &third);
  ::unsetenv("POCL_KERNEL_CACHE");
  EXPECT_EQ(third.kernel.program_source, "built");
  ASSERT_EQ(dir.entries().size(), 1u);
  EXPECT_GT(fs::file_size(dir.entries()[0]), 4096u) << "the binary replaces the marker";
}

TEST(ProgramCache, OffMeansNoFiles) {
  CacheDir dir;
  ::setenv("CLSHADE_CACHE_DIR", "off", 1);
  Context a;
  FrameStats st;
  Random r("ProgramCacheG");
  shade_with(a, cache_scene(), random_gbuffer(r, 4, 4, 2), &st);
  EXPECT_EQ(st.kernel.program_source, "built");
  EXPECT_FALSE(fs::exists(dir.path));
}

}  // namespace
}  // namespace clshade::test
