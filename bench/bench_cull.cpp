// Light culling's frames (bench/cull_frames.hpp: three cameras at 4,096 and 16,384 lights), in
// more detail than bench_frame's Culling/FRAME/N cases. For each: the culled frame and the
// frame with culling off, in the same run (device times from profiling events, the median of the
// iterations after one warm-up), the lights the culled frame shades per surface pixel
// (FrameStats' pixel_lights_mean) against those whose range reaches it and the packet floor, the
// lights that reach some pixel of its packet (both counted exactly on the host, outside timing),
// and the list kernels' share of the culled frame. The two images are compared byte for byte.
//
// Run: ./build/bench/bench_cull [--quick] [--accuracy K] [frame ...]   (--quick: one culled
// iteration, no culling-off frame; --accuracy K: the culled image against the double reference
// on every K-th row, SPEC s.2's figures: no 8-bit sRGB pixel off by 2, at most 1e-4 of them off
// by 1, max rel 2e-5 where the reference passes 1e-3 of the image's largest value; exit 1 where
// one fails)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "clshade/clshade.hpp"
#include "cull_frames.hpp"
#include "sample_rows.hpp"

namespace {

using namespace clshade;
using namespace clshade::bench::cull;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::string frame;
  int lights = 0;
  double range = 0, reach = 0, packet_floor = 0, shaded = 0, tile_mean = 0, culled_ms = 0, cull_ms = 0, shade_ms = 0, off_ms = 0;
  size_t tile_max = 0, entries = 0, list_bytes = 0;
  bool same = false;
  // --accuracy: against the double reference on every accuracy_rows-th row (SPEC s.2's figures).
  double max_rel = 0, off1_share = 0;
  size_t off2 = 0;
};

int accuracy_rows = 0;  // 0: no accuracy check

Row run(Context& context, const Frame& f, int n, double range, bool quick) {
  Scene scene = f.scene;
  scene.lights = lights(f, n, range);
  const GBuffer g = raycast(scene);
  Row row;
  row.frame = f.name;
  row.lights = n;
  row.range = range;
  const Reach reach = reaching_per_pixel(g, scene.lights, range);
  row.reach = reach.pixel;
  row.packet_floor = reach.packet;
  Renderer culled(context, scene, kernel_config(scene, context));
  Image a;
  culled.shade(g, a);  // warm-up (PoCL builds the work-group code at the first launch)
  std::vector<double> total, cull, shade;
  for (int k = 0; k < (quick ? 1 : 5); ++k) {
    culled.shade(g, a);
    const FrameStats& st = culled.stats();
    total.push_back(st.frame.device_ms);
    cull.push_back(st.frame.cull.ms);
    shade.push_back(st.frame.shade_ms);
  }
  const FrameStats& st = culled.stats();
  row.culled_ms = median(total);
  row.cull_ms = median(cull);
  row.shade_ms = median(shade);
  row.shaded = st.frame.cull.pixel_lights_mean;
  row.tile_mean = st.frame.cull.tile_lights_mean;
  row.tile_max = st.frame.cull.tile_lights_max;
  row.entries = st.frame.cull.list_entries;
  row.list_bytes = st.frame.cull.list_bytes;
  if (accuracy_rows > 0) {
    const GBuffer rows = clshade::bench::every_kth_row(g, accuracy_rows);
    const ImageD ref = reference_shade(scene, rows);
    double largest = 0;  // the image's largest value: the relative figure counts above 1e-3 of it
    for (size_t i = 0; i < ref.rgba.size(); ++i)
      if (i % 4 != 3) largest = std::max(largest, ref.rgba[i]);
    const ErrorStats e = compare_images(ref, to_double(clshade::bench::every_kth_row(a, accuracy_rows)), 1e-3 * largest);
    row.max_rel = e.max_rel;
    row.off1_share = double(e.srgb8_steps_hist[0]) / double(e.pixels);
    row.off2 = e.srgb8_steps_hist[1] + e.srgb8_steps_hist[2] + e.srgb8_steps_hist[3];
  }
  if (!quick) {
    Renderer off(context, scene, kernel_config(scene, context));
    off.set_culling(false);
    Image b;
    off.shade(g, b);  // warm-up; one timed frame (tens of seconds at 16,384 lights)
    off.shade(g, b);
    row.off_ms = off.stats().frame.device_ms;
    row.same = a.rgba.size() == b.rgba.size() &&
               std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0;
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  int failed = 0;
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick")
      quick = true;
    else if (arg == "--accuracy" && i + 1 < argc)
      accuracy_rows = std::max(1, std::atoi(argv[++i]));
    else
      only.push_back(arg);
  }
  Context context;
  std::printf("light culling frames, %dx%d; device %s\n\n", kWidth, kHeight, context.info().name.c_str());
  std::printf(
      "| frame | lights, range | reach per pixel | packet floor | shaded per pixel | shaded / reach | tile mean, max | list entries, "
      "bytes | culled ms | cull ms | cull share | culling off ms | speed-up | same image |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  for (const Frame& f : frames()) {
    if (!only.empty() && std::find(only.begin(), only.end(), f.name) == only.end()) continue;
    for (const Count& c : kCounts) {
      const Row r = run(context, f, c.lights, c.range, quick);
      const double share = r.cull_ms / (r.cull_ms + r.shade_ms);
      char off[32] = "-", speedup[32] = "-";
      if (!quick) {
        std::snprintf(off, sizeof off, "%.0f", r.off_ms);
        std::snprintf(speedup, sizeof speedup, "%.1fx", r.off_ms / r.culled_ms);
      }
      std::printf("| %s | %d, %.2f | %.1f | %.1f (%.2f) | %.1f | %.2f | %.1f, %zu | %zu, %zu | %.1f | %.2f | %.3f | %s | %s | %s |\n",
                  r.frame.c_str(), r.lights, r.range, r.reach, r.packet_floor, r.packet_floor / r.reach, r.shaded,
                  r.shaded / r.reach, r.tile_mean, r.tile_max,
                  r.entries, r.list_bytes, r.culled_ms, r.cull_ms, share, off, speedup,
                  quick ? "-" : r.same ? "yes" : "NO");
      if (accuracy_rows > 0)
        std::printf("|   accuracy, every %dth row | max rel %.3g | 8-bit sRGB off by 1: %.2g of pixels | off by 2+: %zu |\n",
                    accuracy_rows, r.max_rel, r.off1_share, r.off2);
      std::fflush(stdout);
      failed += accuracy_rows > 0 && (r.off2 > 0 || r.off1_share > 1e-4 || r.max_rel > 2e-5);
    }
  }
  return failed ? 1 : 0;
}
