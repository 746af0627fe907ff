#pragma once
// Frame sequences: a manifest names a scene and a list of frames, each a G-buffer and the frame
// state that changes (eye, camera, ambient, background, lights, materials). One renderer shades
// them all, sent only what changed from frame to frame. Plain data, no command-line parts: the
// CLI's render-seq and the Python module use the same calls.
//
// The manifest (JSON, the scene file's rules: duplicate keys and unknown keys are errors):
//   {"scene": "scene.json",
//    "frames": [{"gbuffer": "g0.exr", "eye": [0, 1, 5]}, {"eye": [0, 1, 4.5], "lights": [...]}]}
// Paths are the manifest's folder's. A frame's `lights` and `materials` replace the scene's
// lists (read as a scene's, SPEC s.4); `camera` is the camera of the frame's G-buffer: the
// top-level camera of a depth G-buffer (SPEC s.5), or, for a scene whose G-buffer is ray-cast,
// geometry.camera. A frame without `gbuffer` shades the scene's own (ray-cast from its geometry,
// with the frame's eye and camera, or its `gbuffer` file).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/renderer.hpp"
#include "clshade/scene.hpp"

namespace clshade {

// One frame: what it changes in the scene; an unset field keeps the scene's value.
struct SequenceFrame {
  std::string gbuffer;  // the G-buffer EXR, made absolute; empty: the scene's own
  std::optional<Vec3> eye;
  std::optional<Camera> camera;
  std::optional<Vec3> ambient;
  std::optional<Vec3> background;
  std::optional<std::vector<Light>> lights;
  std::optional<std::vector<Material>> materials;
};

struct Manifest {
  std::string source;  // the manifest file, for messages
  std::string scene;   // the scene file, made absolute
  std::vector<SequenceFrame> frames;  // at least one
};

// Reads a manifest: its structure (keys, types) and its frames' G-buffer files (each must exist
// and be a regular file, so a typo in frame 900's name is found before frame 0 is shaded).
// Throws InputError naming the manifest, the key (frames[3].eye) and what was expected. The
// ranges of the frames' values are checked against the scene by check_manifest().
Manifest read_manifest(const std::string& path);
// The same from JSON text; relative paths are taken against base_dir (not checked on disk).
Manifest parse_manifest(const std::string& json_text, const std::string& name, const std::string& base_dir);

// The scene of frame k: `scene` with the frame's changes; with a `gbuffer`, the scene's geometry
// is dropped (SPEC s.4: one or the other). Checked as a scene (the ranges, the texture indices of
// its materials, a camera with a depth G-buffer only); throws InputError naming the manifest and
// the frame's key (frames[3].lights[0].intensity), or frames[3] for a check that the frame's
// changes break elsewhere in the scene (a ray-cast object's material index past a shorter list).
Scene frame_scene(const Manifest& manifest, const Scene& scene, std::size_t k);
// Every frame's scene checked, before any work: the first error thrown.
void check_manifest(const Manifest& manifest, const Scene& scene);

// What apply_frame() sent.
struct FrameChange {
  bool eye = false;     // set_eye()
  bool lights = false;  // set_lights()
  bool full = false;    // update(): ambient, background, materials or camera changed
};

// Brings `renderer`, which holds `current` (the scene it was made with or last given), to
// `next` with the cheapest calls: nothing when they are equal in frame state; set_eye() and
// set_lights() when only those differ; update() when anything else does. The image is the same
// as a renderer made with `next` gives (bit for bit; the kernel variant follows the lights and
// materials as update() says).
FrameChange apply_frame(Renderer& renderer, const Scene& current, const Scene& next);

// The frames a shard takes: the indices k with k mod count == index (0 <= index < count).
std::vector<std::size_t> shard_frames(std::size_t frames, std::size_t index, std::size_t count);

// An output pattern: a path with one integer conversion for the frame's index, %d or %Nd / %0Nd
// (at least N digits, space- or zero-padded, N <= 20); %% is a literal %. parse() throws
// InputError (key "output pattern") for none, two, or any other conversion.
struct OutputPattern {
  std::string before, after;
  int width = 0;
  bool zero = false;
  static OutputPattern parse(const std::string& text);
  std::string path(std::size_t k) const;
};

// A killed run leaves its frame's temporary beside the output (PATH.tmp-XXXXXXXX, eight hex
// digits, as every clshade output is written); removes those of `frames`' outputs and no
// others (another shard's run may be writing its own). Returns how many it removed.
std::size_t remove_temporaries(const OutputPattern& pattern, const std::vector<std::size_t>& frames);

// --- Shading a sequence (clshade::tools: it reads G-buffers and ray-casts) ---------------------

// What every frame is shaded with: render's options.
struct SequenceOptions {
  std::string layer;  // the view layer of multi-layer G-buffer files ("": the only one)
  Variant variant = Variant::Specialised;
  Precision precision = Precision::Precise;
  PixelFormat format = PixelFormat::RGBA32F;  // what the kernel writes (RGBA16F: .exr only)
  Encoding encoding = Encoding::SRGB;         // 8-bit files of float images
  bool culling = true;
  double light_cutoff = 0;
  bool opaque_background = false;
};

// The kernel configuration `clshade render` takes for a scene and its G-buffer: kernel_config()
// and, where the G-buffer gives depth and the scene a camera (SPEC s.5), positions rebuilt from
// depth in the kernel (not in the half-gbuffer and fp64 modes, which read position planes: the
// host makes them, positions_from_depth, as scene_gbuffer() does).
KernelConfig frame_kernel_config(const Scene& scene, const GBuffer& g, Context& context, Variant variant,
                                 Precision precision);

// The frames of a manifest, shaded one at a time by one renderer (made at the first frame, then
// brought from frame to frame by apply_frame(); a frame that needs the other G-buffer layout gets
// a renderer of its own), each written whole to its output: what `clshade render-seq` and the
// Python module's workers run, frame for frame the same bytes as `clshade render` of that
// frame's scene. Holds a reference to the context. One thread at a time.
class SequenceRenderer {
 public:
  // The scene is the manifest's, loaded (load_scene(manifest.scene)); checks every frame
  // (check_manifest) before anything else.
  SequenceRenderer(Context& context, Manifest manifest, Scene scene, SequenceOptions options = {});
  // Shades frame k (its scene, its G-buffer: the file's or ray-cast) and writes the image to
  // `output` whole, in the format of its extension as write_image() takes it. Throws what the
  // steps throw, named as they name it (the G-buffer file, its channel); the caller adds the
  // frame. Returns the frame's statistics, valid until the next call.
  const FrameStats& render(std::size_t k, const std::string& output);
  // Kernel variants this object built (not taken from a cache), and the milliseconds they took.
  std::size_t kernels_built() const { return built_; }
  double build_ms() const { return build_ms_; }
  // The last frame's size.
  int width() const { return width_; }
  int height() const { return height_; }
  const Manifest& manifest() const { return manifest_; }
  const Scene& scene() const { return scene_; }

 private:
  Context& context_;
  Manifest manifest_;
  Scene scene_;
  SequenceOptions options_;
  std::optional<Renderer> renderer_;
  Scene current_;  // the frame state the renderer holds
  Image rgba_;
  ImageHalf half_;
  Image8 srgb8_;
  std::size_t built_ = 0;
  double build_ms_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace clshade
