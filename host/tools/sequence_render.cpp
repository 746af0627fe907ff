// A manifest's frames shaded one at a time by one renderer and written whole
// (clshade/sequence.hpp): the loop body of `clshade render-seq` and of the Python module's
// workers, so that both give `clshade render`'s bytes.
#include <string>
#include <utility>

#include "clshade/raycast.hpp"
#include "clshade/sequence.hpp"

namespace clshade {

KernelConfig frame_kernel_config(const Scene& scene, const GBuffer& g, Context& context, Variant variant,
                                 Precision precision) {
  KernelConfig config = kernel_config(scene, context, variant, precision);
  if (!g.depth.empty() && scene.camera && precision != Precision::HalfGBuffer && precision != Precision::Fp64)
    config.layout.position = GBufferLayout::Position::Depth;
  return config;
}

SequenceRenderer::SequenceRenderer(Context& context, Manifest manifest, Scene scene, SequenceOptions options)
    : context_(context), manifest_(std::move(manifest)), scene_(std::move(scene)), options_(std::move(options)) {
  check_manifest(manifest_, scene_);
}

const FrameStats& SequenceRenderer::render(std::size_t k, const std::string& output) {
  Scene next = frame_scene(manifest_, scene_, k);
  const GBuffer g = scene_gbuffer(next, options_.layer);
  const KernelConfig config = frame_kernel_config(next, g, context_, options_.variant, options_.precision);
  // The layout (position planes or depth) is fixed per renderer: a frame that needs the other
  // one gets a renderer of its own, as `render` would make for it.
  bool new_kernel = true;
  if (!renderer_ || renderer_->config().layout.position != config.layout.position) {
    renderer_.reset();
    renderer_.emplace(context_, next, config);
    renderer_->set_culling(options_.culling);
    renderer_->set_light_cutoff(options_.light_cutoff);
    renderer_->set_opaque_background(options_.opaque_background);
  } else {
    apply_frame(*renderer_, current_, next);
    new_kernel = renderer_->stats().lifetime.rebuilt;
  }
  current_ = std::move(next);
  width_ = g.width;
  height_ = g.height;
  if (options_.format == PixelFormat::RGBA16F) {
    renderer_->shade(g, half_);
    write_image(half_, output);
  } else if (options_.format == PixelFormat::SRGBA8) {
    renderer_->shade(g, srgb8_);
    write_image(srgb8_, output);
  } else {
    renderer_->shade(g, rgba_);
    write_image(rgba_, output, options_.encoding);
  }
  // After the frame: stats() gathers the latest figures when called.
  const FrameStats& s = renderer_->stats();
  if (new_kernel && s.kernel.program_source == "built") {
    ++built_;
    build_ms_ += s.kernel.build_ms;
  }
  return s;
}

}  // namespace clshade
