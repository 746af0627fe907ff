#pragma once
// Shared by the command line's files (main.cpp: dispatch, help, argument parsing; a cmd_*.cpp
// per command or group of commands): the usage error, the quiet file operations and the
// argument helpers. Not installed.
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "clshade/context.hpp"
#include "clshade/frame_stats.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/renderer.hpp"
#include "clshade/scene.hpp"

namespace clshade::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Libraries print on their own while they read and write files (libpng writes "libpng error:
// ..." to fd 2), and clshade's rule is one line on stderr. So fd 2 goes to /dev/null around
// each file operation, here in the CLI only: the library itself never prints, and a program
// that embeds it keeps its own stderr. What went wrong still arrives, as the exception.
template <class F>
auto quietly(F&& f) {
  std::fflush(stderr);
  struct Restore {
    int saved;
    ~Restore() {
      if (saved < 0) return;
      std::fflush(stderr);
      dup2(saved, 2);
      close(saved);
    }
  } restore{dup(2)};
  if (restore.saved >= 0) {
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null >= 0) {
      dup2(null, 2);
      close(null);
    }
  }
  return f();
}

// Arguments of one command: positionals, flags (--stats) and options with a value (--device X).
struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;
  std::map<std::string, bool> flags;

  bool flag(const std::string& name) const { return flags.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const {
    auto it = values.find(name);
    if (it == values.end()) return std::nullopt;
    return it->second;
  }
};

// The arguments of `command` (argv without the command): options named in `with_value` take a
// value (--name V or --name=V), those in `flags` none, -o is --output; exactly `positionals`
// others. Throws UsageError otherwise.
Args parse(const std::string& command, int argc, char** argv, const std::vector<std::string>& with_value,
           const std::vector<std::string>& flags, size_t positionals);

// A path's extension in lower case, "" where it has none.
std::string lower_extension(const std::string& path);

// -o's path, its extension one of `extensions`.
std::string output_path(const Args& a, const std::string& command, const std::vector<std::string>& extensions);

// --name's value as an integer from 1 to 1000000, or a number >= 0; `fallback` where absent.
int positive_int(const Args& a, const std::string& command, const std::string& name, int fallback);
double number(const Args& a, const std::string& command, const std::string& name, double fallback);

// The G-buffer to shade: --gbuffer's file (with --layer), else the scene's own.
GBuffer gbuffer_for(const Scene& scene, const Args& a);

// What render and reference write.
inline const std::vector<std::string> kImageTypes = {"png", "exr", "jpg", "jpeg", "tif", "tiff"};

// The shading options render and render-seq share (cmd_render.cpp), checked against the output
// path's type before any work: --variant, --precision, --pixel-format, --encode, --culling,
// --light-cutoff, --opaque-background.
struct ShadeOptions {
  std::string variant_name = "specialised";
  Variant variant = Variant::Specialised;
  Precision precision = Precision::Precise;
  PixelFormat format = PixelFormat::RGBA32F;
  Encoding encoding = Encoding::SRGB;
  bool culling = true;
  double cutoff = 0;
  bool opaque_background = false;
  bool cull_efficiency = false;  // --stats or --json: the lights that reach each pixel counted too
};
ShadeOptions shade_options(const Args& a, const std::string& command, const std::string& out);
// The kernel configuration for the scene and its G-buffer: position from depth in the kernel
// where the G-buffer gives depth and the mode reads float planes.
KernelConfig shade_config(const Scene& scene, const GBuffer& g, Context& context, const ShadeOptions& o);
// The renderer's frame settings from the options (culling, cutoff, opaque background).
void configure(Renderer& renderer, const ShadeOptions& o);

// One frame's image in the options' pixel format, shaded and written (whole, quietly).
struct FrameImages {
  Image rgba;
  ImageHalf half;
  Image8 srgb8;
  void shade(Renderer& renderer, const GBuffer& g, PixelFormat format);
  void write(const std::string& out, const ShadeOptions& o) const;
};

// "light culling      none (why)\n" for --stats where nothing was culled, else "".
std::string culling_note(const FrameStats& s, const ShadeOptions& o);
// The one stderr line for a kernel variant built (not taken from a program cache).
void say_if_built(const FrameStats& s);

int cmd_render(int argc, char** argv);
int cmd_render_seq(int argc, char** argv);
int cmd_gbuffer(int argc, char** argv);
int cmd_reference(int argc, char** argv);
int cmd_compare(int argc, char** argv);
int cmd_devices(int argc, char** argv);
int cmd_selftest(int argc, char** argv);
int cmd_test_model(int argc, char** argv);

}  // namespace clshade::cli
