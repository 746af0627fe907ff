// Sequence manifests (clshade/sequence.hpp): reading with the scene file's rules, a frame's
// scene, and a live renderer brought from one frame to the next.
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "clshade/error.hpp"
#include "clshade/sequence.hpp"
#include "input_file.hpp"
#include "scene_check.hpp"
#include "scene_json.hpp"

namespace clshade {
namespace {

namespace fs = std::filesystem;
using detail::json;
using detail::ObjectReader;

// As scene files resolve theirs: against the manifest's folder, made absolute.
std::string resolve(const std::string& path, const std::string& base_dir) {
  const fs::path p(path);
  if (p.is_absolute()) return path;
  return fs::absolute(base_dir.empty() ? p : fs::path(base_dir) / p).string();
}

SequenceFrame read_frame(const json& j, const std::string& file, const std::string& path, const std::string& base_dir) {
  ObjectReader r(j, file, path, "a frame");
  r.allow({"gbuffer", "eye", "camera", "ambient", "background", "lights", "materials"});
  SequenceFrame f;
  if (r.has("gbuffer")) f.gbuffer = resolve(r.string("gbuffer"), base_dir);
  if (r.has("eye")) f.eye = r.vec3("eye", {});
  if (r.has("camera")) f.camera = detail::read_camera(r.at("camera"), file, r.key("camera"));
  if (r.has("ambient")) f.ambient = r.vec3("ambient", {});
  if (r.has("background")) f.background = r.vec3("background", {});
  if (r.has("lights"))
    f.lights = r.array<Light>("lights", [&](const json& e, const std::string& p) { return detail::read_light(e, file, p); });
  if (r.has("materials"))
    f.materials =
        r.array<Material>("materials", [&](const json& e, const std::string& p) { return detail::read_material(e, file, p); });
  return f;
}

Manifest read_root(const json& root, const std::string& file, const std::string& base_dir) {
  ObjectReader r(root, file, "", "a sequence manifest");
  r.allow({"scene", "frames"});
  r.require("scene", "a \"scene\" (the scene file's path)");
  r.require("frames", "\"frames\" with at least one frame");
  Manifest m;
  m.source = file;
  m.scene = resolve(r.string("scene"), base_dir);
  m.frames = r.array<SequenceFrame>(
      "frames", [&](const json& e, const std::string& p) { return read_frame(e, file, p, base_dir); });
  if (m.frames.empty()) r.fail("frames", "expected at least one frame, got an empty array");
  return m;
}

bool starts_key(const std::string& key, std::string_view prefix) {
  return key.rfind(prefix, 0) == 0 && (key.size() == prefix.size() || key[prefix.size()] == '.' || key[prefix.size()] == '[');
}

// A check_fields() error on a frame's scene, named by the frame's own key where the frame set
// it; else by the frame alone, saying which of the scene's values its changes broke.
[[noreturn]] void rethrow_for_frame(const InputError& e, const Manifest& m, const SequenceFrame& f, std::size_t k,
                                    bool camera_is_raycasters) {
  const std::string frame = detail::element_key("frames", k);
  const std::string& key = e.key();
  if (camera_is_raycasters && starts_key(key, "geometry.camera"))
    throw InputError(m.source, frame + "." + key.substr(std::string_view("geometry.").size()), e.problem());
  const std::pair<std::string_view, bool> own[] = {
      {"eye", f.eye.has_value()},           {"ambient", f.ambient.has_value()},     {"background", f.background.has_value()},
      {"lights", f.lights.has_value()},     {"materials", f.materials.has_value()}, {"camera", f.camera.has_value()},
      {"gbuffer", !f.gbuffer.empty()}};
  for (const auto& [name, set] : own)
    if (set && starts_key(key, name)) throw InputError(m.source, frame + "." + key, e.problem());
  throw InputError(m.source, frame, "with this frame's changes, the scene's " + key + ": " + e.problem());
}

}  // namespace

Manifest parse_manifest(const std::string& json_text, const std::string& name, const std::string& base_dir) {
  return read_root(detail::parse_json(json_text, name), name, base_dir);
}

Manifest read_manifest(const std::string& path) {
  // "{}" is the smallest JSON object; 256 MiB holds millions of frames.
  detail::check_input_file(path, "manifest", 2, 256 * detail::kMiB);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open manifest: " + std::generic_category().message(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "cannot read manifest");
  Manifest m = parse_manifest(text.str(), path, fs::path(path).parent_path().string());
  // Looked for before anything is shaded, as a scene's textures are before any is read.
  for (std::size_t k = 0; k < m.frames.size(); ++k) {
    const std::string& g = m.frames[k].gbuffer;
    std::error_code ec;
    if (!g.empty() && !fs::is_regular_file(g, ec))
      throw InputError(path, detail::element_key("frames", k) + ".gbuffer",
                       "G-buffer file not found or not a regular file (looked for " + g + ")");
  }
  return m;
}

Scene frame_scene(const Manifest& manifest, const Scene& scene, std::size_t k) {
  if (k >= manifest.frames.size())
    throw InputError(manifest.source, "frames", "no frame " + std::to_string(k) + " (the manifest has " +
                                                    std::to_string(manifest.frames.size()) + ")");
  const SequenceFrame& f = manifest.frames[k];
  Scene s = scene;
  if (!f.gbuffer.empty()) {
    s.gbuffer = f.gbuffer;
    s.geometry.reset();
  }
  if (f.eye) s.eye = *f.eye;
  if (f.ambient) s.ambient = *f.ambient;
  if (f.background) s.background = *f.background;
  if (f.lights) s.lights = *f.lights;
  if (f.materials) s.materials = *f.materials;
  const bool camera_is_raycasters = f.camera && s.geometry.has_value();
  if (f.camera) (camera_is_raycasters ? s.geometry->camera : s.camera.emplace()) = *f.camera;
  try {
    detail::check_fields(s, manifest.source);
  } catch (const InputError& e) {
    rethrow_for_frame(e, manifest, f, k, camera_is_raycasters);
  }
  return s;
}

void check_manifest(const Manifest& manifest, const Scene& scene) {
  for (std::size_t k = 0; k < manifest.frames.size(); ++k) (void)frame_scene(manifest, scene, k);
}

FrameChange apply_frame(Renderer& renderer, const Scene& current, const Scene& next) {
  FrameChange c;
  // The depth G-buffer's camera is frame constants that only update() sends; the ray-caster's
  // camera shapes the G-buffer, not the renderer's state.
  if (current.ambient != next.ambient || current.background != next.background || current.materials != next.materials ||
      current.camera != next.camera || current.textures != next.textures) {
    renderer.update(next);
    c.full = true;
    return c;
  }
  // The eye first: set_eye() sends the held lights again where they are held relative to it.
  if (current.eye != next.eye) {
    renderer.set_eye(next.eye);
    c.eye = true;
  }
  if (current.lights != next.lights) {
    renderer.set_lights(next.lights);
    c.lights = true;
  }
  return c;
}

std::vector<std::size_t> shard_frames(std::size_t frames, std::size_t index, std::size_t count) {
  if (count == 0 || index >= count)
    throw InputError("", "shard", "expected an index below the count, got " + std::to_string(index) + "/" +
                                      std::to_string(count));
  std::vector<std::size_t> out;
  for (std::size_t k = index; k < frames; k += count) out.push_back(k);
  return out;
}

OutputPattern OutputPattern::parse(const std::string& text) {
  const auto fail = [&] {
    throw InputError("", "output pattern",
                     text + ": expected a path with one integer conversion for the frame's index (%d or %04d; %% for a "
                            "literal %)");
  };
  OutputPattern p;
  bool found = false;
  std::string* side = &p.before;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      *side += text[i];
      continue;
    }
    if (i + 1 < text.size() && text[i + 1] == '%') {
      *side += '%';
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    const bool zero = j < text.size() && text[j] == '0';
    if (zero) ++j;
    int width = 0;
    while (j < text.size() && text[j] >= '0' && text[j] <= '9' && width < 100) width = width * 10 + (text[j++] - '0');
    if (j >= text.size() || text[j] != 'd' || width > 20 || found) fail();
    found = true;
    p.zero = zero;
    p.width = width;
    side = &p.after;
    i = j;
  }
  if (!found) fail();
  return p;
}

std::string OutputPattern::path(std::size_t k) const {
  std::string digits = std::to_string(k);
  if (int(digits.size()) < width) digits.insert(0, std::size_t(width) - digits.size(), zero ? '0' : ' ');
  return before + digits + after;
}

std::size_t remove_temporaries(const OutputPattern& pattern, const std::vector<std::size_t>& frames) {
  std::set<std::string> outputs;
  std::set<fs::path> folders;
  for (std::size_t k : frames) {
    outputs.insert(pattern.path(k));
    folders.insert(fs::path(pattern.path(k)).parent_path());
  }
  std::size_t removed = 0;
  for (const fs::path& folder : folders) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder.empty() ? fs::path(".") : folder, ec)) {
      const std::string name = e.path().filename().string();
      const auto tmp = name.rfind(".tmp-");
      if (tmp == std::string::npos || name.size() != tmp + 13 ||
          name.find_first_not_of("0123456789abcdef", tmp + 5) != std::string::npos)
        continue;
      if (outputs.count((folder / name.substr(0, tmp)).string()) && fs::remove(e.path(), ec)) ++removed;
    }
  }
  return removed;
}

}  // namespace clshade
