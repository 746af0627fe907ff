// clshade: the command-line front end. Each command is a few calls into the library; the work
// (loading, ray-casting, shading, comparing) lives there.
#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "clshade/clshade.hpp"
#include "clshade/version.hpp"

namespace {

using namespace clshade;
using json = nlohmann::json;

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
    "  gbuffer SCENE.json -o G.exr                   write the ray-cast G-buffer of the scene's geometry\n"
    "  reference SCENE.json -o OUT.exr               shade with the double-precision scalar reference\n"
    "  compare A.exr B.exr                           error of B against the reference A (SPEC s.2)\n"
    "  devices                                       list the OpenCL devices\n"
    "  selftest [--device SPEC]                      the stability catalogue and random scenes against the\n"
    "                                                reference on a device (docs/NUMERICS.md)\n"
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
    {"devices",
     "usage: clshade devices [--json]\n"
     "\n"
     "Lists the OpenCL platforms and devices, and which one clshade picks by default.\n"},
};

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

const std::vector<std::string> kImageTypes = {"png", "exr", "jpg", "jpeg", "tif", "tiff"};

// The median of a non-empty list.
double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
}

int cmd_render(int argc, char** argv) {
  const Args a = parse("render", argc, argv,
                       {"output", "device", "gbuffer", "layer", "repeat", "encode", "variant", "culling", "light-cutoff",
                        "precision", "pixel-format"},
                       {"stats", "json", "opaque-background"}, 1);
  const std::string culling_arg = a.value("culling").value_or("on");
  if (culling_arg != "on" && culling_arg != "off")
    throw UsageError("render: --culling " + culling_arg + ": expected on or off");
  const double cutoff = number(a, "render", "light-cutoff", 0);
  if (!std::isfinite(cutoff)) throw UsageError("render: --light-cutoff " + *a.value("light-cutoff") + ": expected a finite number >= 0");
  const std::string out = output_path(a, "render", kImageTypes);
  const int repeat = positive_int(a, "render", "repeat", 1);
  const std::string encode = a.value("encode").value_or("srgb");
  if (encode != "srgb" && encode != "raw") throw UsageError("render: --encode " + encode + ": expected srgb or raw");
  const std::string variant_name = a.value("variant").value_or("specialised");
  if (variant_name != "specialised" && variant_name != "general")
    throw UsageError("render: --variant " + variant_name + ": expected specialised or general");
  const Variant variant = variant_name == "general" ? Variant::General : Variant::Specialised;
  const std::string precision_arg = a.value("precision").value_or("precise");
  Precision precision = Precision::Precise;
  if (!parse_precision(precision_arg, &precision))
    throw UsageError("render: --precision " + precision_arg +
                     ": expected precise, fast, poly-pow, schlick-pow, half-gbuffer or fp64");

  const std::string format_arg = a.value("pixel-format").value_or("float");
  PixelFormat format = PixelFormat::RGBA32F;
  if (!parse_pixel_format(format_arg, &format))
    throw UsageError("render: --pixel-format " + format_arg + ": expected float, half or srgb8");
  const bool exr = out.size() >= 4 && (out.substr(out.size() - 4) == ".exr" || out.substr(out.size() - 4) == ".EXR");
  if (format == PixelFormat::RGBA16F && !exr)
    throw UsageError("render: --pixel-format half writes .exr files only, not " + out);
  if (format == PixelFormat::SRGBA8 && exr)
    throw UsageError("render: --pixel-format srgb8 writes 8-bit files (.png .tif .jpg), not " + out);
  if (format == PixelFormat::SRGBA8 && encode == "raw")
    throw UsageError("render: --pixel-format srgb8 is sRGB-encoded: --encode raw does not apply");

  const Scene scene = quietly([&] { return load_scene(a.positional[0]); });
  const GBuffer g = gbuffer_for(scene, a);
  Context context(a.value("device").value_or(""));
  KernelConfig config = kernel_config(scene, context, variant, precision);
  // A depth G-buffer (SPEC s.5) has its positions rebuilt in the kernel from the depth and the
  // scene's camera; the half-gbuffer and fp64 modes read position planes, which the host then
  // makes (positions_from_depth, in double, already done by gbuffer_for).
  if (!g.depth.empty() && scene.camera && precision != Precision::HalfGBuffer && precision != Precision::Fp64)
    config.layout.position = GBufferLayout::Position::Depth;
  Renderer renderer(context, scene, config);
  // A new variant costs seconds once (the build, then PoCL's first launch); say so, since a run
  // that takes the program from the disk cache takes well under one.
  if (renderer.stats().kernel.program_source == "built")
    std::fprintf(stderr, "clshade: built a new kernel variant in %.1f s; later runs take it from the disk cache\n",
                 renderer.stats().kernel.build_ms * 1e-3);
  renderer.set_culling(culling_arg == "on");
  renderer.set_light_cutoff(cutoff);
  renderer.set_opaque_background(a.flag("opaque-background"));
  Image image;
  ImageHalf image_half;
  Image8 image8;
  auto shade = [&] {
    if (format == PixelFormat::RGBA16F) renderer.shade(g, image_half);
    else if (format == PixelFormat::SRGBA8) renderer.shade(g, image8);
    else renderer.shade(g, image);
  };
  // With --repeat, one launch first that is not timed: PoCL compiles a kernel's work-group code
  // at its first launch (first_launch_ms reports it). Each timed frame's device time (culling
  // and shading), and its shading and culling apart.
  if (repeat > 1) shade();
  std::vector<double> device, shading, culling;
  for (int i = 0; i < repeat; ++i) {
    shade();
    const FrameResult& f = renderer.stats().frame;
    device.push_back(f.device_ms);
    shading.push_back(f.shade_ms);
    culling.push_back(f.cull.ms);
  }
  quietly([&] {
    if (format == PixelFormat::RGBA16F) write_image(image_half, out);
    else if (format == PixelFormat::SRGBA8) write_image(image8, out);
    else write_image(image, out, encode == "raw" ? Encoding::Raw : Encoding::SRGB);
  });

  const FrameStats& s = renderer.stats();
  const double median = median_of(device);
  if (a.flag("json")) {
    const json j = {{"output", out},
                    {"width", g.width},
                    {"height", g.height},
                    {"variant", variant_name},
                    {"precision", precision_name(precision)},
                    {"pixel_format", pixel_format_name(format)},
                    {"light_cutoff", cutoff},
                    {"decisions", renderer.config().describe()},
                    {"repeat", repeat},
                    {"times",
                     {{"device_ms", median},
                      {"device_ms_min", *std::min_element(device.begin(), device.end())},
                      {"device_ms_max", *std::max_element(device.begin(), device.end())},
                      {"shade_ms", median_of(shading)},
                      {"cull_ms", median_of(culling)}}},
                    {"stats", json::parse(stats_json(s))}};
    std::cout << j.dump() << "\n";
  } else if (a.flag("stats")) {
    std::printf("output             %s\n", out.c_str());
    std::printf("pixels             %zu (%d x %d)\n", s.frame.pixels, g.width, g.height);
    std::printf("%s", renderer.config().describe().c_str());
    std::printf("%s", stats_text(s).c_str());
    if (!s.frame.cull.culled)
      std::printf("light culling      none (%s)\n",
                  culling_arg == "off"           ? "--culling off"
                  : precision == Precision::Fp64 ? "the fp64 mode takes every light at every pixel"
                                                 : "no point or spot light has a reach");
    if (repeat > 1)
      std::printf("device time        %.3f ms (median of %d): shading %.3f ms, culling %.3f ms\n", median, repeat,
                  median_of(shading), median_of(culling));
  } else if (repeat > 1) {
    std::printf("device time        %.3f ms (median of %d)\n", median, repeat);
  }
  return 0;
}

int cmd_gbuffer(int argc, char** argv) {
  const Args a = parse("gbuffer", argc, argv, {"output"}, {}, 1);
  const std::string out = output_path(a, "gbuffer", {"exr"});
  const Scene scene = quietly([&] { return load_scene(a.positional[0]); });
  if (!scene.geometry) throw InputError(a.positional[0], "geometry", "the scene has no geometry to ray-cast");
  const GBuffer g = raycast(scene);
  quietly([&] { write_gbuffer(g, out); });
  return 0;
}

int cmd_reference(int argc, char** argv) {
  const Args a = parse("reference", argc, argv, {"output", "gbuffer", "layer"}, {}, 1);
  const std::string out = output_path(a, "reference", kImageTypes);
  const Scene scene = quietly([&] { return load_scene(a.positional[0]); });
  const GBuffer g = gbuffer_for(scene, a);
  const Image image = to_float(reference_shade(scene, g));
  quietly([&] { write_image(image, out); });
  return 0;
}

// compare --error-map: each pixel's relative error max_c |t - r| / max(|r|, floor) as a colour,
// log10 from -8 (dark blue) through -5 (green) to -2 and above (red); background (the
// reference's alpha 0) grey, a non-finite test value white.
Image error_map(const ImageD& ref, const ImageD& test, double floor) {
  Image m(ref.width, ref.height);
  for (size_t i = 0; i < ref.pixels(); ++i) {
    float* o = &m.rgba[4 * i];
    o[3] = 1;
    if (ref.rgba[4 * i + 3] == 0) {
      o[0] = o[1] = o[2] = 0.5f;
      continue;
    }
    double e = 0;
    bool finite = true;
    for (size_t c = 0; c < 3; ++c) {
      const double r = ref.rgba[4 * i + c], t = test.rgba[4 * i + c];
      finite = finite && std::isfinite(t);
      e = std::max(e, std::abs(t - r) / std::max(std::abs(r), floor));
    }
    if (!finite) {
      o[0] = o[1] = o[2] = 1;
      continue;
    }
    const double x = std::clamp((std::log10(std::max(e, 1e-12)) + 8) / 6, 0.0, 1.0);  // 0 at 1e-8, 1 at 1e-2
    // A blue-green-yellow-red ramp.
    o[0] = float(std::clamp(2 * x - 0.6, 0.0, 1.0));
    o[1] = float(x < 0.75 ? std::clamp(1.6 * x, 0.0, 1.0) : std::clamp(4 * (1 - x), 0.0, 1.0));
    o[2] = float(std::clamp(0.6 - 1.2 * x, 0.0, 1.0) + 0.2);
  }
  return m;
}

int cmd_compare(int argc, char** argv) {
  const Args a = parse("compare", argc, argv, {"floor", "max-abs", "max-rel", "error-map"}, {"json"}, 2);
  const double floor = number(a, "compare", "floor", 1e-3);
  const double max_abs = number(a, "compare", "max-abs", INFINITY), max_rel = number(a, "compare", "max-rel", INFINITY);
  const ImageD ref = quietly([&] { return read_image(a.positional[0]); });
  const ImageD test = quietly([&] { return read_image(a.positional[1]); });
  const ErrorStats e = compare_images(ref, test, floor);
  if (const auto map = a.value("error-map")) {
    const std::string ext = lower_extension(*map);
    if (ext != "png") throw UsageError("compare: --error-map " + *map + ": expected a .png path");
    quietly([&] { write_image(error_map(ref, test, floor), *map, Encoding::Raw); });
  }
  std::string report = a.flag("json") ? e.to_json() : e.to_text();
  if (report.empty() || report.back() != '\n') report += '\n';
  std::cout << report;
  const bool bounded = a.value("max-abs") || a.value("max-rel");
  const bool ok = !bounded || (e.max_abs <= max_abs && e.max_rel <= max_rel && e.nonfinite == 0);
  if (!ok) std::cerr << "clshade: compare: the error exceeds the bound given\n";
  return ok ? 0 : 1;
}

int cmd_devices(int argc, char** argv) {
  const Args a = parse("devices", argc, argv, {}, {"json"}, 0);
  const auto devices = list_devices();
  int chosen = -1;
  try {
    chosen = Context().info().index;
  } catch (const Error&) {
  }
  if (a.flag("json")) {
    json list = json::array();
    for (const auto& d : devices)
      list.push_back({{"platform", d.platform},
                      {"name", d.name},
                      {"type", d.type},
                      {"version", d.version},
                      {"compute_units", d.compute_units},
                      {"preferred_float_width", d.preferred_float_width},
                      {"default", d.index == chosen}});
    std::cout << list.dump() << "\n";
  } else {
    for (const auto& d : devices)
      std::printf("%s %s: %s (%s, %u compute units, %s)\n", d.index == chosen ? "*" : " ",
                  d.platform.c_str(), d.name.c_str(), d.type.c_str(), d.compute_units, d.version.c_str());
  }
  return 0;
}


std::string figure(double x) {
  char b[32];
  if (std::isinf(x)) return "inf";
  std::snprintf(b, sizeof b, "%.2g", x);
  return b;
}

// A Markdown table cell: its pipes escaped.
std::string md(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|') o += '\\';
    o += c;
  }
  return o;
}

int cmd_selftest(int argc, char** argv) {
  const Args a = parse("selftest", argc, argv, {"device", "precision", "variant", "case", "random", "seed"},
                       {"table"}, 0);
  const bool table = a.flag("table");
  std::vector<Precision> modes;
  const std::string mode_arg = a.value("precision").value_or(table ? "all" : "precise");
  if (mode_arg == "all") {
    modes = {Precision::Precise,    Precision::Fast,        Precision::PolyPow,
             Precision::SchlickPow, Precision::HalfGBuffer, Precision::Fp64};
  } else {
    Precision p = Precision::Precise;
    if (!parse_precision(mode_arg, &p))
      throw UsageError("selftest: --precision " + mode_arg +
                       ": expected precise, fast, poly-pow, schlick-pow, half-gbuffer, fp64 or all");
    modes = {p};
  }
  const std::string variant_arg = a.value("variant").value_or("both");
  std::vector<Variant> variants;
  if (variant_arg == "both") variants = {Variant::General, Variant::Specialised};
  else if (variant_arg == "general") variants = {Variant::General};
  else if (variant_arg == "specialised") variants = {Variant::Specialised};
  else throw UsageError("selftest: --variant " + variant_arg + ": expected specialised, general or both");
  int random = 3;
  if (auto v = a.value("random")) {
    char* end = nullptr;
    const long n = std::strtol(v->c_str(), &end, 10);
    if (end == v->c_str() || *end != '\0' || n < 0 || n > 1000)
      throw UsageError("selftest: --random " + *v + ": expected an integer from 0 to 1000");
    random = int(n);
  }
  std::uint64_t seed = 0;
  if (auto v = a.value("seed")) {
    char* end = nullptr;
    seed = std::strtoull(v->c_str(), &end, 10);
    if (end == v->c_str() || *end != '\0' || (*v)[0] == '-')
      throw UsageError("selftest: --seed " + *v + ": expected a non-negative integer");
  } else {
    std::random_device rd;
    seed = (std::uint64_t(rd()) << 32) ^ rd();
  }
  std::vector<StabilityCase> cases = stability_catalogue();
  for (auto& c : random_stability_cases(seed, random)) cases.push_back(std::move(c));
  if (auto ids = a.value("case")) {
    std::vector<std::string> want;
    std::string cur;
    for (char ch : *ids + ",") {
      if (ch == ',') {
        if (!cur.empty()) want.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    std::vector<StabilityCase> chosen;
    for (const std::string& id : want) {
      auto it = std::find_if(cases.begin(), cases.end(), [&](const StabilityCase& c) { return c.id == id; });
      if (it == cases.end()) throw UsageError("selftest: --case " + id + ": no such case (see docs/NUMERICS.md)");
      chosen.push_back(*it);
    }
    cases = std::move(chosen);
  }

  Context context(a.value("device").value_or(""));
  // fp64 runs only where the device has cl_khr_fp64: asked for by name, its absence is an error;
  // within "all" it is left out, with a line (a comment under --table) that says why.
  std::string skipped;
  if (std::string why; !precision_supported(context, Precision::Fp64, &why) &&
                       std::find(modes.begin(), modes.end(), Precision::Fp64) != modes.end()) {
    if (mode_arg != "all") throw Error(why);
    modes.erase(std::find(modes.begin(), modes.end(), Precision::Fp64));
    skipped = "fp64: skipped: " + why;
  }
  const DenormalProbe probe = probe_denormals(context);
  if (!skipped.empty()) std::printf(table ? "<!-- %s -->\n" : "%s\n", skipped.c_str());
  if (!table) {
    std::printf("device %s (%s)\n", context.info().name.c_str(), context.info().platform.c_str());
    std::printf("denormals: %s\n", probe.describe().c_str());
    std::printf("random scenes: %d, --seed %llu\n", random, static_cast<unsigned long long>(seed));
  } else {
    std::printf("| case | what | condition number | bound |");
    for (Precision p : modes) std::printf(" %s |", precision_name(p));
    std::printf("\n| --- | --- | --- | --- |");
    for (size_t i = 0; i < modes.size(); ++i) std::printf(" --- |");
    std::printf("\n");
  }
  size_t failed = 0, run = 0;
  for (const StabilityCase& c : cases) {
    std::string row;
    for (Precision p : modes) {
      double max_rel = 0, worst = 0;
      bool pass = true, judged = true;
      size_t nonfinite = 0;
      // The fp64 kernel is one for every scene (kernel_config: the general configuration).
      const std::vector<Variant> one{Variant::General};
      for (Variant v : p == Precision::Fp64 ? one : variants) {
        const StabilityResult r = run_stability_case(context, c, v, p);
        ++run;
        failed += !r.pass;
        judged = judged && r.judged;
        pass = pass && r.pass;
        max_rel = std::max(max_rel, r.max_rel);
        worst = std::max(worst, r.worst_ratio);
        nonfinite += r.nonfinite;
        if (!table) {
          std::printf("%-4s %-4s %-11s %-12s error %-8s bound %-8s (%s of it), max rel %s, %zu of %zu pixels checked%s%s\n",
                      !r.judged ? "n/a " : r.pass ? "pass" : "FAIL", c.id.c_str(), v == Variant::General ? "general" : "specialised",
                      precision_name(p), figure(r.worst_error).c_str(), figure(r.worst_bound).c_str(),
                      figure(r.worst_ratio).c_str(), figure(r.max_rel).c_str(), r.checked, r.pixels,
                      r.nonfinite ? (", " + std::to_string(r.nonfinite) + " non-finite").c_str() : "",
                      r.alpha_wrong ? (", " + std::to_string(r.alpha_wrong) + " alpha wrong").c_str() : "");
          std::fflush(stdout);
        }
      }
      char cell[96];
      std::snprintf(cell, sizeof cell, " %s (%s)%s%s |", figure(max_rel).c_str(), figure(worst).c_str(),
                    nonfinite ? (", " + std::to_string(nonfinite) + " non-finite").c_str() : "",
                    !judged ? " n/a" : pass ? "" : " FAIL");
      row += cell;
    }
    if (table) {
      char bound[160];
      std::snprintf(bound, sizeof bound, "%.2g \\|I\\| + %.2g size%s", c.relative, c.absolute,
                    c.absolute_pixel.empty() ? "" : " + per pixel");
      std::printf("| %s | %s | %s | %s |%s\n", c.id.c_str(), md(c.name).c_str(), md(c.condition).c_str(), bound,
                  row.c_str());
      std::fflush(stdout);
    }
  }
  if (table) {
    std::printf("\n| formulation | replaces | inputs | error before | error after |\n| --- | --- | --- | --- | --- |\n");
    for (const FormulationFigure& f : formulation_figures())
      std::printf("| %s | `%s` | %s | %s | %s |\n", md(f.name).c_str(), md(f.naive).c_str(), md(f.inputs).c_str(),
                  figure(f.before).c_str(), figure(f.after).c_str());
    std::printf("\ndenormals: %s\n", probe.describe().c_str());
  }
  if (failed) {
    std::fprintf(stderr, "clshade: selftest: %zu of %zu runs failed\n", failed, run);
    return 1;
  }
  if (!table) std::printf("all %zu runs passed\n", run);
  return 0;
}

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
    if (command == "gbuffer") return cmd_gbuffer(argc - 2, argv + 2);
    if (command == "reference") return cmd_reference(argc - 2, argv + 2);
    if (command == "compare") return cmd_compare(argc - 2, argv + 2);
    if (command == "devices") return cmd_devices(argc - 2, argv + 2);
    if (command == "selftest") return cmd_selftest(argc - 2, argv + 2);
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
