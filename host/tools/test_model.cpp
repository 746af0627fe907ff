// Users' own shading models (docs/CUSTOM-MODELS.md): the scene keys and their errors, the model's
// build (its errors name the user's file and line), the kernel against the model's double build,
// the custom Blinn-Phong against the built-in one, the harness catching the unstable example,
// and clshade::testing's assertion. Kernel builds are few: most tests share the examples'.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "clshade/clshade.hpp"
#include "clshade/judge.hpp"
#include "clshade/model_test.hpp"
#include "clshade/raycast.hpp"
#include "clshade/reference.hpp"
#include "clshade/testing.hpp"
#include "common.hpp"

namespace fs = std::filesystem;
using namespace clshade;

namespace {

const std::string kModels = std::string(CLSHADE_SOURCE_DIR) + "/examples/models";

// A scratch folder with files written into it, removed at the end.
struct Dir {
  fs::path path;
  Dir() {
    path = fs::temp_directory_path() / ("clshade-model-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    fs::create_directories(path);
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

const char* kLambert =
    "// Lambert, for the key tests.\n"
    "//@param gain 0 2\n"
    "//@param steps 1 8 int\n"
    "real3 model(ModelInput in) { return scale3(in.kdT, in.nL * (real)(in.p[0])); }\n";

std::string scene_text(const std::string& params, const std::string& model_path = "m.cl",
                       const std::string& extra = "") {
  return std::string("{\"version\": 1, \"eye\": [0, 0, 4], \"models\": {\"m\": \"") + model_path +
         "\"}, \"materials\": [{\"specular\": \"custom\", \"model\": \"m\", \"params\": " + params + extra +
         "}], \"lights\": [{\"type\": \"point\", \"position\": [1, 2, 3]}], "
         "\"geometry\": {\"width\": 8, \"height\": 6, \"objects\": [{\"type\": \"sphere\"}]}}";
}

// The InputError of loading `scene`, its key and message.
std::string error_of(const std::string& path, std::string* key = nullptr) {
  try {
    load_scene(path);
  } catch (const InputError& e) {
    if (key) *key = e.key();
    return e.what();
  }
  return "";
}

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun cli(const std::string& args) {
  Dir d;
  const std::string out = (d.path / "o").string(), err = (d.path / "e").string();
  const std::string cmd = std::string(CLSHADE_CLI) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  std::ostringstream o, e;
  o << std::ifstream(out).rdbuf();
  e << std::ifstream(err).rdbuf();
  r.out = o.str();
  r.err = e.str();
  return r;
}

}  // namespace

TEST(ModelKeys, ParamsModelsAndDeclarations) {
  Dir d;
  d.write("m.cl", kLambert);
  const Scene s = load_scene(d.write("s.json", scene_text("[1.5, 3]")));
  ASSERT_EQ(s.models.size(), 1u);
  const CustomModel& m = s.models.at("m");
  ASSERT_EQ(m.params.size(), 2u);
  EXPECT_EQ(m.params[0].name, "gain");
  EXPECT_EQ(m.params[1].hi, 8);
  EXPECT_TRUE(m.params[1].integer);
  EXPECT_FALSE(m.bound.has_value());
  EXPECT_EQ(s.materials[0].specular, SpecularModel::Custom);
  EXPECT_EQ(s.materials[0].params[1], 3);
  EXPECT_EQ(s.materials[0].params[2], 0);  // missing ones are 0
  // Saved and read back: the same model file (absolute) and numbers.
  const std::string again = d.write("again.json", scene_to_json(s));
  const Scene t = load_scene(again);
  EXPECT_EQ(t.models.at("m").source, m.source);
  EXPECT_EQ(t.materials[0].params, s.materials[0].params);
}

TEST(ModelKeys, ErrorsNameTheKey) {
  Dir d;
  d.write("m.cl", kLambert);
  std::string key;
  EXPECT_NE(error_of(d.write("a.json", scene_text("[2.5, 3]")), &key).find("gain"), std::string::npos);
  EXPECT_EQ(key, "materials[0].params[0]");
  error_of(d.write("b.json", scene_text("[1, 2.5]")), &key);  // an integer parameter
  EXPECT_EQ(key, "materials[0].params[1]");
  error_of(d.write("c.json", scene_text("[1]")), &key);  // steps missing: 0, outside [1, 8]
  EXPECT_EQ(key, "materials[0].params[1]");
  error_of(d.write("e.json", scene_text("[1, 2, 0.5]")), &key);  // beyond the declared two
  EXPECT_EQ(key, "materials[0].params[2]");
  error_of(d.write("f.json", scene_text("[1, 2, 3, 4, 5, 6, 7, 8, 9]")), &key);
  EXPECT_EQ(key, "materials[0].params");
  EXPECT_NE(error_of(d.write("g.json", scene_text("[1, 2]", "missing.cl")), &key).find("not found"), std::string::npos);
  EXPECT_EQ(key, "models.m");
  std::string other = scene_text("[1, 2]");
  other.replace(other.find("\"model\": \"m\""), 12, "\"model\": \"zz\"");
  error_of(d.write("h.json", other), &key);  // no such model
  EXPECT_EQ(key, "materials[0].model");
  // A declaration that does not parse: the model file and its line.
  d.write("bad.cl", "// ok\n//@param gain 0\nreal3 model(ModelInput in) { return in.kdT; }\n");
  const std::string why = error_of(d.write("i.json", scene_text("[1]", "bad.cl")), &key);
  EXPECT_EQ(key, "line 2") << why;
  EXPECT_NE(why.find("bad.cl"), std::string::npos) << why;
}

// A model that does not compile is the model file's error, at its line; a branch on a lane
// value does not compile in the float build.
TEST(ModelBuild, ErrorsNameTheFileAndLine) {
  Dir d;
  d.write("m.cl", "//@param gain 0 2\n\nreal3 model(ModelInput in) {\n  return undefined_name;\n}\n");
  const Scene s = load_scene(d.write("s.json", scene_text("[1]")));
  try {
    Renderer r(test::context(), s, kernel_config(s, test::context(), Variant::General));
    FAIL() << "built";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "line 4") << e.what();
    EXPECT_NE(e.file().find("m.cl"), std::string::npos) << e.what();
  }
}

// The examples' custom Blinn-Phong gives the built-in Blinn-Phong's image within the stated
// bound (judge.hpp, sizes from the built-in scene's reference), in the specialised variant.
TEST(ModelBlinnPhong, MatchesTheBuiltIn) {
  const Scene custom = load_scene(kModels + "/blinn_phong/scene.json");
  const Scene builtin = load_scene(kModels + "/blinn_phong/builtin.json");
  const GBuffer g = scene_gbuffer(custom);
  std::vector<std::uint8_t> near;
  std::vector<double> sizes, jumps;
  ReferenceOptions o;
  o.near_discontinuity = &near;
  o.term_size = &sizes;
  o.jump = &jumps;
  const ImageD ref = reference_shade(builtin, g, o);
  Renderer r(test::context(), custom);
  Image k(g.width, g.height);
  std::fill(k.rgba.begin(), k.rgba.end(), NAN);
  r.shade(g, k);
  JudgeInputs in;
  in.near = &near;
  in.jumps = &jumps;
  in.sizes = &sizes;
  const Judgement j = judge_image(ref, k, {}, in);
  EXPECT_TRUE(j.pass) << j.describe(ref, k);
  EXPECT_GT(j.checked, g.pixels() / 2);
}

// The unstable example fails its test with a line naming the case and the pixel; its fixed
// form passes (the scene's own frame: the model's float and double builds, both variants).
TEST(ModelHarness, CatchesTheUnstableExample) {
  const std::string dir = kModels + "/unstable_beckmann/";
  const CliRun bad = cli("test-model " + dir + "scene.json --random 0 --no-stiff");
  EXPECT_EQ(bad.code, 1) << bad.out << bad.err;
  bool named = false;
  std::istringstream lines(bad.out);
  for (std::string line; std::getline(lines, line);)
    named |= line.rfind("scene ", 0) == 0 && line.find("at pixel (") != std::string::npos &&
             line.find("FAIL") != std::string::npos;
  EXPECT_TRUE(named) << bad.out;
  EXPECT_NE(bad.err.find("failed"), std::string::npos) << bad.err;
  const CliRun good = cli("test-model " + dir + "fixed.json --random 0 --no-stiff");
  EXPECT_EQ(good.code, 0) << good.out << good.err;
}

// A model that returns a non-finite value on finite inputs fails, in its double build already.
TEST(ModelHarness, NonFiniteFails) {
  Dir d;
  d.write("m.cl", "//@param gain 0 2\nreal3 model(ModelInput in) { return splat3(in.nL / (in.nL - in.nL)); }\n");
  const Scene s = load_scene(d.write("s.json", scene_text("[1]")));
  const GBuffer g = scene_gbuffer(s);
  ModelTestOptions o;
  o.random = 0;
  o.stiff = false;
  o.variants = {Variant::General};
  const ModelTestReport r = test_model(test::context(), s, &g, o);
  EXPECT_FALSE(r.pass);
  ASSERT_FALSE(r.cases.empty());
  EXPECT_TRUE(std::isinf(r.cases[0].worst_ratio)) << r.cases[0].line();
  EXPECT_NE(r.cases[0].line().find("non-finite"), std::string::npos) << r.cases[0].line();
}

// clshade::testing's assertion over the Oren-Nayar example's frame, with a C++ twin of the
// model as a second reference.
TEST(ModelHarness, GoogleTestHelperWithATwin) {
  const std::map<std::string, ModelTwin> twins = {{"oren_nayar", [](const ModelInputs& in) {
                                                     const double s2 = in.p[0] * in.p[0];
                                                     const double A = 1 - 0.5 * s2 / (s2 + 0.33);
                                                     const double B = 0.45 * s2 / (s2 + 0.09);
                                                     const double LV = in.L[0] * in.V[0] + in.L[1] * in.V[1] +
                                                                       in.L[2] * in.V[2];
                                                     const double t =
                                                         std::max(LV - in.nL * in.nV, 0.0) / std::max(in.nL, in.nV);
                                                     const double f = in.nL * (A + B * t);
                                                     return Vec3{in.kdT[0] * f, in.kdT[1] * f, in.kdT[2] * f};
                                                   }}};
  ModelTestOptions o;
  o.random = 0;
  o.stiff = false;
  o.variants = {Variant::General};
  o.twins = &twins;
  EXPECT_TRUE(clshade::testing::ModelPasses(kModels + "/oren_nayar/scene.json", o));
  // The twin's line is there: a report with both references.
  const Scene s = load_scene(kModels + "/oren_nayar/scene.json");
  const GBuffer g = scene_gbuffer(s);
  const ModelTestReport r = test_model(test::context(), s, &g, o);
  ASSERT_EQ(r.cases.size(), 2u);
  EXPECT_EQ(r.cases[1].reference, "twin");
  EXPECT_TRUE(r.pass) << r.cases[0].line() << "\n" << r.cases[1].line();
}

// Two models never share a program, and an edit of a model's source rebuilds.
TEST(ModelBuild, SourceHashInTheOptions) {
  Dir d;
  d.write("m.cl", kLambert);
  Scene s = load_scene(d.write("s.json", scene_text("[1, 2]")));
  const KernelConfig a = kernel_config(s, test::context(), Variant::General);
  s.models.at("m").source += "\n// an edit\n";
  const KernelConfig b = kernel_config(s, test::context(), Variant::General);
  EXPECT_NE(a.build_options(), b.build_options());
  EXPECT_NE(a.build_options().find("-DN_CUSTOM=1"), std::string::npos);
  // Without custom models, no custom option at all (the kernel of such a scene is unchanged).
  Scene plain = s;
  plain.models.clear();
  plain.materials[0] = Material{};
  EXPECT_EQ(kernel_config(plain, test::context()).build_options().find("CUSTOM"), std::string::npos);
}
