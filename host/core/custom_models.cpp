// A user's shading models (SPEC s.1, docs/CUSTOM-MODELS.md): their declarations read from the
// source, and the text the kernel program gets in place of model.cl's marker line.
#include "custom_models.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"
#include "program_cache.hpp"

namespace clshade {
namespace {

// The words of a declaration line after its tag ("//@param roughness 0.01 1" -> {"roughness",
// "0.01", "1"}).
std::vector<std::string> words(const std::string& rest) {
  std::istringstream in(rest);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

bool number(const std::string& text, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool identifier(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

// A file name inside a #line directive's quotes.
std::string quoted(const std::string& s) {
  std::string q;
  for (char c : s) {
    if (c == '"' || c == '\\') q.push_back('\\');
    if (c != '\n') q.push_back(c);
  }
  return q;
}

}  // namespace

CustomModel parse_model_source(const std::string& source, const std::string& file, const std::string& path) {
  CustomModel m;
  m.path = path;
  m.file = file;
  m.source = source;
  std::istringstream in(source);
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const std::size_t at = line.find_first_not_of(" \t");
    if (at == std::string::npos || line.compare(at, 3, "//@") != 0) continue;
    const std::string key = "line " + std::to_string(line_no);
    const std::vector<std::string> w = words(line.substr(at + 3));
    if (w.empty()) throw InputError(file, key, "expected //@param NAME LO HI [int] or //@bound B after \"//@\"");
    if (w[0] == "param") {
      ModelParam p;
      if (w.size() < 4 || w.size() > 5 || !identifier(w[1]) || !number(w[2], &p.lo) || !number(w[3], &p.hi) ||
          (w.size() == 5 && w[4] != "int"))
        throw InputError(file, key, "expected //@param NAME LO HI [int] (a name, two finite numbers, optional \"int\")");
      if (!(p.lo <= p.hi)) throw InputError(file, key, "expected LO <= HI in //@param " + w[1]);
      p.name = w[1];
      p.integer = w.size() == 5;
      for (const ModelParam& q : m.params)
        if (q.name == p.name) throw InputError(file, key, "parameter " + p.name + " is declared twice");
      if (m.params.size() == std::size_t(kMaxModelParams))
        throw InputError(file, key, "more than " + std::to_string(kMaxModelParams) + " parameters declared");
      m.params.push_back(p);
    } else if (w[0] == "bound") {
      double b = 0;
      if (w.size() != 2 || !number(w[1], &b) || !(b >= 0))
        throw InputError(file, key, "expected //@bound B, a finite number >= 0");
      if (m.bound) throw InputError(file, key, "//@bound is declared twice");
      m.bound = b;
    } else {
      throw InputError(file, key, "unknown declaration //@" + w[0] + ": expected //@param or //@bound");
    }
  }
  return m;
}

namespace detail {

std::size_t custom_model_index(const Scene& scene, const std::string& name) {
  std::size_t k = 0;
  for (const auto& entry : scene.models) {
    if (entry.first == name) return k;
    ++k;
  }
  return scene.models.size();
}

std::string custom_models_text(const Scene& scene) {
  if (scene.models.empty()) return "";
  std::ostringstream o;
  std::size_t k = 0;
  for (const auto& [name, model] : scene.models) {
    // The user's function `model` under a name of its own, declared always-inline first so that
    // the light loop folds it in like a built-in model; #line gives build logs the user's file.
    o << "#define model clshade_model_" << k << "\n"
      << "ALWAYS_INLINE real3 model(ModelInput in);\n"
      << "#line 1 \"" << quoted(model.file.empty() ? name : model.file) << "\"\n"
      << model.source << "\n"
      << "#undef model\n";
    ++k;
  }
  o << "inline ALWAYS_INLINE real3 custom_model(const int k, ModelInput in) {\n";
  for (std::size_t i = 0; i < k; ++i) o << "  if (k == " << i << ") return clshade_model_" << i << "(in);\n";
  o << "  return splat3((real)(0));\n}\n";
  return o.str();
}

unsigned long long custom_models_hash(const std::string& text) { return fnv1a(text.data(), text.size()); }

std::string with_custom_models(std::string_view base, const std::string& text) {
  std::string src(base);
  if (text.empty()) return src;
  static const std::string marker = "//@clshade-custom-models";
  const std::size_t at = src.find(marker);
  if (at == std::string::npos) throw Error("the kernel source has no place for custom models (model.cl's marker)");
  // The lines after the marker keep their own #line numbering: the embedded source puts a #line
  // before every piece, and the next piece follows the marker.
  src.replace(at, marker.size(), text);
  return src;
}

}  // namespace detail
}  // namespace clshade
