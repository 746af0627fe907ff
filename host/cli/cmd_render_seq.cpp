// clshade render-seq: the frames of a sequence manifest (clshade/sequence.hpp) shaded by one
// renderer, each written whole to the output pattern's file for its index; a shard of them with
// --shard, the missing ones with --resume.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "cli.hpp"
#include "clshade/error.hpp"
#include "clshade/raycast.hpp"
#include "clshade/sequence.hpp"

namespace clshade::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// -o's pattern; its errors are usage errors.
OutputPattern parse_pattern(const std::string& text) {
  try {
    return OutputPattern::parse(text);
  } catch (const InputError& e) {
    throw UsageError("render-seq: -o " + e.problem());
  }
}

// --shard I/N: 0 <= I < N.
std::pair<std::size_t, std::size_t> parse_shard(const std::string& v) {
  const std::string usage = "render-seq: --shard " + v + ": expected I/N with 0 <= I < N (e.g. --shard 0/3)";
  const auto slash = v.find('/');
  if (slash == std::string::npos) throw UsageError(usage);
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) throw UsageError(usage);
    return std::size_t(std::stoul(s));
  };
  const std::size_t i = number(v.substr(0, slash)), n = number(v.substr(slash + 1));
  if (n == 0 || i >= n) throw UsageError(usage);
  return {i, n};
}

bool exists(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// The progress line, on a terminal only: a log file gets nothing but errors.
class Progress {
 public:
  Progress() : on_(isatty(2) != 0) {}
  void show(std::size_t done, std::size_t total, std::size_t k) {
    if (!on_) return;
    std::fprintf(stderr, "\rclshade: frame %zu of %zu (frames[%zu])   ", done, total, k);
    std::fflush(stderr);
    shown_ = true;
  }
  // Ends the line, so that what follows starts on its own.
  void end() {
    if (shown_) std::fputc('\n', stderr);
    shown_ = false;
  }

 private:
  bool on_;
  bool shown_ = false;
};

}  // namespace

int cmd_render_seq(int argc, char** argv) {
  const Args a = parse("render-seq", argc, argv,
                       {"output", "device", "layer", "shard", "encode", "variant", "culling", "light-cutoff", "precision",
                        "pixel-format"},
                       {"resume", "stats", "json", "opaque-background"}, 1);
  const std::string out = output_path(a, "render-seq", kImageTypes);
  const OutputPattern pattern = parse_pattern(out);
  const ShadeOptions o = shade_options(a, "render-seq", out);
  const auto [shard, shards] = a.value("shard") ? parse_shard(*a.value("shard")) : std::pair<std::size_t, std::size_t>{0, 1};

  // Everything that can be checked is, before the first frame: the manifest, its G-buffer files'
  // presence, the scene, every frame's values, the output folder.
  const Manifest m = quietly([&] { return read_manifest(a.positional[0]); });
  const Scene scene = quietly([&] { return load_scene(m.scene); });
  check_manifest(m, scene);
  std::vector<std::size_t> todo;
  std::size_t skipped = 0;
  for (std::size_t k : shard_frames(m.frames.size(), shard, shards)) {
    if (a.flag("resume") && exists(pattern.path(k))) ++skipped;
    else todo.push_back(k);
  }
  std::set<fs::path> folders;
  for (std::size_t k : todo) folders.insert(fs::path(pattern.path(k)).parent_path());
  for (const fs::path& folder : folders) {
    std::error_code ec;
    if (!folder.empty() && !fs::is_directory(folder, ec))
      throw Error("cannot write " + out + ": the folder " + folder.string() + " does not exist");
  }
  if (a.flag("resume")) remove_temporaries(pattern, todo);

  SequenceOptions options;
  options.layer = a.value("layer").value_or("");
  options.variant = o.variant;
  options.precision = o.precision;
  options.format = o.format;
  options.encoding = o.encoding;
  options.culling = o.culling;
  options.light_cutoff = o.cutoff;
  options.opaque_background = o.opaque_background;

  Progress progress;
  const auto start = std::chrono::steady_clock::now();
  std::optional<Context> context;
  std::optional<SequenceRenderer> frames;
  double device_ms = 0;
  for (std::size_t done = 0; done < todo.size(); ++done) {
    const std::size_t k = todo[done];
    progress.show(done + 1, todo.size(), k);
    const std::string path = pattern.path(k);
    try {
      if (!context) {
        context.emplace(a.value("device").value_or(""));
        frames.emplace(*context, m, scene, options);
      }
      const FrameStats& s = quietly([&]() -> const FrameStats& { return frames->render(k, path); });
      device_ms += s.frame.device_ms;
      if (a.flag("json")) {
        progress.end();
        const json j = {{"frame", k},
                        {"output", path},
                        {"width", frames->width()},
                        {"height", frames->height()},
                        {"variant", o.variant_name},
                        {"precision", precision_name(o.precision)},
                        {"pixel_format", pixel_format_name(o.format)},
                        {"light_cutoff", o.cutoff},
                        {"times", {{"device_ms", s.frame.device_ms}, {"shade_ms", s.frame.shade_ms}, {"cull_ms", s.frame.cull.ms}}},
                        {"stats", json::parse(stats_json(s))}};
        std::cout << j.dump() << "\n" << std::flush;
      } else if (a.flag("stats")) {
        progress.end();
        std::printf("frames[%zu]  %s  %d x %d  device %.3f ms%s\n", k, path.c_str(), frames->width(), frames->height(),
                    s.frame.device_ms, s.lifetime.rebuilt ? "  (rebuilt)" : "");
        std::fflush(stdout);
      }
    } catch (const BuildError&) {
      progress.end();
      throw;  // main prints its log
    } catch (const std::exception& e) {
      progress.end();
      // Frames before this one are written; this one is not (outputs are renamed into place).
      throw Error(m.source + ": frames[" + std::to_string(k) + "]: " + e.what());
    }
  }
  progress.end();
  if (a.flag("stats")) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("frames             %zu shaded, %zu skipped (--resume): shard %zu/%zu of the manifest's %zu\n",
                todo.size(), skipped, shard, shards, m.frames.size());
    std::printf("time               %.3f s, %.2f frames/s; device %.3f ms in all\n", s,
                s > 0 ? double(todo.size()) / s : 0.0, device_ms);
  }
  // As render says it, once, at the end (a failing run prints its one error line alone).
  const std::size_t built = frames ? frames->kernels_built() : 0;
  if (built == 1)
    std::fprintf(stderr, "clshade: built a new kernel variant in %.1f s; later runs take it from the program cache\n",
                 frames->build_ms() * 1e-3);
  else if (built > 1)
    std::fprintf(stderr, "clshade: built %zu new kernel variants in %.1f s; later runs take them from the program cache\n",
                 built, frames->build_ms() * 1e-3);
  return 0;
}

}  // namespace clshade::cli
