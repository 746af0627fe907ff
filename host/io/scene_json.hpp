#pragma once
// The reading of JSON input files with the scene file's rules (SPEC s.4): duplicate keys refused,
// every key known, every value of the right type, each error naming the file, the key path and
// what was expected. Shared by scene_io.cpp (scene files) and manifest.cpp (sequence manifests,
// whose lights, materials and cameras are read as a scene's). Internal to the io library: the
// public headers name no JSON type.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"
#include "scene_check.hpp"

namespace clshade::detail {

using json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Names of the enumerations (the tables are scene_io.cpp's), shared by reading and writing so
// the two cannot drift apart.

template <typename E>
struct Name {
  const char* name;
  E value;
};

template <typename E, std::size_t N>
inline const char* name_of(const Name<E> (&names)[N], E value) {
  for (const Name<E>& n : names)
    if (n.value == value) return n.name;
  return "?";
}

template <typename E, std::size_t N>
inline std::string list_names(const Name<E> (&names)[N]) {
  std::string s;
  for (std::size_t i = 0; i < N; ++i) s += (i ? ", \"" : "\"") + std::string(names[i].name) + "\"";
  return s;
}

// "a string", "an array of 2 values", "-1.5"...: what was found instead of what was expected.
inline std::string describe(const json& j) {
  if (j.is_array()) return "an array of " + std::to_string(j.size()) + (j.size() == 1 ? " value" : " values");
  if (j.is_object()) return "an object";
  if (j.is_string()) return "the string " + j.dump();
  if (j.is_number() || j.is_boolean()) return j.dump();
  return std::string(j.type_name());
}

// ---------------------------------------------------------------------------------------------
// Parsing the text. Duplicate keys are an error: nlohmann::json would silently keep the last one.

class DuplicateKeyCheck {
 public:
  explicit DuplicateKeyCheck(const std::string& file) : file_(file) {}

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: frames_.push_back({false, 0, "", {}}); break;
      case json::parse_event_t::array_start: frames_.push_back({true, 0, "", {}}); break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        count_element();
        break;
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second) throw InputError(file_, path(), "key appears twice in one object");
        break;
      }
      case json::parse_event_t::value: count_element(); break;
    }
    return true;
  }

 private:
  struct Frame {
    bool is_array;
    std::size_t index;  // arrays: the element being read
    std::string key;    // objects: the key being read
    std::set<std::string> keys;
  };

  void count_element() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().index;
  }

  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) p = f.is_array ? element_key(p, f.index) : child_key(p, f.key);
    return p;
  }

  std::string file_;
  std::vector<Frame> frames_;
};

inline json parse_json(const std::string& text, const std::string& file) {
  try {
    return json::parse(text, DuplicateKeyCheck(file));
  } catch (const json::exception& e) {
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix; keep the line and column.
    std::string why = e.what();
    if (auto end = why.find("] "); why.rfind("[json.exception", 0) == 0 && end != std::string::npos)
      why.erase(0, end + 2);
    throw InputError(file, "", "malformed JSON: " + why);
  }
}

// ---------------------------------------------------------------------------------------------
// Reading one JSON object: it knows its file, its key path and what it is ("a point light"), so
// each error names all three.

class ObjectReader {
 public:
  ObjectReader(const json& j, const std::string& file, const std::string& path, std::string what)
      : j_(j), file_(file), path_(path), what_(std::move(what)) {
    if (!j.is_object()) throw InputError(file_, path_, "expected " + what_ + " (a JSON object), got " + describe(j));
  }

  // Every key present must be one of `keys`: unknown keys and keys of another kind of object
  // (a `direction` on a point light) are both mistakes the user wants to hear about.
  void allow(std::initializer_list<std::string_view> keys) const {
    for (const auto& item : j_.items()) {
      if (std::find(keys.begin(), keys.end(), item.key()) != keys.end()) continue;
      std::string list;
      for (std::string_view k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
      throw InputError(file_, key(item.key()), "not a key of " + what_ + " (its keys: " + list + ")");
    }
  }

  bool has(const char* k) const { return j_.contains(k); }
  std::string key(std::string_view k) const { return child_key(path_, k); }
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const char* k, const std::string& why) const { throw InputError(file_, key(k), why); }

  void require(const char* k, const std::string& expected) const {
    if (!has(k)) fail(k, "missing: " + what_ + " needs " + expected);
  }

  double number(const char* k, double fallback) const {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    if (!v.is_number()) fail(k, "expected a number, got " + describe(v));
    return v.get<double>();
  }

  Vec3 vec3(const char* k, const Vec3& fallback) const {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    if (!v.is_array() || v.size() != 3 || !std::all_of(v.begin(), v.end(), [](const json& c) { return c.is_number(); }))
      fail(k, "expected an array of 3 numbers, got " + describe(v));
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  }

  Vec3 required_vec3(const char* k) const {
    require(k, "a \"" + std::string(k) + "\" [x, y, z]");
    return vec3(k, {});
  }

  // An integer; a float with an integral value (1.0) is accepted, as JSON writers differ there.
  int integer(const char* k, int fallback) const {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    const double x = v.is_number() ? v.get<double>() : 0.5;
    if (!v.is_number() || x != std::floor(x) || x < -2147483648.0 || x > 2147483647.0)
      fail(k, "expected an integer, got " + describe(v));
    return int(x);
  }

  bool boolean(const char* k, bool fallback) const {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    if (!v.is_boolean()) fail(k, "expected true or false, got " + describe(v));
    return v.get<bool>();
  }

  std::string string(const char* k) const {
    const json& v = j_.at(k);
    if (!v.is_string() || v.get_ref<const std::string&>().empty())
      fail(k, "expected a non-empty string, got " + describe(v));
    return v.get<std::string>();
  }

  template <typename E, std::size_t N>
  E choice(const char* k, const Name<E> (&names)[N], E fallback) const {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    if (v.is_string())
      for (const Name<E>& n : names)
        if (v.get_ref<const std::string&>() == n.name) return n.value;
    fail(k, "expected one of " + list_names(names) + ", got " + describe(v));
  }

  // An array of objects, each read by `read(element, its key path)`; absent: empty.
  template <typename T, typename F>
  std::vector<T> array(const char* k, F read) const {
    std::vector<T> out;
    if (!has(k)) return out;
    const json& v = j_.at(k);
    if (!v.is_array()) fail(k, "expected an array, got " + describe(v));
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(read(v[i], element_key(key(k), i)));
    return out;
  }

  const json& at(const char* k) const { return j_.at(k); }

 private:
  const json& j_;
  const std::string& file_;
  std::string path_;
  std::string what_;
};

// ---------------------------------------------------------------------------------------------
// Parts of a scene file, read as scene_io.cpp reads them in a scene (structure only; the ranges
// are check_fields()'s, on the Scene they end up in). `path` is the object's key path.

Light read_light(const json& j, const std::string& file, const std::string& path);
Material read_material(const json& j, const std::string& file, const std::string& path);
Camera read_camera(const json& j, const std::string& file, const std::string& path);

}  // namespace clshade::detail
