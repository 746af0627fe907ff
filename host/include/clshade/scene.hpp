#pragma once
// The scene of SPEC section 4: viewer, ambient light, lights, materials, textures, and either
// analytic geometry to ray-cast or the path of a G-buffer EXR. Plain data in double precision;
// the kernels get a float copy, the reference uses it as it is.
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace clshade {

using Vec3 = std::array<double, 3>;

enum class LightType { Point, Directional, Spot };

// SPEC s.1: how a point or spot light falls off. Lecture: min(1 / (c1 + c2 d + c3 d^2), 1), the
// window max(0, 1 - (d/r)^4)^2 and the cone max(cos_a, 0)^e. Gltf: KHR_lights_punctual's
// w_g(d) / max(d^2, 1e-4) with w_g = min(max(1 - (d/r)^4, 0), 1), and the cone
// min(max(cos_a s + o, 0), 1)^2 between inner_cone_deg and outer_cone_deg. A directional
// light's f_att is 1 under either.
enum class Falloff { Lecture, Gltf };

struct Light {
  LightType type = LightType::Point;
  Vec3 position{0, 0, 0};     // point, spot
  Vec3 direction{0, 0, -1};   // directional, spot: the direction the light travels
  Vec3 intensity{1, 1, 1};    // Ip
  Vec3 attenuation{1, 0, 0};  // c1, c2, c3 of min(1 / (c1 + c2 d + c3 d^2), 1); point, spot
  double cutoff_deg = 180;    // spot: [0, 90] or exactly 180 (no cone)
  double exponent = 0;        // spot: e >= 0
  // point, spot: the reach r > 0 of SPEC s.1's window max(0, 1 - (d/r)^4)^2, exactly 0 from
  // d = r on; infinite: no range (the file has no "range"), the window is 1.
  double range = INFINITY;
  Falloff falloff = Falloff::Lecture;
  // gltf spot: the cone's inner and outer angles, 0 <= inner < outer <= 90 (the lecture's
  // attenuation, cutoff_deg and exponent do not apply to a gltf light).
  double inner_cone_deg = 0;
  double outer_cone_deg = 45;
  // Field by field (== on the doubles): what a frame of a sequence compares to send only what
  // changed.
  bool operator==(const Light&) const = default;
};

// A spot whose factor is not 1 everywhere: a gltf spot, or a lecture spot with a cone
// (cutoff_deg 180 makes a lecture spot a point light, SPEC s.1).
inline bool has_cone(const Light& l) {
  return l.type == LightType::Spot && (l.falloff == Falloff::Gltf || l.cutoff_deg != 180);
}

// Custom: the user's own shading model (SPEC s.1), named by Material::model among Scene::models.
enum class SpecularModel { None, Phong, BlinnPhong, CookTorrance, Custom };

// The most numbers a custom model's material gives it (SPEC s.1's `params`).
constexpr int kMaxModelParams = 8;

// A texture's further roles (SPEC s.3), each absent where `texture` is -1.
// The light map: LM = strength * texel colour at uv set `uv`, added to the ambient light.
struct LightMap {
  int texture = -1;
  int uv = 1;             // 0 or 1
  double strength = 1;    // finite, >= 0
  bool operator==(const LightMap&) const = default;
};
// A tangent-space normal map at uv0: t = 2 c - 1, t.x and t.y times `scale`, t.y negated where
// `green_down` ("green": "-y", DirectX's convention); n = normalize(t.x T' + t.y B' + t.z n0).
struct NormalMap {
  int texture = -1;
  double scale = 1;       // finite
  bool green_down = false;
  bool operator==(const NormalMap&) const = default;
};
// A height field at uv0 (the texel's first channel): n = normalize(n0 - scale (h_u T' + h_v B')),
// with the derivatives of its bilinear interpolant whatever the texture's filter.
struct BumpMap {
  int texture = -1;
  double scale = 1;       // finite; negative inverts the bumps
  bool operator==(const BumpMap&) const = default;
};

struct Material {
  Vec3 ka{1, 1, 1};
  Vec3 kd{1, 1, 1};
  Vec3 ks{0, 0, 0};
  double shininess = 1;  // Phong and Blinn-Phong exponent s >= 0
  SpecularModel specular = SpecularModel::Phong;
  int texture0 = -1;  // index into Scene::textures, -1: none; sampled at uv0
  int texture1 = -1;  // sampled at uv1
  double mix = 0.5;   // T = (1 - mix) tex0 + mix tex1 when both are present
  bool lit = true;    // false: the output is T alone
  double roughness = 0.5;  // Cook-Torrance Beckmann m > 0
  Vec3 f0{0.04, 0.04, 0.04};  // Cook-Torrance Schlick reflectance at normal incidence
  // specular Custom: the model's name (a key of Scene::models) and its numbers (missing ones 0).
  std::string model;
  std::array<double, kMaxModelParams> params{};
  // SPEC s.3's roles; at most one of normal_map and bump_map. An unlit material applies none.
  LightMap light_map;
  NormalMap normal_map;
  BumpMap bump_map;
  bool has_light_map() const { return light_map.texture >= 0; }
  // Whether the material perturbs its normal (a normal or bump map): it needs the G-buffer's
  // tangent (SPEC s.5).
  bool needs_tangent() const { return normal_map.texture >= 0 || bump_map.texture >= 0; }
  bool operator==(const Material&) const = default;
};

// A parameter a custom model's file declares (docs/CUSTOM-MODELS.md: `//@param NAME LO HI [int]`):
// a scene's value must lie in [lo, hi], and be an integer where `integer`.
struct ModelParam {
  std::string name;
  double lo = 0, hi = 0;
  bool integer = false;
};

// A user's shading model (SPEC s.1, docs/CUSTOM-MODELS.md): one OpenCL C function, compiled into
// the float kernel and, from the same text, into the double (fp64) one.
struct CustomModel {
  std::string path;    // as the scene wrote it (for messages and for saving the scene)
  std::string file;    // the file read (resolved), named by build errors through #line
  std::string source;  // the file's text
  std::vector<ModelParam> params;  // the declared parameters, in the order of Material::params
  // `//@bound B`: the model returns at most B per unit of f_att Ip in every channel (the light
  // cutoff's budget); unset: unbounded, lights without a range are not culled by the cutoff.
  std::optional<double> bound;
};

// Reads a model's declarations from its source (`//@param`, `//@bound` lines); throws InputError
// naming `file`, the line (as key "line N") and what was expected.
CustomModel parse_model_source(const std::string& source, const std::string& file, const std::string& path);

enum class Filter { Nearest, Linear };
enum class Wrap { Repeat, Clamp, Mirror };
enum class ColorSpace { SRGB, Linear, Raw };

struct Texture {
  // As written in the scene (for messages and for saving the scene); may be empty for a texture
  // whose texels are filled in code.
  std::string path;
  Filter filter = Filter::Nearest;
  Wrap wrap = Wrap::Repeat;
  bool flip_y = true;  // v = 0 is the image's bottom row
  std::optional<ColorSpace> color_space;  // unset: from the file's pixel format (SPEC s.3)
  int width = 0;
  int height = 0;
  // Linear RGBA after decoding (sRGB decoded, raw scaled), row 0 = the image's top row,
  // width * height * 4 values. Filled by load_scene(), or by the caller: texels given in code
  // are taken as linear values as they stand. `color_space` says how a file's values are
  // decoded when it is read; nothing applies it to texels already here.
  std::vector<double> texels;
  bool operator==(const Texture&) const = default;
};

enum class ObjectType { Sphere, Plane, Box };

struct Object {
  ObjectType type = ObjectType::Sphere;
  Vec3 center{0, 0, 0};  // sphere
  double radius = 1;     // sphere
  Vec3 point{0, 0, 0};   // plane
  Vec3 normal{0, 1, 0};  // plane
  Vec3 u_axis{1, 0, 0};  // plane: the direction of u
  Vec3 min{-1, -1, -1};  // box
  Vec3 max{1, 1, 1};     // box
  int material = 0;
};

struct Camera {
  double fov_deg = 60;  // vertical field of view
  Vec3 target{0, 0, 0};
  Vec3 up{0, 1, 0};
  bool operator==(const Camera&) const = default;
};

struct Geometry {
  int width = 0;
  int height = 0;
  Camera camera;
  std::vector<Object> objects;
};

struct Scene {
  Vec3 eye{0, 0, 0};
  Vec3 ambient{0, 0, 0};
  Vec3 background{0, 0, 0};
  std::vector<Texture> textures;
  std::vector<Material> materials;
  std::vector<Light> lights;
  std::optional<Geometry> geometry;  // ray-cast into a G-buffer, or
  std::string gbuffer;               // the G-buffer EXR, resolved against the scene's folder
  // SPEC s.5: the camera of a `gbuffer` that gives depth instead of position (the eye is `eye`);
  // only with `gbuffer`. Meanings and defaults as geometry.camera.
  std::optional<Camera> camera;
  std::string source;                // the file the scene came from (for messages); may be empty
  // SPEC s.1: the custom shading models materials name, by name (the scene's "models").
  std::map<std::string, CustomModel> models;
};

// SPEC s.4's "gltf_lights": the KHR_lights_punctual lights of a glTF 2.0 file (.gltf or .glb),
// one per node that carries one, of the nodes reachable from the file's scene in ascending node
// index, each with falloff Gltf; z_up maps glTF's (x, y, z) to (x, -z, y). Buffers and images
// are not read. Throws InputError naming the file and the key.
std::vector<Light> load_gltf_lights(const std::string& path, bool z_up);

// Reads and validates a scene file (SPEC s.4) and loads its textures. Throws InputError that
// names the file, the key and what was expected; nothing is loaded on error.
Scene load_scene(const std::string& path);

// Parses a scene from JSON text; relative paths are taken against base_dir. `name` is used in
// messages. Textures are loaded from disk unless load_textures is false.
Scene parse_scene(const std::string& json_text, const std::string& name, const std::string& base_dir,
                  bool load_textures = true);

// Checks the invariants SPEC states (counts, ranges, indices, texel sizes); throws InputError.
void validate_scene(const Scene& scene);

// Writes a scene as SPEC s.4 JSON with every key written out. Texture paths are written as
// stored in Texture::path; texels are not written.
std::string scene_to_json(const Scene& scene);
void save_scene(const Scene& scene, const std::string& path);

// Reads an image with OpenImageIO and decodes it to linear RGBA as SPEC s.3 says; the texture's
// color_space (or, if unset, the file's format) decides the decoding.
void load_texture(Texture& texture, const std::string& resolved_path);
// The same, and *resolved is the colour space the texels were decoded with (the texture's, or
// the file format's default).
void load_texture(Texture& texture, const std::string& resolved_path, ColorSpace* resolved);

// Whether some material of the scene, lit or not (SPEC s.3), uses a normal or bump map, so that
// its G-buffer must hold the tangent channels (SPEC s.5).
bool scene_needs_tangents(const Scene& scene);

// sRGB electro-optical transfer function (IEC 61966-2-1), and its inverse.
double srgb_to_linear(double encoded);
double linear_to_srgb(double linear);

}  // namespace clshade
