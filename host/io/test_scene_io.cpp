// Scene files (SPEC s.4) and textures (SPEC s.3): the golden scenes, defaults, every kind of bad
// input, the JSON round trip, the sRGB transfer functions and texture decoding.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace clshade;

namespace {

const std::string kGolden = CLSHADE_GOLDEN_DIR;

// A fresh folder under the system's temporary directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("clshade-scene-io-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Writes an image with OpenImageIO in the given pixel type from values already in that type.
template <typename T>
void write_image(const std::string& path, int w, int h, int nc, OIIO::TypeDesc type, const std::vector<T>& data) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, nc, type);
  // The values given are straight (unassociated) alpha: OIIO must not un-premultiply them.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(type, data.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

// ---------------------------------------------------------------------------------------------
// Scene equality, field by field, so a failure says which field differs.

void expect_same(const Texture& a, const Texture& b, const std::string& where) {
  SCOPED_TRACE(where);
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.filter, b.filter);
  EXPECT_EQ(a.wrap, b.wrap);
  EXPECT_EQ(a.flip_y, b.flip_y);
  EXPECT_EQ(a.color_space, b.color_space);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.texels, b.texels);
}

void expect_same(const Material& a, const Material& b, const std::string& where) {
  SCOPED_TRACE(where);
  EXPECT_EQ(a.ka, b.ka);
  EXPECT_EQ(a.kd, b.kd);
  EXPECT_EQ(a.ks, b.ks);
  EXPECT_EQ(a.shininess, b.shininess);
  EXPECT_EQ(a.specular, b.specular);
  EXPECT_EQ(a.texture0, b.texture0);
  EXPECT_EQ(a.texture1, b.texture1);
  EXPECT_EQ(a.mix, b.mix);
  EXPECT_EQ(a.lit, b.lit);
  EXPECT_EQ(a.roughness, b.roughness);
  EXPECT_EQ(a.f0, b.f0);
  EXPECT_EQ(a.light_map.texture, b.light_map.texture);
  EXPECT_EQ(a.light_map.uv, b.light_map.uv);
  EXPECT_EQ(a.light_map.strength, b.light_map.strength);
  EXPECT_EQ(a.normal_map.texture, b.normal_map.texture);
  EXPECT_EQ(a.normal_map.scale, b.normal_map.scale);
  EXPECT_EQ(a.normal_map.green_down, b.normal_map.green_down);
  EXPECT_EQ(a.bump_map.texture, b.bump_map.texture);
  EXPECT_EQ(a.bump_map.scale, b.bump_map.scale);
}

// Fields that do not apply to a light's type are not in the file, so they are not compared.
void expect_same(const Light& a, const Light& b, const std::string& where) {
  SCOPED_TRACE(where);
  ASSERT_EQ(a.type, b.type);
  if (a.type != LightType::Directional) {
    EXPECT_EQ(a.position, b.position);
    EXPECT_EQ(a.attenuation, b.attenuation);
    EXPECT_EQ(a.range, b.range);
  }
  if (a.type != LightType::Point) {
    EXPECT_EQ(a.direction, b.direction);
  }
  EXPECT_EQ(a.intensity, b.intensity);
  if (a.type == LightType::Spot) {
    EXPECT_EQ(a.cutoff_deg, b.cutoff_deg);
    EXPECT_EQ(a.exponent, b.exponent);
  }
}

void expect_same(const Object& a, const Object& b, const std::string& where) {
  SCOPED_TRACE(where);
  ASSERT_EQ(a.type, b.type);
  switch (a.type) {
    case ObjectType::Sphere:
      EXPECT_EQ(a.center, b.center);
      EXPECT_EQ(a.radius, b.radius);
      break;
    case ObjectType::Plane:
      EXPECT_EQ(a.point, b.point);
      EXPECT_EQ(a.normal, b.normal);
      EXPECT_EQ(a.u_axis, b.u_axis);
      break;
    case ObjectType::Box:
      EXPECT_EQ(a.min, b.min);
      EXPECT_EQ(a.max, b.max);
      break;
  }
  EXPECT_EQ(a.material, b.material);
}

void expect_same(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.eye, b.eye);
  EXPECT_EQ(a.ambient, b.ambient);
  EXPECT_EQ(a.background, b.background);
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (std::size_t i = 0; i < a.textures.size(); ++i) expect_same(a.textures[i], b.textures[i], "textures[" + std::to_string(i) + "]");
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (std::size_t i = 0; i < a.materials.size(); ++i) expect_same(a.materials[i], b.materials[i], "materials[" + std::to_string(i) + "]");
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (std::size_t i = 0; i < a.lights.size(); ++i) expect_same(a.lights[i], b.lights[i], "lights[" + std::to_string(i) + "]");
  ASSERT_EQ(a.geometry.has_value(), b.geometry.has_value());
  if (a.geometry) {
    const Geometry &ga = *a.geometry, &gb = *b.geometry;
    EXPECT_EQ(ga.width, gb.width);
    EXPECT_EQ(ga.height, gb.height);
    EXPECT_EQ(ga.camera.fov_deg, gb.camera.fov_deg);
    EXPECT_EQ(ga.camera.target, gb.camera.target);
    EXPECT_EQ(ga.camera.up, gb.camera.up);
    ASSERT_EQ(ga.objects.size(), gb.objects.size());
    for (std::size_t i = 0; i < ga.objects.size(); ++i) expect_same(ga.objects[i], gb.objects[i], "objects[" + std::to_string(i) + "]");
  }
  EXPECT_EQ(a.gbuffer, b.gbuffer);
  ASSERT_EQ(a.camera.has_value(), b.camera.has_value());
  if (a.camera) {
    EXPECT_EQ(a.camera->fov_deg, b.camera->fov_deg);
    EXPECT_EQ(a.camera->target, b.camera->target);
    EXPECT_EQ(a.camera->up, b.camera->up);
  }
}

// A scene that uses every feature, with values that do not print short (1/3, 0.1).
Scene rich_scene() {
  Scene s;
  s.eye = {0.1, 1.0 / 3.0, 5};
  s.ambient = {0.05, 0.06, 0.07};
  s.background = {0.02, 0.02, 0.03};
  Texture t0;
  t0.path = "textures/a.png";
  t0.filter = Filter::Linear;
  t0.wrap = Wrap::Mirror;
  t0.flip_y = false;
  t0.color_space = ColorSpace::Raw;
  Texture t1;
  t1.path = "/abs/b.exr";
  t1.wrap = Wrap::Clamp;
  s.textures = {t0, t1};
  Material m0;
  m0.ka = {0.1, 0.2, 0.3};
  m0.kd = {0.4, 0.5, 0.6};
  m0.ks = {0.7, 0.8, 0.9};
  m0.shininess = 1e6;
  m0.specular = SpecularModel::CookTorrance;
  m0.texture0 = 0;
  m0.texture1 = 1;
  m0.mix = 0.25;
  m0.lit = false;
  m0.roughness = 0.3;
  m0.f0 = {0.9, 0.8, 0.7};
  Material m1;
  m1.specular = SpecularModel::None;
  m1.texture1 = 1;
  Material m2;
  m2.specular = SpecularModel::BlinnPhong;
  m2.shininess = 0;
  s.materials = {m0, m1, m2};
  Light point;
  point.position = {2, 2, 2};
  point.intensity = {1e30, 1, 0};
  point.attenuation = {0, 0.1, 0.01};
  Light dir;
  dir.type = LightType::Directional;
  dir.direction = {0, -1, -1};
  dir.intensity = {0.3, 0.3, 0.3};
  Light spot;
  spot.type = LightType::Spot;
  spot.position = {0, 3, 0};
  spot.direction = {0, -1, 1e-30};
  spot.cutoff_deg = 30;
  spot.exponent = 8;
  spot.range = 7.25;
  Light spot180 = spot;
  spot180.cutoff_deg = 180;
  spot180.exponent = 0;
  spot180.range = INFINITY;  // no range: nothing written, infinite on reading
  s.lights = {point, dir, spot, spot180};
  Geometry g;
  g.width = 1920;
  g.height = 1080;
  g.camera.fov_deg = 45.5;
  g.camera.target = {0, 0.5, 0};
  g.camera.up = {0, 0, 1};
  Object sphere;
  sphere.center = {1, 2, 3};
  sphere.radius = 0.1;
  sphere.material = 2;
  Object plane;
  plane.type = ObjectType::Plane;
  plane.point = {0, -1, 0};
  plane.normal = {0, 2, 0};
  plane.u_axis = {1, 0, 1};
  Object box;
  box.type = ObjectType::Box;
  box.min = {-1, -2, -3};
  box.max = {1, 2, 3.5};
  box.material = 1;
  g.objects = {sphere, plane, box};
  s.geometry = g;
  return s;
}

// The smallest valid scene, as JSON, for the bad-input cases to break one key at a time.
json base_json() {
  return json::parse(R"({
    "version": 1, "eye": [0, 0, 5],
    "textures": [{"path": "a.png"}, {"path": "b.png"}],
    "materials": [{"texture0": 0}, {"specular": "cook-torrance"}],
    "lights": [{"type": "point", "position": [1, 2, 3]},
               {"type": "directional", "direction": [0, -1, 0]},
               {"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "cutoff_deg": 30}],
    "gbuffer": "g.exr"})");
}

json geometry_json() {
  return json::parse(R"({"version": 1, "eye": [0, 0, 5], "materials": [{}],
    "geometry": {"width": 8, "height": 4,
                 "objects": [{"type": "sphere"}, {"type": "plane"}, {"type": "box"}]}})");
}

// Parses `text` as "bad.json" and expects an InputError naming the file and `key`, with
// `fragment` in its message.
void expect_rejected(const std::string& text, const std::string& key, const std::string& fragment = "") {
  SCOPED_TRACE("expected key " + key);
  try {
    parse_scene(text, "bad.json", "", false);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), "bad.json") << what;
    EXPECT_EQ(e.key(), key) << what;
    EXPECT_NE(what.find("bad.json"), std::string::npos) << what;
    if (!key.empty()) {
      EXPECT_NE(what.find(key), std::string::npos) << what;
    }
    EXPECT_NE(what.find(fragment), std::string::npos) << what << "\n(expected to contain \"" << fragment << "\")";
  }
}

void expect_json_rejected(const json& j, const std::string& key, const std::string& fragment = "") {
  expect_rejected(j.dump(), key, fragment);
}

// Applies `edit` to a copy of `base` and expects it rejected.
void expect_edit_rejected(json base, const std::function<void(json&)>& edit, const std::string& key,
                          const std::string& fragment = "") {
  edit(base);
  expect_json_rejected(base, key, fragment);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The golden scenes.

TEST(GoldenScenes, Lecture) {
  const std::string path = kGolden + "/lecture/scene.json";
  const Scene s = load_scene(path);
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.eye, (Vec3{3.2, 2.4, 4.5}));
  EXPECT_EQ(s.ambient, (Vec3{0.1, 0.1, 0.1}));
  EXPECT_EQ(s.background, (Vec3{0.02, 0.02, 0.03}));
  EXPECT_FALSE(s.geometry.has_value());
  EXPECT_TRUE(fs::path(s.gbuffer).is_absolute());
  EXPECT_TRUE(fs::equivalent(s.gbuffer, kGolden + "/lecture/gbuffer.exr")) << s.gbuffer;

  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].type, LightType::Point);
  EXPECT_EQ(s.lights[0].position, (Vec3{2, 2, 2}));
  EXPECT_EQ(s.lights[0].attenuation, (Vec3{1, 0.1, 0.01}));
  EXPECT_EQ(s.lights[1].type, LightType::Directional);
  EXPECT_EQ(s.lights[1].direction, (Vec3{0, -1, -1}));
  EXPECT_EQ(s.lights[1].intensity, (Vec3{0.3, 0.3, 0.3}));

  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].texture0, 0);
  EXPECT_EQ(s.materials[0].texture1, 1);
  EXPECT_EQ(s.materials[0].shininess, 32);
  EXPECT_EQ(s.materials[0].specular, SpecularModel::Phong);
  const Material& m = s.materials[1];
  EXPECT_EQ(m.kd, (Vec3{0.7, 0.7, 0.9}));
  EXPECT_EQ(m.ks, (Vec3{0.6, 0.6, 0.6}));
  EXPECT_EQ(m.shininess, 64);
  EXPECT_EQ(m.specular, SpecularModel::BlinnPhong);
  EXPECT_EQ(m.texture0, 0);
  EXPECT_EQ(m.texture1, -1);
  EXPECT_EQ(m.mix, 0.5);
  EXPECT_TRUE(m.lit);

  ASSERT_EQ(s.textures.size(), 2u);
  EXPECT_EQ(s.textures[0].path, "textures/stone-128px.jpg");
  EXPECT_EQ(s.textures[0].color_space, ColorSpace::SRGB);
  EXPECT_EQ(s.textures[0].width, 128);
  EXPECT_EQ(s.textures[0].height, 128);
  EXPECT_EQ(s.textures[0].texels.size(), 128u * 128u * 4u);
  EXPECT_FALSE(s.textures[1].color_space.has_value());
  EXPECT_EQ(s.textures[1].width, 512);
  EXPECT_EQ(s.textures[1].height, 512);
  EXPECT_EQ(s.textures[1].texels.size(), 512u * 512u * 4u);
  EXPECT_NO_THROW(validate_scene(s));
}

TEST(GoldenScenes, Many7) {
  const Scene s = load_scene(kGolden + "/many7/scene.json");
  EXPECT_EQ(s.eye, (Vec3{0, 3.5, 8.5}));
  ASSERT_EQ(s.lights.size(), 7u);
  for (const Light& l : s.lights) {
    EXPECT_EQ(l.type, LightType::Point);
    EXPECT_EQ(l.attenuation, (Vec3{1, 0.2, 0.05}));
  }
  EXPECT_EQ(s.lights[6].position, (Vec3{4.384775161743164, 0.35314376437444195, -5.505349159240723}));
  EXPECT_EQ(s.lights[6].intensity, (Vec3{0.23615970725153312, 0.27479034749067527, 0.3098805301309108}));
  ASSERT_EQ(s.materials.size(), 4u);
  EXPECT_EQ(s.materials[2].ka, (Vec3{0.8, 0.3, 0.2}));
  EXPECT_EQ(s.materials[2].shininess, 128);
  EXPECT_EQ(s.materials[2].texture0, -1);
  EXPECT_EQ(s.materials[2].texture1, -1);
  EXPECT_EQ(s.materials[3].texture0, 1);
  ASSERT_EQ(s.textures.size(), 2u);
  EXPECT_EQ(s.textures[0].width, 128);
  EXPECT_EQ(s.textures[1].width, 512);
  EXPECT_TRUE(fs::equivalent(s.gbuffer, kGolden + "/many7/gbuffer.exr"));
}

TEST(GoldenScenes, RoundTripThroughJson) {
  for (const char* name : {"lecture", "many7"}) {
    SCOPED_TRACE(name);
    const std::string dir = kGolden + "/" + name;
    const Scene a = load_scene(dir + "/scene.json");
    const Scene b = parse_scene(scene_to_json(a), "again.json", dir);
    expect_same(a, b);
  }
}

// ---------------------------------------------------------------------------------------------
// Defaults (SPEC s.3 and s.4).

TEST(SceneDefaults, AppliedToEveryOmittedKey) {
  const Scene s = parse_scene(R"({"version": 1, "eye": [0, 0, 1], "materials": [{}],
      "textures": [{"path": "t.png"}],
      "lights": [{"type": "point", "position": [1, 1, 1]},
                 {"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0]}],
      "gbuffer": "/data/g.exr"})",
                              "min.json", "/somewhere", false);
  EXPECT_EQ(s.source, "min.json");
  EXPECT_EQ(s.ambient, (Vec3{0, 0, 0}));
  EXPECT_EQ(s.background, (Vec3{0, 0, 0}));
  EXPECT_EQ(s.gbuffer, "/data/g.exr");  // absolute: as it is

  const Material& m = s.materials.at(0);
  EXPECT_EQ(m.ka, (Vec3{1, 1, 1}));
  EXPECT_EQ(m.kd, (Vec3{1, 1, 1}));
  EXPECT_EQ(m.ks, (Vec3{0, 0, 0}));
  EXPECT_EQ(m.shininess, 1);
  EXPECT_EQ(m.specular, SpecularModel::Phong);
  EXPECT_EQ(m.texture0, -1);
  EXPECT_EQ(m.texture1, -1);
  EXPECT_EQ(m.mix, 0.5);
  EXPECT_TRUE(m.lit);
  EXPECT_EQ(m.roughness, 0.5);
  EXPECT_EQ(m.f0, (Vec3{0.04, 0.04, 0.04}));

  const Texture& t = s.textures.at(0);
  EXPECT_EQ(t.path, "t.png");
  EXPECT_EQ(t.filter, Filter::Nearest);
  EXPECT_EQ(t.wrap, Wrap::Repeat);
  EXPECT_TRUE(t.flip_y);
  EXPECT_FALSE(t.color_space.has_value());
  EXPECT_TRUE(t.texels.empty());  // not loaded

  for (const Light& l : s.lights) {
    EXPECT_EQ(l.intensity, (Vec3{1, 1, 1}));
    EXPECT_EQ(l.attenuation, (Vec3{1, 0, 0}));
    EXPECT_EQ(l.cutoff_deg, 180);
    EXPECT_EQ(l.exponent, 0);
  }
}

TEST(SceneDefaults, EmptyListsAndGeometry) {
  const Scene s = parse_scene(geometry_json().dump(), "geo.json", "", false);
  EXPECT_TRUE(s.lights.empty());
  EXPECT_TRUE(s.textures.empty());
  EXPECT_TRUE(s.gbuffer.empty());
  ASSERT_TRUE(s.geometry.has_value());
  const Geometry& g = *s.geometry;
  EXPECT_EQ(g.width, 8);
  EXPECT_EQ(g.height, 4);
  EXPECT_EQ(g.camera.fov_deg, 60);
  EXPECT_EQ(g.camera.target, (Vec3{0, 0, 0}));
  EXPECT_EQ(g.camera.up, (Vec3{0, 1, 0}));
  ASSERT_EQ(g.objects.size(), 3u);
  EXPECT_EQ(g.objects[0].type, ObjectType::Sphere);
  EXPECT_EQ(g.objects[0].radius, 1);
  EXPECT_EQ(g.objects[1].type, ObjectType::Plane);
  EXPECT_EQ(g.objects[1].u_axis, (Vec3{1, 0, 0}));
  EXPECT_EQ(g.objects[2].type, ObjectType::Box);
  for (const Object& o : g.objects) EXPECT_EQ(o.material, 0);
}

TEST(SceneDefaults, RelativePathsResolvedAgainstTheSceneFolder) {
  const Scene s = parse_scene(R"({"version": 1, "eye": [0, 0, 1], "materials": [{}], "gbuffer": "sub/g.exr"})",
                              "x.json", "/base/dir", false);
  EXPECT_EQ(fs::path(s.gbuffer), fs::path("/base/dir/sub/g.exr"));
  const Scene r = parse_scene(R"({"version": 1, "eye": [0, 0, 1], "materials": [{}], "gbuffer": "g.exr"})", "x.json",
                              "rel", false);
  EXPECT_EQ(fs::path(r.gbuffer), fs::absolute("rel/g.exr"));
}

// ---------------------------------------------------------------------------------------------
// Bad input: every error names the file and the key.

TEST(SceneErrors, MalformedJson) {
  expect_rejected("{\"version\": 1,\n \"eye\": [0, 0, 5],, }", "", "line 2");
  expect_rejected("", "", "malformed JSON");
  expect_rejected("[1, 2, 3]", "", "expected a scene");
  expect_rejected(R"({"version": 1, "eye": [1e400, 0, 0], "materials": [{}], "gbuffer": "g"})", "", "overflow");
}

TEST(SceneErrors, DuplicateKey) {
  expect_rejected(R"({"version": 1, "eye": [0, 0, 5], "materials": [{}, {"ka": [1, 1, 1], "ka": [0, 0, 0]}],
                      "gbuffer": "g"})",
                  "materials[1].ka", "twice");
}

TEST(SceneErrors, UnknownAndInapplicableKeys) {
  const json b = base_json();
  expect_edit_rejected(b, [](json& j) { j["colour"] = 1; }, "colour", "not a key of a scene");
  expect_edit_rejected(b, [](json& j) { j["lights"][0]["direction"] = {0, -1, 0}; }, "lights[0].direction",
                       "not a key of a point light");
  expect_edit_rejected(b, [](json& j) { j["lights"][1]["cutoff_deg"] = 30; }, "lights[1].cutoff_deg",
                       "not a key of a directional light");
  expect_edit_rejected(b, [](json& j) { j["lights"][1]["attenuation"] = {1, 0, 0}; }, "lights[1].attenuation",
                       "not a key of a directional light");
  expect_edit_rejected(b, [](json& j) { j["lights"][1]["range"] = 5; }, "lights[1].range",
                       "not a key of a directional light");
  expect_edit_rejected(b, [](json& j) { j["lights"][0]["range"] = "far"; }, "lights[0].range", "expected a number");
  expect_edit_rejected(b, [](json& j) { j["lights"][2]["colour"] = 1; }, "lights[2].colour", "not a key of a spot light");
  expect_edit_rejected(b, [](json& j) { j["materials"][1]["shine"] = 1; }, "materials[1].shine", "not a key of a material");
  expect_edit_rejected(b, [](json& j) { j["textures"][1]["mipmap"] = true; }, "textures[1].mipmap", "not a key of a texture");
  const json g = geometry_json();
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][1]["radius"] = 1; }, "geometry.objects[1].radius",
                       "not a key of a plane");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][0]["normal"] = {0, 1, 0}; },
                       "geometry.objects[0].normal", "not a key of a sphere");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][2]["center"] = {0, 1, 0}; },
                       "geometry.objects[2].center", "not a key of a box");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["camera"] = {{"fov", 30}}; }, "geometry.camera.fov",
                       "not a key of a camera");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["depth"] = 3; }, "geometry.depth", "not a key of geometry");
}

TEST(SceneErrors, WrongTypes) {
  const json b = base_json();
  expect_edit_rejected(b, [](json& j) { j["eye"] = "origin"; }, "eye", "expected an array of 3 numbers");
  expect_edit_rejected(b, [](json& j) { j["eye"] = {0, 0}; }, "eye", "got an array of 2 values");
  expect_edit_rejected(b, [](json& j) { j["ambient"] = {0, 0, 0, 1}; }, "ambient", "expected an array of 3 numbers");
  expect_edit_rejected(b, [](json& j) { j["background"] = {0, "0", 0}; }, "background", "expected an array of 3 numbers");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["shininess"] = "32"; }, "materials[0].shininess",
                       "expected a number");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["lit"] = 1; }, "materials[0].lit", "expected true or false");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["texture0"] = 0.5; }, "materials[0].texture0",
                       "expected an integer");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["specular"] = "gouraud"; }, "materials[0].specular",
                       "\"blinn-phong\"");
  expect_edit_rejected(b, [](json& j) { j["materials"] = json::object(); }, "materials", "expected an array");
  expect_edit_rejected(b, [](json& j) { j["materials"][0] = 3; }, "materials[0]", "expected a material");
  expect_edit_rejected(b, [](json& j) { j["lights"][0]["type"] = "area"; }, "lights[0].type", "\"directional\"");
  expect_edit_rejected(b, [](json& j) { j["textures"][0]["filter"] = "cubic"; }, "textures[0].filter", "\"nearest\"");
  expect_edit_rejected(b, [](json& j) { j["textures"][0]["wrap"] = "edge"; }, "textures[0].wrap", "\"mirror\"");
  expect_edit_rejected(b, [](json& j) { j["textures"][0]["color_space"] = "sRGB"; }, "textures[0].color_space",
                       "\"srgb\"");
  expect_edit_rejected(b, [](json& j) { j["textures"][0]["flip_y"] = "yes"; }, "textures[0].flip_y", "true or false");
  expect_edit_rejected(b, [](json& j) { j["textures"][0]["path"] = 7; }, "textures[0].path", "expected a non-empty string");
  expect_edit_rejected(b, [](json& j) { j["gbuffer"] = ""; }, "gbuffer", "expected a non-empty string");
  const json g = geometry_json();
  expect_edit_rejected(g, [](json& j) { j["geometry"]["width"] = 8.5; }, "geometry.width", "expected an integer");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][0]["type"] = "cone"; }, "geometry.objects[0].type",
                       "\"sphere\"");
}

TEST(SceneErrors, MissingRequiredKeys) {
  const json b = base_json();
  expect_edit_rejected(b, [](json& j) { j.erase("version"); }, "version", "missing");
  expect_edit_rejected(b, [](json& j) { j.erase("eye"); }, "eye", "missing");
  expect_edit_rejected(b, [](json& j) { j.erase("materials"); }, "materials", "missing");
  expect_edit_rejected(b, [](json& j) { j["materials"] = json::array(); }, "materials", "at least one material");
  expect_edit_rejected(b, [](json& j) { j["lights"][0].erase("type"); }, "lights[0].type", "missing");
  expect_edit_rejected(b, [](json& j) { j["lights"][0].erase("position"); }, "lights[0].position",
                       "a point light needs");
  expect_edit_rejected(b, [](json& j) { j["lights"][1].erase("direction"); }, "lights[1].direction", "missing");
  expect_edit_rejected(b, [](json& j) { j["lights"][2].erase("direction"); }, "lights[2].direction",
                       "a spot light needs");
  expect_edit_rejected(b, [](json& j) { j["lights"][2].erase("position"); }, "lights[2].position", "missing");
  expect_edit_rejected(b, [](json& j) { j["textures"][1].erase("path"); }, "textures[1].path", "missing");
  const json g = geometry_json();
  expect_edit_rejected(g, [](json& j) { j["geometry"].erase("width"); }, "geometry.width", "missing");
  expect_edit_rejected(g, [](json& j) { j["geometry"].erase("height"); }, "geometry.height", "missing");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][0].erase("type"); }, "geometry.objects[0].type",
                       "missing");
}

TEST(SceneErrors, GeometryOrGbufferExactlyOne) {
  json both = base_json();
  both["geometry"] = geometry_json()["geometry"];
  expect_json_rejected(both, "gbuffer", "not both");
  json neither = base_json();
  neither.erase("gbuffer");
  expect_json_rejected(neither, "", "\"geometry\" or a \"gbuffer\"");
}

TEST(SceneErrors, OutOfRange) {
  const json b = base_json();
  expect_edit_rejected(b, [](json& j) { j["version"] = 2; }, "version", "expected 1");
  expect_edit_rejected(b, [](json& j) { j["lights"][0]["attenuation"] = {1, -0.1, 0}; }, "lights[0].attenuation",
                       ">= 0");
  expect_edit_rejected(b, [](json& j) { j["lights"][2]["attenuation"] = {1, 0, -1}; }, "lights[2].attenuation",
                       ">= 0");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["shininess"] = -1; }, "materials[0].shininess",
                       ">= 0, got -1");
  expect_edit_rejected(b, [](json& j) { j["lights"][2]["exponent"] = -2; }, "lights[2].exponent", ">= 0");
  for (double r : {0.0, -1.0})
    expect_edit_rejected(b, [&](json& j) { j["lights"][0]["range"] = r; }, "lights[0].range", "expected a number > 0");
  for (double cutoff : {-1.0, 90.5, 179.0, 181.0})
    expect_edit_rejected(b, [&](json& j) { j["lights"][2]["cutoff_deg"] = cutoff; }, "lights[2].cutoff_deg",
                         "[0, 90] or exactly 180");
  for (double roughness : {0.0, -0.5})
    expect_edit_rejected(b, [&](json& j) { j["materials"][1]["roughness"] = roughness; }, "materials[1].roughness",
                         "> 0");
  for (double mix : {-0.01, 1.01})
    expect_edit_rejected(b, [&](json& j) { j["materials"][0]["mix"] = mix; }, "materials[0].mix", "[0, 1]");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["texture0"] = 2; }, "materials[0].texture0",
                       "the scene has 2 textures");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["texture1"] = -1; }, "materials[0].texture1", ">= 0");
  expect_edit_rejected(b, [](json& j) { j["lights"][1]["direction"] = {0, 0, 0}; }, "lights[1].direction",
                       "non-zero length");
  expect_edit_rejected(b, [](json& j) { j["lights"][2]["direction"] = {0, 0, 0}; }, "lights[2].direction",
                       "non-zero length");
  const json g = geometry_json();
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][1]["material"] = 1; }, "geometry.objects[1].material",
                       "material index");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["width"] = 0; }, "geometry.width", "[1, ");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["height"] = -3; }, "geometry.height", "[1, ");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][0]["radius"] = 0; }, "geometry.objects[0].radius", "> 0");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][1]["normal"] = {0, 0, 0}; },
                       "geometry.objects[1].normal", "non-zero");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][1]["u_axis"] = {0, 3, 0}; },
                       "geometry.objects[1].u_axis", "parallel");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["objects"][2]["max"] = {1, -1, 1}; }, "geometry.objects[2].max",
                       "above min");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["camera"] = {{"fov_deg", 180}}; }, "geometry.camera.fov_deg",
                       "(0, 180)");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["camera"] = {{"target", {0, 0, 5}}}; }, "geometry.camera.target",
                       "other than the eye");
  expect_edit_rejected(g, [](json& j) { j["geometry"]["camera"] = {{"up", {0, 0, -2}}}; }, "geometry.camera.up",
                       "parallel");
}

TEST(SceneErrors, ValidExtremesAccepted) {
  json b = base_json();
  b["lights"][2]["cutoff_deg"] = 180;
  b["lights"][2]["exponent"] = 0;
  b["lights"][0]["attenuation"] = {0, 0, 0};
  b["materials"][0]["shininess"] = 0;
  b["materials"][0]["mix"] = 1;
  b["materials"][0]["texture1"] = 1.0;  // an integral float is an integer
  b["lights"][0]["intensity"] = {1e30, 1e30, 1e30};
  const Scene s = parse_scene(b.dump(), "ok.json", "", false);
  EXPECT_EQ(s.materials[0].texture1, 1);
  b["lights"][2]["cutoff_deg"] = 0;
  EXPECT_NO_THROW(parse_scene(b.dump(), "ok.json", "", false));
  b["lights"][2]["cutoff_deg"] = 90;
  EXPECT_NO_THROW(parse_scene(b.dump(), "ok.json", "", false));
  b["lights"] = json::array();  // ambient only
  EXPECT_NO_THROW(parse_scene(b.dump(), "ok.json", "", false));
}

TEST(SceneErrors, MissingAndUnreadableTextures) {
  TempDir dir;
  json j = base_json();
  j["textures"] = {{{"path", "present.png"}}, {{"path", "missing.png"}}};
  write_image<std::uint8_t>(dir.file("present.png"), 1, 1, 3, OIIO::TypeDesc::UINT8, {1, 2, 3});
  write_text(dir.file("scene.json"), j.dump());
  try {
    load_scene(dir.file("scene.json"));
    ADD_FAILURE() << "a missing texture was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(dir.file("scene.json")), std::string::npos) << what;
    EXPECT_EQ(e.key(), "textures[1].path");
    EXPECT_NE(what.find("textures[1].path"), std::string::npos) << what;
    EXPECT_NE(what.find("missing.png"), std::string::npos) << what;
  }

  write_text(dir.file("missing.png"), "not an image");
  try {
    load_scene(dir.file("scene.json"));
    ADD_FAILURE() << "an unreadable texture was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.key(), "textures[1].path") << what;
    EXPECT_NE(what.find("missing.png"), std::string::npos) << what;
  }

  // With both present the scene loads; the relative paths were taken against its folder.
  write_image<std::uint8_t>(dir.file("missing.png"), 2, 1, 3, OIIO::TypeDesc::UINT8, {1, 2, 3, 4, 5, 6});
  const Scene s = load_scene(dir.file("scene.json"));
  EXPECT_EQ(s.textures[1].width, 2);
  EXPECT_EQ(fs::path(s.gbuffer), fs::absolute(dir.path() / "g.exr"));
}

TEST(SceneErrors, UnreadableSceneFile) {
  TempDir dir;
  try {
    load_scene(dir.file("nope.json"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.json"), std::string::npos);
  }
}

// A device, a directory or an empty file is refused before it is read: /dev/zero would never
// end (issue: it hung the CLI for a minute).
TEST(SceneErrors, NotARegularFileIsRefusedBeforeReading) {
  TempDir dir;
  const std::string empty = dir.file("empty.json");
  { std::ofstream(empty).flush(); }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"/dev/zero", "not a regular file"}, {dir.path().string(), "not a regular file"}, {empty, "at least 2 bytes"}};
  for (const auto& [path, why] : cases) {
    try {
      load_scene(path);
      ADD_FAILURE() << path;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// validate_scene on scenes built in code.

TEST(ValidateScene, ChecksRangesAndTexels) {
  Scene s = rich_scene();
  s.source = "code";
  for (Texture& t : s.textures) {
    t.width = 2;
    t.height = 3;
    t.texels.assign(2 * 3 * 4, 0.5);
  }
  EXPECT_NO_THROW(validate_scene(s));

  auto expect_invalid = [](const Scene& bad, const std::string& key) {
    try {
      validate_scene(bad);
      ADD_FAILURE() << "accepted; expected an error on " << key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_EQ(e.file(), "code");
    }
  };
  Scene bad = s;
  bad.textures[1].texels.pop_back();
  expect_invalid(bad, "textures[1]");
  bad = s;
  bad.textures[0].width = 0;
  bad.textures[0].texels.clear();
  expect_invalid(bad, "textures[0]");
  bad = s;
  bad.textures[0].texels[5] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(bad, "textures[0]");
  bad = s;
  bad.eye[1] = std::numeric_limits<double>::infinity();
  expect_invalid(bad, "eye");
  bad = s;
  bad.materials[2].texture0 = 7;
  expect_invalid(bad, "materials[2].texture0");
  bad = s;
  bad.lights[0].attenuation[2] = -1e-9;
  expect_invalid(bad, "lights[0].attenuation");
  bad = s;
  bad.lights[2].cutoff_deg = 100;
  expect_invalid(bad, "lights[2].cutoff_deg");
  bad = s;
  bad.gbuffer = "/g.exr";  // with geometry too
  expect_invalid(bad, "gbuffer");
  bad = s;
  bad.geometry->objects[0].material = 3;
  expect_invalid(bad, "geometry.objects[0].material");
  bad = s;
  bad.materials.clear();
  expect_invalid(bad, "materials");

  // A scene whose G-buffer comes from memory has neither geometry nor a gbuffer path: valid.
  Scene memory = s;
  memory.geometry.reset();
  EXPECT_NO_THROW(validate_scene(memory));
}

// ---------------------------------------------------------------------------------------------
// Round trip: scene -> JSON -> scene.

TEST(SceneRoundTrip, EveryFieldSurvives) {
  const Scene a = rich_scene();
  const std::string text = scene_to_json(a);
  const Scene b = parse_scene(text, "rt.json", "", false);
  expect_same(a, b);
  // Every key is written out, defaults included.
  const json j = json::parse(text);
  EXPECT_EQ(j["materials"][1]["mix"], 0.5);
  EXPECT_EQ(j["materials"][1]["roughness"], 0.5);
  EXPECT_FALSE(j["materials"][1].contains("texture0"));
  EXPECT_EQ(j["lights"][0]["attenuation"].size(), 3u);
  EXPECT_FALSE(j["lights"][1].contains("position"));
  EXPECT_EQ(j["textures"][1]["filter"], "nearest");
  EXPECT_EQ(j["geometry"]["camera"]["up"], json({0, 0, 1}));
  EXPECT_FALSE(j.contains("gbuffer"));
}

TEST(SceneRoundTrip, GbufferSceneAndSaveScene) {
  TempDir dir;
  Scene a = rich_scene();
  a.geometry.reset();
  a.textures.clear();
  for (Material& m : a.materials) m.texture0 = m.texture1 = -1;
  a.gbuffer = dir.file("g.exr");
  const std::string path = dir.file("saved.json");
  save_scene(a, path);
  const Scene b = load_scene(path);
  expect_same(a, b);
  EXPECT_EQ(b.source, path);
  // Only the scene file is left: the temporary was renamed over it.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);

  // A scene that would not load back is not written, and the old file is kept.
  Scene bad = a;
  bad.ambient[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(save_scene(bad, path), InputError);
  EXPECT_NO_THROW(load_scene(path));
  EXPECT_THROW(save_scene(a, dir.file("no/such/folder/s.json")), Error);
}

// ---------------------------------------------------------------------------------------------
// The top-level camera of a depth G-buffer (SPEC s.5).

TEST(SceneCamera, DefaultsAndValues) {
  json j = base_json();
  j["camera"] = json::object();
  Scene s = parse_scene(j.dump(), "cam.json", "", false);
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->fov_deg, 60);  // geometry.camera's defaults
  EXPECT_EQ(s.camera->target, (Vec3{0, 0, 0}));
  EXPECT_EQ(s.camera->up, (Vec3{0, 1, 0}));
  j["camera"] = {{"fov_deg", 39.6}, {"target", {1, 2, 3}}, {"up", {0, 0, 1}}};
  s = parse_scene(j.dump(), "cam.json", "", false);
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->fov_deg, 39.6);
  EXPECT_EQ(s.camera->target, (Vec3{1, 2, 3}));
  EXPECT_EQ(s.camera->up, (Vec3{0, 0, 1}));
  // Without the key: no camera (a G-buffer with positions needs none).
  EXPECT_FALSE(parse_scene(base_json().dump(), "cam.json", "", false).camera.has_value());
}

TEST(SceneCamera, Errors) {
  // SPEC s.5: a camera key without a gbuffer is an error, with geometry as well (its camera is
  // geometry.camera).
  json geo = geometry_json();
  geo["camera"] = json::object();
  expect_json_rejected(geo, "camera", "\"gbuffer\"");
  const json b = base_json();
  expect_edit_rejected(b, [](json& j) { j["camera"] = {{"fov", 30}}; }, "camera.fov", "not a key of a camera");
  expect_edit_rejected(b, [](json& j) { j["camera"] = 3; }, "camera", "expected a camera");
  expect_edit_rejected(b, [](json& j) { j["camera"] = {{"fov_deg", 180}}; }, "camera.fov_deg", "(0, 180)");
  expect_edit_rejected(b, [](json& j) { j["camera"] = {{"fov_deg", "wide"}}; }, "camera.fov_deg", "expected a number");
  expect_edit_rejected(b, [](json& j) { j["camera"] = {{"target", {0, 0, 5}}}; }, "camera.target", "other than the eye");
  expect_edit_rejected(b, [](json& j) { j["camera"] = {{"up", {0, 0, -2}}}; }, "camera.up", "not parallel");
  expect_edit_rejected(b, [](json& j) { j["camera"] = {{"up", {0, 0, 0}}}; }, "camera.up", "non-zero length");
  // The same checks for a scene built in code; the message is one line.
  Scene s = parse_scene(b.dump(), "code.json", "", false);
  s.textures.clear();  // validate_scene wants loaded texels
  for (Material& m : s.materials) m.texture0 = m.texture1 = -1;
  s.camera = Camera{};
  EXPECT_NO_THROW(validate_scene(s));
  s.gbuffer.clear();
  s.geometry = parse_scene(geometry_json().dump(), "geo.json", "", false).geometry;
  try {
    validate_scene(s);
    ADD_FAILURE() << "a camera without a gbuffer was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "camera");
    EXPECT_EQ(e.file(), "code.json");
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  EXPECT_THROW(save_scene(s, "/nonexistent-dir/never.json"), InputError);
}

TEST(SceneCamera, RoundTripsThroughJsonAndSaveScene) {
  TempDir dir;
  Scene a = parse_scene(base_json().dump(), "cam.json", dir.path().string(), false);
  a.camera = Camera{};
  a.camera->fov_deg = 1.0 / 3.0 * 100;
  a.camera->target = {0.1, -0.2, 1e-30};
  a.camera->up = {0, 0, 1};
  const std::string text = scene_to_json(a);
  const json j = json::parse(text);
  ASSERT_TRUE(j.contains("camera"));
  EXPECT_EQ(j["camera"]["up"], json({0, 0, 1}));
  EXPECT_EQ(j["camera"].size(), 3u);  // every key written out
  expect_same(a, parse_scene(text, "again.json", dir.path().string(), false));
  const std::string path = dir.file("cam.json");
  save_scene(a, path);
  std::ifstream in(path);
  std::stringstream back;
  back << in.rdbuf();
  expect_same(a, parse_scene(back.str(), path, dir.path().string(), false));
  // A scene without a camera writes none.
  a.camera.reset();
  EXPECT_FALSE(json::parse(scene_to_json(a)).contains("camera"));
}

// ---------------------------------------------------------------------------------------------
// The sRGB transfer functions (IEC 61966-2-1).

TEST(SrgbTransfer, KnownValues) {
  EXPECT_EQ(srgb_to_linear(0), 0);
  EXPECT_DOUBLE_EQ(srgb_to_linear(1), 1);
  EXPECT_NEAR(srgb_to_linear(0.5), 0.21404114048223255, 1e-15);
  EXPECT_DOUBLE_EQ(srgb_to_linear(0.04045), 0.04045 / 12.92);  // the toe includes its end
  EXPECT_DOUBLE_EQ(srgb_to_linear(0.02), 0.02 / 12.92);
  EXPECT_EQ(linear_to_srgb(0), 0);
  EXPECT_DOUBLE_EQ(linear_to_srgb(1), 1);
  EXPECT_NEAR(linear_to_srgb(0.21404114048223255), 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(linear_to_srgb(0.0031308), 0.0031308 * 12.92);
  EXPECT_NEAR(linear_to_srgb(0.18), 0.46135612950044164, 1e-15);
}

TEST(SrgbTransfer, InverseRoundTrips) {
  for (int k = 0; k <= 1000; ++k) {
    const double x = k / 1000.0;
    EXPECT_NEAR(linear_to_srgb(srgb_to_linear(x)), x, 1e-14) << x;
    EXPECT_NEAR(srgb_to_linear(linear_to_srgb(x)), x, 1e-14) << x;
  }
}

// ---------------------------------------------------------------------------------------------
// Texture decoding (SPEC s.3).

namespace {

Texture load(const std::string& path, std::optional<ColorSpace> space) {
  Texture t;
  t.path = path;
  t.color_space = space;
  load_texture(t, path);
  return t;
}

// Texel (x, y) of row-major RGBA, row 0 the image's top row.
const double* texel(const Texture& t, int x, int y) { return &t.texels[(std::size_t(y) * t.width + x) * 4]; }

}  // namespace

TEST(TextureLoad, Png8BitRgb) {
  TempDir dir;
  const std::string path = dir.file("rgb8.png");
  // 3x2, row 0 on top: values chosen to cross the sRGB toe (10) and the power segment.
  const std::vector<std::uint8_t> data = {0, 10, 255, 128, 64, 32, 1, 2, 3,
                                          255, 255, 255, 200, 100, 50, 7, 8, 9};
  write_image(path, 3, 2, 3, OIIO::TypeDesc::UINT8, data);

  const Texture raw = load(path, ColorSpace::Raw);
  ASSERT_EQ(raw.width, 3);
  ASSERT_EQ(raw.height, 2);
  ASSERT_EQ(raw.texels.size(), 3u * 2u * 4u);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(texel(raw, x, y)[c], data[(y * 3 + x) * 3 + c] / 255.0) << x << "," << y << "," << c;
        EXPECT_EQ(texel(raw, x, y)[3], 1.0);
      }

  const Texture linear = load(path, ColorSpace::Linear);  // values as read: same as raw
  EXPECT_EQ(linear.texels, raw.texels);

  const Texture srgb = load(path, ColorSpace::SRGB);
  const Texture fallback = load(path, std::nullopt);  // 8-bit: sRGB by default
  EXPECT_EQ(fallback.texels, srgb.texels);
  for (std::size_t i = 0; i < srgb.texels.size(); ++i) {
    const double expected = i % 4 == 3 ? 1.0 : srgb_to_linear(raw.texels[i]);
    EXPECT_EQ(srgb.texels[i], expected) << i;
  }
  EXPECT_EQ(texel(srgb, 0, 0)[1], (10 / 255.0) / 12.92);  // the linear toe
  EXPECT_NEAR(texel(srgb, 1, 0)[0], std::pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-15);
}

TEST(TextureLoad, Png16Bit) {
  TempDir dir;
  const std::string path = dir.file("rgba16.png");
  const std::vector<std::uint16_t> data = {0, 32768, 65535, 1000, 65535, 1, 2, 40000};
  write_image(path, 2, 1, 4, OIIO::TypeDesc::UINT16, data);
  const Texture raw = load(path, ColorSpace::Raw);
  ASSERT_EQ(raw.width, 2);
  for (std::size_t i = 0; i < data.size(); ++i) EXPECT_EQ(raw.texels[i], data[i] / 65535.0) << i;
  const Texture fallback = load(path, std::nullopt);
  EXPECT_EQ(fallback.texels[1], srgb_to_linear(32768 / 65535.0));
  EXPECT_EQ(fallback.texels[3], 1000 / 65535.0);  // alpha is not decoded
  EXPECT_EQ(fallback.texels[7], 40000 / 65535.0);
}

TEST(TextureLoad, FloatExrIsLinearByDefault) {
  TempDir dir;
  const std::string path = dir.file("hdr.exr");
  const std::vector<float> data = {0.25f, 2.0f, -0.5f, 0.5f, 0.1f, 0.2f};
  write_image(path, 2, 1, 3, OIIO::TypeDesc::FLOAT, data);
  const Texture t = load(path, std::nullopt);
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 1);
  EXPECT_EQ(texel(t, 0, 0)[0], 0.25);
  EXPECT_EQ(texel(t, 0, 0)[1], 2.0);
  EXPECT_EQ(texel(t, 0, 0)[2], -0.5);
  EXPECT_EQ(texel(t, 0, 0)[3], 1.0);
  EXPECT_EQ(texel(t, 1, 0)[1], double(0.1f));  // float widened to double exactly
  const Texture srgb = load(path, ColorSpace::SRGB);  // a scene may still say sRGB
  EXPECT_EQ(texel(srgb, 1, 0)[0], srgb_to_linear(0.5));
  EXPECT_EQ(texel(srgb, 0, 0)[1], srgb_to_linear(2.0));
}

TEST(TextureLoad, GrayAndGrayAlpha) {
  TempDir dir;
  const std::string gray = dir.file("gray.png");
  write_image<std::uint8_t>(gray, 2, 2, 1, OIIO::TypeDesc::UINT8, {0, 51, 102, 255});
  const Texture g = load(gray, ColorSpace::Raw);
  ASSERT_EQ(g.width, 2);
  ASSERT_EQ(g.height, 2);
  EXPECT_EQ(texel(g, 1, 0)[0], 51 / 255.0);
  EXPECT_EQ(texel(g, 1, 0)[1], 51 / 255.0);
  EXPECT_EQ(texel(g, 1, 0)[2], 51 / 255.0);
  EXPECT_EQ(texel(g, 1, 0)[3], 1.0);
  EXPECT_EQ(texel(g, 0, 1)[0], 102 / 255.0);
  const Texture gs = load(gray, std::nullopt);
  EXPECT_EQ(texel(gs, 1, 0)[2], srgb_to_linear(51 / 255.0));

  const std::string ga = dir.file("gray-alpha.png");
  write_image<std::uint8_t>(ga, 1, 1, 2, OIIO::TypeDesc::UINT8, {128, 64});
  const Texture a = load(ga, std::nullopt);
  EXPECT_EQ(texel(a, 0, 0)[0], srgb_to_linear(128 / 255.0));
  EXPECT_EQ(texel(a, 0, 0)[1], srgb_to_linear(128 / 255.0));
  EXPECT_EQ(texel(a, 0, 0)[3], 64 / 255.0);
}

TEST(TextureLoad, ErrorsNameTheFile) {
  TempDir dir;
  const std::string path = dir.file("broken.png");
  write_text(path, "definitely not a PNG");
  try {
    Texture t;
    load_texture(t, path);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("broken.png"), std::string::npos);
  }
  Texture t;
  EXPECT_THROW(load_texture(t, dir.file("absent.png")), InputError);
}

// ---------------------------------------------------------------------------------------------
// SPEC s.3's texture roles: light_map, normal_map, bump_map.

namespace {

json roles_json() {
  return json::parse(R"({
    "version": 1, "eye": [0, 0, 5],
    "textures": [{"path": "a.png", "color_space": "raw"}, {"path": "b.exr"}, {"path": "c.png"}],
    "materials": [{"light_map": {"texture": 2}},
                  {"normal_map": {"texture": 0, "scale": 0.5, "green": "-y"}, "light_map": {"texture": 1, "uv": 0, "strength": 4}},
                  {"bump_map": {"texture": 1, "scale": -30}}],
    "gbuffer": "g.exr"})");
}

}  // namespace

TEST(SceneRoles, KeysAndDefaults) {
  const Scene s = parse_scene(roles_json().dump(), "roles.json", "", false);
  ASSERT_EQ(s.materials.size(), 3u);
  const Material &a = s.materials[0], &b = s.materials[1], &c = s.materials[2];
  EXPECT_EQ(a.light_map.texture, 2);
  EXPECT_EQ(a.light_map.uv, 1);  // SPEC s.3's defaults
  EXPECT_EQ(a.light_map.strength, 1);
  EXPECT_EQ(a.normal_map.texture, -1);
  EXPECT_EQ(a.bump_map.texture, -1);
  EXPECT_FALSE(a.needs_tangent());
  EXPECT_EQ(b.normal_map.texture, 0);
  EXPECT_EQ(b.normal_map.scale, 0.5);
  EXPECT_TRUE(b.normal_map.green_down);
  EXPECT_EQ(b.light_map.uv, 0);
  EXPECT_EQ(b.light_map.strength, 4);
  EXPECT_TRUE(b.needs_tangent());
  EXPECT_EQ(c.bump_map.texture, 1);
  EXPECT_EQ(c.bump_map.scale, -30);
  EXPECT_TRUE(scene_needs_tangents(s));
  json j = json::parse(R"({"version": 1, "eye": [0, 0, 5], "textures": [{"path": "a.png", "color_space": "linear"}],
                           "materials": [{"normal_map": {"texture": 0}}], "gbuffer": "g.exr"})");
  const Scene d = parse_scene(j.dump(), "d.json", "", false);
  EXPECT_EQ(d.materials[0].normal_map.scale, 1);
  EXPECT_FALSE(d.materials[0].normal_map.green_down);  // "+y"
}

TEST(SceneRoles, RoundTripThroughJson) {
  const Scene s = parse_scene(roles_json().dump(), "roles.json", "", false);
  const Scene back = parse_scene(scene_to_json(s), "back.json", "", false);
  for (std::size_t k = 0; k < s.materials.size(); ++k)
    expect_same(s.materials[k], back.materials[k], "materials[" + std::to_string(k) + "]");
}

TEST(SceneRoles, ErrorsNameTheirKey) {
  const json b = roles_json();
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["light_map"]["uv"] = 2; }, "materials[0].light_map.uv",
                       "expected 0 or 1");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["light_map"]["uv"] = 0.5; }, "materials[0].light_map.uv",
                       "expected an integer");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["light_map"]["strength"] = -1; },
                       "materials[0].light_map.strength", ">= 0");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["light_map"]["texture"] = 3; },
                       "materials[0].light_map.texture", "texture index in [0, 3)");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["light_map"]["texture"] = -1; },
                       "materials[0].light_map.texture", "expected a texture index >= 0");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["light_map"].erase("texture"); },
                       "materials[0].light_map.texture", "missing");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["light_map"]["scale"] = 1; },
                       "materials[0].light_map.scale", "not a key of a light map");
  expect_edit_rejected(b, [](json& j) { j["materials"][0]["light_map"] = 2; }, "materials[0].light_map",
                       "expected a light map");
  expect_edit_rejected(b, [](json& j) { j["materials"][1]["normal_map"]["green"] = "y"; },
                       "materials[1].normal_map.green", "\"+y\", \"-y\"");
  expect_edit_rejected(b, [](json& j) { j["materials"][1]["normal_map"]["scale"] = "big"; },
                       "materials[1].normal_map.scale", "expected a number");
  expect_edit_rejected(b, [](json& j) { j["materials"][1]["normal_map"]["uv"] = 0; }, "materials[1].normal_map.uv",
                       "not a key of a normal map");
  expect_edit_rejected(b, [](json& j) { j["materials"][2]["bump_map"]["green"] = "+y"; },
                       "materials[2].bump_map.green", "not a key of a bump map");
  expect_edit_rejected(b, [](json& j) { j["materials"][2]["normal_map"] = {{"texture", 0}}; },
                       "materials[2].bump_map", "at most one of");
  // An explicit srgb on a normal or bump map's texture: its color_space key.
  expect_edit_rejected(b, [](json& j) { j["textures"][0]["color_space"] = "srgb"; }, "textures[0].color_space",
                       "materials[1].normal_map");
  expect_edit_rejected(b, [](json& j) { j["textures"][1]["color_space"] = "srgb"; }, "textures[1].color_space",
                       "materials[2].bump_map");
  // A light map may be sRGB (colour, not raw values).
  json ok = b;
  ok["textures"][2]["color_space"] = "srgb";
  EXPECT_NO_THROW(parse_scene(ok.dump(), "ok.json", "", false));
}

TEST(SceneRoles, NonFiniteScalesAreRefusedInCode) {
  Scene s = parse_scene(roles_json().dump(), "roles.json", "", false);
  s.source = "code";
  s.materials[1].normal_map.scale = NAN;
  try {
    validate_scene(s);
    ADD_FAILURE() << "a NaN scale accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "materials[1].normal_map.scale") << e.what();
  }
  s.materials[1].normal_map.scale = 1;
  s.materials[2].bump_map.scale = INFINITY;
  try {
    validate_scene(s);
    ADD_FAILURE() << "an infinite scale accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "materials[2].bump_map.scale") << e.what();
  }
}

// SPEC s.3: "as resolved (the default included)": an 8-bit PNG without a color_space is sRGB,
// which a normal map may not be; with "raw" it may, and a float EXR is linear by default.
TEST(SceneRoles, ResolvedColourSpaceOfAMap) {
  TempDir dir;
  write_image<std::uint8_t>(dir.file("n.png"), 2, 2, 3, OIIO::TypeDesc::UINT8, std::vector<std::uint8_t>(12, 128));
  write_image<float>(dir.file("h.exr"), 2, 2, 3, OIIO::TypeDesc::FLOAT, std::vector<float>(12, 0.5f));
  const std::string scene = dir.file("s.json");
  write_text(scene, R"({"version": 1, "eye": [0, 0, 5], "textures": [{"path": "h.exr"}, {"path": "n.png"}],
                        "materials": [{"bump_map": {"texture": 0}}, {"normal_map": {"texture": 1}}], "gbuffer": "g.exr"})");
  try {
    load_scene(scene);
    ADD_FAILURE() << "an sRGB normal map accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "textures[1].color_space") << e.what();
    EXPECT_NE(std::string(e.what()).find("materials[1].normal_map"), std::string::npos) << e.what();
  }
  write_text(scene, R"({"version": 1, "eye": [0, 0, 5], "textures": [{"path": "h.exr"}, {"path": "n.png", "color_space": "raw"}],
                        "materials": [{"bump_map": {"texture": 0}}, {"normal_map": {"texture": 1}}], "gbuffer": "g.exr"})");
  const Scene s = load_scene(scene);
  EXPECT_NEAR(s.textures[1].texels[0], 128.0 / 255.0, 1e-15);  // raw: not decoded
}
