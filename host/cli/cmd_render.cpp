// clshade render: the scene's G-buffer shaded on an OpenCL device, written as an image, with
// its statistics on request.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "clshade/context.hpp"
#include "clshade/frame_stats.hpp"
#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/renderer.hpp"
#include "clshade/sequence.hpp"

namespace clshade::cli {
namespace {

using json = nlohmann::json;

// The median of a non-empty list.
double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
}

}  // namespace

ShadeOptions shade_options(const Args& a, const std::string& command, const std::string& out) {
  ShadeOptions o;
  const std::string culling_arg = a.value("culling").value_or("on");
  if (culling_arg != "on" && culling_arg != "off")
    throw UsageError(command + ": --culling " + culling_arg + ": expected on or off");
  o.culling = culling_arg == "on";
  o.cutoff = number(a, command, "light-cutoff", 0);
  if (!std::isfinite(o.cutoff))
    throw UsageError(command + ": --light-cutoff " + *a.value("light-cutoff") + ": expected a finite number >= 0");
  const std::string encode = a.value("encode").value_or("srgb");
  if (encode != "srgb" && encode != "raw") throw UsageError(command + ": --encode " + encode + ": expected srgb or raw");
  o.encoding = encode == "raw" ? Encoding::Raw : Encoding::SRGB;
  o.variant_name = a.value("variant").value_or("specialised");
  if (o.variant_name != "specialised" && o.variant_name != "general")
    throw UsageError(command + ": --variant " + o.variant_name + ": expected specialised or general");
  o.variant = o.variant_name == "general" ? Variant::General : Variant::Specialised;
  const std::string precision_arg = a.value("precision").value_or("precise");
  if (!parse_precision(precision_arg, &o.precision))
    throw UsageError(command + ": --precision " + precision_arg +
                     ": expected precise, fast, poly-pow, schlick-pow, half-gbuffer or fp64");
  const std::string format_arg = a.value("pixel-format").value_or("float");
  if (!parse_pixel_format(format_arg, &o.format))
    throw UsageError(command + ": --pixel-format " + format_arg + ": expected float, half or srgb8");
  const bool exr = lower_extension(out) == "exr";
  if (o.format == PixelFormat::RGBA16F && !exr)
    throw UsageError(command + ": --pixel-format half writes .exr files only, not " + out);
  if (o.format == PixelFormat::SRGBA8 && exr)
    throw UsageError(command + ": --pixel-format srgb8 writes 8-bit files (.png .tif .jpg), not " + out);
  if (o.format == PixelFormat::SRGBA8 && o.encoding == Encoding::Raw)
    throw UsageError(command + ": --pixel-format srgb8 is sRGB-encoded: --encode raw does not apply");
  o.opaque_background = a.flag("opaque-background");
  o.cull_efficiency = a.flag("stats") || a.flag("json");
  return o;
}

KernelConfig shade_config(const Scene& scene, const GBuffer& g, Context& context, const ShadeOptions& o) {
  return frame_kernel_config(scene, g, context, o.variant, o.precision);
}

void configure(Renderer& renderer, const ShadeOptions& o) {
  renderer.set_culling(o.culling);
  renderer.set_cull_efficiency(o.cull_efficiency);
  renderer.set_light_cutoff(o.cutoff);
  renderer.set_opaque_background(o.opaque_background);
}

void FrameImages::shade(Renderer& renderer, const GBuffer& g, PixelFormat format) {
  if (format == PixelFormat::RGBA16F) renderer.shade(g, half);
  else if (format == PixelFormat::SRGBA8) renderer.shade(g, srgb8);
  else renderer.shade(g, rgba);
}

void FrameImages::write(const std::string& out, const ShadeOptions& o) const {
  quietly([&] {
    if (o.format == PixelFormat::RGBA16F) write_image(half, out);
    else if (o.format == PixelFormat::SRGBA8) write_image(srgb8, out);
    else write_image(rgba, out, o.encoding);
  });
}

std::string culling_note(const FrameStats& s, const ShadeOptions& o) {
  if (s.frame.cull.culled) return "";
  return std::string("light culling      none (") +
         (!o.culling                       ? "--culling off"
          : o.precision == Precision::Fp64 ? "the fp64 mode takes every light at every pixel"
                                           : "no point or spot light has a reach") +
         ")\n";
}

void say_if_built(const FrameStats& s) {
  // A new variant costs seconds once (the build, then PoCL's first launch); say so, since a run
  // that takes the program from a cache (ours on disk, or the driver's) takes well under one. Said at the end, so that
  // a run that fails prints its one error line alone.
  if (s.kernel.program_source == "built")
    std::fprintf(stderr, "clshade: built a new kernel variant in %.1f s; later runs take it from the program cache\n",
                 s.kernel.build_ms * 1e-3);
}

int cmd_render(int argc, char** argv) {
  const Args a = parse("render", argc, argv,
                       {"output", "device", "gbuffer", "layer", "repeat", "encode", "variant", "culling", "light-cutoff",
                        "precision", "pixel-format"},
                       {"stats", "json", "opaque-background"}, 1);
  const std::string out = output_path(a, "render", kImageTypes);
  const ShadeOptions o = shade_options(a, "render", out);
  const int repeat = positive_int(a, "render", "repeat", 1);

  const Scene scene = quietly([&] { return load_scene(a.positional[0]); });
  const GBuffer g = gbuffer_for(scene, a);
  Context context(a.value("device").value_or(""));
  // The build is quiet on stderr: PoCL prints a failing build's diagnostics there itself, and a
  // custom model's compile error is one line (an InputError naming its file and line).
  Renderer renderer = quietly([&] { return Renderer(context, scene, shade_config(scene, g, context, o)); });
  configure(renderer, o);
  FrameImages images;
  // With --repeat, one launch first that is not timed: PoCL compiles a kernel's work-group code
  // at its first launch (first_launch_ms reports it). Each timed frame's device time (culling
  // and shading), and its shading and culling apart.
  if (repeat > 1) images.shade(renderer, g, o.format);
  std::vector<double> device, shading, culling;
  for (int i = 0; i < repeat; ++i) {
    images.shade(renderer, g, o.format);
    const FrameResult& f = renderer.stats().frame;
    device.push_back(f.device_ms);
    shading.push_back(f.shade_ms);
    culling.push_back(f.cull.ms);
  }
  images.write(out, o);

  const FrameStats& s = renderer.stats();
  const double median = median_of(device);
  if (a.flag("json")) {
    const json j = {{"output", out},
                    {"width", g.width},
                    {"height", g.height},
                    {"variant", o.variant_name},
                    {"precision", precision_name(o.precision)},
                    {"pixel_format", pixel_format_name(o.format)},
                    {"light_cutoff", o.cutoff},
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
    std::printf("%s", culling_note(s, o).c_str());
    if (repeat > 1)
      std::printf("device time        %.3f ms (median of %d): shading %.3f ms, culling %.3f ms\n", median, repeat,
                  median_of(shading), median_of(culling));
  } else if (repeat > 1) {
    std::printf("device time        %.3f ms (median of %d)\n", median, repeat);
  }
  say_if_built(s);
  return 0;
}

}  // namespace clshade::cli
