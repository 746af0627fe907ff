// The commands without a device: gbuffer (the ray-cast G-buffer), reference (the double
// reference's image) and compare (SPEC s.2's error figures, and an error map).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "clshade/compare.hpp"
#include "clshade/error.hpp"
#include "clshade/image.hpp"
#include "clshade/raycast.hpp"
#include "clshade/reference.hpp"

namespace clshade::cli {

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

namespace {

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

}  // namespace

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

}  // namespace clshade::cli
