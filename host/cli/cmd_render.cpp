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
  // A new variant costs seconds once (the build, then PoCL's first launch); say so, since a run
  // that takes the program from the disk cache takes well under one. Said at the end, so that
  // a run that fails prints its one error line alone.
  if (s.kernel.program_source == "built")
    std::fprintf(stderr, "clshade: built a new kernel variant in %.1f s; later runs take it from the disk cache\n",
                 s.kernel.build_ms * 1e-3);
  return 0;
}

}  // namespace clshade::cli
