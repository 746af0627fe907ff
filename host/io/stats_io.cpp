// The statistics' two forms: JSON for programs, aligned text for people. Each field appears in
// both, by its owner; a field added to frame_stats.hpp is added here once for each.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "clshade/frame_stats.hpp"

namespace clshade {

namespace {

using json = nlohmann::json;

json cull_json(const CullStats& c) {
  return {{"culled", c.culled},
          {"tiles", c.tiles},
          {"list_entries", c.list_entries},
          {"list_bytes", c.list_bytes},
          {"surface_tiles", c.surface_tiles},
          {"tile_lights_min", c.tile_lights_min},
          {"tile_lights_mean", c.tile_lights_mean},
          {"tile_lights_max", c.tile_lights_max},
          {"culled_share", c.culled_share},
          {"pixel_lights", c.pixel_lights},
          {"pixel_lights_mean", c.pixel_lights_mean},
          {"reach_counted", c.reach_counted},
          {"pixel_reach", c.pixel_reach},
          {"pixel_reach_mean", c.pixel_reach_mean},
          {"ms", c.ms}};
}

std::string format(const char* fmt, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

}  // namespace

std::string stats_json(const FrameStats& s) {
  const FrameResult& f = s.frame;
  const json j = {
      {"frame",
       {{"number", f.number},
        {"pixels", f.pixels},
        {"background_pixels", f.background_pixels},
        {"shade_ms", f.shade_ms},
        {"device_ms", f.device_ms},
        {"slices", f.slices},
        {"slice_rows", f.slice_rows},
        {"cull", cull_json(f.cull)}}},
      {"scene",
       {{"lights", s.scene.lights},
        {"materials", s.scene.materials},
        {"lights_with_reach", s.scene.lights_with_reach},
        {"reach_min", s.scene.reach_min},
        {"reach_max", s.scene.reach_max},
        {"light_cutoff", s.scene.light_cutoff}}},
      {"kernel",
       {{"device", s.kernel.device},
        {"lanes", s.kernel.lanes},
        {"work_group_size", s.kernel.work_group_size},
        {"build_options", s.kernel.build_options},
        {"models", s.kernel.models},
        {"build_ms", s.kernel.build_ms},
        {"program_source", s.kernel.program_source},
        {"first_launch_ms", s.kernel.first_launch_ms}}},
      {"limits",
       {{"max_alloc_bytes", s.limits.max_alloc_bytes},
        {"max_launch_pixels", s.limits.max_launch_pixels},
        {"fp64", s.limits.fp64}}},
      {"lifetime",
       {{"rebuilt", s.lifetime.rebuilt},
        {"rebuilds", s.lifetime.rebuilds},
        {"frames", s.lifetime.frames},
        {"buffers_created", s.lifetime.buffers_created},
        {"texture_uploads", s.lifetime.texture_uploads}}}};
  return j.dump();
}

std::string stats_text(const FrameStats& s) {
  const FrameResult& f = s.frame;
  const CullStats& c = f.cull;
  std::string t;
  t += format("background pixels  %zu of %zu\n", f.background_pixels, f.pixels);
  t += format("lights             %zu\n", s.scene.lights);
  t += format("materials          %zu\n", s.scene.materials);
  t += format("device             %s (%d pixels per packet)\n", s.kernel.device.c_str(), s.kernel.lanes);
  t += format("device limits      largest allocation %zu bytes, fp64 %s\n", s.limits.max_alloc_bytes,
              s.limits.fp64 ? "yes" : "no (the fp64 mode needs it)");
  t += format("work-group size    %zu work-items\n", s.kernel.work_group_size);
  if (f.slices > 1) t += format("slices             %zu of %d rows\n", f.slices, f.slice_rows);
  t += format("program            %s, %.1f ms; first launch %.1f ms (PoCL builds its work-group code)\n",
              s.kernel.program_source.c_str(), s.kernel.build_ms, s.kernel.first_launch_ms);
  if (s.scene.lights_with_reach > 0)
    t += format("light reaches      %zu lights, %.4g to %.4g%s\n", s.scene.lights_with_reach, s.scene.reach_min,
                s.scene.reach_max, s.scene.light_cutoff > 0 ? " (ranges, and the --light-cutoff budget's)" : " (ranges)");
  if (c.culled) {
    t += format("light culling      %zu tiles of 16 x 16 pixels (%zu with surface), %zu list entries in a "
                "buffer of %zu bytes\n",
                c.tiles, c.surface_tiles, c.list_entries, c.list_bytes);
    t += format("lights per tile    min %zu, mean %.1f, max %zu point and spot lights (%.1f%% of them culled); "
                "lists built in %.3f ms\n",
                c.tile_lights_min, c.tile_lights_mean, c.tile_lights_max, 100 * c.culled_share, c.ms);
    t += format("lights per pixel   mean %.1f (a surface pixel's tile list, its row's entries)\n", c.pixel_lights_mean);
    if (c.reach_counted)
      t += format("lights reaching    mean %.1f per surface pixel: shaded %.2fx the lights that reach\n",
                  c.pixel_reach_mean, c.pixel_reach_mean > 0 ? c.pixel_lights_mean / c.pixel_reach_mean : 0.0);
  }
  t += format("device time        %.3f ms (the last frame): shading %.3f ms, culling %.3f ms\n", f.device_ms,
              f.shade_ms, c.ms);
  return t;
}

}  // namespace clshade
