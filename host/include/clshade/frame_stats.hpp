#pragma once
// What a Renderer reports (Renderer::stats(), collect()), nested by the part that owns each
// figure: the frame, its light culling, the scene, the kernel in use, the device's limits, and
// the renderer's lifetime counters. docs/STATS.md lists each field with its --json key.
#include <cstddef>
#include <string>
#include <vector>

namespace clshade {

// Light culling (kernels/cull.cl) of one frame: its tiles of 16 x 16 pixels, each with a list of
// the point lights and spots that reach it (no cap) and, per entry, the tile's rows it reaches.
// Not culled where it is off (set_culling), or where no point or spot light has a reach.
struct CullStats {
  bool culled = false;
  std::size_t tiles = 0;
  // The tiles' lists: their entries (one per light and tile, over the frame's slices) and the
  // bytes of the list buffer that held them (6 an entry: its index and row mark; kept between
  // frames, grown when a frame needs more).
  std::size_t list_entries = 0, list_bytes = 0;
  // Over the surface tiles (those with a surface pixel; the others shade nothing): how many
  // there were, the fewest, mean and most point and spot lights their pixels take (each tile's
  // list length), and the share of the scene's point and spot lights left out, on average.
  std::size_t surface_tiles = 0, tile_lights_min = 0, tile_lights_max = 0;
  double tile_lights_mean = 0, culled_share = 0;
  // The lights the shading takes at each surface pixel of a listed tile, the entries of its
  // tile's list marked for its row: their sum over those pixels and its mean per pixel.
  std::size_t pixel_lights = 0;
  double pixel_lights_mean = 0;
  // With Renderer::set_cull_efficiency (--stats): the lights that reach each of those pixels
  // (a point light within its reach, a spot also inside its cone, a light without a reach
  // everywhere), counted by a statistics pass after the frame's shading, outside its timed
  // kernels; their sum and mean per pixel, beside pixel_lights (0 where not counted).
  bool reach_counted = false;
  std::size_t pixel_reach = 0;
  double pixel_reach_mean = 0;
  double ms = 0;  // building the boxes and lists on the device (profiling events; else 0)
};

// One frame, as collected (shade(), or collect() after enqueue()).
struct FrameResult {
  std::size_t number = 0;  // frames are numbered from 1 in launch order
  std::size_t pixels = 0;
  std::size_t background_pixels = 0;  // counted by the kernel
  // Device time from the profiling events (0 if the queue has no profiling): the shading
  // kernels alone, and the whole frame from its first culling kernel to its last shading
  // kernel's end (cull.ms is the culling kernels').
  double shade_ms = 0, device_ms = 0;
  // Slicing (docs/ROBUSTNESS.md): the frame was shaded in `slices` launches of `slice_rows`
  // rows (the last one may be shorter); 1 and the frame's height where it fit one launch. The
  // counts (pixels, background, tiles and their statistics) are the frame's, over its slices.
  std::size_t slices = 0;
  int slice_rows = 0;
  CullStats cull;
};

// The scene as last given (constructor, update(), set_lights(), set_light_cutoff()).
struct SceneStats {
  std::size_t lights = 0;
  std::size_t materials = 0;
  // Point and spot lights with a range, or with a finite reach from the light cutoff's budget
  // (set_light_cutoff), and the shortest and longest reach among them.
  std::size_t lights_with_reach = 0;
  double reach_min = 0, reach_max = 0;
  double light_cutoff = 0;  // set_light_cutoff()'s budget (0: none)
};

// The kernel in use.
struct KernelStats {
  std::string device;
  int lanes = 0;
  std::size_t work_group_size = 0;  // work-items per group of the shading kernel
  std::string build_options;
  // The specular models the variant's loops hold (phong, blinn-phong, cook-torrance, none):
  // a material whose model is not among them shades without a specular term, as a material
  // with ks = 0 does.
  std::vector<std::string> models;
  double build_ms = 0;         // getting the program when the renderer was made or last rebuilt (0: from memory)
  std::string program_source;  // "built", "memory cache", "disk cache" or "driver cache"
  // The first launch of the kernel in use: PoCL compiles a kernel's work-group function at its
  // first launch (and caches that itself), so this is part of the cost of a new variant. Wall
  // time from enqueueing to the counters' read-back when shade() made that launch; from the
  // profiling events (queued to end) when enqueue() did.
  double first_launch_ms = 0;
};

// The device's limits the renderer works within (Context::limits(), options applied).
struct LimitStats {
  std::size_t max_alloc_bytes = 0, max_launch_pixels = 0;
  bool fp64 = false;  // the device has double precision (the float kernels need none)
};

// Since the renderer was made.
struct LifetimeStats {
  bool rebuilt = false;      // the last update() or set_lights() changed the kernel variant
  std::size_t rebuilds = 0;  // how many changes of the scene did
  std::size_t frames = 0;    // frames launched (shade() and enqueue())
  // OpenCL buffers this renderer created: its scene arrays and counters at construction, a
  // scene array grown past its capacity, host G-buffer planes and images whose address or size
  // changed, culling buffers grown. A steady frame loop leaves it unchanged.
  std::size_t buffers_created = 0;
  std::size_t texture_uploads = 0;  // writes of the textures to the device (1 at construction)
};

struct FrameStats {
  FrameResult frame;  // the last frame collected
  SceneStats scene;
  KernelStats kernel;
  LimitStats limits;
  LifetimeStats lifetime;
};

}  // namespace clshade

namespace clshade {

// The statistics as one JSON object, nested as above with the fields' names as keys
// (docs/STATS.md; clshade_io). `render --json` carries it under "stats".
std::string stats_json(const FrameStats& s);
// The statistics as `render --stats` prints them, one aligned line per item.
std::string stats_text(const FrameStats& s);

}  // namespace clshade
