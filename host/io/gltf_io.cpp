// SPEC s.4's "gltf_lights": the KHR_lights_punctual lights of a glTF 2.0 file, read from its
// JSON (a .gltf, or a .glb's JSON chunk) with the project's JSON parser. Only the scene graph
// and the lights are read: buffers, images and meshes are never opened (docs/DECISIONS.md says
// why this is not tinygltf). Every error names the glTF file and the key path in it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"
#include "input_file.hpp"
#include "scene_json.hpp"
#include "scene_check.hpp"

namespace clshade {

namespace {

using json = nlohmann::json;
using detail::child_key;
using detail::element_key;
using detail::format_number;

// A 4x4 affine transform, m[row][col]; the last row is (0, 0, 0, 1) and is not stored.
using Mat = std::array<std::array<double, 4>, 3>;

constexpr Mat kIdentity{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};

Mat multiply(const Mat& a, const Mat& b) {
  Mat c{};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 4; ++k) {
      double s = k == 3 ? a[r][3] : 0.0;
      for (int j = 0; j < 3; ++j) s += a[r][j] * b[j][k];
      c[r][k] = s;
    }
  return c;
}

const char* type_name(const json& j) {
  if (j.is_array()) return "an array";
  if (j.is_object()) return "an object";
  if (j.is_string()) return "a string";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  return "null";
}

// The reading of one file: its name for messages and its root.
class Gltf {
 public:
  Gltf(std::string file, json root) : file_(std::move(file)), root_(std::move(root)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const { throw InputError(file_, key, why); }

  const json* member(const json& obj, const char* k) const {
    auto it = obj.find(k);
    return it == obj.end() ? nullptr : &*it;
  }

  const json& object(const json& j, const std::string& key) const {
    if (!j.is_object()) fail(key, std::string("expected an object, got ") + type_name(j));
    return j;
  }
  const json& array(const json& j, const std::string& key) const {
    if (!j.is_array()) fail(key, std::string("expected an array, got ") + type_name(j));
    return j;
  }
  double number(const json& j, const std::string& key) const {
    if (!j.is_number()) fail(key, std::string("expected a number, got ") + type_name(j));
    const double x = j.get<double>();
    if (!std::isfinite(x)) fail(key, "expected a finite number, got " + format_number(x));
    return x;
  }
  // An index into an array of `count` `what`s (a plural; the singular drops its "s").
  std::size_t index(const json& j, const std::string& key, std::size_t count, std::string what) const {
    if (count == 1) what.pop_back();
    const double x = j.is_number() ? j.get<double>() : -0.5;
    if (!j.is_number() || x != std::floor(x) || x < 0)
      fail(key, std::string("expected an index (an integer >= 0), got ") + (j.is_number() ? j.dump() : type_name(j)));
    if (x >= double(count))
      fail(key, j.dump() + " is out of range (" + std::to_string(count) + " " + what + ")");
    return std::size_t(x);
  }
  template <std::size_t N>
  std::array<double, N> numbers(const json& j, const std::string& key) const {
    if (!j.is_array() || j.size() != N)
      fail(key, "expected an array of " + std::to_string(N) + " numbers, got " +
                    (j.is_array() ? "an array of " + std::to_string(j.size()) + " values" : type_name(j)));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(j[i], element_key(key, i));
    return out;
  }

  const std::string& file() const { return file_; }
  const json& root() const { return root_; }

 private:
  std::string file_;
  json root_;
};

// One light of the file's KHR_lights_punctual.lights, in glTF's own frame (position at the
// origin, pointing along -z): the fields a node's transform does not change.
Light read_light(const Gltf& g, const json& j, const std::string& key) {
  g.object(j, key);
  Light l;
  l.falloff = Falloff::Gltf;
  const json* type = g.member(j, "type");
  if (type == nullptr) g.fail(child_key(key, "type"), "missing: a light needs a \"type\" (\"point\", \"spot\", \"directional\")");
  const std::string t = type->is_string() ? type->get<std::string>() : "";
  if (t == "point") l.type = LightType::Point;
  else if (t == "spot") l.type = LightType::Spot;
  else if (t == "directional") l.type = LightType::Directional;
  else g.fail(child_key(key, "type"), "expected \"point\", \"spot\" or \"directional\", got " + type->dump());
  Vec3 color{1, 1, 1};
  if (const json* c = g.member(j, "color")) {
    const auto v = g.numbers<3>(*c, child_key(key, "color"));
    for (double x : v)
      if (x < 0) g.fail(child_key(key, "color"), "expected 3 numbers >= 0, got " + c->dump());
    color = {v[0], v[1], v[2]};
  }
  double intensity = 1;
  if (const json* i = g.member(j, "intensity")) {
    intensity = g.number(*i, child_key(key, "intensity"));
    if (intensity < 0) g.fail(child_key(key, "intensity"), "expected a number >= 0, got " + format_number(intensity));
  }
  for (int k = 0; k < 3; ++k) l.intensity[size_t(k)] = color[size_t(k)] * intensity;
  // SPEC s.4: a directional light's range is ignored.
  if (const json* r = g.member(j, "range"); r != nullptr && l.type != LightType::Directional) {
    l.range = g.number(*r, child_key(key, "range"));
    if (!(l.range > 0)) g.fail(child_key(key, "range"), "expected a number > 0 (the light's reach), got " + format_number(l.range));
  }
  if (l.type == LightType::Spot) {
    const std::string sk = child_key(key, "spot");
    const json* spot = g.member(j, "spot");
    if (spot == nullptr) g.fail(sk, "missing: a spot light needs its \"spot\" object");
    g.object(*spot, sk);
    double inner = 0, outer = std::numbers::pi / 4;
    if (const json* v = g.member(*spot, "innerConeAngle")) inner = g.number(*v, child_key(sk, "innerConeAngle"));
    if (const json* v = g.member(*spot, "outerConeAngle")) outer = g.number(*v, child_key(sk, "outerConeAngle"));
    if (!(outer > 0 && outer <= std::numbers::pi / 2))
      g.fail(child_key(sk, "outerConeAngle"), "expected an angle in (0, pi/2] radians, got " + format_number(outer));
    if (!(inner >= 0))
      g.fail(child_key(sk, "innerConeAngle"), "expected an angle >= 0 radians, got " + format_number(inner));
    if (!(inner < outer))
      g.fail(child_key(sk, "innerConeAngle"), "expected an angle below outerConeAngle (" + format_number(outer) +
                                                  "), got " + format_number(inner));
    // Radians to SPEC s.4's degrees; pi/2 may round above 90 by an ulp.
    l.inner_cone_deg = std::min(inner * 180 / std::numbers::pi, 90.0);
    l.outer_cone_deg = std::min(outer * 180 / std::numbers::pi, 90.0);
    if (!(l.inner_cone_deg < l.outer_cone_deg)) g.fail(child_key(sk, "innerConeAngle"), "expected an angle below outerConeAngle");
  }
  return l;
}

// A node's own transform: its matrix (column-major), or T R S; the quaternion is normalised.
Mat local_matrix(const Gltf& g, const json& node, const std::string& key) {
  const json* matrix = g.member(node, "matrix");
  const json* t = g.member(node, "translation");
  const json* r = g.member(node, "rotation");
  const json* s = g.member(node, "scale");
  if (matrix != nullptr && (t != nullptr || r != nullptr || s != nullptr))
    g.fail(child_key(key, "matrix"), std::string("a node has a matrix or a translation, rotation and scale, not both (it has \"") +
                                         (t != nullptr ? "translation" : r != nullptr ? "rotation" : "scale") + "\" too)");
  Mat m = kIdentity;
  if (matrix != nullptr) {
    // glTF's matrix is column-major; its last row is (0, 0, 0, 1) for every transform glTF allows.
    const auto v = g.numbers<16>(*matrix, child_key(key, "matrix"));
    for (size_t c = 0; c < 4; ++c)
      for (size_t row = 0; row < 3; ++row) m[row][c] = v[c * 4 + row];
    return m;
  }
  std::array<double, 4> q{0, 0, 0, 1};
  if (r != nullptr) {
    q = g.numbers<4>(*r, child_key(key, "rotation"));
    const double n = std::hypot(std::hypot(q[0], q[1]), std::hypot(q[2], q[3]));
    if (n == 0) g.fail(child_key(key, "rotation"), "expected a non-zero quaternion [x, y, z, w], got [0, 0, 0, 0]");
    for (double& x : q) x /= n;
  }
  std::array<double, 3> sc{1, 1, 1};
  if (s != nullptr) sc = g.numbers<3>(*s, child_key(key, "scale"));
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double rot[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 3; ++c) m[size_t(row)][size_t(c)] = rot[row][c] * sc[size_t(c)];
  if (t != nullptr) {
    const auto v = g.numbers<3>(*t, child_key(key, "translation"));
    for (int row = 0; row < 3; ++row) m[size_t(row)][3] = v[size_t(row)];
  }
  return m;
}

// The file's JSON: a .glb's first chunk (after the 12-byte header), else the whole text.
// A .glb's binary chunk is not read.
std::string json_text_of(const std::string& path) {
  detail::check_input_file(path, "glTF file", 2, 1024 * detail::kMiB);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open glTF file");
  char header[12] = {};
  in.read(header, sizeof header);
  const std::streamsize got = in.gcount();
  auto u32 = [](const char* p) {
    std::uint32_t v = 0;
    for (int k = 3; k >= 0; --k) v = (v << 8) | std::uint8_t(p[k]);
    return v;
  };
  if (got == 12 && std::memcmp(header, "glTF", 4) == 0) {
    if (u32(header + 4) != 2)
      throw InputError(path, "", "expected a glTF 2.0 binary file, got container version " + std::to_string(u32(header + 4)));
    char chunk[8] = {};
    in.read(chunk, sizeof chunk);
    if (in.gcount() != 8 || u32(chunk + 4) != 0x4E4F534Au)
      throw InputError(path, "", "not a glTF binary file: its first chunk is not the JSON chunk");
    const std::uint32_t length = u32(chunk);
    if (std::uint64_t(length) + 20 > std::uint64_t(u32(header + 8)))
      throw InputError(path, "", "not a glTF binary file: its JSON chunk of " + std::to_string(length) +
                                     " bytes runs past the file's stated length");
    std::string text(length, '\0');
    in.read(text.data(), std::streamsize(length));
    if (in.gcount() != std::streamsize(length))
      throw InputError(path, "", "not a glTF binary file: the file ends inside its JSON chunk");
    return text;
  }
  std::string text(header, size_t(got));
  text.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "", "cannot read glTF file");
  return text;
}

Vec3 map_axes(const Vec3& v, bool z_up) { return z_up ? Vec3{v[0], -v[2], v[1]} : v; }

// The roots: the scene's nodes (scene, default 0), or every root node without scenes; each with
// the key that names it.
std::vector<std::pair<std::size_t, std::string>> root_nodes(const Gltf& g, const json& r, std::size_t n,
                                                            const std::vector<bool>& is_child) {
  std::vector<std::pair<std::size_t, std::string>> roots;
  if (const json* scenes = g.member(r, "scenes")) {
    g.array(*scenes, "scenes");
    std::size_t s = 0;
    if (const json* which = g.member(r, "scene")) s = g.index(*which, "scene", scenes->size(), "scenes");
    else if (scenes->empty()) g.fail("scenes", "expected at least one scene (there is no \"scene\" 0)");
    const std::string sk = element_key("scenes", s);
    const json& scene = g.object((*scenes)[s], sk);
    if (const json* list = g.member(scene, "nodes")) {
      g.array(*list, child_key(sk, "nodes"));
      for (std::size_t k = 0; k < list->size(); ++k) {
        const std::string key = element_key(child_key(sk, "nodes"), k);
        roots.emplace_back(g.index((*list)[k], key, n, "nodes"), key);
      }
    }
  } else {
    for (std::size_t i = 0; i < n; ++i)
      if (!is_child[i]) roots.emplace_back(i, element_key("nodes", i));
  }
  return roots;
}

// The walk, without recursion (a chain of nodes may be deep): each node's world matrix into
// `world`, and whether it is reached into `reached`; a node reached twice (a cycle or a shared
// child) is an error.
void walk_nodes(const Gltf& g, const std::vector<std::pair<std::size_t, std::string>>& roots,
                const std::vector<Mat>& local, const std::vector<std::vector<std::size_t>>& children,
                std::vector<Mat>& world, std::vector<bool>& reached) {
  std::vector<std::pair<std::size_t, std::string>> stack;
  for (const auto& [root_node, root_key] : roots) {
    if (reached[root_node]) g.fail(root_key, "node " + std::to_string(root_node) + " is reached twice (a cycle or a shared child)");
    reached[root_node] = true;
    world[root_node] = local[root_node];
    stack.emplace_back(root_node, root_key);
    while (!stack.empty()) {
      const std::size_t p = stack.back().first;
      stack.pop_back();
      for (std::size_t k = 0; k < children[p].size(); ++k) {
        const std::size_t c = children[p][k];
        const std::string key = element_key(element_key("nodes", p) + ".children", k);
        if (reached[c]) g.fail(key, "node " + std::to_string(c) + " is reached twice (a cycle or a shared child)");
        reached[c] = true;
        world[c] = multiply(world[p], local[c]);
        stack.emplace_back(c, key);
      }
    }
  }
}

}  // namespace

std::vector<Light> load_gltf_lights(const std::string& path, bool z_up) {
  const std::string text = json_text_of(path);
  json root;
  try {
    root = detail::parse_json(text, path);
  } catch (const InputError& e) {
    throw InputError(path, e.key(), "not a glTF file: " + e.problem());
  }
  const Gltf g(path, std::move(root));
  const json& r = g.root();
  if (!r.is_object()) g.fail("", std::string("not a glTF file: expected a JSON object, got ") + type_name(r));
  const json* asset = g.member(r, "asset");
  const json* version = asset != nullptr && asset->is_object() ? g.member(*asset, "version") : nullptr;
  if (version == nullptr || !version->is_string() || version->get<std::string>().rfind("2.", 0) != 0)
    g.fail("asset.version", "not a glTF 2.0 file: expected \"asset\": {\"version\": \"2.0\"}, got " +
                                (version != nullptr ? version->dump() : std::string("none")));

  // The lights, in the light's own frame.
  std::vector<Light> defs;
  const std::string lights_key = "extensions.KHR_lights_punctual.lights";
  if (const json* ext = g.member(r, "extensions")) {
    g.object(*ext, "extensions");
    if (const json* khr = g.member(*ext, "KHR_lights_punctual")) {
      g.object(*khr, "extensions.KHR_lights_punctual");
      if (const json* list = g.member(*khr, "lights")) {
        g.array(*list, lights_key);
        for (std::size_t i = 0; i < list->size(); ++i) defs.push_back(read_light(g, (*list)[i], element_key(lights_key, i)));
      }
    }
  }

  // The nodes: each one's transform, children and light, checked before any is walked.
  static const json kNoNodes = json::array();
  const json* nodes_json = g.member(r, "nodes");
  const json& nodes = nodes_json != nullptr ? g.array(*nodes_json, "nodes") : kNoNodes;
  const std::size_t n = nodes.size();
  std::vector<Mat> local(n);
  std::vector<std::vector<std::size_t>> children(n);
  std::vector<long> light_of(n, -1);
  std::vector<bool> is_child(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string key = element_key("nodes", i);
    const json& node = g.object(nodes[i], key);
    local[i] = local_matrix(g, node, key);
    if (const json* c = g.member(node, "children")) {
      g.array(*c, child_key(key, "children"));
      for (std::size_t k = 0; k < c->size(); ++k) {
        const std::size_t child = g.index((*c)[k], element_key(child_key(key, "children"), k), n, "nodes");
        children[i].push_back(child);
        is_child[child] = true;
      }
    }
    const json* ext = g.member(node, "extensions");
    const json* khr = ext != nullptr ? g.member(g.object(*ext, child_key(key, "extensions")), "KHR_lights_punctual") : nullptr;
    if (khr != nullptr) {
      const std::string kk = child_key(key, "extensions.KHR_lights_punctual");
      const json* light = g.member(g.object(*khr, kk), "light");
      if (light == nullptr) g.fail(child_key(kk, "light"), "missing: the node's light index");
      light_of[i] = long(g.index(*light, child_key(kk, "light"), defs.size(), "lights"));
    }
  }

  const auto roots = root_nodes(g, r, n, is_child);
  std::vector<Mat> world(n);
  std::vector<bool> reached(n, false);
  walk_nodes(g, roots, local, children, world, reached);

  // The lights of the reached nodes, in ascending node index.
  std::vector<Light> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (!reached[i] || light_of[i] < 0) continue;
    Light l = defs[size_t(light_of[i])];
    const Mat& m = world[i];
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(m[size_t(k)][3]))
        g.fail(element_key("nodes", i), "the light's position is not finite (its transforms overflow)");
    }
    l.position = map_axes({m[0][3], m[1][3], m[2][3]}, z_up);
    if (l.type != LightType::Point) {
      const Vec3 d{-m[0][2], -m[1][2], -m[2][2]};  // M3 (0, 0, -1)
      const double len = std::hypot(std::hypot(d[0], d[1]), d[2]);
      if (!(len > 0) || !std::isfinite(len))
        g.fail(element_key("nodes", i), "the light's direction M3 (0, 0, -1) is " +
                                            std::string(len > 0 ? "not finite" : "zero (a scale of 0 along z?)"));
      l.direction = map_axes({d[0] / len, d[1] / len, d[2] / len}, z_up);
    }
    out.push_back(l);
  }
  return out;
}

}  // namespace clshade
