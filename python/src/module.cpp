// The extension module clshade._clshade; python/clshade/__init__.py re-exports it (docs/PYTHON.md).
#include <pybind11/stl.h>

#include <filesystem>

#include "binding.hpp"
#include "clshade/compare.hpp"
#include "clshade/error.hpp"
#include "clshade/judge.hpp"
#include "clshade/raycast.hpp"
#include "clshade/reference.hpp"
#include "clshade/version.hpp"
#include "renderer.hpp"

namespace clshade::python {

namespace {

py::dict device_dict(const DeviceInfo& d) {
  py::dict r;
  r["index"] = d.index;
  r["platform"] = d.platform;
  r["name"] = d.name;
  r["type"] = d.type;
  r["version"] = d.version;
  r["compute_units"] = d.compute_units;
  r["preferred_float_width"] = d.preferred_float_width;
  return r;
}

Scene scene_from_dict(const py::dict& d, const py::object& base_dir, const std::string& name) {
  const std::string text = py::module_::import("json").attr("dumps")(d, py::arg("allow_nan") = false).cast<std::string>();
  const std::string dir =
      base_dir.is_none() ? std::filesystem::current_path().string() : py::str(base_dir).cast<std::string>();
  return parse_scene(text, name, dir, true);
}

Scene scene_arg(const py::object& s) {
  if (py::isinstance<Scene>(s)) return s.cast<Scene>();
  if (py::isinstance<py::dict>(s)) return scene_from_dict(s.cast<py::dict>(), py::none(), "<dict>");
  throw InputError("", "scene", "expected a clshade.Scene or a dict of the scene file's keys");
}

py::array reference_array(const ImageD& img) {
  py::array_t<double> a({py::ssize_t(img.height), py::ssize_t(img.width), py::ssize_t(4)});
  std::memcpy(a.mutable_data(), img.rgba.data(), img.rgba.size() * sizeof(double));
  return a;
}

void bind_errors(py::module_& m) {
  // Registered base first: pybind11 tries the translators last-registered first.
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<InputError> input(m, "InputError", error.ptr());
  static py::exception<CLError> cl(m, "CLError", error.ptr());
  static py::exception<BuildError> build(m, "BuildError", cl.ptr());
  // pybind11 declares its translators as void(*)(std::exception_ptr): by value.
  py::register_exception_translator([](std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param)
    try {
      if (p) std::rethrow_exception(p);
    } catch (const BuildError& e) {
      py::object x = py::handle(build.ptr())(e.what());
      x.attr("log") = e.log();
      x.attr("options") = e.options();
      x.attr("code") = e.code();
      PyErr_SetObject(build.ptr(), x.ptr());
    } catch (const CLError& e) {
      py::object x = py::handle(cl.ptr())(e.what());
      x.attr("call") = e.call();
      x.attr("code") = e.code();
      PyErr_SetObject(cl.ptr(), x.ptr());
    } catch (const InputError& e) {
      py::object x = py::handle(input.ptr())(e.what());
      x.attr("file") = e.file();
      x.attr("key") = e.key();
      x.attr("problem") = e.problem();
      PyErr_SetObject(input.ptr(), x.ptr());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
}

void bind_scene(py::module_& m) {
  py::class_<Scene>(m, "Scene", R"(A scene (SPEC s.4): viewer, ambient, lights, materials, textures, and geometry to
ray-cast or the path of a G-buffer EXR. Made by clshade.load_scene(path) or
Scene.from_dict(d); to_dict() gives the scene file's keys as Python values.)")
      .def_static("from_dict", &scene_from_dict, py::arg("d"), py::arg("base_dir") = py::none(), py::arg("name") = "<dict>",
                  R"(The scene of a dict of the scene file's keys, read and checked by the library's scene parser
(the same messages as a file). Texture and G-buffer paths are taken against base_dir
(default: the current directory); textures are loaded.)")
      .def(
          "to_dict", [](const Scene& s) { return from_json(scene_to_json(s)); },
          "The scene file's keys as Python values (every key written out; texels are not).")
      .def("save", [](const Scene& s, const std::string& path) { save_scene(s, path); }, py::arg("path"),
           "Writes the scene as a scene file (whole or not at all).")
      .def_property(
          "eye", [](const Scene& s) { return s.eye; }, [](Scene& s, const Vec3& v) { s.eye = v; })
      .def_property(
          "ambient", [](const Scene& s) { return s.ambient; }, [](Scene& s, const Vec3& v) { s.ambient = v; })
      .def_property(
          "background", [](const Scene& s) { return s.background; }, [](Scene& s, const Vec3& v) { s.background = v; })
      .def_property_readonly("source", [](const Scene& s) { return s.source; }, "The file it came from (may be empty).")
      .def_property_readonly("gbuffer", [](const Scene& s) { return s.gbuffer; }, "Its G-buffer file ('' if ray-cast).")
      .def_property_readonly("light_count", [](const Scene& s) { return s.lights.size(); })
      .def_property_readonly("material_count", [](const Scene& s) { return s.materials.size(); })
      .def("with_changes", &with_overrides, py::arg("changes"),
           R"(A copy with some of the scene file's top-level keys replaced (eye, camera, ambient,
background, lights, materials), checked as a scene file is; textures kept.)")
      .def("__repr__", [](const Scene& s) {
        return "<clshade.Scene " + (s.source.empty() ? std::string("(code)") : s.source) + ": " +
               std::to_string(s.lights.size()) + " lights, " + std::to_string(s.materials.size()) + " materials>";
      });
  m.def("load_scene", &load_scene, py::arg("path"), "Reads and checks a scene file (SPEC s.4) and loads its textures.");
}

void bind_renderer(py::module_& m) {
  py::class_<PyContext>(m, "Context", R"(An OpenCL device, its queue and program cache.

Context(device=None): device is a "PLATFORM:DEVICE" spec of case-insensitive substrings
("pocl:", "nvidia", "portable:cpu"); None means CLSHADE_DEVICE, else PoCL's CPU device.)")
      .def(py::init([](const py::object& device) {
             return std::make_unique<PyContext>(device.is_none() ? std::string() : py::str(device).cast<std::string>());
           }),
           py::arg("device") = py::none())
      .def_property_readonly("device", [](const PyContext& c) { return device_dict(c.context.info()); })
      .def_property_readonly("is_cpu", [](const PyContext& c) { return c.context.is_cpu(); });

  py::class_<PyRenderer>(m, "Renderer", R"(The deferred lighting pass for one scene on one context, frame after frame.

Renderer(context, scene, variant="specialised", precision="precise") builds (or takes from
the cache) the scene's kernel and uploads its lights, materials and textures.

shade(gbuffer, pixel_format="float", out=None) -> numpy array (H, W, 4): float32 ("float"),
float16 ("half") or uint8 ("srgb8": sRGB colour, linear alpha, the PNG's bytes). gbuffer is a
dict of numpy arrays: position (3, H, W) or (H, W, 3) float32, or depth (H, W) float32 with
the scene's camera (SPEC s.5); normal (3, H, W) or (H, W, 3); uv0 (2, H, W) or (H, W, 2);
optional uv1 (absent: uv1 = uv0); optional tangent (4, H, W) or (H, W, 4): x, y, z and the
bitangent's sign w (three channels: w = +1), needed by normal and bump maps (SPEC s.3);
material (H, W) int32. All C-contiguous. Planar arrays on
a CPU device are read in place; interleaved ones are copied. out: an array of the result's
shape and dtype to write into (kept from frame to frame it saves an allocation).

Frame changes: update(scene); change({"eye": [...], "lights": [...], ...}) with the scene
file's keys (eye, camera, ambient, background, lights, materials); set_culling,
set_light_cutoff, set_opaque_background. stats: the last frame's statistics, as
`clshade render --json` gives them under "stats" (docs/STATS.md).

Errors: clshade.InputError, CLError, BuildError. close() (or a with block) frees the device
buffers; any call after it raises InputError. One thread shades at a time; the GIL is
released while it does.)")
      .def(py::init([](PyContext& c, const py::object& scene, const std::string& variant, const std::string& precision) {
             return std::make_unique<PyRenderer>(c, scene_arg(scene), variant, precision);
           }),
           py::arg("context"), py::arg("scene"), py::arg("variant") = "specialised", py::arg("precision") = "precise",
           py::keep_alive<1, 2>())
      .def("shade", &PyRenderer::shade, py::arg("gbuffer"), py::arg("pixel_format") = "float", py::arg("out") = py::none(),
           "Shades one frame; returns the image as a numpy array (H, W, 4).")
      .def(
          "update", [](PyRenderer& r, const py::object& s) { r.update(scene_arg(s)); }, py::arg("scene"),
          "Takes the scene's frame state (eye, ambient, background, lights, materials, textures).")
      .def(
          "apply", [](PyRenderer& r, const Scene& next) { return frame_change_dict(r.apply(next)); }, py::arg("scene"),
          R"(Brings the renderer to `scene` (a frame's scene) with the cheapest calls, as render-seq does:
nothing, set_eye/set_lights, or update. Returns which were sent.)")
      .def("change", &PyRenderer::change, py::arg("changes"),
           "Replaces some of the scene file's top-level keys: eye, camera, ambient, background, lights, materials.")
      .def(
          "set_eye", [](PyRenderer& r, const py::object& eye) { r.change(py::dict(py::arg("eye") = eye)); },
          py::arg("eye"))
      .def(
          "set_lights", [](PyRenderer& r, const py::object& l) { r.change(py::dict(py::arg("lights") = l)); },
          py::arg("lights"), "The lights as the scene file's list of dicts.")
      .def("set_culling", &PyRenderer::set_culling, py::arg("on"))
      .def("set_light_cutoff", &PyRenderer::set_light_cutoff, py::arg("eps"))
      .def("set_opaque_background", &PyRenderer::set_opaque_background, py::arg("on"))
      .def_property_readonly("stats", &PyRenderer::stats, "The statistics of the last frame (dict).")
      .def_property_readonly("config", &PyRenderer::config, "The kernel configuration in use (dict).")
      .def_property_readonly("scene", &PyRenderer::scene, "A copy of the scene the renderer holds.")
      .def_property_readonly("closed", &PyRenderer::closed)
      .def("close", &PyRenderer::close, "Frees the renderer's device resources; later calls raise InputError.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](PyRenderer& r, const py::args&) { r.close(); });
}

void bind_tools(py::module_& m) {
  m.def("devices", [] {
    py::list l;
    for (const DeviceInfo& d : list_devices()) l.append(device_dict(d));
    return l;
  }, "Every OpenCL device of every platform, as dicts (as `clshade devices --json`).");
  m.def(
      "read_gbuffer",
      [](const std::string& path, const py::object& layer) {
        return gbuffer_dict(read_gbuffer(path, layer.is_none() ? std::string() : py::str(layer).cast<std::string>()));
      },
      py::arg("path"), py::arg("layer") = py::none(),
      "Reads a G-buffer EXR (SPEC s.5, Blender's passes included) as a dict of planar arrays.");
  m.def(
      "raycast",
      [](const py::object& scene) {
        const Scene s = scene_arg(scene);
        GBuffer g;
        {
          const py::gil_scoped_release release;
          g = raycast(s);
        }
        return gbuffer_dict(g);
      },
      py::arg("scene"), "The ray-cast G-buffer of the scene's geometry, as a dict of planar arrays.");
  m.def(
      "reference_shade",
      [](const py::object& scene, const py::dict& gbuffer) {
        const Scene s = scene_arg(scene);
        const FrameArrays f = frame_arrays(gbuffer);
        GBuffer g;
        copy_to_gbuffer(f, g);
        validate_gbuffer(g, s, "gbuffer");
        ImageD img;
        {
          const py::gil_scoped_release release;
          img = reference_shade(s, g);
        }
        return reference_array(img);
      },
      py::arg("scene"), py::arg("gbuffer"),
      "The double-precision scalar reference of SPEC s.1: float64 (H, W, 4).");
  m.def(
      "read_image", [](const std::string& path) { return reference_array(read_image(path)); }, py::arg("path"),
      "Reads an RGBA image file as float64 (H, W, 4), values as stored (RGB files get A = 1).");
  m.def(
      "write_image",
      [](const py::object& obj, const std::string& path, const std::string& encode) {
        if (encode != "srgb" && encode != "raw") throw InputError(path, "encode", "\"" + encode + "\": expected srgb or raw");
        const py::array a = py::isinstance<py::array>(obj) ? py::reinterpret_borrow<py::array>(obj) : py::array();
        const std::string t = a ? py::str(a.dtype()).cast<std::string>() : std::string();
        const PixelFormat format = t == "float16" ? PixelFormat::RGBA16F : t == "uint8" ? PixelFormat::SRGBA8 : PixelFormat::RGBA32F;
        if (t != "float32" && t != "float16" && t != "uint8")
          throw InputError(path, "image", "expected a numpy array (H, W, 4) of float32, float16 or uint8 (a shade() result)");
        if (a.ndim() != 3 || a.shape(2) != 4)
          throw InputError(path, "image", "expected shape (height, width, 4)");
        const py::array img = image_array(format, int(a.shape(1)), int(a.shape(0)), obj, "image", false);
        const int w = int(a.shape(1)), h = int(a.shape(0));
        const size_t n = size_t(w) * size_t(h) * 4;
        const py::gil_scoped_release release;
        if (format == PixelFormat::RGBA16F) {
          ImageHalf i(w, h);
          std::memcpy(i.rgba.data(), img.data(), n * 2);
          write_image(i, path);
        } else if (format == PixelFormat::SRGBA8) {
          Image8 i(w, h);
          std::memcpy(i.rgba.data(), img.data(), n);
          write_image(i, path);
        } else {
          Image i(w, h);
          std::memcpy(i.rgba.data(), img.data(), n * 4);
          write_image(i, path, encode == "raw" ? Encoding::Raw : Encoding::SRGB);
        }
      },
      py::arg("image"), py::arg("path"), py::arg("encode") = "srgb",
      R"(Writes a shade() result whole (temporary name, then rename), as `clshade render` does: float32
to .exr or 8-bit files (sRGB-encoded unless encode="raw"), float16 to .exr, uint8 (srgb8) to
.png/.tif/.jpg.)");
  m.def(
      "judge",
      [](const py::object& scene, const py::dict& gbuffer, const py::object& image) {
        const Scene s = scene_arg(scene);
        const FrameArrays f = frame_arrays(gbuffer);
        GBuffer g;
        copy_to_gbuffer(f, g);
        validate_gbuffer(g, s, "gbuffer");
        const Image k = to_float(image_from_array(image, "image"));
        if (k.width != g.width || k.height != g.height)
          throw InputError("", "image", "its size differs from the G-buffer's");
        std::vector<std::uint8_t> near;
        std::vector<double> jumps, sizes;
        Judgement a;
        ImageD ref;
        {
          const py::gil_scoped_release release;
          ReferenceOptions opt;
          opt.near_discontinuity = &near;
          opt.term_size = &sizes;
          opt.jump = &jumps;
          ref = reference_shade(s, g, opt);
          JudgeInputs in;
          in.near = &near;
          in.jumps = &jumps;
          in.sizes = &sizes;
          a = judge_image(ref, k, Bound{}, in);
        }
        py::dict d;
        d["pass"] = a.pass;
        d["pixels"] = a.pixels;
        d["checked"] = a.checked;
        d["skipped"] = a.skipped;
        d["nonfinite"] = a.nonfinite;
        d["alpha_wrong"] = a.alpha_wrong;
        d["max_abs"] = a.max_abs;
        d["max_rel"] = a.max_rel;
        d["worst_ratio"] = a.worst_ratio;
        d["describe"] = a.describe(ref, k);
        return d;
      },
      py::arg("scene"), py::arg("gbuffer"), py::arg("image"),
      R"(The float image against the double reference under the kernels' stated bound (judge.hpp), pixels
near a discontinuity skipped only where their jump could pass it: a dict with pass, worst_ratio
(error / bound), max_abs, max_rel, checked, skipped, nonfinite, alpha_wrong and describe.)");
  m.def(
      "compare",
      [](const py::object& ref, const py::object& img, double rel_floor) {
        return from_json(compare_images(image_from_array(ref, "ref"), image_from_array(img, "img"), rel_floor).to_json());
      },
      py::arg("ref"), py::arg("img"), py::arg("rel_floor") = 1e-3,
      "SPEC s.2's error figures of img against the reference ref, as `clshade compare --json` gives them.");
}

}  // namespace

}  // namespace clshade::python

namespace clshade::python {
void bind_sequence(py::module_& m);
}

PYBIND11_MODULE(_clshade, m) {
  using namespace clshade::python;
  m.doc() = "clshade: deferred shading on OpenCL devices (docs/PYTHON.md)";
  m.attr("__version__") = CLSHADE_VERSION_STRING;
  bind_errors(m);
  bind_scene(m);
  bind_renderer(m);
  bind_tools(m);
  bind_sequence(m);
}
