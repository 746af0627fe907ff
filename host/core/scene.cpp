// Scenes built in code or read from files: the range checks of SPEC s.1, s.3 and s.4
// (validate_scene) and the sRGB transfer functions. Part of the core library: no JSON, no
// OpenImageIO. scene_io.cpp reads and writes the file format and runs the same checks.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"
#include "scene_check.hpp"

namespace clshade {

namespace detail {

// Shortest text that reads back as the same double, so a message shows the value as written.
std::string format_number(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[32];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string child_key(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string element_key(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

}  // namespace detail

namespace {

using detail::child_key;
using detail::element_key;
using detail::format_number;

// Generous limits for a ray-cast frame: beyond them width * height overflows the kernels' int math.
constexpr int kMaxImageSide = 65536;

// ---------------------------------------------------------------------------------------------
// Range checks on a Scene (SPEC s.1, s.3, s.4), shared by files and scenes built in code.

class FieldCheck {
 public:
  explicit FieldCheck(const std::string& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const { throw InputError(file_, key, why); }

  void finite(const std::string& key, double x) const {
    if (!std::isfinite(x)) fail(key, "expected a finite number, got " + format_number(x));
  }
  void finite(const std::string& key, const Vec3& v) const {
    for (double x : v)
      if (!std::isfinite(x)) fail(key, "expected 3 finite numbers, got " + text(v));
  }
  void at_least(const std::string& key, double x, double low) const {
    finite(key, x);
    if (!(x >= low)) fail(key, "expected a number >= " + format_number(low) + ", got " + format_number(x));
  }
  void above(const std::string& key, double x, double low) const {
    finite(key, x);
    if (!(x > low)) fail(key, "expected a number > " + format_number(low) + ", got " + format_number(x));
  }
  void in_range(const std::string& key, double x, double low, double high) const {
    finite(key, x);
    if (!(x >= low && x <= high))
      fail(key, "expected a number in [" + format_number(low) + ", " + format_number(high) + "], got " + format_number(x));
  }
  void non_negative(const std::string& key, const Vec3& v) const {
    finite(key, v);
    for (double x : v)
      if (x < 0) fail(key, "expected 3 numbers >= 0, got " + text(v));
  }
  void non_zero(const std::string& key, const Vec3& v) const {
    finite(key, v);
    if (v[0] == 0 && v[1] == 0 && v[2] == 0) fail(key, "expected a vector of non-zero length, got [0, 0, 0]");
  }
  void index(const std::string& key, int i, std::size_t count, const char* what) const {
    if (i >= 0 && std::size_t(i) < count) return;
    const std::string plural = std::string(what) + (count == 1 ? "" : "s");
    if (count == 0) fail(key, "got " + std::string(what) + " index " + std::to_string(i) + ", but the scene has no " + plural);
    fail(key, "expected a " + std::string(what) + " index in [0, " + std::to_string(count) + "), got " +
                  std::to_string(i) + " (the scene has " + std::to_string(count) + " " + plural + ")");
  }

  static std::string text(const Vec3& v) {
    // Appended rather than "[" + ...: GCC 12 warns falsely (-Wrestrict) on that form here.
    std::string s = "[";
    s.append(format_number(v[0])).append(", ").append(format_number(v[1])).append(", ");
    return s.append(format_number(v[2])).append("]");
  }

 private:
  const std::string& file_;
};

// Scaled so that huge or tiny components neither overflow nor underflow the cross product.
bool parallel(const Vec3& a, const Vec3& b) {
  auto scaled = [](const Vec3& v) {
    const double m = std::max({std::fabs(v[0]), std::fabs(v[1]), std::fabs(v[2])});
    return Vec3{v[0] / m, v[1] / m, v[2] / m};
  };
  const Vec3 x = scaled(a), y = scaled(b);
  return x[1] * y[2] - x[2] * y[1] == 0 && x[2] * y[0] - x[0] * y[2] == 0 && x[0] * y[1] - x[1] * y[0] == 0;
}

// A texture filled in code (texels given) needs no path: its texels are used as they are
// (check_texels checks their count).
void check_texture(const FieldCheck& c, const Texture& t, const std::string& key) {
  if (t.path.empty() && t.texels.empty())
    c.fail(child_key(key, "path"), "expected a non-empty path (or texels filled in code)");
}

// SPEC s.3: normal and bump maps read raw values, so their texture's colour space must be raw or
// linear. Here the one a scene states; a file texture without one is checked once its format is
// known (scene_io.cpp, check_map_color_space). Texels given in code are linear as they stand.
void check_map_texture(const FieldCheck& c, const std::vector<Texture>& textures, int t, const std::string& key) {
  c.index(child_key(key, "texture"), t, textures.size(), "texture");
  const Texture& tex = textures[std::size_t(t)];
  if (tex.color_space == ColorSpace::SRGB)
    c.fail(element_key("textures", std::size_t(t)) + ".color_space",
           "expected \"raw\" or \"linear\": the texture is " + key +
               "'s, which reads raw values (SPEC s.3), got \"srgb\"");
}

void check_roles(const FieldCheck& c, const Material& m, const std::string& key, const std::vector<Texture>& textures) {
  if (m.light_map.texture != -1) {
    const std::string lm = child_key(key, "light_map");
    c.index(child_key(lm, "texture"), m.light_map.texture, textures.size(), "texture");
    if (m.light_map.uv != 0 && m.light_map.uv != 1)
      c.fail(child_key(lm, "uv"), "expected 0 or 1 (the uv set), got " + std::to_string(m.light_map.uv));
    c.at_least(child_key(lm, "strength"), m.light_map.strength, 0);
  }
  if (m.normal_map.texture != -1 && m.bump_map.texture != -1)
    c.fail(child_key(key, "bump_map"), "a material has at most one of \"normal_map\" and \"bump_map\"");
  if (m.normal_map.texture != -1) {
    const std::string nm = child_key(key, "normal_map");
    check_map_texture(c, textures, m.normal_map.texture, nm);
    c.finite(child_key(nm, "scale"), m.normal_map.scale);
  }
  if (m.bump_map.texture != -1) {
    const std::string bm = child_key(key, "bump_map");
    check_map_texture(c, textures, m.bump_map.texture, bm);
    c.finite(child_key(bm, "scale"), m.bump_map.scale);
  }
}

void check_material(const FieldCheck& c, const Material& m, const std::string& key, const std::vector<Texture>& all) {
  const std::size_t textures = all.size();
  // Non-negative: the error bound sums the terms' magnitudes (docs/DECISIONS.md).
  c.non_negative(child_key(key, "ka"), m.ka);
  c.non_negative(child_key(key, "kd"), m.kd);
  c.non_negative(child_key(key, "ks"), m.ks);
  c.at_least(child_key(key, "shininess"), m.shininess, 0);
  if (m.texture0 != -1) c.index(child_key(key, "texture0"), m.texture0, textures, "texture");
  if (m.texture1 != -1) c.index(child_key(key, "texture1"), m.texture1, textures, "texture");
  c.in_range(child_key(key, "mix"), m.mix, 0, 1);
  c.above(child_key(key, "roughness"), m.roughness, 0);
  c.finite(child_key(key, "f0"), m.f0);
  check_roles(c, m, key, all);
}

// SPEC s.1's custom model of a material: a model the scene has, numbers within the ranges its
// file declares (docs/CUSTOM-MODELS.md), none beyond the declared ones.
void check_model_of(const FieldCheck& c, const Material& m, const std::string& key,
                    const std::map<std::string, CustomModel>& models) {
  if (m.specular != SpecularModel::Custom) {
    if (!m.model.empty())
      c.fail(child_key(key, "model"), "applies to \"specular\": \"custom\" only, got \"" + m.model + "\"");
    for (std::size_t j = 0; j < m.params.size(); ++j)
      if (m.params[j] != 0)
        c.fail(element_key(child_key(key, "params"), j), "applies to \"specular\": \"custom\" only");
    return;
  }
  const auto it = models.find(m.model);
  if (it == models.end()) {
    std::string names;
    for (const auto& entry : models) names += (names.empty() ? "\"" : ", \"") + entry.first + "\"";
    c.fail(child_key(key, "model"), "expected the name of one of the scene's \"models\" (" +
                                        (names.empty() ? std::string("it has none") : names) + "), got \"" + m.model +
                                        "\"");
  }
  const std::vector<ModelParam>& declared = it->second.params;
  for (std::size_t j = 0; j < m.params.size(); ++j) {
    const std::string pk = element_key(child_key(key, "params"), j);
    const double x = m.params[j];
    c.finite(pk, x);
    if (j >= declared.size()) {
      if (x != 0)
        c.fail(pk, "model \"" + m.model + "\" declares " + std::to_string(declared.size()) + " parameter" +
                       (declared.size() == 1 ? "" : "s") + ", got a value for parameter " + std::to_string(j));
      continue;
    }
    const ModelParam& p = declared[j];
    if (!(x >= p.lo && x <= p.hi))
      c.fail(pk, "expected " + p.name + " of model \"" + m.model + "\" in [" + format_number(p.lo) + ", " +
                     format_number(p.hi) + "] (its file's //@param), got " + format_number(x) +
                     " (a missing value is 0)");
    if (p.integer && x != std::floor(x))
      c.fail(pk, "expected an integer for " + p.name + " of model \"" + m.model + "\", got " + format_number(x));
  }
}

void check_light(const FieldCheck& c, const Light& l, const std::string& key) {
  c.non_negative(child_key(key, "intensity"), l.intensity);
  if (l.type != LightType::Directional) {
    c.finite(child_key(key, "position"), l.position);
    if (l.falloff == Falloff::Lecture) c.non_negative(child_key(key, "attenuation"), l.attenuation);
    // No "range" is an infinite one; a given range must be a number > 0.
    if (!(l.range > 0))
      c.fail(child_key(key, "range"), "expected a number > 0 (the light's reach), got " + format_number(l.range));
  }
  if (l.type != LightType::Point) c.non_zero(child_key(key, "direction"), l.direction);
  if (l.type == LightType::Spot && l.falloff == Falloff::Gltf) {
    const std::string inner = child_key(key, "inner_cone_deg"), outer = child_key(key, "outer_cone_deg");
    c.in_range(outer, l.outer_cone_deg, 0, 90);
    c.in_range(inner, l.inner_cone_deg, 0, 90);
    if (!(l.inner_cone_deg < l.outer_cone_deg))
      c.fail(inner, "expected an angle below outer_cone_deg (" + format_number(l.outer_cone_deg) + "), got " +
                        format_number(l.inner_cone_deg));
  } else if (l.type == LightType::Spot) {
    const std::string cutoff = child_key(key, "cutoff_deg");
    c.finite(cutoff, l.cutoff_deg);
    if (!((l.cutoff_deg >= 0 && l.cutoff_deg <= 90) || l.cutoff_deg == 180))
      c.fail(cutoff, "expected a number in [0, 90] or exactly 180 (no cone), got " + format_number(l.cutoff_deg));
    c.at_least(child_key(key, "exponent"), l.exponent, 0);
  }
}

void check_object(const FieldCheck& c, const Object& o, const std::string& key, std::size_t materials) {
  switch (o.type) {
    case ObjectType::Sphere:
      c.finite(child_key(key, "center"), o.center);
      c.above(child_key(key, "radius"), o.radius, 0);
      break;
    case ObjectType::Plane:
      c.finite(child_key(key, "point"), o.point);
      c.non_zero(child_key(key, "normal"), o.normal);
      c.non_zero(child_key(key, "u_axis"), o.u_axis);
      // u_axis is made perpendicular to the normal: along the normal it has nothing left.
      if (parallel(o.u_axis, o.normal)) c.fail(child_key(key, "u_axis"), "expected a direction not parallel to the normal");
      break;
    case ObjectType::Box:
      c.finite(child_key(key, "min"), o.min);
      c.finite(child_key(key, "max"), o.max);
      // The UVs divide by max - min: a flat box has none.
      for (int k = 0; k < 3; ++k)
        if (!(o.min[k] < o.max[k]))
          c.fail(child_key(key, "max"), "expected each component above min's, got min " + FieldCheck::text(o.min) +
                                            " and max " + FieldCheck::text(o.max));
      break;
  }
  c.index(child_key(key, "material"), o.material, materials, "material");
}

// geometry.camera (SPEC s.4) and the top-level camera of a depth G-buffer (SPEC s.5) alike.
void check_camera(const FieldCheck& c, const Camera& cam, const Vec3& eye, const std::string& key) {
  const std::string fov = child_key(key, "fov_deg"), target = child_key(key, "target"), up = child_key(key, "up");
  c.finite(fov, cam.fov_deg);
  if (!(cam.fov_deg > 0 && cam.fov_deg < 180)) c.fail(fov, "expected a number in (0, 180), got " + format_number(cam.fov_deg));
  c.finite(target, cam.target);
  c.non_zero(up, cam.up);
  // The camera's frame needs a view direction and an up that is not along it.
  const Vec3 view{cam.target[0] - eye[0], cam.target[1] - eye[1], cam.target[2] - eye[2]};
  if (view[0] == 0 && view[1] == 0 && view[2] == 0) c.fail(target, "expected a point other than the eye " + FieldCheck::text(eye));
  if (parallel(cam.up, view)) c.fail(up, "expected a direction not parallel to the view direction");
}

void check_geometry(const FieldCheck& c, const Geometry& g, const Vec3& eye, std::size_t materials) {
  if (g.width < 1 || g.width > kMaxImageSide)
    c.fail("geometry.width", "expected an integer in [1, " + std::to_string(kMaxImageSide) + "], got " + std::to_string(g.width));
  if (g.height < 1 || g.height > kMaxImageSide)
    c.fail("geometry.height",
           "expected an integer in [1, " + std::to_string(kMaxImageSide) + "], got " + std::to_string(g.height));
  check_camera(c, g.camera, eye, "geometry.camera");
  for (std::size_t i = 0; i < g.objects.size(); ++i)
    check_object(c, g.objects[i], element_key("geometry.objects", i), materials);
}

void check_texels(const Scene& s, const std::string& file) {
  const FieldCheck c(file);
  for (std::size_t i = 0; i < s.textures.size(); ++i) {
    const Texture& t = s.textures[i];
    const std::string key = element_key("textures", i);
    if (t.width < 1 || t.height < 1)
      c.fail(key, "expected a loaded image of at least 1x1 texels, got " + std::to_string(t.width) + "x" +
                      std::to_string(t.height));
    const std::size_t expected = std::size_t(t.width) * std::size_t(t.height) * 4;
    if (t.texels.size() != expected)
      c.fail(key, "expected width * height * 4 = " + std::to_string(expected) + " texel values, got " +
                      std::to_string(t.texels.size()));
    for (std::size_t k = 0; k < expected; ++k)
      if (!std::isfinite(t.texels[k])) c.fail(key, "texel value " + std::to_string(k) + " is not finite");
  }
}

}  // namespace

void detail::check_fields(const Scene& s, const std::string& file) {
  const FieldCheck c(file);
  c.finite("eye", s.eye);
  c.non_negative("ambient", s.ambient);
  c.finite("background", s.background);
  for (std::size_t i = 0; i < s.textures.size(); ++i) check_texture(c, s.textures[i], element_key("textures", i));
  if (s.materials.empty()) c.fail("materials", "expected at least one material");
  for (std::size_t i = 0; i < s.materials.size(); ++i)
    check_material(c, s.materials[i], element_key("materials", i), s.textures);
  for (std::size_t i = 0; i < s.materials.size(); ++i)
    check_model_of(c, s.materials[i], element_key("materials", i), s.models);
  for (const auto& [name, model] : s.models)
    if (model.source.empty()) c.fail("models." + name, "the model's source is empty (file " + model.path + ")");
  for (std::size_t i = 0; i < s.lights.size(); ++i) check_light(c, s.lights[i], element_key("lights", i));
  if (s.geometry && !s.gbuffer.empty()) c.fail("gbuffer", "a scene has \"geometry\" or \"gbuffer\", not both");
  if (s.geometry) check_geometry(c, *s.geometry, s.eye, s.materials.size());
  // SPEC s.5: the top-level camera rebuilds positions from a G-buffer's depth; the ray-caster
  // has its own (geometry.camera).
  if (s.camera && s.gbuffer.empty())
    c.fail("camera",
           "a top-level \"camera\" belongs to a scene with a \"gbuffer\" (it rebuilds positions from the "
           "file's depth); the ray-caster's camera is geometry.camera");
  if (s.camera) check_camera(c, *s.camera, s.eye, "camera");
}

void validate_scene(const Scene& scene) {
  detail::check_fields(scene, scene.source);
  check_texels(scene, scene.source);
}

bool scene_needs_tangents(const Scene& scene) {
  return std::any_of(scene.materials.begin(), scene.materials.end(), [](const Material& m) { return m.needs_tangent(); });
}

double srgb_to_linear(double encoded) {
  // IEC 61966-2-1, piecewise: the linear toe below 0.04045, the 2.4 power above.
  if (encoded <= 0.04045) return encoded / 12.92;
  return std::pow((encoded + 0.055) / 1.055, 2.4);
}

double linear_to_srgb(double linear) {
  if (linear <= 0.0031308) return linear * 12.92;
  return 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

}  // namespace clshade
