// Sequence manifests (clshade/sequence.hpp) for Python: the library's reader, each frame's scene
// and G-buffer, and a live renderer brought from frame to frame, as `clshade render-seq` does;
// clshade.distributed shades them on Dask with these.
#include <pybind11/stl.h>

#include "binding.hpp"
#include "clshade/raycast.hpp"
#include "clshade/sequence.hpp"
#include "clshade/frame_stats.hpp"
#include "renderer.hpp"

namespace clshade::python {

py::dict frame_change_dict(const FrameChange& c) {
  py::dict d;
  d["eye"] = c.eye;
  d["lights"] = c.lights;
  d["full"] = c.full;
  return d;
}

namespace {

// A SequenceRenderer with its options given as the CLI's names, and the context it refers to
// kept alive by the Python object (keep_alive).
SequenceOptions sequence_options(const std::string& layer, const std::string& variant, const std::string& precision,
                                 const std::string& pixel_format, const std::string& encode, bool culling,
                                 double light_cutoff, bool opaque_background) {
  SequenceOptions o;
  o.layer = layer;
  if (variant == "general") o.variant = Variant::General;
  else if (variant != "specialised") throw InputError("", "variant", "\"" + variant + "\": expected specialised or general");
  if (!parse_precision(precision, &o.precision))
    throw InputError("", "precision",
                     "\"" + precision + "\": expected precise, fast, poly-pow, schlick-pow, half-gbuffer or fp64");
  if (!parse_pixel_format(pixel_format, &o.format))
    throw InputError("", "pixel_format", "\"" + pixel_format + "\": expected float, half or srgb8");
  if (encode != "srgb" && encode != "raw") throw InputError("", "encode", "\"" + encode + "\": expected srgb or raw");
  o.encoding = encode == "raw" ? Encoding::Raw : Encoding::SRGB;
  o.culling = culling;
  o.light_cutoff = light_cutoff;
  o.opaque_background = opaque_background;
  return o;
}

}  // namespace

void bind_sequence(py::module_& m) {
  py::class_<Manifest>(m, "Manifest", R"(A sequence manifest (the file `clshade render-seq` reads): a scene and its
frames, each a G-buffer and the frame state it changes. clshade.read_manifest(path) reads it.)")
      .def_property_readonly("source", [](const Manifest& x) { return x.source; })
      .def_property_readonly("scene", [](const Manifest& x) { return x.scene; }, "The scene file, absolute.")
      .def_property_readonly("frames", [](const Manifest& x) { return x.frames.size(); }, "How many frames.")
      .def("gbuffer", [](const Manifest& x, std::size_t k) {
             if (k >= x.frames.size()) throw InputError(x.source, "frames", "no frame " + std::to_string(k));
             return x.frames[k].gbuffer;
           }, py::arg("k"), "Frame k's G-buffer file ('' for the scene's own).")
      .def("frame_scene", &frame_scene, py::arg("scene"), py::arg("k"),
           "The scene of frame k: the scene with the frame's changes, checked.")
      .def("__len__", [](const Manifest& x) { return x.frames.size(); });
  m.def("read_manifest", &read_manifest, py::arg("path"),
        "Reads a sequence manifest and checks that its frames' G-buffer files exist.");
  m.def("check_manifest", &check_manifest, py::arg("manifest"), py::arg("scene"),
        "Checks every frame's scene against the scene's rules; raises the first error.");
  m.def("shard_frames", &shard_frames, py::arg("frames"), py::arg("index"), py::arg("count"),
        "The frames of shard index/count: k with k % count == index.");
  py::class_<SequenceRenderer>(m, "SequenceRenderer", R"(The frames of a manifest shaded one at a time by one renderer and written whole, as
`clshade render-seq` does (the library's SequenceRenderer: the same bytes frame for frame).

SequenceRenderer(context, manifest, layer="", variant="specialised", precision="precise",
pixel_format="float", encode="srgb", culling=True, light_cutoff=0, opaque_background=False):
manifest is a path or a clshade.Manifest; every frame is checked first. render(k, output)
shades frame k into the file `output` (its extension the format) and returns its statistics.)")
      .def(py::init([](PyContext& c, const py::object& manifest, const std::string& layer, const std::string& variant,
                       const std::string& precision, const std::string& pixel_format, const std::string& encode,
                       bool culling, double light_cutoff, bool opaque_background) {
             Manifest mf = py::isinstance<Manifest>(manifest) ? manifest.cast<Manifest>()
                                                              : read_manifest(py::str(manifest).cast<std::string>());
             Scene scene = load_scene(mf.scene);
             return std::make_unique<SequenceRenderer>(
                 c.context, std::move(mf), std::move(scene),
                 sequence_options(layer, variant, precision, pixel_format, encode, culling, light_cutoff, opaque_background));
           }),
           py::arg("context"), py::arg("manifest"), py::arg("layer") = "", py::arg("variant") = "specialised",
           py::arg("precision") = "precise", py::arg("pixel_format") = "float", py::arg("encode") = "srgb",
           py::arg("culling") = true, py::arg("light_cutoff") = 0.0, py::arg("opaque_background") = false,
           py::keep_alive<1, 2>())
      .def(
          "render",
          [](SequenceRenderer& s, std::size_t k, const std::string& output) {
            if (k >= s.manifest().frames.size())
              throw InputError(s.manifest().source, "frames", "no frame " + std::to_string(k) + " (the manifest has " +
                                                                  std::to_string(s.manifest().frames.size()) + ")");
            std::string stats;
            {
              const py::gil_scoped_release release;
              stats = stats_json(s.render(k, output));
            }
            return from_json(stats);
          },
          py::arg("k"), py::arg("output"), "Shades frame k and writes it whole to `output`; returns its statistics.")
      .def_property_readonly("manifest", &SequenceRenderer::manifest)
      .def_property_readonly("kernels_built", &SequenceRenderer::kernels_built);
  m.def(
      "output_path", [](const std::string& pattern, std::size_t k) { return OutputPattern::parse(pattern).path(k); },
      py::arg("pattern"), py::arg("k"),
      R"(Frame k's path by an output pattern as render-seq -o takes it (one %d, %Nd or %0Nd; %% a literal
%); InputError (key "output pattern") for another pattern.)");
  m.def(
      "remove_temporaries",
      [](const std::string& pattern, const std::vector<std::size_t>& frames) {
        return remove_temporaries(OutputPattern::parse(pattern), frames);
      },
      py::arg("pattern"), py::arg("frames"),
      "Removes the temporaries a killed writer left beside these frames' outputs; returns how many.");
  m.def(
      "scene_gbuffer",
      [](const Scene& scene, const py::object& layer) {
        const std::string l = layer.is_none() ? std::string() : py::str(layer).cast<std::string>();
        GBuffer g;
        {
          const py::gil_scoped_release release;
          g = scene_gbuffer(scene, l);
        }
        return gbuffer_dict(g);
      },
      py::arg("scene"), py::arg("layer") = py::none(),
      R"(The G-buffer a scene describes, as a dict of planar arrays: ray-cast from its geometry, or read
from its gbuffer file and checked against it (a depth file gets positions from the scene's
camera and keeps its depth), as `clshade render` takes it.)");
}

}  // namespace clshade::python
