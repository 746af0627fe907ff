// clshade: the command-line front end. Each command is a few calls into the library; the work
// (loading, ray-casting, shading, comparing) lives there. This file holds the dispatch, the help
// and the argument helpers (cli.hpp); the commands live in the cmd_*.cpp files.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "cli.hpp"
#include "clshade/error.hpp"
#include "clshade/raycast.hpp"
#include "clshade/version.hpp"

namespace clshade::cli {

Args parse(const std::string& command, int argc, char** argv, const std::vector<std::string>& with_value,
           const std::vector<std::string>& flags, size_t positionals) {
  Args a;
  for (int i = 0; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "-o") s = "--output";
    if (s.size() > 1 && s[0] == '-' && s[1] != '-')
      throw UsageError(command + ": unknown option " + s + " (see clshade " + command + " --help)");
    if (s.rfind("--", 0) == 0) {
      std::string name = s.substr(2), val;
      const auto eq = name.find('=');
      const bool inline_value = eq != std::string::npos;
      if (inline_value) {
        val = name.substr(eq + 1);
        name.resize(eq);
      }
      if (std::find(with_value.begin(), with_value.end(), name) != with_value.end()) {
        if (!inline_value) {
          if (i + 1 >= argc) throw UsageError(command + ": --" + name + " needs a value");
          val = argv[++i];
        }
        a.values[name] = val;
      } else if (std::find(flags.begin(), flags.end(), name) != flags.end() && !inline_value) {
        a.flags[name] = true;
      } else {
        throw UsageError(command + ": unknown option " + s + " (see clshade " + command + " --help)");
      }
    } else {
      a.positional.push_back(s);
    }
  }
  if (a.positional.size() != positionals)
    throw UsageError(command + ": expected " + std::to_string(positionals) + " argument" +
                     (positionals == 1 ? "" : "s") + ", got " + std::to_string(a.positional.size()) +
                     " (see clshade " + command + " --help)");
  return a;
}

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

// Checked before any work, so a typo costs nothing and writes nothing.
std::string output_path(const Args& a, const std::string& command, const std::vector<std::string>& extensions) {
  auto out = a.value("output");
  if (!out || out->empty()) throw UsageError(command + ": -o OUT is required (see clshade " + command + " --help)");
  const std::string e = lower_extension(*out);
  if (std::find(extensions.begin(), extensions.end(), e) == extensions.end()) {
    std::string list;
    for (const auto& x : extensions) list += (list.empty() ? "." : ", .") + x;
    throw UsageError(command + ": " + *out + ": unsupported output type; expected " + list);
  }
  return *out;
}

int positive_int(const Args& a, const std::string& command, const std::string& name, int fallback) {
  auto v = a.value(name);
  if (!v) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v->c_str(), &end, 10);
  if (end == v->c_str() || *end != '\0' || n < 1 || n > 1000000)
    throw UsageError(command + ": --" + name + " " + *v + ": expected a positive integer");
  return int(n);
}

double number(const Args& a, const std::string& command, const std::string& name, double fallback) {
  auto v = a.value(name);
  if (!v) return fallback;
  char* end = nullptr;
  const double x = std::strtod(v->c_str(), &end);
  if (end == v->c_str() || *end != '\0' || !(x >= 0))
    throw UsageError(command + ": --" + name + " " + *v + ": expected a number >= 0");
  return x;
}

GBuffer gbuffer_for(const Scene& scene, const Args& a) {
  const std::string layer = a.value("layer").value_or("");
  if (!layer.empty() && !a.value("gbuffer") && scene.gbuffer.empty())
    throw UsageError("--layer " + layer + ": the scene's G-buffer is ray-cast from its geometry, not read from a file");
  if (auto path = a.value("gbuffer")) {
    GBuffer g = quietly([&] { return read_gbuffer(*path, layer); });
    validate_gbuffer(g, scene, *path);
    if (needs_positions(g)) positions_from_depth(scene, g);  // SPEC s.5: depth with the scene's camera
    return g;
  }
  return quietly([&] { return scene_gbuffer(scene, layer); });
}

}  // namespace clshade::cli

namespace {

using namespace clshade;
using namespace clshade::cli;

// The first line of a message: OpenImageIO's errors run to several.
std::string first_line(const char* what) {
  std::string s(what);
  const auto nl = s.find('\n');
  if (nl != std::string::npos) s.erase(nl);
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == ':')) s.pop_back();
  return s;
}

const char* kTopHelp =
    "usage: clshade COMMAND [ARGS]\n"
    "\n"
    "Deferred shading of G-buffers with OpenCL kernels (docs/MODEL.md).\n"
    "\n"
    "commands:\n"
    "  render SCENE.json -o OUT.{png,exr,jpg,tif}   shade the scene's G-buffer on an OpenCL device\n"
    "  render-seq MANIFEST.json -o DIR/f_%04d.exr    shade a sequence of frames (one renderer; --shard, --resume)\n"
    "  gbuffer SCENE.json -o G.exr                   write the ray-cast G-buffer of the scene's geometry\n"
    "  reference SCENE.json -o OUT.exr               shade with the double-precision scalar reference\n"
    "  compare A.exr B.exr                           error of B against the reference A (SPEC s.2)\n"
    "  devices                                       list the OpenCL devices\n"
    "  selftest [--device SPEC]                      the stability catalogue and random scenes against the\n"
    "                                                reference on a device (docs/NUMERICS.md)\n"
    "  test-model SCENE.json                         test the scene's custom shading models against their\n"
    "                                                double build (docs/CUSTOM-MODELS.md)\n"
    "\n"
    "Run 'clshade COMMAND --help' for a command's options; 'clshade --version' for the version.\n";

const std::map<std::string, std::string> kHelp = {
    {"render",
     "usage: clshade render SCENE.json -o OUT.{png,exr,jpg,tif} [options]\n"
     "\n"
     "Shades the scene's G-buffer (ray-cast from its `geometry`, or read from its `gbuffer`)\n"
     "with the OpenCL kernels and writes the image: EXR as linear float RGBA, the others as\n"
     "8-bit sRGB.\n"
     "\n"
     "options:\n"
     "  -o, --output PATH   the image to write (required)\n"
     "  --device SPEC       OpenCL device, PLATFORM:DEVICE substrings (default: $CLSHADE_DEVICE,\n"
     "                      else PoCL's CPU device)\n"
     "  --gbuffer G.exr     take the G-buffer from this file instead of the scene's\n"
     "  --layer NAME        the view layer of a multi-layer (Blender) G-buffer\n"
     "  --repeat N          shade N times after one untimed warm-up, report the median kernel time\n"
     "  --encode srgb|raw   8-bit outputs: sRGB-encode (default) or clamp only\n"
     "  --pixel-format F    what the kernel writes: float (default, RGBA32F), half (RGBA16F, above\n"
     "                      65504 clamped; .exr only) or srgb8 (8-bit RGBA encoded on the device,\n"
     "                      the same bytes as the float image's PNG; .png .tif .jpg only)\n"
     "  --stats             print statistics (pixels, lights, device, build and device time)\n"
     "  --json              print the statistics as one JSON object on stdout (docs/STATS.md)\n"
     "  --opaque-background background pixels get alpha 1 (default 0, SPEC s.6)\n"
     "  --variant V         specialised (default: the kernel holds only what the scene uses, integer\n"
     "                      shininess as constants) or general (every feature, shininess at run time)\n"
     "  --culling on|off    light culling by reach per 16 x 16 tile (default on; the same image)\n"
     "  --light-cutoff EPS  cull lights without a range beyond the distance where they add less\n"
     "                      than EPS (linear output units) to any pixel (default 0: never)\n"
     "  --precision MODE    precise (default), fast (-cl-fast-relaxed-math, native rsqrt),\n"
     "                      poly-pow (cheaper log2/exp2 in the specular power) or schlick-pow\n"
     "                      (Schlick's x / (s - s x + x)) or half-gbuffer (positions, normals\n"
     "                      and uvs rounded to half) or fp64 (double, as the reference computes:\n"
     "                      slow, needs cl_khr_fp64; no culling, no --light-cutoff, no --variant);\n"
     "                      bounds in docs/MODEL.md\n"},
    {"render-seq",
     "usage: clshade render-seq MANIFEST.json -o DIR/frame_%04d.exr [options]\n"
     "\n"
     "Shades the frames of a sequence manifest with one renderer and writes frame k to the output\n"
     "pattern with k in place of its one integer conversion (%d, %04d; %% is a literal %), in the\n"
     "format of its extension (as render -o). The manifest (paths relative to it):\n"
     "  {\"scene\": \"scene.json\",\n"
     "   \"frames\": [{\"gbuffer\": \"g0.exr\", \"eye\": [0, 1, 5]}, {\"eye\": [0, 1, 4.5]}, ...]}\n"
     "A frame may set `gbuffer` (else the scene's own: ray-cast with the frame's eye and camera, or\n"
     "its file), `eye`, `camera` (the G-buffer's: a depth file's, or the ray-caster's), `ambient`,\n"
     "`background`, and `lights` and `materials`, which replace the scene's lists. Only what\n"
     "changes from frame to frame is sent to the device. Each output is written whole (a\n"
     "temporary name, then renamed). An error at frame k exits 1 naming frames[k]; the frames\n"
     "before it are written, it is not. A progress line is shown on a terminal.\n"
     "\n"
     "options:\n"
     "  -o, --output PATTERN the images to write (required)\n"
     "  --shard I/N         shade only the frames whose index is I modulo N (0 <= I < N): a Slurm\n"
     "                      job array --array=0-$((N-1)) runs --shard $SLURM_ARRAY_TASK_ID/N\n"
     "  --resume            skip the frames whose output exists (outputs exist only whole)\n"
     "  --stats             one line per frame (its output, size, device time), then the frames\n"
     "                      shaded and skipped, the wall time and frames per second\n"
     "  --json              one JSON object per frame on stdout (render --json's, with \"frame\")\n"
     "  --device, --layer, --encode, --pixel-format, --variant, --culling, --light-cutoff,\n"
     "  --precision, --opaque-background: as render has them, for every frame\n"},
    {"gbuffer",
     "usage: clshade gbuffer SCENE.json -o G.exr\n"
     "\n"
     "Ray-casts the scene's `geometry` (SPEC s.4) and writes the G-buffer (SPEC s.5).\n"
     "\n"
     "options:\n"
     "  -o, --output PATH   the EXR to write (required)\n"},
    {"reference",
     "usage: clshade reference SCENE.json -o OUT.{exr,png,jpg,tif} [options]\n"
     "\n"
     "Shades the scene with the scalar double-precision reference (slow, exact) and writes the\n"
     "image: EXR as linear float RGBA (what `compare` wants), the others as 8-bit sRGB.\n"
     "\n"
     "options:\n"
     "  -o, --output PATH   the image to write (required)\n"
     "  --gbuffer G.exr     take the G-buffer from this file instead of the scene's\n"
     "  --layer NAME        the view layer of a multi-layer G-buffer\n"},
    {"compare",
     "usage: clshade compare A.exr B.exr [options]\n"
     "\n"
     "Prints SPEC s.2's error figures of B against the reference A: max absolute error, max\n"
     "relative error where |A| > floor, RMSE, PSNR (peak 1) and the pixels whose 8-bit sRGB value\n"
     "differs.\n"
     "\n"
     "options:\n"
     "  --floor F           relative errors only where |A| > F (default 1e-3)\n"
     "  --max-abs X         exit with status 1 if the max absolute error exceeds X\n"
     "  --max-rel X         exit with status 1 if the max relative error exceeds X\n"
     "  --json              print the figures as one JSON object\n"
     "  --error-map M.png   write each pixel's relative error (floored as above) as a colour:\n"
     "                      log10 from -8 (blue) to -2 (red); background grey, non-finite white\n"},
    {"selftest",
     "usage: clshade selftest [options]\n"
     "\n"
     "Runs the numerical-stability catalogue (docs/NUMERICS.md: grazing light, shininess to 1e6,\n"
     "lights at the point and 1e30 away, odd normals, positions 1e7 from the origin, intensities\n"
     "1e30, 10,000 lights, extreme texture coordinates, Cook-Torrance at its limits, denormals,\n"
     "range windows) and random scenes on the device, each against the double reference, and\n"
     "prints one line per case, variant and mode: its worst error, that pixel's bound, pass or\n"
     "FAIL (n/a: outside the mode's domain, e.g. the fast mode where d^2 overflows). Exit status 1\n"
     "when any case fails.\n"
     "\n"
     "options:\n"
     "  --device SPEC       OpenCL device, PLATFORM:DEVICE substrings (default: $CLSHADE_DEVICE,\n"
     "                      else PoCL's CPU device)\n"
     "  --precision MODE    precise (default), fast, poly-pow, schlick-pow, half-gbuffer, fp64, or\n"
     "                      all (fp64 only where the device has cl_khr_fp64; a line says when not)\n"
     "  --variant V         specialised, general, or both (default; fp64 has one kernel, general)\n"
     "  --case IDS          only these cases, comma-separated ids (1, 3b, ...; R1.. the random ones)\n"
     "  --random N          random scenes (default 3)\n"
     "  --seed S            their seed (default: fresh, printed)\n"
     "  --table             print docs/NUMERICS.md's table in Markdown instead (every mode unless\n"
     "                      --precision), then the formulations' table\n"},
    {"test-model",
     "usage: clshade test-model SCENE.json [options]\n"
     "\n"
     "Tests the custom shading models of the scene's materials (docs/CUSTOM-MODELS.md): each model's\n"
     "float kernel against the same source compiled in double (the fp64 kernel; the device needs\n"
     "cl_khr_fp64), on the scene's frame, on random scenes with parameters drawn from the ranges the\n"
     "model's file declares, and on the stiff geometries of the stability catalogue (grazing light,\n"
     "L + V near 0, lights at the point and far away, normals of extreme length, positions 1e7 from\n"
     "the origin, 10,000 lights), in both kernel variants of the precise mode. Each case prints its\n"
     "worst error over its bound (2e-5 |ref| + 1e-6 size), the pixel, pass or FAIL; a non-finite\n"
     "value fails. Exit status 1 when any case fails.\n"
     "\n"
     "options:\n"
     "  --random N          random scenes (default 4)\n"
     "  --seed S            their seed (default: fresh, printed)\n"
     "  --variant V         specialised, general or both (default)\n"
     "  --no-stiff          leave out the stiff geometries\n"
     "  --no-scene          leave out the scene's own frame\n"
     "  --device SPEC       OpenCL device (default: $CLSHADE_DEVICE, else PoCL's CPU device)\n"
     "  --gbuffer G.exr     the frame to test instead of the scene's own (with --layer NAME)\n"},
    {"devices",
     "usage: clshade devices [--json]\n"
     "\n"
     "Lists the OpenCL platforms and devices, and which one clshade picks by default.\n"},
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" || std::string(argv[1]) == "help") {
    std::fputs(kTopHelp, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (std::string(argv[1]) == "--version") {
    std::printf("clshade %s\n", CLSHADE_VERSION_STRING);
    return 0;
  }
  const std::string command = argv[1];
  for (int i = 2; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      auto it = kHelp.find(command);
      if (it == kHelp.end()) break;
      std::fputs(it->second.c_str(), stdout);
      return 0;
    }
  try {
    if (command == "render") return cmd_render(argc - 2, argv + 2);
    if (command == "render-seq") return cmd_render_seq(argc - 2, argv + 2);
    if (command == "gbuffer") return cmd_gbuffer(argc - 2, argv + 2);
    if (command == "reference") return cmd_reference(argc - 2, argv + 2);
    if (command == "compare") return cmd_compare(argc - 2, argv + 2);
    if (command == "devices") return cmd_devices(argc - 2, argv + 2);
    if (command == "selftest") return cmd_selftest(argc - 2, argv + 2);
    if (command == "test-model") return cmd_test_model(argc - 2, argv + 2);
    std::fprintf(stderr, "clshade: unknown command '%s' (see clshade --help)\n", command.c_str());
    return 2;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "clshade: %s\n", e.what());
    return 2;
  } catch (const BuildError& e) {
    // Not an input error but a kernel that does not compile (an edited kernel file, a driver's
    // limit): the compiler's own messages follow the one line.
    std::fprintf(stderr, "clshade: error: %s\n%s", first_line(e.what()).c_str(), e.log().c_str());
    if (!e.log().empty() && e.log().back() != '\n') std::fputc('\n', stderr);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "clshade: error: %s\n", first_line(e.what()).c_str());
    return 1;
  }
}
