// The scene file of SPEC section 4: strict reading (every key known and applicable, every value
// of the right type and range) and writing.
//
// Reading is in two steps. The JSON is first turned into a Scene, checking only structure (keys,
// types, array lengths, required keys); then check_fields() checks the ranges and indices on the
// Scene itself. The key paths of a Scene's fields are the same as the JSON's ("lights[2].direction"),
// so the one range check serves files and scenes built in code alike. The range checks and
// validate_scene() are scene.cpp's, in the core library (no JSON there).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>


#include <nlohmann/json.hpp>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"
#include "input_file.hpp"
#include "scene_check.hpp"
#include "scene_json.hpp"
#include "write_whole.hpp"

namespace clshade {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

// The JSON reading helpers (scene_json.hpp), shared with manifest.cpp.
using detail::describe;
using detail::list_names;
using detail::Name;
using detail::name_of;
using detail::ObjectReader;
using detail::parse_json;

// ---------------------------------------------------------------------------------------------
// Names of the enumerations, shared by reading and writing so the two cannot drift apart.

constexpr Name<LightType> kLightTypes[] = {
    {"point", LightType::Point}, {"directional", LightType::Directional}, {"spot", LightType::Spot}};
constexpr Name<Falloff> kFalloffs[] = {{"lecture", Falloff::Lecture}, {"gltf", Falloff::Gltf}};
constexpr Name<SpecularModel> kSpecularModels[] = {{"none", SpecularModel::None},
                                                   {"phong", SpecularModel::Phong},
                                                   {"blinn-phong", SpecularModel::BlinnPhong},
                                                   {"cook-torrance", SpecularModel::CookTorrance},
                                                   {"custom", SpecularModel::Custom}};
constexpr Name<Filter> kFilters[] = {{"nearest", Filter::Nearest}, {"linear", Filter::Linear}};
constexpr Name<Wrap> kWraps[] = {{"repeat", Wrap::Repeat}, {"clamp", Wrap::Clamp}, {"mirror", Wrap::Mirror}};
constexpr Name<ColorSpace> kColorSpaces[] = {
    {"srgb", ColorSpace::SRGB}, {"linear", ColorSpace::Linear}, {"raw", ColorSpace::Raw}};
constexpr Name<ObjectType> kObjectTypes[] = {
    {"sphere", ObjectType::Sphere}, {"plane", ObjectType::Plane}, {"box", ObjectType::Box}};

// ---------------------------------------------------------------------------------------------
// The range checks and the key-path helpers are shared with scene.cpp (scene_check.hpp).

using detail::check_fields;
using detail::child_key;
using detail::element_key;

// ---------------------------------------------------------------------------------------------
// JSON to Scene: structure only; ranges are check_fields()'s.

Texture read_texture(const json& j, const std::string& file, const std::string& path) {
  ObjectReader r(j, file, path, "a texture");
  r.allow({"path", "filter", "wrap", "flip_y", "color_space"});
  Texture t;
  r.require("path", "a \"path\" to its image");
  t.path = r.string("path");
  t.filter = r.choice("filter", kFilters, t.filter);
  t.wrap = r.choice("wrap", kWraps, t.wrap);
  t.flip_y = r.boolean("flip_y", t.flip_y);
  if (r.has("color_space")) t.color_space = r.choice("color_space", kColorSpaces, ColorSpace::SRGB);
  return t;
}

// A role's texture index (SPEC s.3): required, and >= 0 (its range is check_fields()'s).
int role_texture(const ObjectReader& r) {
  r.require("texture", "a \"texture\" (an index into \"textures\")");
  const int t = r.integer("texture", -1);
  if (t < 0) r.fail("texture", "expected a texture index >= 0, got " + describe(r.at("texture")));
  return t;
}

constexpr Name<bool> kGreens[] = {{"+y", false}, {"-y", true}};

LightMap read_light_map(const json& j, const std::string& file, const std::string& path) {
  ObjectReader r(j, file, path, "a light map");
  r.allow({"texture", "uv", "strength"});
  LightMap lm;
  lm.texture = role_texture(r);
  lm.uv = r.integer("uv", lm.uv);
  lm.strength = r.number("strength", lm.strength);
  return lm;
}

NormalMap read_normal_map(const json& j, const std::string& file, const std::string& path) {
  ObjectReader r(j, file, path, "a normal map");
  r.allow({"texture", "scale", "green"});
  NormalMap nm;
  nm.texture = role_texture(r);
  nm.scale = r.number("scale", nm.scale);
  nm.green_down = r.choice("green", kGreens, nm.green_down);
  return nm;
}

BumpMap read_bump_map(const json& j, const std::string& file, const std::string& path) {
  ObjectReader r(j, file, path, "a bump map");
  r.allow({"texture", "scale"});
  BumpMap bm;
  bm.texture = role_texture(r);
  bm.scale = r.number("scale", bm.scale);
  return bm;
}

Material read_material(const json& j, const std::string& file, const std::string& path) {
  ObjectReader r(j, file, path, "a material");
  r.allow({"ka", "kd", "ks", "shininess", "specular", "texture0", "texture1", "mix", "lit", "roughness", "f0",
           "model", "params", "light_map", "normal_map", "bump_map"});
  Material m;  // its initialisers are SPEC s.4's defaults
  m.ka = r.vec3("ka", m.ka);
  m.kd = r.vec3("kd", m.kd);
  m.ks = r.vec3("ks", m.ks);
  m.shininess = r.number("shininess", m.shininess);
  m.specular = r.choice("specular", kSpecularModels, m.specular);
  m.texture0 = r.integer("texture0", m.texture0);
  m.texture1 = r.integer("texture1", m.texture1);
  // -1 is how a Scene says "no texture"; in a file that is said by leaving the key out.
  if (r.has("texture0") && m.texture0 < 0) r.fail("texture0", "expected a texture index >= 0, got " + describe(r.at("texture0")));
  if (r.has("texture1") && m.texture1 < 0) r.fail("texture1", "expected a texture index >= 0, got " + describe(r.at("texture1")));
  m.mix = r.number("mix", m.mix);
  m.lit = r.boolean("lit", m.lit);
  m.roughness = r.number("roughness", m.roughness);
  m.f0 = r.vec3("f0", m.f0);
  if (r.has("light_map")) m.light_map = read_light_map(r.at("light_map"), file, r.key("light_map"));
  if (r.has("normal_map")) m.normal_map = read_normal_map(r.at("normal_map"), file, r.key("normal_map"));
  if (r.has("bump_map")) m.bump_map = read_bump_map(r.at("bump_map"), file, r.key("bump_map"));
  // SPEC s.1: a custom model's name and up to 8 numbers (missing ones 0); their ranges are the
  // model file's, checked with the other fields.
  if (r.has("model")) m.model = r.string("model");
  if (r.has("params")) {
    const json& p = r.at("params");
    if (!p.is_array() || p.size() > std::size_t(kMaxModelParams))
      r.fail("params", "expected an array of at most " + std::to_string(kMaxModelParams) + " numbers, got " + describe(p));
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (!p[j].is_number())
        throw InputError(file, element_key(r.key("params"), j), "expected a number, got " + describe(p[j]));
      m.params[j] = p[j].get<double>();
    }
  }
  if (m.specular == SpecularModel::Custom && !r.has("model"))
    r.fail("model", "missing: a material with \"specular\": \"custom\" names its model (a key of \"models\")");
  return m;
}

Light read_light(const json& j, const std::string& file, const std::string& path) {
  // The type and the falloff decide which keys apply, so they are read before the keys are checked.
  ObjectReader untyped(j, file, path, "a light");
  untyped.require("type", "a \"type\" (" + list_names(kLightTypes) + ")");
  Light l;
  l.type = untyped.choice("type", kLightTypes, l.type);
  l.falloff = untyped.choice("falloff", kFalloffs, l.falloff);
  const bool gltf = l.falloff == Falloff::Gltf;
  ObjectReader r(j, file, path, std::string("a ") + (gltf ? "gltf " : "") + name_of(kLightTypes, l.type) + " light");
  // SPEC s.1: the keys of the other falloff are errors, with a message that says why.
  for (const char* k : {"attenuation", "cutoff_deg", "exponent"})
    if (gltf && l.type != LightType::Directional && r.has(k))
      r.fail(k, "not a key of a light with \"falloff\": \"gltf\" (it applies to \"lecture\" lights)");
  for (const char* k : {"inner_cone_deg", "outer_cone_deg"})
    if (!gltf && l.type == LightType::Spot && r.has(k))
      r.fail(k, "not a key of a light with \"falloff\": \"lecture\" (it applies to \"gltf\" spots)");
  switch (l.type) {
    case LightType::Point:
      if (gltf) r.allow({"type", "position", "intensity", "range", "falloff"});
      else r.allow({"type", "position", "intensity", "attenuation", "range", "falloff"});
      break;
    case LightType::Directional: r.allow({"type", "direction", "intensity", "falloff"}); break;
    case LightType::Spot:
      if (gltf)
        r.allow({"type", "position", "direction", "intensity", "range", "falloff", "inner_cone_deg", "outer_cone_deg"});
      else
        r.allow({"type", "position", "direction", "intensity", "attenuation", "cutoff_deg", "exponent", "range",
                 "falloff"});
      break;
  }
  if (l.type != LightType::Directional) l.position = r.required_vec3("position");
  if (l.type != LightType::Point) l.direction = r.required_vec3("direction");
  l.intensity = r.vec3("intensity", l.intensity);
  l.attenuation = r.vec3("attenuation", l.attenuation);
  l.cutoff_deg = r.number("cutoff_deg", l.cutoff_deg);
  l.exponent = r.number("exponent", l.exponent);
  l.range = r.number("range", l.range);  // validated (> 0) with the other fields
  l.inner_cone_deg = r.number("inner_cone_deg", l.inner_cone_deg);
  l.outer_cone_deg = r.number("outer_cone_deg", l.outer_cone_deg);
  return l;
}

Object read_object(const json& j, const std::string& file, const std::string& path) {
  ObjectReader untyped(j, file, path, "an object");
  untyped.require("type", "a \"type\" (" + list_names(kObjectTypes) + ")");
  Object o;
  o.type = untyped.choice("type", kObjectTypes, o.type);
  ObjectReader r(j, file, path, std::string("a ") + name_of(kObjectTypes, o.type));
  switch (o.type) {
    case ObjectType::Sphere: r.allow({"type", "center", "radius", "material"}); break;
    case ObjectType::Plane: r.allow({"type", "point", "normal", "u_axis", "material"}); break;
    case ObjectType::Box: r.allow({"type", "min", "max", "material"}); break;
  }
  // The shape keys default to the Object's initialisers (the unit sphere, the y = 0 plane, the
  // [-1, 1] cube): SPEC s.4 names no shape key as required.
  o.center = r.vec3("center", o.center);
  o.radius = r.number("radius", o.radius);
  o.point = r.vec3("point", o.point);
  o.normal = r.vec3("normal", o.normal);
  o.u_axis = r.vec3("u_axis", o.u_axis);
  o.min = r.vec3("min", o.min);
  o.max = r.vec3("max", o.max);
  o.material = r.integer("material", o.material);
  return o;
}

Camera read_camera(const json& j, const std::string& file, const std::string& path) {
  ObjectReader r(j, file, path, "a camera");
  r.allow({"fov_deg", "target", "up"});
  Camera c;
  c.fov_deg = r.number("fov_deg", c.fov_deg);
  c.target = r.vec3("target", c.target);
  c.up = r.vec3("up", c.up);
  return c;
}

Geometry read_geometry(const json& j, const std::string& file, const std::string& path) {
  ObjectReader r(j, file, path, "geometry");
  r.allow({"width", "height", "camera", "objects"});
  Geometry g;
  r.require("width", "a \"width\" in pixels");
  r.require("height", "a \"height\" in pixels");
  g.width = r.integer("width", 0);
  g.height = r.integer("height", 0);
  if (r.has("camera")) g.camera = read_camera(r.at("camera"), file, r.key("camera"));
  g.objects = r.array<Object>("objects", [&](const json& e, const std::string& p) { return read_object(e, file, p); });
  return g;
}

// Relative paths are the scene file's folder's; the result is made absolute so that the scene
// still names the same file after it is saved elsewhere.
std::string resolve(const std::string& path, const std::string& base_dir) {
  const fs::path p(path);
  if (p.is_absolute()) return path;
  return fs::absolute(base_dir.empty() ? p : fs::path(base_dir) / p).string();
}

// SPEC s.4's "gltf_lights": {"path": ..., "z_up": false}; the file's lights come after the
// scene's own.
std::vector<Light> read_gltf_lights(const json& j, const std::string& file, const std::string& base_dir) {
  ObjectReader r(j, file, "gltf_lights", "the glTF lights");
  r.allow({"path", "z_up"});
  r.require("path", "a \"path\" to a .gltf or .glb file");
  const std::string path = r.string("path");
  const bool z_up = r.boolean("z_up", false);
  const std::string resolved = resolve(path, base_dir);
  std::error_code ec;
  if (!fs::is_regular_file(resolved, ec))
    r.fail("path", "glTF file \"" + path + "\" not found (looked for " + resolved + ")");
  return load_gltf_lights(resolved, z_up);
}

// A custom model's file: found, of a sane size, its declarations read (parse_model_source).
CustomModel read_model(const std::string& path, const std::string& file, const std::string& key,
                       const std::string& base_dir) {
  const std::string resolved = resolve(path, base_dir);
  std::error_code ec;
  if (!fs::is_regular_file(resolved, ec))
    throw InputError(file, key, "model file \"" + path + "\" not found (looked for " + resolved + ")");
  try {
    detail::check_input_file(resolved, "model file", 1, 16 * detail::kMiB);
  } catch (const InputError& e) {
    throw InputError(file, key, e.what());
  }
  std::ifstream in(resolved, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw InputError(file, key, "cannot read model file " + resolved);
  return parse_model_source(text.str(), resolved, path);
}

Scene read_scene(const json& root, const std::string& file, const std::string& base_dir) {
  ObjectReader r(root, file, "", "a scene");
  r.allow({"version", "eye", "ambient", "background", "textures", "materials", "lights", "gltf_lights", "geometry",
           "gbuffer", "camera", "models"});
  r.require("version", "\"version\": 1");
  if (r.integer("version", 0) != 1) r.fail("version", "expected 1 (the only version), got " + describe(r.at("version")));

  Scene s;
  s.source = file;
  s.eye = r.required_vec3("eye");
  s.ambient = r.vec3("ambient", s.ambient);
  s.background = r.vec3("background", s.background);
  s.textures = r.array<Texture>("textures", [&](const json& e, const std::string& p) { return read_texture(e, file, p); });
  // SPEC s.1: the custom models, each a .cl file relative to the scene, read now: the materials'
  // parameters are checked against the ranges the files declare.
  if (r.has("models")) {
    const json& models = r.at("models");
    if (!models.is_object()) r.fail("models", "expected an object of model names and .cl file paths, got " + describe(models));
    for (const auto& [name, value] : models.items()) {
      const std::string key = "models." + name;
      if (!value.is_string() || value.get<std::string>().empty())
        throw InputError(file, key, "expected the path of the model's .cl file, got " + describe(value));
      s.models[name] = read_model(value.get<std::string>(), file, key, base_dir);
    }
  }
  r.require("materials", "\"materials\" with at least one material");
  s.materials =
      r.array<Material>("materials", [&](const json& e, const std::string& p) { return read_material(e, file, p); });
  s.lights = r.array<Light>("lights", [&](const json& e, const std::string& p) { return read_light(e, file, p); });
  if (r.has("gltf_lights")) {
    std::vector<Light> more = read_gltf_lights(r.at("gltf_lights"), file, base_dir);
    s.lights.insert(s.lights.end(), more.begin(), more.end());
  }

  // SPEC s.4: one or the other. Neither leaves the renderer nothing to shade.
  if (r.has("geometry") && r.has("gbuffer"))
    r.fail("gbuffer", "a scene has \"geometry\" or \"gbuffer\", not both");
  if (!r.has("geometry") && !r.has("gbuffer"))
    throw InputError(file, "", "expected a \"geometry\" or a \"gbuffer\" key (a scene has one of them)");
  if (r.has("geometry")) s.geometry = read_geometry(r.at("geometry"), file, "geometry");
  if (r.has("gbuffer")) s.gbuffer = resolve(r.string("gbuffer"), base_dir);
  // SPEC s.5: the camera of a depth G-buffer; without a `gbuffer` it is check_fields()'s error.
  if (r.has("camera")) s.camera = read_camera(r.at("camera"), file, "camera");
  return s;
}

// All textures are looked for before any is read, so a missing one costs nothing; a Scene is
// only returned whole, so nothing half-loaded escapes on error.
void load_textures_of(Scene& s, const std::string& file, const std::string& base_dir) {
  std::vector<std::string> resolved;
  for (std::size_t i = 0; i < s.textures.size(); ++i) {
    resolved.push_back(resolve(s.textures[i].path, base_dir));
    std::error_code ec;
    if (!fs::is_regular_file(resolved.back(), ec))
      throw InputError(file, element_key("textures", i) + ".path",
                       "texture file \"" + s.textures[i].path + "\" not found (looked for " + resolved.back() + ")");
  }
  std::vector<ColorSpace> spaces(s.textures.size(), ColorSpace::Linear);
  for (std::size_t i = 0; i < s.textures.size(); ++i) {
    try {
      load_texture(s.textures[i], resolved[i], &spaces[i]);
    } catch (const InputError& e) {
      throw InputError(file, element_key("textures", i) + ".path", "cannot read texture: " + std::string(e.what()));
    }
  }
  // SPEC s.3: a normal or bump map's colour space as resolved, the file format's default
  // included, is raw or linear (a stated "srgb" is check_fields()'s error already).
  for (std::size_t k = 0; k < s.materials.size(); ++k) {
    const Material& m = s.materials[k];
    const std::pair<int, const char*> maps[] = {{m.normal_map.texture, "normal_map"}, {m.bump_map.texture, "bump_map"}};
    for (const auto& [t, role] : maps)
      if (t >= 0 && spaces[std::size_t(t)] == ColorSpace::SRGB)
        throw InputError(file, element_key("textures", std::size_t(t)) + ".color_space",
                         "expected \"raw\" or \"linear\": the texture is " + element_key("materials", k) + "." +
                             role + "'s, which reads raw values (SPEC s.3), and its integer format defaults to "
                             "\"srgb\" (set \"color_space\": \"raw\")");
  }
}

// ---------------------------------------------------------------------------------------------
// Scene to JSON: every key written, in SPEC's order.

ordered_json vec3_json(const Vec3& v) { return ordered_json::array({v[0], v[1], v[2]}); }

ordered_json texture_json(const Texture& t) {
  ordered_json j;
  j["path"] = t.path;
  j["filter"] = name_of(kFilters, t.filter);
  j["wrap"] = name_of(kWraps, t.wrap);
  j["flip_y"] = t.flip_y;
  // Unset means "from the file's format", which the file can only say by leaving the key out.
  if (t.color_space) j["color_space"] = name_of(kColorSpaces, *t.color_space);
  return j;
}

ordered_json material_json(const Material& m) {
  ordered_json j;
  j["ka"] = vec3_json(m.ka);
  j["kd"] = vec3_json(m.kd);
  j["ks"] = vec3_json(m.ks);
  j["shininess"] = m.shininess;
  j["specular"] = name_of(kSpecularModels, m.specular);
  // "No texture" is said by leaving the key out (SPEC s.4 has no value for it).
  if (m.texture0 >= 0) j["texture0"] = m.texture0;
  if (m.texture1 >= 0) j["texture1"] = m.texture1;
  j["mix"] = m.mix;
  j["lit"] = m.lit;
  j["roughness"] = m.roughness;
  j["f0"] = vec3_json(m.f0);
  if (m.specular == SpecularModel::Custom) {
    j["model"] = m.model;
    ordered_json p = ordered_json::array();
    for (double x : m.params) p.push_back(x);
    j["params"] = p;
  }
  if (m.has_light_map()) {
    ordered_json& lm = j["light_map"];
    lm["texture"] = m.light_map.texture;
    lm["uv"] = m.light_map.uv;
    lm["strength"] = m.light_map.strength;
  }
  if (m.normal_map.texture >= 0) {
    ordered_json& nm = j["normal_map"];
    nm["texture"] = m.normal_map.texture;
    nm["scale"] = m.normal_map.scale;
    nm["green"] = name_of(kGreens, m.normal_map.green_down);
  }
  if (m.bump_map.texture >= 0) {
    ordered_json& bm = j["bump_map"];
    bm["texture"] = m.bump_map.texture;
    bm["scale"] = m.bump_map.scale;
  }
  return j;
}

ordered_json light_json(const Light& l) {
  ordered_json j;
  const bool gltf = l.falloff == Falloff::Gltf;
  j["type"] = name_of(kLightTypes, l.type);
  if (l.type != LightType::Directional) j["position"] = vec3_json(l.position);
  if (l.type != LightType::Point) j["direction"] = vec3_json(l.direction);
  j["intensity"] = vec3_json(l.intensity);
  // The default falloff is left out, so that a scene of lecture lights is written as before.
  if (gltf) j["falloff"] = name_of(kFalloffs, l.falloff);
  if (l.type != LightType::Directional && !gltf) j["attenuation"] = vec3_json(l.attenuation);
  if (l.type == LightType::Spot && !gltf) {
    j["cutoff_deg"] = l.cutoff_deg;
    j["exponent"] = l.exponent;
  }
  if (l.type == LightType::Spot && gltf) {
    j["inner_cone_deg"] = l.inner_cone_deg;
    j["outer_cone_deg"] = l.outer_cone_deg;
  }
  if (l.type != LightType::Directional && std::isfinite(l.range)) j["range"] = l.range;
  return j;
}

ordered_json object_json(const Object& o) {
  ordered_json j;
  j["type"] = name_of(kObjectTypes, o.type);
  switch (o.type) {
    case ObjectType::Sphere:
      j["center"] = vec3_json(o.center);
      j["radius"] = o.radius;
      break;
    case ObjectType::Plane:
      j["point"] = vec3_json(o.point);
      j["normal"] = vec3_json(o.normal);
      j["u_axis"] = vec3_json(o.u_axis);
      break;
    case ObjectType::Box:
      j["min"] = vec3_json(o.min);
      j["max"] = vec3_json(o.max);
      break;
  }
  j["material"] = o.material;
  return j;
}

ordered_json camera_json(const Camera& c) {
  ordered_json j;
  j["fov_deg"] = c.fov_deg;
  j["target"] = vec3_json(c.target);
  j["up"] = vec3_json(c.up);
  return j;
}

ordered_json geometry_json(const Geometry& g) {
  ordered_json j;
  j["width"] = g.width;
  j["height"] = g.height;
  j["camera"] = camera_json(g.camera);
  j["objects"] = ordered_json::array();
  for (const Object& o : g.objects) j["objects"].push_back(object_json(o));
  return j;
}

}  // namespace

// The scene's readers of lights, materials and cameras, for manifest.cpp (scene_json.hpp).
// Qualified calls: the unqualified names here are these functions themselves.
Light detail::read_light(const json& j, const std::string& file, const std::string& path) {
  return clshade::read_light(j, file, path);
}
Material detail::read_material(const json& j, const std::string& file, const std::string& path) {
  return clshade::read_material(j, file, path);
}
Camera detail::read_camera(const json& j, const std::string& file, const std::string& path) {
  return clshade::read_camera(j, file, path);
}

// ---------------------------------------------------------------------------------------------
// The public functions.

Scene parse_scene(const std::string& json_text, const std::string& name, const std::string& base_dir,
                  bool load_textures) {
  Scene scene = read_scene(parse_json(json_text, name), name, base_dir);
  check_fields(scene, name);  // everything is checked before any texture is read
  if (load_textures) load_textures_of(scene, name, base_dir);
  return scene;
}

Scene load_scene(const std::string& path) {
  // "{}" is the smallest scene text; 256 MiB is far beyond any scene of lights and materials.
  detail::check_input_file(path, "scene file", 2, 256 * detail::kMiB);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open scene file: " + std::generic_category().message(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "cannot read scene file");
  return parse_scene(text.str(), path, fs::path(path).parent_path().string(), true);
}

std::string scene_to_json(const Scene& scene) {
  ordered_json j;
  j["version"] = 1;
  j["eye"] = vec3_json(scene.eye);
  j["ambient"] = vec3_json(scene.ambient);
  j["background"] = vec3_json(scene.background);
  j["textures"] = ordered_json::array();
  for (const Texture& t : scene.textures) j["textures"].push_back(texture_json(t));
  j["materials"] = ordered_json::array();
  for (const Material& m : scene.materials) j["materials"].push_back(material_json(m));
  j["lights"] = ordered_json::array();
  for (const Light& l : scene.lights) j["lights"].push_back(light_json(l));
  if (scene.geometry) j["geometry"] = geometry_json(*scene.geometry);
  if (!scene.gbuffer.empty()) j["gbuffer"] = scene.gbuffer;
  if (scene.camera) j["camera"] = camera_json(*scene.camera);
  // The model files as read (absolute), so that the scene saved elsewhere names the same files.
  if (!scene.models.empty()) {
    ordered_json models = ordered_json::object();
    for (const auto& [name, model] : scene.models) models[name] = model.file.empty() ? model.path : model.file;
    j["models"] = models;
  }
  return j.dump(2) + "\n";
}

void save_scene(const Scene& scene, const std::string& path) {
  // A scene that would not load back (a NaN is written as null) is not written at all.
  check_fields(scene, path);
  const std::string text = scene_to_json(scene);

  detail::write_whole(path, [&](const std::string& tmp) -> std::string {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (out) out << text;
    out.close();
    return out ? "" : std::generic_category().message(errno);
  });
}

}  // namespace clshade
