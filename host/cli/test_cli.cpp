// The clshade command line, run as a separate process: exit statuses, what it prints on stdout
// and stderr, the files it writes (and, on bad input, does not write).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "clshade/clshade.hpp"
#include "common.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const std::string kCli = CLSHADE_CLI;
const std::string kLecture = std::string(CLSHADE_SOURCE_DIR) + "/examples/lecture/scene.json";
const std::string kGolden = std::string(CLSHADE_GOLDEN_DIR) + "/lecture/scene.json";

struct Result {
  int code = -1;  // the exit status; -1 if the process did not exit normally
  std::string out, err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

// Nothing on stderr but, where the kernel variant was not in a program cache, the one line that
// says it was built.
bool quiet_but_for_a_build(const std::string& err) {
  return err.empty() || (err.rfind("clshade: built a new kernel variant in ", 0) == 0 && lines(err) == 1);
}

// Every test gets a fresh folder under one per-run temp folder, removed at the end.
class Cli : public ::testing::Test {
 protected:
  static fs::path root_;

  static void SetUpTestSuite() {
    std::random_device rd;
    root_ = fs::temp_directory_path() /
            ("clshade-test-cli-" + std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = root_ / info->name();
    fs::create_directories(dir_);
  }

  // Runs clshade with `args` (each quoted), `env` put in front ("VAR=value "), from dir_.
  Result run(const std::vector<std::string>& args, const std::string& env = "") {
    const fs::path out = dir_ / ".stdout", err = dir_ / ".stderr";
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
    std::string cmd = "cd ";
    cmd += quote(dir_.string());
    cmd += " && ";
    cmd += env;
    cmd += quote(kCli);
    for (const auto& a : args) {
      cmd += ' ';
      cmd += quote(a);
    }
    cmd += " >";
    cmd += quote(out.string());
    cmd += " 2>";
    cmd += quote(err.string());
    cmd += " </dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // A copy of the lecture example with `edit` applied, texture paths made absolute so that it
  // loads from dir_.
  template <class Edit>
  std::string lecture_variant(const std::string& name, Edit edit) {
    json j = json::parse(slurp(kLecture));
    for (auto& t : j["textures"]) t["path"] = std::string(CLSHADE_SOURCE_DIR) + "/examples/lecture/" + t["path"].get<std::string>();
    edit(j);
    const std::string p = path(name);
    std::ofstream(p) << j.dump(1);
    return p;
  }

  // A sequence of `frames` frames over the lecture example ray-cast at 64 x 48 (its kernel
  // variant is the lecture's): the eye moves every frame, the lights change every fourth frame
  // (set_lights) and the background every seventh (update), every kind kept. Returns the
  // manifest's path; the scene is NAME-scene.json beside it.
  std::string lecture_sequence(const std::string& name, int frames) {
    lecture_variant(name + "-scene.json", [](json& j) {
      j["geometry"]["width"] = 64;
      j["geometry"]["height"] = 48;
    });
    json m = {{"scene", name + "-scene.json"}, {"frames", json::array()}};
    for (int k = 0; k < frames; ++k) {
      const double t = 0.25 * k;
      json f = {{"eye", {3.2 * std::cos(t) + 4.5 * std::sin(t), 2.4 + 0.05 * k, 4.5 * std::cos(t) - 3.2 * std::sin(t)}}};
      if (k % 4 == 3)
        f["lights"] = {{{"type", "point"}, {"position", {2.0 - 0.2 * k, 2, 2}}, {"intensity", {1, 0.9, 0.8}},
                        {"attenuation", {1, 0.1, 0.01}}},
                       {{"type", "point"}, {"position", {-3, 3, 1}}, {"intensity", {0.6, 0.6, 0.7}},
                        {"attenuation", {1, 0.1, 0.01}}}};
      if (k % 7 == 6) f["background"] = {0.1, 0.2, 0.3};
      m["frames"].push_back(f);
    }
    const std::string p = path(name + ".json");
    std::ofstream(p) << m.dump(1);
    return p;
  }

  // The images of a folder by name, decoded (their float pixels, here as doubles, compare
  // exactly, and a failure names the file without printing its bytes). A file cut short does not
  // decode: the test fails there. Temporaries (NAME.tmp-...) are counted apart, not read.
  static std::map<std::string, std::vector<double>> images_of(const fs::path& folder, size_t* temporaries = nullptr) {
    std::map<std::string, std::vector<double>> out;
    if (temporaries) *temporaries = 0;
    for (const auto& e : fs::directory_iterator(folder)) {
      const std::string name = e.path().filename().string();
      if (name.find(".tmp-") != std::string::npos) {
        if (temporaries) ++*temporaries;
        continue;
      }
      out[name] = clshade::read_image(e.path().string()).rgba;
    }
    return out;
  }

  fs::path dir_;
};

fs::path Cli::root_;

// A failure as the CLI reports it: exactly one line on stderr, starting with "clshade:".
void expect_one_line_error(const Result& r, const std::string& what) {
  EXPECT_NE(r.code, 0) << what;
  EXPECT_EQ(lines(r.err), 1u) << what << ": stderr is\n" << r.err;
  EXPECT_FALSE(r.err.empty() || r.err.back() != '\n') << what << ": stderr is\n" << r.err;
  EXPECT_EQ(r.err.rfind("clshade:", 0), 0u) << what << ": stderr is\n" << r.err;
}

// ---------------------------------------------------------------------------------- help, usage

TEST_F(Cli, TopLevelHelp) {
  for (const std::string h : {"--help", "-h", "help"}) {
    const Result r = run({h});
    EXPECT_EQ(r.code, 0) << h;
    EXPECT_NE(r.out.find("usage:"), std::string::npos) << h << ": " << r.out;
    for (const char* cmd : {"render", "render-seq", "gbuffer", "reference", "compare", "devices", "test-model"})
      EXPECT_NE(r.out.find(cmd), std::string::npos) << h << " does not mention " << cmd;
    EXPECT_TRUE(r.err.empty()) << r.err;
  }
}

TEST_F(Cli, CommandHelp) {
  for (const std::string cmd : {"render", "render-seq", "gbuffer", "reference", "compare", "devices", "selftest", "test-model"}) {
    for (const std::string h : {"--help", "-h"}) {
      const Result r = run({cmd, h});
      EXPECT_EQ(r.code, 0) << cmd << " " << h << ": " << r.err;
      EXPECT_NE(r.out.find("usage: clshade " + cmd), std::string::npos) << cmd << ": " << r.out;
      EXPECT_TRUE(r.err.empty()) << r.err;
    }
  }
  // --help wins wherever it stands, even after arguments that would be an error.
  const Result r = run({"render", "no-such.json", "-o", "x.bmp", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("usage: clshade render"), std::string::npos);
  EXPECT_FALSE(fs::exists(path("x.bmp")));
}

TEST_F(Cli, NoArgumentsIsAUsageError) {
  const Result r = run({});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("usage:"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(Cli, UnknownCommandIsAUsageError) {
  for (const auto& args : std::vector<std::vector<std::string>>{{"frobnicate"}, {"frobnicate", "--help"}}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2);
    expect_one_line_error(r, "unknown command");
    EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
  }
}

TEST_F(Cli, MissingOutputAndWrongArgumentCountAreUsageErrors) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"render", kLecture}, {"render"}, {"render", kLecture, kLecture, "-o", "a.png"},
        {"compare", "a.exr"}, {"devices", "extra"}, {"render", kLecture, "-o"}, {"gbuffer", kLecture, "-o", "g.png"}}) {
    std::string what;
    for (const auto& a : args) what += a + " ";
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    expect_one_line_error(r, what);
  }
  EXPECT_TRUE(fs::is_empty(dir_));
}

// ------------------------------------------------------------------------------------- render

TEST_F(Cli, RenderPngWithStats) {
  const std::string out = path("lecture.png");
  const Result r = run({"render", kLecture, "-o", out, "--stats"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(quiet_but_for_a_build(r.err)) << r.err;
  ASSERT_TRUE(fs::exists(out));
  const clshade::ImageD img = clshade::read_image(out);
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 480);
  for (const char* word : {"pixels", "background pixels", "lights", "materials", "device", "variant", "constant shininess", "program", "first launch", "device time", "specular models    phong", "device limits", "fp64"})
    EXPECT_NE(r.out.find(word), std::string::npos) << "no \"" << word << "\" in\n" << r.out;
  EXPECT_NE(r.out.find("307200"), std::string::npos) << r.out;
  // Nothing but the image in the folder: no temporary left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

// Every precision mode renders, says which it is, and builds its own kernel.
TEST_F(Cli, RenderEachPrecision) {
  std::set<std::string> options;
  for (const char* mode : {"precise", "fast", "poly-pow", "schlick-pow", "half-gbuffer", "fp64"}) {
    const Result r = run({"render", kLecture, "-o", path(std::string(mode) + ".exr"), "--json", "--precision", mode});
    ASSERT_EQ(r.code, 0) << mode << ": " << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j.value("precision", ""), mode);
    options.insert(j["stats"]["kernel"].value("build_options", ""));
  }
  EXPECT_EQ(options.size(), 6u);
}

// Culling's statistics: the lecture scene with a spot and a point light given ranges, one light
// without; without a cutoff that light is in every list, with --light-cutoff it gets a reach.
TEST_F(Cli, RenderCullingStats) {
  const std::string scene = lecture_variant("ranges.json", [](json& j) {
    j["lights"][0]["range"] = 2.5;
    j["lights"].push_back({{"type", "spot"},
                           {"position", {0, 3, 0}},
                           {"direction", {0, -1, 0}},
                           {"cutoff_deg", 20},
                           {"intensity", {1, 1, 1}},
                           {"attenuation", {1, 0.1, 0.1}},
                           {"range", 3}});
  });
  const Result plain = run({"render", scene, "-o", path("a.png"), "--stats"});
  ASSERT_EQ(plain.code, 0) << plain.err;
  for (const char* word : {"light reaches      2 lights, 2.5 to 3 (ranges)", "light culling      1200 tiles",
                           "lights per tile    min ", "culled); lists built in", "lights reaching    mean "})
    EXPECT_NE(plain.out.find(word), std::string::npos) << "no \"" << word << "\" in\n" << plain.out;
  const Result cut = run({"render", scene, "-o", path("b.png"), "--json", "--light-cutoff", "1e-3"});
  ASSERT_EQ(cut.code, 0) << cut.err;
  const json j = json::parse(cut.out);
  const json& cull = j["stats"]["frame"]["cull"];
  EXPECT_EQ(j["stats"]["scene"].value("lights_with_reach", 0), 3);
  EXPECT_TRUE(cull.value("culled", false));
  EXPECT_LE(cull.value("tile_lights_min", 99), cull.value("tile_lights_max", -1));
  EXPECT_GT(cull.value("culled_share", 0.0), 0.0);
  // --json counts the lights that reach each pixel too: no more than the lists give it.
  EXPECT_TRUE(cull.value("reach_counted", false));
  EXPECT_GT(cull.value("pixel_reach", 0), 0);
  EXPECT_LE(cull.value("pixel_reach", 0), cull.value("pixel_lights", 0));
  EXPECT_DOUBLE_EQ(j.value("light_cutoff", 0.0), 1e-3);
  EXPECT_DOUBLE_EQ(j["stats"]["scene"].value("light_cutoff", 0.0), 1e-3);
}

TEST_F(Cli, RenderWithoutStatsPrintsNothing) {
  const Result r = run({"render", kLecture, "--output=" + path("quiet.jpg")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  // Nothing but, where the variant was not cached, the one line that says it was built.
  EXPECT_TRUE(quiet_but_for_a_build(r.err)) << r.err;
  EXPECT_EQ(clshade::read_image(path("quiet.jpg")).width, 640);
  // A second process takes the variant from a cache (ours, or the driver's): no line.
  const Result again = run({"render", kLecture, "--output=" + path("quiet2.jpg")});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(again.err.empty()) << again.err;
}

TEST_F(Cli, RenderJson) {
  const Result r = run({"render", kLecture, "-o", path("a.png"), "--json", "--repeat", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines(r.out), 1u) << r.out;
  json j;
  ASSERT_NO_THROW(j = json::parse(r.out)) << r.out;  // throws on anything after the object too
  ASSERT_TRUE(j.is_object()) << r.out;
  // The schema of docs/STATS.md: the command's own keys, its times, and the statistics nested by owner.
  for (const char* key : {"output", "width", "height", "variant", "precision", "pixel_format", "light_cutoff",
                          "decisions", "repeat", "times", "stats"})
    EXPECT_TRUE(j.contains(key)) << "no " << key << " in " << r.out;
  for (const char* part : {"frame", "scene", "kernel", "limits", "lifetime"})
    EXPECT_TRUE(j["stats"].contains(part)) << "no stats." << part << " in " << r.out;
  const json& st = j["stats"];
  const json& t = j["times"];
  EXPECT_EQ(j.value("repeat", 0), 3);
  EXPECT_EQ(j.value("variant", ""), "specialised");
  EXPECT_EQ(st["frame"].value("pixels", 0), 640 * 480);
  EXPECT_EQ(st["scene"].value("lights", 0), 2);
  EXPECT_EQ(st["scene"].value("materials", 0), 3);
  EXPECT_EQ(j.value("width", 0), 640);
  EXPECT_EQ(j.value("height", 0), 480);
  EXPECT_LE(st["frame"].value("background_pixels", -1), 640 * 480);
  EXPECT_GE(st["frame"].value("background_pixels", -1), 0);
  EXPECT_TRUE(st["kernel"]["device"].is_string() && !st["kernel"]["device"].get<std::string>().empty());
  EXPECT_GE(st["kernel"].value("build_ms", -1.0), 0.0);
  EXPECT_TRUE(st["kernel"]["models"].is_array());
  EXPECT_TRUE(st["kernel"]["program_source"].is_string());
  EXPECT_GE(st["kernel"].value("first_launch_ms", -1.0), 0.0);
  EXPECT_GE(t.value("device_ms", -1.0), 0.0);
  EXPECT_LE(t.value("device_ms_min", 0.0), t.value("device_ms", 0.0));
  EXPECT_LE(t.value("device_ms", 0.0), t.value("device_ms_max", 0.0));
  EXPECT_LE(t.value("shade_ms", 1e9), t.value("device_ms", 0.0) * (1 + 1e-9));
  // The last frame's own figures: its shading within its device time.
  EXPECT_LE(st["frame"].value("shade_ms", 1e9), st["frame"].value("device_ms", 0.0) * (1 + 1e-9));
  EXPECT_TRUE(fs::exists(path("a.png")));

  // --json wins over --stats: still one object; the default repeat is 1.
  const Result once = run({"render", kLecture, "-o", path("b.png"), "--json", "--stats"});
  ASSERT_EQ(once.code, 0) << once.err;
  EXPECT_EQ(lines(once.out), 1u) << once.out;
  EXPECT_EQ(json::parse(once.out).value("repeat", 0), 1);
}

// --variant general shades the same image within twice the stated bound (both hold it against
// the reference; test_kernel checks the bound itself); an unknown variant is a usage error.
TEST_F(Cli, VariantGeneral) {
  const Result r = run({"render", kLecture, "-o", path("g.exr"), "--json", "--variant", "general"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.value("variant", ""), "general");
  EXPECT_NE(j["stats"]["kernel"].value("build_options", "").find("-DN_CASES=0"), std::string::npos) << r.out;
  ASSERT_EQ(run({"render", kLecture, "-o", path("s.exr")}).code, 0);
  const clshade::ImageD g = clshade::read_image(path("g.exr")), s = clshade::read_image(path("s.exr"));
  ASSERT_EQ(g.rgba.size(), s.rgba.size());
  for (size_t i = 0; i < g.rgba.size(); ++i)
    ASSERT_NEAR(g.rgba[i], s.rgba[i], 2 * (clshade::kStatedRelative * std::abs(g.rgba[i]) + clshade::kStatedAbsolute))
        << "value " << i;
  const Result bad = run({"render", kLecture, "-o", path("b.png"), "--variant", "fastest"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--variant fastest"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("b.png")));
}

TEST_F(Cli, EncodeRawDiffersFromSrgb) {
  const std::string srgb = path("srgb.png"), raw = path("raw.png"), dflt = path("default.png");
  ASSERT_EQ(run({"render", kLecture, "-o", srgb, "--encode", "srgb"}).code, 0);
  ASSERT_EQ(run({"render", kLecture, "-o", raw, "--encode=raw"}).code, 0);
  ASSERT_EQ(run({"render", kLecture, "-o", dflt}).code, 0);
  EXPECT_NE(slurp(srgb), slurp(raw));
  const clshade::ImageD s = clshade::read_image(srgb), r = clshade::read_image(raw), d = clshade::read_image(dflt);
  ASSERT_EQ(s.rgba.size(), r.rgba.size());
  EXPECT_EQ(s.rgba, d.rgba) << "srgb is not the default encoding";
  // The sRGB curve lies above the identity on (0, 1): no sRGB value below its raw one.
  double sum_s = 0, sum_r = 0;
  size_t below = 0;
  for (size_t i = 0; i < s.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    sum_s += s.rgba[i];
    sum_r += r.rgba[i];
    below += s.rgba[i] + 1.0 / 255 < r.rgba[i];
  }
  EXPECT_GT(sum_s, sum_r);
  EXPECT_EQ(below, 0u);

  const Result bad = run({"render", kLecture, "-o", path("x.png"), "--encode", "linear"});
  EXPECT_EQ(bad.code, 2);
  expect_one_line_error(bad, "--encode linear");
  EXPECT_NE(bad.err.find("linear"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("x.png")));
}

// ------------------------------------------------------------- render, reference and compare

TEST_F(Cli, KernelMatchesReferenceOnGolden) {
  const std::string kern = path("kern.exr"), ref = path("ref.exr");
  Result r = run({"render", kGolden, "-o", kern});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"reference", kGolden, "-o", ref});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const clshade::ImageD k = clshade::read_image(kern), f = clshade::read_image(ref);
  EXPECT_EQ(k.width, 48);
  EXPECT_EQ(k.height, 32);
  EXPECT_EQ(f.width, 48);
  EXPECT_EQ(f.height, 32);

  r = run({"compare", ref, kern, "--json", "--max-rel", "1e-4"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_EQ(lines(r.out), 1u) << r.out;
  json j;
  ASSERT_NO_THROW(j = json::parse(r.out)) << r.out;
  ASSERT_TRUE(j.is_object());
  ASSERT_TRUE(j["max_rel"].is_number()) << r.out;
  EXPECT_LT(j["max_rel"].get<double>(), 1e-4) << r.out;
  EXPECT_GE(j["max_rel"].get<double>(), 0.0);
  EXPECT_EQ(j.value("pixels", 0), 48 * 32);
  EXPECT_EQ(j.value("nonfinite", -1), 0);

  // The text form prints something and honours the same bound.
  r = run({"compare", ref, kern, "--max-rel=1e-4"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(r.out.empty());

  // An image against itself: no error at all, even with --max-abs 0.
  r = run({"compare", ref, ref, "--json", "--max-abs", "0"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out).value("max_abs", -1.0), 0.0);
}

TEST_F(Cli, CompareFailsOverTheBound) {
  clshade::Image a(4, 3), b(4, 3);
  for (size_t i = 0; i < a.pixels(); ++i) a.rgba[4 * i + 3] = b.rgba[4 * i + 3] = 1;
  b.rgba[4 * 5 + 1] = 0.5f;
  const std::string pa = path("a.exr"), pb = path("b.exr");
  clshade::write_image(a, pa);
  clshade::write_image(b, pb);

  Result r = run({"compare", pa, pb, "--max-abs", "0"});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  expect_one_line_error(r, "compare --max-abs 0");
  EXPECT_FALSE(r.out.empty()) << "the figures are still printed";

  r = run({"compare", pa, pb, "--json", "--max-abs", "0.25"});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_DOUBLE_EQ(json::parse(r.out).value("max_abs", -1.0), 0.5);

  r = run({"compare", pa, pb, "--max-abs", "0.5"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;

  r = run({"compare", pa, pb, "--max-abs", "minus-one"});
  EXPECT_EQ(r.code, 2) << r.out << r.err;

  r = run({"compare", pa, path("missing.exr")});
  EXPECT_EQ(r.code, 1);
  expect_one_line_error(r, "compare missing");
  EXPECT_NE(r.err.find("missing.exr"), std::string::npos) << r.err;
}

// ------------------------------------------------------------------------------------ gbuffer

TEST_F(Cli, GbufferRoundTripRendersTheSame) {
  const std::string g = path("G.exr");
  Result r = run({"gbuffer", kLecture, "-o", g});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty() && r.err.empty()) << r.out << r.err;
  const clshade::GBuffer gb = clshade::read_gbuffer(g);
  EXPECT_EQ(gb.width, 640);
  EXPECT_EQ(gb.height, 480);

  const std::string from_geometry = path("geometry.png"), from_file = path("file.png");
  r = run({"render", kLecture, "-o", from_geometry});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"render", kLecture, "--gbuffer", g, "-o", from_file});
  ASSERT_EQ(r.code, 0) << r.err;
  const clshade::ImageD a = clshade::read_image(from_geometry), b = clshade::read_image(from_file);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_TRUE(a.rgba == b.rgba) << "the G-buffer file shades differently from the ray-cast one";
  EXPECT_EQ(slurp(from_geometry), slurp(from_file));

  // A scene without geometry has nothing to ray-cast.
  r = run({"gbuffer", kGolden, "-o", path("none.exr")});
  EXPECT_EQ(r.code, 1);
  expect_one_line_error(r, "gbuffer of a gbuffer scene");
  EXPECT_NE(r.err.find("geometry"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("none.exr")));
}

// --------------------------------------------------------------------- depth G-buffers (SPEC s.5)

// The lecture scene at 160 x 120 (fov 60) as a depth-only G-buffer (Z, no P) with the ray-caster's camera
// as the scene's top-level camera. Returns the scene's path; `geometry_scene` gets the ray-cast one.
std::string make_depth_scene(const std::function<std::string(const std::string&, std::function<void(json&)>)>& variant,
                             const std::string& gbuffer_path, std::string& geometry_scene,
                             std::size_t& background) {
  const auto smaller = [](json& j) {
    j["geometry"]["width"] = 160;
    j["geometry"]["height"] = 120;
    j["geometry"]["camera"]["fov_deg"] = 60;  // wider: sky above the horizon, background pixels
  };
  geometry_scene = variant("geometry.json", smaller);
  const clshade::Scene s = clshade::load_scene(geometry_scene);
  clshade::GBuffer g = clshade::raycast(s);
  const clshade::CameraFrame cam =
      clshade::camera_frame(s.eye, s.geometry->camera, g.width, g.height, s.source, "geometry.camera");
  g.depth.resize(g.pixels());
  background = 0;
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    const double d[3] = {g.px[i] - s.eye[0], g.py[i] - s.eye[1], g.pz[i] - s.eye[2]};
    const bool bg = clshade::is_background(g, i);
    background += bg;
    g.depth[i] = bg ? 1e10f : float(d[0] * cam.forward[0] + d[1] * cam.forward[1] + d[2] * cam.forward[2]);
  }
  g.px.clear();
  g.py.clear();
  g.pz.clear();
  clshade::write_gbuffer(g, gbuffer_path);
  return variant("depth.json", [&](json& j) {
    smaller(j);
    j["camera"] = j["geometry"]["camera"];
    j.erase("geometry");
    j["gbuffer"] = fs::path(gbuffer_path).filename().string();  // relative to the scene's folder
  });
}

// (b) `clshade render` of a scene with a camera and a depth-only G-buffer, against `clshade
// reference` of the same, held to the kernels' stated bound (clshade/judge.hpp: kStatedRelative,
// kStatedAbsolute).
TEST_F(Cli, DepthGBufferRendersWithinTheKernelBound) {
  auto variant = [this](const std::string& name, std::function<void(json&)> edit) { return lecture_variant(name, edit); };
  std::string geometry;
  std::size_t background = 0;
  const std::string scene = make_depth_scene(variant, path("depth.exr"), geometry, background);
  const std::string kern = path("kern.exr"), ref = path("ref.exr");
  Result r = run({"render", scene, "-o", kern, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json stats = json::parse(r.out);
  EXPECT_EQ(stats["stats"]["frame"].value("background_pixels", size_t(0)), background);
  EXPECT_GT(background, 0u);
  r = run({"reference", scene, "-o", ref});
  ASSERT_EQ(r.code, 0) << r.err;

  // The bound, as the kernel tests hold it, skipping the pixels the reference marks as near a
  // discontinuity. The reference here is the in-process one (double), which the CLI's file holds
  // rounded to float.
  const clshade::Scene s = clshade::load_scene(scene);
  ASSERT_TRUE(s.camera.has_value());
  const clshade::GBuffer g = clshade::scene_gbuffer(s);
  ASSERT_FALSE(g.depth.empty());
  std::vector<uint8_t> near;
  clshade::ReferenceOptions opt;
  opt.near_discontinuity = &near;
  const clshade::ImageD exact = clshade::reference_shade(s, g, opt);
  const clshade::ImageD ref_file = clshade::read_image(ref);
  EXPECT_TRUE(clshade::to_float(exact).rgba == clshade::to_float(ref_file).rgba) << "the CLI's reference differs";
  const clshade::Image k = clshade::to_float(clshade::read_image(kern));
  const clshade::Judgement a = clshade::judge_image(exact, k, clshade::test::bound_of(), clshade::test::skipping(near));
  clshade::test::expect_pass(a, exact, k, "render vs reference");
  EXPECT_LE(a.skipped, g.pixels() / 50);
  std::printf("[ depth    ] render vs reference, 160x120 depth-only lecture scene: max abs %.3g, max rel %.3g, worst "
              "error / bound %.3g, %zu of %zu pixels skipped near discontinuities\n",
              a.max_abs, a.max_rel, a.worst_ratio, a.skipped, g.pixels());

  // clshade compare agrees, and the depth render is next to the ray-cast one.
  r = run({"compare", ref, kern, "--json", "--max-rel", "1e-4"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  std::printf("[ depth    ] clshade compare ref.exr kern.exr: %s", r.out.c_str());
  const std::string kern_geo = path("kern-geometry.exr");
  r = run({"render", geometry, "-o", kern_geo});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"compare", kern_geo, kern, "--json", "--max-rel", "1e-5"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  std::printf("[ depth    ] clshade compare kern-geometry.exr kern.exr (ray-cast P vs P from depth): %s", r.out.c_str());

  // --gbuffer with the depth file works the same way.
  const std::string kern2 = path("kern2.exr");
  r = run({"render", scene, "--gbuffer", path("depth.exr"), "-o", kern2});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(clshade::read_image(kern2).rgba == clshade::read_image(kern).rgba);
}

// (d) Depth without a camera, a camera without a gbuffer: one line each, nothing written.
TEST_F(Cli, DepthErrors) {
  auto variant = [this](const std::string& name, std::function<void(json&)> edit) { return lecture_variant(name, edit); };
  std::string geometry;
  std::size_t background = 0;
  const std::string scene = make_depth_scene(variant, path("depth.exr"), geometry, background);
  const std::string no_camera = lecture_variant("no-camera.json", [](json& j) {
    j.erase("geometry");
    j["gbuffer"] = "depth.exr";
  });
  const std::string camera_and_geometry =
      lecture_variant("camera-geometry.json", [](json& j) { j["camera"] = j["geometry"]["camera"]; });
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> mentions;
    std::string output;
  };
  const std::vector<Case> cases = {
      {{"render", no_camera, "-o", path("a.exr")}, {"no-camera.json", "camera", "depth.exr"}, path("a.exr")},
      {{"reference", no_camera, "-o", path("b.exr")}, {"no-camera.json", "camera", "depth.exr"}, path("b.exr")},
      {{"render", geometry, "--gbuffer", path("depth.exr"), "-o", path("c.exr")},
       {"geometry.json", "camera", "depth.exr"},
       path("c.exr")},
      {{"render", camera_and_geometry, "-o", path("d.exr")}, {"camera-geometry.json", "camera", "gbuffer"}, path("d.exr")},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.code, 1) << c.args[1] << ": " << r.err;
    expect_one_line_error(r, c.args[1]);
    for (const auto& m : c.mentions) EXPECT_NE(r.err.find(m), std::string::npos) << "no " << m << " in " << r.err;
    EXPECT_FALSE(fs::exists(c.output)) << c.output;
    std::printf("[ message  ] %s", r.err.c_str());
  }
}

// ---------------------------------------------------------------------------------- bad input

struct BadCase {
  std::string name;
  std::vector<std::string> args;
  std::vector<std::string> mentions;  // what stderr must name
  int code;                           // 1 error, 2 usage error
  std::string output;                 // the path that must not exist afterwards
};

TEST_F(Cli, BadInputWritesNothing) {
  const std::string unknown_key = lecture_variant("unknown-key.json", [](json& j) { j["colour"] = 1; });
  const std::string missing_texture = lecture_variant(
      "missing-texture.json", [](json& j) { j["textures"][1]["path"] = "textures/no-such-texture.png"; });
  const std::string malformed = path("malformed.json");
  std::ofstream(malformed) << "{\"version\": 1, \"eye\": [0, 0, 5],\n";
  const std::string nonexistent = path("no-such-scene.json");
  const std::string unknown_material_key =
      lecture_variant("material-key.json", [](json& j) { j["materials"][2]["shine"] = 3; });
  // A PNG cut short: libpng prints its own "libpng error: ..." to fd 2, which the CLI silences,
  // and OpenImageIO's message runs to several lines, of which the CLI keeps the first.
  const std::string truncated_png = path("truncated.png");
  {
    const std::string whole = slurp(std::string(CLSHADE_SOURCE_DIR) + "/examples/lecture/textures/webgl-logo-512px.png");
    std::ofstream(truncated_png, std::ios::binary) << whole.substr(0, whole.size() / 2);
  }
  const std::string truncated_texture =
      lecture_variant("truncated-texture.json", [&](json& j) { j["textures"][1]["path"] = truncated_png; });
  const std::string negative_intensity =
      lecture_variant("negative.json", [](json& j) { j["lights"][0]["intensity"] = {-1, 0, 0}; });

  std::vector<BadCase> cases;
  auto add = [&](const std::string& name, std::vector<std::string> args, std::vector<std::string> mentions, int code) {
    const fs::path out_dir = dir_ / ("out-" + name);
    fs::create_directories(out_dir);
    std::string output;
    for (auto& a : args)
      if (a.rfind("OUT", 0) == 0) a = output = (out_dir / a.substr(3)).string();
    cases.push_back({name, args, mentions, code, output});
  };
  add("unknown-key", {"render", unknown_key, "-o", "OUTa.png"}, {"unknown-key.json", "colour"}, 1);
  add("unknown-material-key", {"render", unknown_material_key, "-o", "OUTa.png"}, {"material-key.json", "shine"}, 1);
  add("missing-texture", {"render", missing_texture, "-o", "OUTa.png"}, {"missing-texture.json", "no-such-texture.png"},
      1);
  add("malformed", {"render", malformed, "-o", "OUTa.png"}, {"malformed.json"}, 1);
  add("nonexistent", {"render", nonexistent, "-o", "OUTa.png"}, {"no-such-scene.json"}, 1);
  // Not regular files: refused before reading (/dev/zero hung the CLI before).
  add("scene-dev-zero", {"render", "/dev/zero", "-o", "OUTa.png"}, {"/dev/zero", "not a regular file"}, 1);
  add("scene-directory", {"render", dir_.string(), "-o", "OUTa.png"}, {"not a regular file"}, 1);
  add("gbuffer-dev-zero", {"render", kLecture, "--gbuffer", "/dev/zero", "-o", "OUTa.exr"},
      {"/dev/zero", "not a regular file"}, 1);
  add("compare-dev-zero", {"compare", "/dev/zero", "/dev/zero"}, {"/dev/zero", "not a regular file"}, 1);
  add("truncated-png", {"render", truncated_texture, "-o", "OUTa.png"}, {"truncated-texture.json", "textures[1]"}, 1);
  add("negative-intensity", {"render", negative_intensity, "-o", "OUTa.png"}, {"lights[0].intensity", ">= 0"}, 1);
  add("bmp", {"render", kLecture, "-o", "OUTa.bmp"}, {"a.bmp"}, 2);
  add("repeat-0", {"render", kLecture, "-o", "OUTa.png", "--repeat", "0"}, {"--repeat"}, 2);
  add("repeat-junk", {"render", kLecture, "-o", "OUTa.png", "--repeat=3x"}, {"--repeat"}, 2);
  add("unknown-option", {"render", kLecture, "-o", "OUTa.png", "--frobnicate"}, {"--frobnicate"}, 2);
  add("culling-junk", {"render", kLecture, "-o", "OUTa.png", "--culling", "maybe"}, {"--culling", "on or off"}, 2);
  add("precision-junk", {"render", kLecture, "-o", "OUTa.png", "--precision", "exact"}, {"--precision", "schlick-pow"}, 2);
  add("cutoff-negative", {"render", kLecture, "-o", "OUTa.png", "--light-cutoff", "-1e-3"}, {"--light-cutoff", ">= 0"}, 2);
  add("cutoff-infinite", {"render", kLecture, "-o", "OUTa.png", "--light-cutoff", "inf"}, {"--light-cutoff", "finite"}, 2);
  add("cutoff-junk", {"render", kLecture, "-o", "OUTa.png", "--light-cutoff", "1e-3x"}, {"--light-cutoff"}, 2);
  add("flag-with-value", {"render", kLecture, "-o", "OUTa.png", "--stats=yes"}, {"--stats"}, 2);
  add("reference-unknown-key", {"reference", unknown_key, "-o", "OUTr.exr"}, {"unknown-key.json", "colour"}, 1);
  add("gbuffer-malformed", {"gbuffer", malformed, "-o", "OUTg.exr"}, {"malformed.json"}, 1);
  add("gbuffer-png", {"gbuffer", kLecture, "-o", "OUTg.png"}, {"g.png"}, 2);
  add("missing-gbuffer-file", {"render", kLecture, "--gbuffer", path("no-such-g.exr"), "-o", "OUTa.exr"},
      {"no-such-g.exr"}, 1);
  add("missing-output-folder", {"render", kGolden, "-o", path("no-such-folder/a.exr")}, {"no-such-folder"}, 1);
  // render-seq: the output pattern, the shard, and a manifest's errors, all before any frame.
  const std::string seq = lecture_sequence("seq", 3);
  auto seq_variant = [&](const std::string& name, const std::function<void(json&)>& edit) {
    json j = json::parse(slurp(seq));
    edit(j);
    std::ofstream(path(name)) << j.dump(1);
    return path(name);
  };
  add("seq-no-conversion", {"render-seq", seq, "-o", "OUTf.png"}, {"f.png", "one integer conversion"}, 2);
  add("seq-two-conversions", {"render-seq", seq, "-o", "OUTf_%d_%04d.png"}, {"one integer conversion"}, 2);
  add("seq-string-conversion", {"render-seq", seq, "-o", "OUTf_%s.png"}, {"one integer conversion"}, 2);
  add("seq-bare-percent", {"render-seq", seq, "-o", "OUTf_%d_%.png"}, {"one integer conversion"}, 2);
  add("seq-bmp", {"render-seq", seq, "-o", "OUTf_%04d.bmp"}, {"unsupported output type"}, 2);
  add("seq-shard-past-count", {"render-seq", seq, "-o", "OUTf_%04d.png", "--shard", "3/3"}, {"--shard 3/3"}, 2);
  add("seq-shard-junk", {"render-seq", seq, "-o", "OUTf_%04d.png", "--shard", "1"}, {"--shard 1", "I/N"}, 2);
  add("seq-resume-with-value", {"render-seq", seq, "-o", "OUTf_%04d.png", "--resume=yes"}, {"--resume"}, 2);
  add("seq-unknown-frame-key",
      {"render-seq", seq_variant("seq-key.json", [](json& j) { j["frames"][2]["textures"] = json::array(); }), "-o",
       "OUTf_%04d.png"},
      {"seq-key.json: frames[2].textures: not a key of a frame"}, 1);
  add("seq-eye-type",
      {"render-seq", seq_variant("seq-eye.json", [](json& j) { j["frames"][1]["eye"] = {0, 1}; }), "-o", "OUTf_%04d.png"},
      {"seq-eye.json: frames[1].eye: expected an array of 3 numbers"}, 1);
  add("seq-missing-gbuffer",
      {"render-seq", seq_variant("seq-g.json", [](json& j) { j["frames"][2]["gbuffer"] = "no-such-g.exr"; }), "-o",
       "OUTf_%04d.png"},
      {"seq-g.json: frames[2].gbuffer", "no-such-g.exr"}, 1);
  add("seq-negative-intensity",
      {"render-seq", seq_variant("seq-i.json",
                                 [](json& j) {
                                   j["frames"][1]["lights"] = json::parse(
                                       R"([{"type": "point", "position": [0, 1, 0], "intensity": [1, -1, 1]}])");
                                 }),
       "-o", "OUTf_%04d.png"},
      {"seq-i.json: frames[1].lights[0].intensity"}, 1);
  add("seq-missing-scene",
      {"render-seq", seq_variant("seq-s.json", [](json& j) { j["scene"] = "no-such-scene.json"; }), "-o", "OUTf_%04d.png"},
      {"no-such-scene.json"}, 1);
  add("seq-missing-output-folder", {"render-seq", seq, "-o", path("no-such-folder/f_%04d.png")}, {"no-such-folder"}, 1);

  for (const BadCase& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.code, c.code) << c.name << ": " << r.err;
    expect_one_line_error(r, c.name);
    if (c.code == 1) {
      EXPECT_EQ(r.err.rfind("clshade: error: ", 0), 0u) << c.name << ": " << r.err;
    }
    for (const auto& m : c.mentions) EXPECT_NE(r.err.find(m), std::string::npos) << c.name << ": no " << m << " in " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.name << ": stdout is " << r.out;
    if (!c.output.empty()) {
      EXPECT_FALSE(fs::exists(c.output)) << c.name;
      EXPECT_TRUE(fs::is_empty(fs::path(c.output).parent_path())) << c.name << ": something was left in the folder";
    }
  }
  EXPECT_FALSE(fs::exists(path("no-such-folder")));
}

// --------------------------------------------------------------------------------- render-seq

// 24 frames shaded in one run, in 3 shards, and each alone by `render` from its own scene
// file: the same bytes in every frame.
TEST_F(Cli, RenderSeqShardsAndRenderAloneGiveTheSameBytes) {
  const int n = 24;
  const std::string seq = lecture_sequence("seq", n);
  for (const char* d : {"all", "shards", "alone", "scenes"}) fs::create_directories(dir_ / d);
  Result r = run({"render-seq", seq, "-o", path("all/f_%04d.exr")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(quiet_but_for_a_build(r.err)) << r.err;  // no progress line off a terminal
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (int i = 0; i < 3; ++i) {
    std::vector<std::string> args = {"render-seq", seq, "-o", path("shards/f_%04d.exr"), "--shard", std::to_string(i) + "/3"};
    if (i == 0) args.push_back("--json");
    if (i == 1) args.push_back("--stats");
    r = run(args);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(quiet_but_for_a_build(r.err)) << r.err;
    EXPECT_EQ(images_of(dir_ / "shards").size(), size_t(n / 3 * (i + 1)));
    if (i == 0) {  // one JSON object per frame, in order: frames 0, 3, 6, ...
      std::istringstream lines_in(r.out);
      std::string line;
      int count = 0;
      for (; std::getline(lines_in, line); ++count) {
        const json j = json::parse(line);
        EXPECT_EQ(j["frame"], 3 * count);
        EXPECT_EQ(j["width"], 64);
        EXPECT_EQ(j["stats"]["frame"]["pixels"], 64 * 48);
      }
      EXPECT_EQ(count, n / 3);
    }
    if (i == 1) {
      EXPECT_NE(r.out.find("frames[22]  " + path("shards/f_0022.exr")), std::string::npos) << r.out;
      EXPECT_NE(r.out.find("8 shaded, 0 skipped"), std::string::npos) << r.out;
    }
  }
  const auto all = images_of(dir_ / "all"), shards = images_of(dir_ / "shards");
  ASSERT_EQ(all.size(), size_t(n));
  const clshade::Manifest m = clshade::read_manifest(seq);
  const clshade::Scene scene = clshade::load_scene(m.scene);
  std::string previous;
  for (int k = 0; k < n; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "f_%04d.exr", k);
    ASSERT_TRUE(all.count(name)) << name;
    EXPECT_TRUE(shards.count(name) && shards.at(name) == all.at(name)) << name << ": the shards' differs";
    // Files carry no time stamp: the same pixels are the same bytes.
    EXPECT_TRUE(slurp(dir_ / "shards" / name) == slurp(dir_ / "all" / name)) << name << ": the shards' file differs";
    // Each frame alone: its scene as a scene file, shaded by a fresh process.
    const std::string alone = path("scenes/" + std::string(name) + ".json");
    clshade::save_scene(clshade::frame_scene(m, scene, size_t(k)), alone);
    r = run({"render", alone, "-o", path("alone/" + std::string(name))});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(clshade::read_image(path("alone/" + std::string(name))).rgba == all.at(name))
        << name << ": render alone differs";
    EXPECT_TRUE(slurp(path("alone/" + std::string(name))) == slurp(dir_ / "all" / name)) << name << ": render alone's file differs";
    // The frames differ (the eye moves), so equal bytes are not equal by accident.
    if (!previous.empty()) {
      EXPECT_FALSE(all.at(name) == all.at(previous)) << name;
    }
    previous = name;
  }
}

// A run killed while frames are in flight leaves only whole frames (the same bytes as a full
// run's); --resume shades the rest, skips those, and leaves no temporary behind.
TEST_F(Cli, RenderSeqResumeAfterAKillLeavesEveryFrameWhole) {
  const int n = 24;
  const std::string seq = lecture_sequence("seq", n);
  fs::create_directories(dir_ / "ref");
  fs::create_directories(dir_ / "killed");
  Result r = run({"render-seq", seq, "-o", path("ref/f_%04d.exr")});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ref = images_of(dir_ / "ref");
  ASSERT_EQ(ref.size(), size_t(n));

  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string out = path("killed/f_%04d.exr");
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execl(kCli.c_str(), kCli.c_str(), "render-seq", seq.c_str(), "-o", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Killed once a few frames are written: the next is then being shaded or written.
  for (int i = 0; i < 20000; ++i) {
    std::error_code ec;
    size_t whole = 0;
    for (const auto& e : fs::directory_iterator(dir_ / "killed", ec))
      if (e.path().filename().string().find(".tmp-") == std::string::npos) ++whole;
    if (whole >= 3 || waitpid(pid, nullptr, WNOHANG) != 0) break;
    usleep(500);
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);

  size_t left = 0;
  const auto killed = images_of(dir_ / "killed", &left);
  for (const auto& [name, pixels] : killed) {
    ASSERT_TRUE(ref.count(name)) << name;
    EXPECT_TRUE(pixels == ref.at(name)) << name << " is not whole";
  }
  const size_t whole = killed.size();
  std::cout << "[ killed   ] after " << whole << " of " << n << " frames, " << left << " temporary left\n";
  r = run({"render-seq", seq, "-o", path("killed/f_%04d.exr"), "--resume", "--stats"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(n - int(whole)) + " shaded, " + std::to_string(whole) + " skipped"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(images_of(dir_ / "killed", &left) == ref);  // every frame, whole
  EXPECT_EQ(left, 0u);                                     // and no temporary left
  // Nothing left to do: every frame skipped, none written again.
  r = run({"render-seq", seq, "-o", path("killed/f_%04d.exr"), "--resume", "--stats"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("0 shaded, " + std::to_string(n) + " skipped"), std::string::npos) << r.out;
}

// A sequence over a depth G-buffer (positions rebuilt in the kernel from the frame's eye and
// camera) with a frame of a position G-buffer between (the other layout: a renderer of its
// own), each frame the bytes of `render` of its scene alone.
TEST_F(Cli, RenderSeqDepthAndPositionFrames) {
  auto variant = [this](const std::string& name, std::function<void(json&)> edit) { return lecture_variant(name, edit); };
  std::string geometry;
  std::size_t background = 0;
  const std::string scene = make_depth_scene(variant, path("depth.exr"), geometry, background);
  clshade::write_gbuffer(clshade::raycast(clshade::load_scene(geometry)), path("positions.exr"));
  const json frames = json::parse(R"([{}, {"camera": {"fov_deg": 50, "target": [0, 0.2, 0]}},
      {"gbuffer": "positions.exr"}, {"ambient": [0.2, 0.2, 0.2]}])");
  std::ofstream(path("seq.json")) << json({{"scene", "depth.json"}, {"frames", frames}}).dump();
  fs::create_directories(dir_ / "out");
  fs::create_directories(dir_ / "alone");
  Result r = run({"render-seq", path("seq.json"), "-o", path("out/f_%d.exr"), "--stats"});
  ASSERT_EQ(r.code, 0) << r.err;
  const clshade::Manifest m = clshade::read_manifest(path("seq.json"));
  const clshade::Scene base = clshade::load_scene(m.scene);
  std::vector<std::string> files;
  for (size_t k = 0; k < m.frames.size(); ++k) {
    const std::string alone = path("alone/f_" + std::to_string(k) + ".json");
    clshade::save_scene(clshade::frame_scene(m, base, k), alone);
    r = run({"render", alone, "-o", path("alone/f_" + std::to_string(k) + ".exr")});
    ASSERT_EQ(r.code, 0) << r.err;
    files.push_back(slurp(path("out/f_" + std::to_string(k) + ".exr")));
    EXPECT_TRUE(files.back() == slurp(path("alone/f_" + std::to_string(k) + ".exr"))) << "frame " << k;
  }
  // The camera moved the view, the position file is the depth file's frame, the ambient lit it.
  EXPECT_FALSE(files[1] == files[0]);
  EXPECT_FALSE(files[3] == files[0]);
}

// The progress line is for a terminal: under script(1) (a pseudo-terminal; bsdutils, essential
// in Debian) each frame's count is shown and the line ended; redirected, stderr holds nothing
// (RenderSeqShardsAndRenderAloneGiveTheSameBytes).
TEST_F(Cli, RenderSeqProgressOnATerminal) {
  const std::string seq = lecture_sequence("seq", 3);
  fs::create_directories(dir_ / "out");
  const std::string inner = quote(kCli) + " render-seq " + quote(seq) + " -o " + quote(path("out/f_%d.png"));
  const std::string cmd = "script -qec " + quote(inner) + " /dev/null >" + quote(path("tty.txt")) + " 2>&1 </dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string tty = slurp(path("tty.txt"));
  for (int k = 0; k < 3; ++k) {
    const std::string line = "\rclshade: frame " + std::to_string(k + 1) + " of 3 (frames[" + std::to_string(k) + "])";
    EXPECT_NE(tty.find(line), std::string::npos) << tty;
  }
  EXPECT_NE(tty.find("frames[2])   \r\n"), std::string::npos) << tty;  // the line ended (the terminal's CR LF)
  EXPECT_EQ(images_of(dir_ / "out").size(), 3u);
}

// An error at frame 5 (its G-buffer file is not an EXR): exit 1 naming the frame; frames 0-4
// written whole, nothing of frame 5 or after.
TEST_F(Cli, RenderSeqErrorAtAFrameNamesItAndKeepsTheFramesBefore) {
  const std::string seq = lecture_sequence("seq", 8);
  std::ofstream(path("bad.exr")) << "not an OpenEXR file";
  json j = json::parse(slurp(seq));
  j["frames"][5]["gbuffer"] = "bad.exr";
  std::ofstream(seq) << j.dump(1);
  fs::create_directories(dir_ / "out");
  const Result r = run({"render-seq", seq, "-o", path("out/f_%d.png")});
  EXPECT_EQ(r.code, 1);
  // The one error line; a build line may follow it only where the variant was new.
  EXPECT_EQ(r.err.rfind("clshade: error: " + seq + ": frames[5]: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.substr(0, r.err.find('\n')).find("bad.exr"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"f_0.png", "f_1.png", "f_2.png", "f_3.png", "f_4.png"}));
}

// ------------------------------------------------------------------------------------ devices

TEST_F(Cli, Devices) {
  Result r = run({"devices"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(r.out.empty());
  EXPECT_NE(r.out.find('*'), std::string::npos) << "no default marked:\n" << r.out;

  r = run({"devices", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  json j;
  ASSERT_NO_THROW(j = json::parse(r.out)) << r.out;
  ASSERT_TRUE(j.is_array()) << r.out;
  ASSERT_FALSE(j.empty());
  int defaults = 0;
  for (const auto& d : j) {
    ASSERT_TRUE(d.is_object());
    for (const char* key : {"platform", "name", "type", "version", "compute_units"})
      EXPECT_TRUE(d.contains(key)) << key << " missing in " << d.dump();
    defaults += d.value("default", false) ? 1 : 0;
  }
  EXPECT_GE(defaults, 1) << r.out;

  r = run({"devices", "--frobnicate"});
  EXPECT_EQ(r.code, 2);
}

TEST_F(Cli, UnknownDeviceNamesTheDevicesAvailable) {
  const Result list = run({"devices", "--json"});
  ASSERT_EQ(list.code, 0);
  const json devices = json::parse(list.out);
  ASSERT_FALSE(devices.empty());
  const std::string name = devices[0].value("name", "");

  for (const auto& [env, extra] :
       {std::pair<std::string, std::vector<std::string>>{"CLSHADE_DEVICE=no-such-device ", {}},
        {"", {"--device", "no-such-device"}}}) {
    const std::string out = path("a.png");
    std::vector<std::string> args{"render", kLecture, "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const Result r = run(args, env);
    EXPECT_EQ(r.code, 1) << r.err;
    expect_one_line_error(r, "no-such-device");
    EXPECT_EQ(r.err.rfind("clshade: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("no-such-device"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << "does not name the device " << name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

// selftest: one line per case, variant and mode with its error, bound and verdict; exit 0 when
// all pass; --table prints Markdown; a case that does not exist, a bad mode or device is an error.
TEST_F(Cli, Selftest) {
  {
    const Result r = run({"selftest", "--case", "2,11,R1", "--variant", "general", "--random", "1", "--seed", "42"});
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_NE(r.out.find("--seed 42"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("denormals: "), std::string::npos) << r.out;
    for (const std::string id : {"2 ", "11 ", "R1 "}) {
      const auto at = r.out.find("pass " + id);
      ASSERT_NE(at, std::string::npos) << id << ": " << r.out;
      const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
      EXPECT_NE(line.find("general"), std::string::npos) << line;
      EXPECT_NE(line.find(" error "), std::string::npos) << line;
      EXPECT_NE(line.find(" bound "), std::string::npos) << line;
    }
    EXPECT_EQ(r.out.find("FAIL"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("all 3 runs passed"), std::string::npos) << r.out;
  }
  {
    const Result r = run({"selftest", "--table", "--case", "2", "--precision", "precise", "--variant", "general",
                          "--random", "0"});
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.rfind("| case | what | condition number | bound | precise |\n", 0), 0u) << r.out;
    EXPECT_NE(r.out.find("\n| 2 | "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("| formulation |"), std::string::npos) << r.out;
  }
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"selftest", "--case", "99"}, std::vector<std::string>{"selftest", "--precision", "exact"},
        std::vector<std::string>{"selftest", "--variant", "other"}, std::vector<std::string>{"selftest", "--random", "-1"},
        std::vector<std::string>{"selftest", "--seed", "x"}, std::vector<std::string>{"selftest", "extra"}}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args[1] << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const Result r = run({"selftest", "--device", "no-such-device", "--random", "0"});
  EXPECT_EQ(r.code, 1);
  expect_one_line_error(r, "no-such-device");
}

// selftest --precision fp64 (PoCL's CPU device has cl_khr_fp64): one run per case, in the
// general variant whatever --variant (the fp64 kernel is one for every scene).
TEST_F(Cli, SelftestFp64) {
  const Result r = run({"selftest", "--case", "2,R1", "--precision", "fp64", "--random", "1", "--seed", "42"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  for (const std::string id : {"2 ", "R1 "}) {
    const auto at = r.out.find("pass " + id);
    ASSERT_NE(at, std::string::npos) << id << ": " << r.out;
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_NE(line.find("general     fp64"), std::string::npos) << line;
  }
  EXPECT_NE(r.out.find("all 2 runs passed"), std::string::npos) << r.out;
}

// No OpenCL platform at all (the ICD loader pointed at an empty folder of vendors): the message
// says what to install.
TEST_F(Cli, NoPlatformSaysToInstallPocl) {
  const std::string vendors = path("no-vendors");
  fs::create_directories(vendors);
  const std::string out = path("a.png");
  for (const std::vector<std::string>& args : {std::vector<std::string>{"devices"},
                                               std::vector<std::string>{"render", kLecture, "-o", out}}) {
    const Result r = run(args, "OCL_ICD_VENDORS=" + vendors + " ");
    EXPECT_EQ(r.code, 1) << r.err;
    expect_one_line_error(r, "pocl-opencl-icd");
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
