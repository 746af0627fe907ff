#pragma once
// The Python module's Context and Renderer (module.cpp binds them).
#include <memory>
#include <mutex>
#include <string>

#include "binding.hpp"
#include "clshade/context.hpp"
#include "clshade/frame_stats.hpp"
#include "clshade/renderer.hpp"
#include "clshade/sequence.hpp"

namespace clshade::python {

struct PyContext {
  explicit PyContext(const std::string& spec) : context(spec) {}
  Context context;
};

// A Renderer and the scene it holds, with the settings a new kernel layout keeps (a frame that
// gives depth where the last gave positions, or the reverse, makes the renderer again). One
// thread at a time shades (the mutex), with the GIL released meanwhile.
class PyRenderer {
 public:
  PyRenderer(PyContext& context, const Scene& scene, const std::string& variant, const std::string& precision);

  py::array shade(const py::dict& gbuffer, const std::string& pixel_format, const py::object& out);
  void update(const Scene& scene);
  // apply_frame (sequence.hpp): the renderer brought to `next` with the cheapest calls.
  FrameChange apply(const Scene& next);
  // Frame changes by the scene file's keys (eye, camera, ambient, background, lights, materials).
  void change(const py::dict& changes);
  void set_culling(bool on);
  void set_light_cutoff(double eps);
  void set_opaque_background(bool on);
  py::object stats();
  py::object config();
  const Scene& scene() const { return scene_; }
  void close();
  bool closed() const { return !renderer_; }

 private:
  void make(GBufferLayout::Position position);
  Renderer& live();
  void shade_frame(const FrameArrays& f, void* image, PixelFormat format);
  void shade_in_place(const FrameArrays& f, void* image, PixelFormat format);

  PyContext& context_;
  Scene scene_;
  Variant variant_;
  Precision precision_ = Precision::Precise;
  bool culling_ = true, opaque_background_ = false;
  double light_cutoff_ = 0;
  GBufferLayout::Position position_ = GBufferLayout::Position::Planes;
  std::unique_ptr<Renderer> renderer_;
  GBuffer scratch_;
  Image float_;
  ImageHalf half_;
  Image8 srgb8_;
  std::mutex mutex_;
};

}  // namespace clshade::python
