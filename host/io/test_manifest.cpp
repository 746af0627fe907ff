// Sequence manifests (clshade/sequence.hpp): reading, every kind of bad manifest, a frame's
// scene, the shards, and a live renderer brought from frame to frame against fresh renderers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "clshade/clshade.hpp"
#include "common.hpp"

namespace fs = std::filesystem;
using namespace clshade;

namespace {

const std::string kLecture = std::string(CLSHADE_SOURCE_DIR) + "/examples/lecture/scene.json";

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("clshade-manifest-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }

 private:
  fs::path path_;
};

// The InputError's message, or "" when the call does not throw one.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The lecture example, ray-cast at 64 x 48 (its kernel variant is the one the CLI's tests build).
Scene small_lecture() {
  Scene s = load_scene(kLecture);
  s.geometry->width = 64;
  s.geometry->height = 48;
  return s;
}

}  // namespace

TEST(Manifest, ReadsFramesAndResolvesPathsAgainstItsFolder) {
  TempDir d;
  d.write("g1.exr", "not read here");
  const std::string path = d.write("seq.json", R"({"scene": "scene.json", "frames": [
      {},
      {"gbuffer": "g1.exr", "eye": [0, 1, 5], "ambient": [0.2, 0.2, 0.2], "background": [1, 0, 0]},
      {"camera": {"fov_deg": 40}, "lights": [], "materials": [{"kd": [0.5, 0.5, 0.5]}]},
      {"lights": [{"type": "point", "position": [1, 2, 3], "range": 4}]}]})");
  const Manifest m = read_manifest(path);
  EXPECT_EQ(m.source, path);
  EXPECT_EQ(m.scene, d.file("scene.json"));
  ASSERT_EQ(m.frames.size(), 4u);
  const SequenceFrame& f0 = m.frames[0];
  EXPECT_TRUE(f0.gbuffer.empty());
  EXPECT_FALSE(f0.eye || f0.camera || f0.ambient || f0.background || f0.lights || f0.materials);
  const SequenceFrame& f1 = m.frames[1];
  EXPECT_EQ(f1.gbuffer, d.file("g1.exr"));
  EXPECT_EQ(f1.eye, (Vec3{0, 1, 5}));
  EXPECT_EQ(f1.ambient, (Vec3{0.2, 0.2, 0.2}));
  EXPECT_EQ(f1.background, (Vec3{1, 0, 0}));
  const SequenceFrame& f2 = m.frames[2];
  ASSERT_TRUE(f2.camera && f2.lights && f2.materials);
  EXPECT_EQ(f2.camera->fov_deg, 40);
  EXPECT_EQ(f2.camera->target, (Vec3{0, 0, 0}));  // the scene file's defaults
  EXPECT_TRUE(f2.lights->empty());                 // an empty list replaces the scene's: no lights
  ASSERT_EQ(f2.materials->size(), 1u);
  EXPECT_EQ((*f2.materials)[0].kd, (Vec3{0.5, 0.5, 0.5}));
  EXPECT_EQ((*f2.materials)[0].specular, SpecularModel::Phong);
  ASSERT_EQ(m.frames[3].lights->size(), 1u);
  EXPECT_EQ((*m.frames[3].lights)[0].range, 4);
}

// Every structural error: the manifest's name, the key and what was expected, as one line.
TEST(Manifest, ErrorsNameTheFileAndTheKey) {
  struct Case {
    const char* text;
    const char* expected;  // a part of the message after "seq.json: "
  };
  const Case cases[] = {
      {R"({"scene": "s.json", "frames": [{}])", "malformed JSON"},
      {R"({"scene": "s.json", "scene": "t.json", "frames": [{}]})", "scene: key appears twice"},
      {R"({"scene": "s.json", "frames": [{}], "fps": 24})", "fps: not a key of a sequence manifest"},
      {R"({"frames": [{}]})", "scene: missing"},
      {R"({"scene": "s.json"})", "frames: missing"},
      {R"({"scene": "", "frames": [{}]})", "scene: expected a non-empty string"},
      {R"({"scene": 3, "frames": [{}]})", "scene: expected a non-empty string, got 3"},
      {R"({"scene": "s.json", "frames": []})", "frames: expected at least one frame"},
      {R"({"scene": "s.json", "frames": {}})", "frames: expected an array, got an object"},
      {R"([1, 2])", "expected a sequence manifest (a JSON object)"},
      {R"({"scene": "s.json", "frames": [{}, 7]})", "frames[1]: expected a frame (a JSON object), got 7"},
      {R"({"scene": "s.json", "frames": [{}, {}, {"textures": []}]})", "frames[2].textures: not a key of a frame"},
      {R"({"scene": "s.json", "frames": [{}, {}, {}, {"eye": [0, 1]}]})",
       "frames[3].eye: expected an array of 3 numbers, got an array of 2 values"},
      {R"({"scene": "s.json", "frames": [{"eye": "up"}]})", "frames[0].eye: expected an array of 3 numbers"},
      {R"({"scene": "s.json", "frames": [{"ambient": [0, 0, "x"]}]})", "frames[0].ambient: expected an array of 3 numbers"},
      {R"({"scene": "s.json", "frames": [{"background": 1}]})", "frames[0].background: expected an array of 3 numbers"},
      {R"({"scene": "s.json", "frames": [{"gbuffer": ""}]})", "frames[0].gbuffer: expected a non-empty string"},
      {R"({"scene": "s.json", "frames": [{"lights": {}}]})", "frames[0].lights: expected an array, got an object"},
      {R"({"scene": "s.json", "frames": [{"lights": [{"position": [0, 0, 0]}]}]})", "frames[0].lights[0].type: missing"},
      {R"({"scene": "s.json", "frames": [{"lights": [{"type": "point", "position": [0, 0, 0], "cutoff_deg": 30}]}]})",
       "frames[0].lights[0].cutoff_deg: not a key of a point light"},
      {R"({"scene": "s.json", "frames": [{"lights": [{"type": "laser"}]}]})", "frames[0].lights[0].type: expected one of"},
      {R"({"scene": "s.json", "frames": [{"materials": [{"kd": [1, 1, 1], "gloss": 2}]}]})",
       "frames[0].materials[0].gloss: not a key of a material"},
      {R"({"scene": "s.json", "frames": [{"materials": [{"specular": "mirror"}]}]})",
       "frames[0].materials[0].specular: expected one of"},
      {R"({"scene": "s.json", "frames": [{"camera": {"fov": 40}}]})", "frames[0].camera.fov: not a key of a camera"},
      {R"({"scene": "s.json", "frames": [{"camera": [0, 0, 1]}]})", "frames[0].camera: expected a camera"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string what = input_error([&] { parse_manifest(c.text, "seq.json", "/tmp"); });
    EXPECT_EQ(what.rfind("seq.json: ", 0), 0u) << what;
    EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Manifest, FilesAreCheckedBeforeAnyFrame) {
  TempDir d;
  d.write("g0.exr", "x");
  fs::create_directories(d.file("g2.exr"));
  const std::string missing =
      d.write("a.json", R"({"scene": "s.json", "frames": [{"gbuffer": "g0.exr"}, {}, {"gbuffer": "g9.exr"}]})");
  std::string what = input_error([&] { read_manifest(missing); });
  EXPECT_NE(what.find(missing + ": frames[2].gbuffer: G-buffer file not found"), std::string::npos) << what;
  EXPECT_NE(what.find(d.file("g9.exr")), std::string::npos) << what;
  const std::string folder = d.write("b.json", R"({"scene": "s.json", "frames": [{"gbuffer": "g2.exr"}]})");
  what = input_error([&] { read_manifest(folder); });
  EXPECT_NE(what.find("frames[0].gbuffer: G-buffer file not found or not a regular file"), std::string::npos) << what;
  what = input_error([&] { read_manifest(d.file("none.json")); });
  EXPECT_NE(what.find(d.file("none.json")), std::string::npos) << what;
  what = input_error([&] { read_manifest("/dev/zero"); });
  EXPECT_NE(what.find("/dev/zero"), std::string::npos) << what;
}

// The frame's values are checked in its scene with the scene file's ranges, and named by the
// frame's own key.
TEST(Manifest, FrameScenesAreCheckedWithTheScenesRanges) {
  const Scene scene = small_lecture();
  auto error_of = [&](const std::string& frames) {
    const Manifest m = parse_manifest(R"({"scene": "s.json", "frames": [{}, )" + frames + "]}", "seq.json", "/tmp");
    return input_error([&] { check_manifest(m, scene); });
  };
  EXPECT_NE(error_of(R"({"lights": [{"type": "point", "position": [0, 0, 0], "intensity": [1, -1, 1]}]})")
                .find("seq.json: frames[1].lights[0].intensity: "),
            std::string::npos);
  EXPECT_NE(error_of(R"({"ambient": [-1, 0, 0]})").find("seq.json: frames[1].ambient: "), std::string::npos);
  // The lecture scene has two textures: index 2 is past the list.
  EXPECT_NE(error_of(R"({"materials": [{"texture0": 2}, {}]})").find("seq.json: frames[1].materials[0].texture0: "),
            std::string::npos);
  // The ray-cast scene's camera is geometry.camera: the frame's camera is named as the frame has it.
  EXPECT_NE(error_of(R"({"camera": {"fov_deg": 0}})").find("seq.json: frames[1].camera.fov_deg: "), std::string::npos);
  // One material where the lecture's objects use two: the frame is named, and the scene's key.
  const std::string fewer = error_of(R"({"materials": [{}]})");
  EXPECT_NE(fewer.find("seq.json: frames[1]: with this frame's changes, the scene's geometry.objects["), std::string::npos)
      << fewer;
  EXPECT_EQ(error_of(R"({"eye": [0, 1, 6]}, {"lights": []})"), "");
}

TEST(Manifest, FrameSceneTakesTheFramesChanges) {
  const Scene scene = small_lecture();
  const Manifest m = parse_manifest(R"({"scene": "s.json", "frames": [
      {},
      {"eye": [0, 1, 6], "camera": {"fov_deg": 45}, "lights": [], "background": [0, 0, 1]},
      {"gbuffer": "g.exr", "camera": {"fov_deg": 30}}]})",
                                    "seq.json", "/data");
  const Scene s0 = frame_scene(m, scene, 0);
  EXPECT_EQ(s0.eye, scene.eye);
  EXPECT_EQ(s0.lights, scene.lights);
  EXPECT_EQ(s0.geometry->camera, scene.geometry->camera);
  const Scene s1 = frame_scene(m, scene, 1);
  EXPECT_EQ(s1.eye, (Vec3{0, 1, 6}));
  EXPECT_EQ(s1.geometry->camera.fov_deg, 45);  // the ray-caster's camera
  EXPECT_FALSE(s1.camera);
  EXPECT_TRUE(s1.lights.empty());
  EXPECT_EQ(s1.background, (Vec3{0, 0, 1}));
  EXPECT_EQ(s1.ambient, scene.ambient);
  EXPECT_EQ(s1.materials, scene.materials);
  // A G-buffer file replaces the ray-cast geometry; its camera is the depth camera.
  const Scene s2 = frame_scene(m, scene, 2);
  EXPECT_FALSE(s2.geometry);
  EXPECT_EQ(s2.gbuffer, "/data/g.exr");
  ASSERT_TRUE(s2.camera);
  EXPECT_EQ(s2.camera->fov_deg, 30);
  EXPECT_NE(input_error([&] { frame_scene(m, scene, 3); }).find("seq.json: frames: no frame 3"), std::string::npos);
}

TEST(Manifest, ShardsSplitTheFramesOnce) {
  for (std::size_t n : {1u, 2u, 3u, 7u})
    for (std::size_t frames : {0u, 1u, 24u, 25u}) {
      std::vector<int> seen(frames, 0);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k : shard_frames(frames, i, n)) {
          ASSERT_LT(k, frames);
          EXPECT_EQ(k % n, i);
          ++seen[k];
        }
      EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
    }
  EXPECT_EQ(shard_frames(24, 2, 3), (std::vector<std::size_t>{2, 5, 8, 11, 14, 17, 20, 23}));
  EXPECT_NE(input_error([] { shard_frames(24, 3, 3); }), "");
  EXPECT_NE(input_error([] { shard_frames(24, 0, 0); }), "");
}

// One renderer taken through frames that change the eye, the lights, the materials and nothing,
// against a fresh renderer made with each frame's scene: the same bytes, and only what changed
// sent.
TEST(Manifest, ApplyFrameGivesAFreshRenderersImage) {
  const Scene scene = small_lecture();
  // Built in code: the lights and materials are the scene's with values changed and every kind
  // kept, so that the kernel variant stays the scene's.
  Manifest m;
  m.source = "seq.json";
  m.frames.resize(5);
  const Vec3 eye{1.5, 2.5, 5.5};
  for (std::size_t k = 1; k < 5; ++k) m.frames[k].eye = eye;
  std::vector<Light> lights = scene.lights;
  lights[0].position = {-2, 3, 2};
  lights[1].intensity = {0.8, 0.7, 0.6};
  std::vector<Material> materials = scene.materials;
  materials[0].kd = {0.3, 0.6, 0.9};
  materials[2].ks = {0.1, 0.2, 0.3};
  for (std::size_t k = 2; k < 5; ++k) m.frames[k].lights = lights;
  for (std::size_t k = 3; k < 5; ++k) m.frames[k].materials = materials;
  const FrameChange expected[] = {{}, {true, false, false}, {false, true, false}, {false, false, true}, {}};
  Renderer live(test::context(), scene);
  Scene current = scene;
  for (std::size_t k = 0; k < m.frames.size(); ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    const Scene next = frame_scene(m, scene, k);
    const FrameChange c = apply_frame(live, current, next);
    EXPECT_EQ(c.eye, expected[k].eye);
    EXPECT_EQ(c.lights, expected[k].lights);
    EXPECT_EQ(c.full, expected[k].full);
    current = next;
    const GBuffer g = raycast(next);
    Image a(g.width, g.height), b(g.width, g.height);
    std::fill(a.rgba.begin(), a.rgba.end(), NAN);
    std::fill(b.rgba.begin(), b.rgba.end(), NAN);
    live.shade(g, a);
    Renderer fresh(test::context(), next);
    fresh.shade(g, b);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    EXPECT_EQ(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)), 0);
    if (k > 0) {  // each frame changes the image (so the comparison sees a missed change)
      Renderer before(test::context(), frame_scene(m, scene, k - 1));
      Image p(g.width, g.height);
      before.shade(g, p);
      if (k != 4) {
        EXPECT_NE(std::memcmp(a.rgba.data(), p.rgba.data(), a.rgba.size() * sizeof(float)), 0);
      }
    }
  }
}

TEST(Manifest, OutputPatterns) {
  EXPECT_EQ(OutputPattern::parse("out/frame_%04d.exr").path(7), "out/frame_0007.exr");
  EXPECT_EQ(OutputPattern::parse("out/frame_%04d.exr").path(123456), "out/frame_123456.exr");
  EXPECT_EQ(OutputPattern::parse("f%d.png").path(0), "f0.png");
  EXPECT_EQ(OutputPattern::parse("f%3d.png").path(5), "f  5.png");
  EXPECT_EQ(OutputPattern::parse("100%%/%d/f.png").path(12), "100%/12/f.png");
  for (const char* bad : {"f.png", "f%d%d.png", "f%s.png", "f%d_%.png", "f%", "f%5.png", "f%-4d.png", "f%021d.png", "%%d"}) {
    const std::string what = input_error([&] { OutputPattern::parse(bad); });
    EXPECT_NE(what.find(std::string("output pattern: ") + bad + ": expected a path with one integer conversion"),
              std::string::npos)
        << bad << ": " << what;
  }
}

// The temporaries of the given frames' outputs go; other frames', other names and the outputs
// stay.
TEST(Manifest, RemoveTemporariesOfTheFramesOnly) {
  TempDir d;
  const OutputPattern p = OutputPattern::parse(d.file("f_%02d.exr"));
  for (const char* name : {"f_01.exr.tmp-0123abcd", "f_02.exr.tmp-deadbeef", "f_02.exr.tmp-89abcdef", "f_02.exr",
                           "f_03.exr.tmp-01234567", "f_02.exr.tmp-0123abc", "f_02.exr.tmp-0123ABCD", "g_02.exr.tmp-01234567"})
    d.write(name, "x");
  EXPECT_EQ(remove_temporaries(p, {1, 2}), 3u);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(d.file(""))) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"f_02.exr", "f_02.exr.tmp-0123ABCD", "f_02.exr.tmp-0123abc",
                                            "f_03.exr.tmp-01234567", "g_02.exr.tmp-01234567"}));
}
