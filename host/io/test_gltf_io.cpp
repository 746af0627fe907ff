// SPEC s.4's "gltf_lights": a hand-made file whose lights were worked out by hand (nested,
// rotated, scaled nodes, a matrix, an unreached node), the same as a .glb, z_up, the scene
// file's key, every error of SPEC s.4, the falloff keys of the scene file, and a file that
// Blender wrote (tests/data/gltf).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace clshade;

namespace {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("clshade-gltf-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// Node 0 (a root): T (1, 2, 3), 90 degrees about y, scale 2, children 1 and 2. Node 1: T (1, 0, 0),
// the point light. Node 2: a matrix (T (0, 1, 0), -90 degrees about x: -z to -y), the spot.
// Node 3 (a root): -45 degrees about x, the sun. Node 4: in no scene, its light not taken.
// By hand: R_y(90) takes x to -z and -z to -x. Point: (1, 2, 3) + 2 R_y (1, 0, 0) = (1, 2, 1).
// Spot: (1, 2, 3) + 2 R_y (0, 1, 0) = (1, 4, 3), direction R_y (0, -1, 0) = (0, -1, 0). Sun:
// R_x(-45) (0, 0, -1) = (0, -1, -1) / sqrt 2.
json base() {
  return json::parse(R"({
    "asset": {"version": "2.0", "generator": "by hand"},
    "scene": 0,
    "scenes": [{"nodes": [0, 3]}],
    "nodes": [
      {"name": "root", "translation": [1, 2, 3], "rotation": [0, 0.7071067811865476, 0, 0.7071067811865476],
       "scale": [2, 2, 2], "children": [1, 2]},
      {"name": "point", "translation": [1, 0, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
      {"name": "spot", "matrix": [1, 0, 0, 0,  0, 0, -1, 0,  0, 1, 0, 0,  0, 1, 0, 1],
       "extensions": {"KHR_lights_punctual": {"light": 1}}},
      {"name": "sun", "rotation": [-0.3826834323650898, 0, 0, 0.9238795325112867],
       "extensions": {"KHR_lights_punctual": {"light": 2}}},
      {"name": "unreached", "extensions": {"KHR_lights_punctual": {"light": 0}}}
    ],
    "extensions": {"KHR_lights_punctual": {"lights": [
      {"type": "point", "color": [1, 0.5, 0.25], "intensity": 4, "range": 10},
      {"type": "spot", "intensity": 2, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
      {"type": "directional", "color": [0.5, 0.5, 0.5], "intensity": 3, "range": 7}
    ]}},
    "buffers": [{"uri": "no-such-file.bin", "byteLength": 1000}],
    "images": [{"uri": "no-such-image.png"}]
  })");
}

void expect_vec(const Vec3& got, const Vec3& want, const std::string& what) {
  for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-12) << what << " [" << k << "]";
}

void expect_base_lights(const std::vector<Light>& l, bool z_up) {
  ASSERT_EQ(l.size(), 3u);
  auto map = [&](Vec3 v) { return z_up ? Vec3{v[0], -v[2], v[1]} : v; };
  const double h = std::sqrt(0.5);
  for (const Light& x : l) EXPECT_EQ(x.falloff, Falloff::Gltf);
  EXPECT_EQ(l[0].type, LightType::Point);
  expect_vec(l[0].position, map({1, 2, 1}), "point position");
  expect_vec(l[0].intensity, {4, 2, 1}, "point intensity");
  EXPECT_EQ(l[0].range, 10);
  EXPECT_EQ(l[1].type, LightType::Spot);
  expect_vec(l[1].position, map({1, 4, 3}), "spot position");
  expect_vec(l[1].direction, map({0, -1, 0}), "spot direction");
  expect_vec(l[1].intensity, {2, 2, 2}, "spot intensity");
  EXPECT_TRUE(std::isinf(l[1].range));
  EXPECT_NEAR(l[1].inner_cone_deg, 0.2 * 180 / M_PI, 1e-12);
  EXPECT_NEAR(l[1].outer_cone_deg, 0.5 * 180 / M_PI, 1e-12);
  EXPECT_EQ(l[2].type, LightType::Directional);
  expect_vec(l[2].direction, map({0, -h, -h}), "sun direction");
  expect_vec(l[2].intensity, {1.5, 1.5, 1.5}, "sun intensity");
  EXPECT_TRUE(std::isinf(l[2].range)) << "a directional light's range is ignored";
}

// A .glb of the JSON: header, JSON chunk (padded with spaces to 4 bytes), then a BIN chunk that
// is never read.
std::string glb_of(const std::string& text) {
  std::string j = text;
  while (j.size() % 4) j += ' ';
  const std::string bin(16, '\xff');
  auto u32 = [](std::uint32_t v) {
    std::string s(4, '\0');
    for (int k = 0; k < 4; ++k) s[size_t(k)] = char((v >> (8 * k)) & 0xff);
    return s;
  };
  const std::uint32_t total = 12 + 8 + std::uint32_t(j.size()) + 8 + std::uint32_t(bin.size());
  return "glTF" + u32(2) + u32(total) + u32(std::uint32_t(j.size())) + "JSON" + j + u32(std::uint32_t(bin.size())) +
         std::string("BIN\0", 4) + bin;
}

TEST(GltfLights, NestedNodesByHand) {
  TempDir dir;
  const std::string path = dir.file("lights.gltf");
  write_bytes(path, base().dump(2));
  expect_base_lights(load_gltf_lights(path, false), false);
  expect_base_lights(load_gltf_lights(path, true), true);
}

TEST(GltfLights, GlbSameAsGltf) {
  TempDir dir;
  const std::string path = dir.file("lights.glb");
  write_bytes(path, glb_of(base().dump()));
  expect_base_lights(load_gltf_lights(path, false), false);
}

// Without "scenes", every root node (no one's child): node 4 is then taken too.
TEST(GltfLights, NoScenesTakesEveryRoot) {
  TempDir dir;
  json j = base();
  j.erase("scenes");
  j.erase("scene");
  const std::string path = dir.file("roots.gltf");
  write_bytes(path, j.dump());
  const std::vector<Light> l = load_gltf_lights(path, false);
  ASSERT_EQ(l.size(), 4u);
  expect_vec(l[3].position, {0, 0, 0}, "node 4");
}

// The scene file's "gltf_lights": its lights after the scene's own; round trip through JSON.
TEST(GltfLights, SceneKey) {
  TempDir dir;
  write_bytes(dir.file("l.gltf"), base().dump());
  const std::string scene = R"({"version": 1, "eye": [0, 0, 5], "materials": [{}], "gbuffer": "g.exr",
    "lights": [{"type": "point", "position": [0, 0, 1]}],
    "gltf_lights": {"path": "l.gltf", "z_up": true}})";
  const Scene s = parse_scene(scene, "s.json", dir.file(""), false);
  ASSERT_EQ(s.lights.size(), 4u);
  EXPECT_EQ(s.lights[0].falloff, Falloff::Lecture);
  expect_base_lights({s.lights.begin() + 1, s.lights.end()}, true);
  const Scene again = parse_scene(scene_to_json(s), "again.json", dir.file(""), false);
  ASSERT_EQ(again.lights.size(), 4u);
  expect_base_lights({again.lights.begin() + 1, again.lights.end()}, true);
  try {
    parse_scene(R"({"version": 1, "eye": [0, 0, 5], "materials": [{}], "gbuffer": "g.exr",
                    "gltf_lights": {"path": "absent.gltf"}})", "s.json", dir.file(""), false);
    ADD_FAILURE() << "a missing glTF file was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "s.json");
    EXPECT_EQ(e.key(), "gltf_lights.path");
  }
}

struct BadCase {
  const char* what;
  std::function<void(json&)> change;
  const char* key;
  const char* says;
};

// Every error of SPEC s.4: one line naming the file and the key.
TEST(GltfLights, ErrorsNameFileAndKey) {
  const std::vector<BadCase> cases = {
      {"light index out of range", [](json& j) { j["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = 7; },
       "nodes[1].extensions.KHR_lights_punctual.light", "7 is out of range (3 lights)"},
      {"node index out of range (scene)", [](json& j) { j["scenes"][0]["nodes"][1] = 9; }, "scenes[0].nodes[1]",
       "9 is out of range (5 nodes)"},
      {"node index out of range (child)", [](json& j) { j["nodes"][0]["children"][0] = 5; }, "nodes[0].children[0]",
       "5 is out of range (5 nodes)"},
      {"scene index out of range", [](json& j) { j["scene"] = 1; }, "scene", "1 is out of range (1 scene)"},
      {"matrix and TRS", [](json& j) { j["nodes"][2]["scale"] = {1, 1, 1}; }, "nodes[2].matrix", "not both"},
      {"shared child", [](json& j) { j["nodes"][3]["children"] = {1}; }, "nodes[3].children[0]",
       "node 1 is reached twice"},
      {"cycle", [](json& j) { j["nodes"][1]["children"] = {0}; }, "nodes[1].children[0]", "node 0 is reached twice"},
      {"root listed twice", [](json& j) { j["scenes"][0]["nodes"] = {0, 0}; }, "scenes[0].nodes[1]",
       "node 0 is reached twice"},
      {"zero quaternion", [](json& j) { j["nodes"][3]["rotation"] = {0, 0, 0, 0}; }, "nodes[3].rotation",
       "non-zero quaternion"},
      {"spot without spot", [](json& j) { j["extensions"]["KHR_lights_punctual"]["lights"][1].erase("spot"); },
       "extensions.KHR_lights_punctual.lights[1].spot", "needs its \"spot\" object"},
      {"inner >= outer",
       [](json& j) { j["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["innerConeAngle"] = 0.5; },
       "extensions.KHR_lights_punctual.lights[1].spot.innerConeAngle", "below outerConeAngle"},
      {"outer beyond pi/2",
       [](json& j) { j["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["outerConeAngle"] = 1.6; },
       "extensions.KHR_lights_punctual.lights[1].spot.outerConeAngle", "(0, pi/2]"},
      {"range 0", [](json& j) { j["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = 0; },
       "extensions.KHR_lights_punctual.lights[0].range", "expected a number > 0"},
      {"range negative", [](json& j) { j["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = -1; },
       "extensions.KHR_lights_punctual.lights[0].range", "expected a number > 0"},
      {"zero direction (spot)", [](json& j) { j["nodes"][0]["scale"] = {2, 0, 2}; }, "nodes[2]", "is zero"},
      {"zero direction (sun)", [](json& j) { j["nodes"][3]["scale"] = {1, 1, 0}; }, "nodes[3]", "is zero"},
      {"unknown light type", [](json& j) { j["extensions"]["KHR_lights_punctual"]["lights"][0]["type"] = "area"; },
       "extensions.KHR_lights_punctual.lights[0].type", "expected \"point\""},
      {"negative intensity", [](json& j) { j["extensions"]["KHR_lights_punctual"]["lights"][2]["intensity"] = -1; },
       "extensions.KHR_lights_punctual.lights[2].intensity", ">= 0"},
      {"not glTF 2", [](json& j) { j["asset"]["version"] = "1.0"; }, "asset.version", "not a glTF 2.0 file"},
      {"no asset", [](json& j) { j.erase("asset"); }, "asset.version", "not a glTF 2.0 file"},
      {"short matrix", [](json& j) { j["nodes"][2]["matrix"] = {1, 0, 0}; }, "nodes[2].matrix",
       "expected an array of 16 numbers"},
  };
  TempDir dir;
  const std::string path = dir.file("bad.gltf");
  for (const BadCase& c : cases) {
    json j = base();
    c.change(j);
    write_bytes(path, j.dump());
    try {
      load_gltf_lights(path, false);
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.file(), path) << c.what;
      EXPECT_EQ(e.key(), c.key) << c.what << ": " << msg;
      EXPECT_NE(msg.find(c.says), std::string::npos) << c.what << ": " << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << c.what << ": one line";
    }
  }
  // Not glTF at all: malformed JSON, a JSON array, a .glb of another version or cut short.
  for (const std::string& bytes : {std::string("not json"), std::string("[1, 2]"), glb_of("{}").replace(4, 1, "\x01"),
                                   glb_of(base().dump()).substr(0, 40)}) {
    write_bytes(path, bytes);
    try {
      load_gltf_lights(path, false);
      ADD_FAILURE() << "accepted: " << bytes.substr(0, 20);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(std::string(e.what()).find("glTF"), std::string::npos) << e.what();
    }
  }
}

// The scene file's falloff keys (SPEC s.1): the other falloff's keys are errors; the cone's
// range is checked with the other fields.
TEST(GltfLights, FalloffKeysOfTheSceneFile) {
  auto error_of = [](const std::string& light) -> std::string {
    try {
      parse_scene(R"({"version": 1, "eye": [0, 0, 5], "materials": [{}], "gbuffer": "g.exr", "lights": [)" + light +
                      "]}",
                  "s.json", "", false);
    } catch (const InputError& e) {
      return e.key() + ": " + e.problem();
    }
    return "";
  };
  EXPECT_EQ(error_of(R"({"type": "point", "position": [0, 0, 1], "falloff": "gltf"})"), "");
  EXPECT_EQ(error_of(R"({"type": "directional", "direction": [0, 0, -1], "falloff": "gltf"})"), "");
  EXPECT_EQ(error_of(R"({"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "falloff": "gltf",
                        "inner_cone_deg": 10, "outer_cone_deg": 20, "range": 3})"), "");
  EXPECT_NE(error_of(R"({"type": "point", "position": [0, 0, 1], "falloff": "gltf", "attenuation": [1, 0, 0]})")
                .find("lights[0].attenuation: not a key of a light with \"falloff\": \"gltf\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "falloff": "gltf",
                        "cutoff_deg": 20})").find("lights[0].cutoff_deg"), std::string::npos);
  EXPECT_NE(error_of(R"({"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "falloff": "gltf",
                        "exponent": 2})").find("lights[0].exponent"), std::string::npos);
  EXPECT_NE(error_of(R"({"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "inner_cone_deg": 2})")
                .find("lights[0].inner_cone_deg: not a key of a light with \"falloff\": \"lecture\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "falloff": "gltf",
                        "inner_cone_deg": 20, "outer_cone_deg": 20})").find("lights[0].inner_cone_deg: expected an angle below"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "falloff": "gltf",
                        "outer_cone_deg": 91})").find("lights[0].outer_cone_deg"), std::string::npos);
  EXPECT_NE(error_of(R"({"type": "point", "position": [0, 0, 1], "falloff": "glTF"})").find("lights[0].falloff"),
            std::string::npos);
}

// A file from another tool: Blender 3.4's exporter (tests/data/gltf/README.md). Read with z_up,
// each light is where Blender's own matrix_world puts it (blender_lights.expected.json), e.g.
// by hand: Lamp = Rig's (1, 2, 0.5) + R_z(30) (2 (1, 0, 1)) = (2.7320508, 3, 2.5). The nodes are
// nested three deep (Rig > Arm > Spot), rotated and scaled. Intensities: the exporter's
// conversion of Blender's watts, W / (4 pi) 683 for point and spot lights and 683 W for a sun
// (it says so in its source), times the colour; cones: outer = spot_size / 2, inner = outer
// (1 - spot_blend). The file holds float32 values: positions to 1e-5, directions to 1e-6.
TEST(GltfLights, BlenderFile) {
  const std::string dir = std::string(CLSHADE_SOURCE_DIR) + "/tests/data/gltf/";
  std::ifstream in(dir + "blender_lights.expected.json");
  ASSERT_TRUE(in);
  const json expected = json::parse(in);
  const auto& want = expected["lights"];
  for (const char* name : {"blender_lights.gltf", "blender_lights.glb"}) {
    const std::vector<Light> got = load_gltf_lights(dir + name, true);
    ASSERT_EQ(got.size(), want.size()) << name;
    // Ascending node index: Spot (node 0), Lamp (node 2), Sun (node 4).
    const std::vector<std::string> order = {"Spot", "Lamp", "Sun"};
    for (size_t i = 0; i < got.size(); ++i) {
      const json* w = nullptr;
      for (const json& e : want)
        if (e["name"] == order[i]) w = &e;
      ASSERT_NE(w, nullptr);
      const Light& l = got[i];
      const std::string what = std::string(name) + " " + order[i];
      const std::string type = (*w)["type"];
      EXPECT_EQ(l.type, type == "POINT" ? LightType::Point : type == "SPOT" ? LightType::Spot : LightType::Directional)
          << what;
      EXPECT_EQ(l.falloff, Falloff::Gltf);
      for (size_t k = 0; k < 3; ++k) {
        if (l.type != LightType::Directional) {
          EXPECT_NEAR(l.position[k], (*w)["position"][k].get<double>(), 1e-5) << what;
        }
        if (l.type != LightType::Point) {
          EXPECT_NEAR(l.direction[k], (*w)["direction"][k].get<double>(), 1e-6) << what;
        }
      }
      const double watts = (*w)["energy"];
      const double scale = l.type == LightType::Directional ? 683 * watts : watts / (4 * M_PI) * 683;
      for (size_t k = 0; k < 3; ++k)
        EXPECT_NEAR(l.intensity[k], scale * (*w)["color"][k].get<double>(), 1e-6 * scale) << what;
      if (l.type == LightType::Spot) {
        const double outer = (*w)["spot_size"].get<double>() / 2, blend = (*w)["spot_blend"];
        EXPECT_NEAR(l.outer_cone_deg, outer * 180 / M_PI, 1e-5) << what;
        EXPECT_NEAR(l.inner_cone_deg, outer * (1 - blend) * 180 / M_PI, 1e-5) << what;
      }
      EXPECT_TRUE(std::isinf(l.range)) << what;
    }
    EXPECT_NEAR(got[1].position[0], 2.7320508, 1e-6);
    EXPECT_NEAR(got[1].position[1], 3, 1e-6);
    EXPECT_NEAR(got[1].position[2], 2.5, 1e-6);
  }
}

}  // namespace
