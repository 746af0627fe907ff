// numpy arrays as G-buffers and images, and the scene's overrides through the scene parser.
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "binding.hpp"
#include "clshade/error.hpp"

namespace clshade::python {

namespace {

std::string dtype_name(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// The dict's value at `key` as a C-contiguous, aligned array of `dtype` ("float32", "int32").
py::array checked_array(const py::handle& value, const std::string& key, const char* dtype) {
  if (!py::isinstance<py::array>(value))
    throw InputError("", key, std::string("expected a numpy array of ") + dtype + ", got " +
                                  py::str(py::type::of(value)).cast<std::string>());
  py::array a = py::reinterpret_borrow<py::array>(value);
  if (dtype_name(a) != dtype)
    throw InputError("", key, "dtype " + dtype_name(a) + ", expected " + dtype + " (numpy's " + dtype + ", native byte order)");
  if (!(a.flags() & py::array::c_style))
    throw InputError("", key, "not C-contiguous (strides of a view or a transpose): pass np.ascontiguousarray(...)");
  if (!a.attr("flags").attr("aligned").cast<bool>())
    throw InputError("", key, std::string("not aligned to its ") + dtype + " values");
  return a;
}

bool has_shape(const py::array& a, std::initializer_list<py::ssize_t> shape) {
  if (a.ndim() != py::ssize_t(shape.size())) return false;
  py::ssize_t k = 0;
  for (py::ssize_t n : shape)
    if (a.shape(k++) != n) return false;
  return true;
}

// A plane of C channels: planar (C, H, W) or interleaved (H, W, C); planar where both read
// (C = H = W). `fewer`: C - 1 channels are taken too (the tangent without its w); returns the
// channel count taken.
py::ssize_t add_channels(FrameArrays& f, const py::dict& d, const char* key, int first, py::ssize_t channels,
                         bool fewer = false) {
  const std::string k = std::string("gbuffer.") + key;
  py::array a = checked_array(d[key], k, "float32");
  const py::ssize_t h = f.height, w = f.width;
  const auto* data = static_cast<const float*>(a.data());
  if (fewer && (has_shape(a, {channels - 1, h, w}) || has_shape(a, {h, w, channels - 1}))) --channels;
  if (has_shape(a, {channels, h, w})) {
    for (py::ssize_t c = 0; c < channels; ++c) {
      f.plane[size_t(first + c)] = data + size_t(c) * f.pixels();
      f.stride[size_t(first + c)] = 1;
    }
  } else if (has_shape(a, {h, w, channels})) {
    for (py::ssize_t c = 0; c < channels; ++c) {
      f.plane[size_t(first + c)] = data + c;
      f.stride[size_t(first + c)] = size_t(channels);
    }
    f.planar = false;
  } else {
    const std::string c = std::to_string(channels), hs = std::to_string(h), ws = std::to_string(w);
    throw InputError("", k, "shape " + shape_text(a) + ", expected (" + c + ", " + hs + ", " + ws + ") planar or (" + hs +
                                ", " + ws + ", " + c + ") interleaved" + (fewer ? " (or " + std::to_string(channels - 1) + " channels)" : "") +
                                " (height and width from gbuffer.material)");
  }
  f.keep.push_back(a);
  return channels;
}

}  // namespace

FrameArrays frame_arrays(const py::dict& d) {
  static const std::set<std::string> known = {"position", "normal", "uv0", "uv1", "material", "depth", "tangent"};
  for (const auto& item : d) {
    const std::string key = py::str(item.first).cast<std::string>();
    if (!known.count(key))
      throw InputError("", "gbuffer." + key, "unknown key: expected position (or depth), normal, uv0, material, uv1, tangent");
  }
  for (const char* key : {"normal", "uv0", "material"})
    if (!d.contains(key)) throw InputError("", std::string("gbuffer.") + key, "missing");
  if (!d.contains("position") && !d.contains("depth"))
    throw InputError("", "gbuffer.position", "missing: a G-buffer gives position, or depth with the scene's camera");

  FrameArrays f;
  py::array m = checked_array(d["material"], "gbuffer.material", "int32");
  if (m.ndim() != 2 || m.shape(0) < 1 || m.shape(1) < 1)
    throw InputError("", "gbuffer.material", "shape " + shape_text(m) + ", expected (height, width), both at least 1");
  f.height = int(m.shape(0));
  f.width = int(m.shape(1));
  f.material = static_cast<const std::int32_t*>(m.data());
  f.keep.push_back(m);

  // Position, depth or both (what the CLI holds for a depth file: the positions made from it).
  // Which one the kernel reads is the renderer's choice (renderer.cpp), as `clshade render`'s.
  f.has_position = d.contains("position");
  if (f.has_position) add_channels(f, d, "position", PX, 3);
  if (d.contains("depth")) {
    py::array z = checked_array(d["depth"], "gbuffer.depth", "float32");
    if (!has_shape(z, {f.height, f.width}))
      throw InputError("", "gbuffer.depth", "shape " + shape_text(z) + ", expected (" + std::to_string(f.height) + ", " +
                                                std::to_string(f.width) + ") as gbuffer.material");
    f.plane[DEPTH] = static_cast<const float*>(z.data());
    f.stride[DEPTH] = 1;
    f.has_depth = true;
    f.keep.push_back(z);
  }
  add_channels(f, d, "normal", NX, 3);
  add_channels(f, d, "uv0", U0, 2);
  f.has_uv1 = d.contains("uv1");
  if (f.has_uv1) add_channels(f, d, "uv1", U1, 2);
  // SPEC s.5's T.X T.Y T.Z T.W: x, y, z and the bitangent's sign; without w, +1. The kernel reads
  // four planes, so a three-channel tangent takes the copying path, which fills w.
  f.has_tangent = d.contains("tangent");
  if (f.has_tangent && add_channels(f, d, "tangent", TX, 4, true) == 3) f.planar = false;
  return f;
}

void copy_to_gbuffer(const FrameArrays& f, GBuffer& g) {
  const size_t n = f.pixels();
  g.width = f.width;
  g.height = f.height;
  std::vector<float>* planes[15] = {&g.px, &g.py, &g.pz, &g.nx, &g.ny, &g.nz, &g.u0, &g.v0,
                                    &g.u1, &g.v1, &g.depth, &g.tx, &g.ty, &g.tz, &g.tw};
  for (size_t k = 0; k < 15; ++k) {
    std::vector<float>& p = *planes[k];
    const float* src = f.plane[k];
    if (!src) {
      p.clear();
      continue;
    }
    p.resize(n);
    const size_t s = f.stride[k];
    if (s == 1) std::memcpy(p.data(), src, n * sizeof(float));
    else
      for (size_t i = 0; i < n; ++i) p[i] = src[i * s];
  }
  if (f.has_tangent && !f.plane[TW]) g.tw.assign(n, 1.0f);
  g.material.assign(f.material, f.material + n);
}

namespace {

py::array planes_array(const std::vector<const std::vector<float>*>& planes, int h, int w) {
  py::array_t<float> a({py::ssize_t(planes.size()), py::ssize_t(h), py::ssize_t(w)});
  float* out = a.mutable_data();
  const size_t n = size_t(h) * size_t(w);
  for (const std::vector<float>* p : planes) {
    std::memcpy(out, p->data(), n * sizeof(float));
    out += n;
  }
  return a;
}

}  // namespace

py::dict gbuffer_dict(const GBuffer& g) {
  py::dict d;
  const int h = g.height, w = g.width;
  if (!g.px.empty()) d["position"] = planes_array({&g.px, &g.py, &g.pz}, h, w);
  if (!g.depth.empty()) {
    py::array_t<float> z({py::ssize_t(h), py::ssize_t(w)});
    std::memcpy(z.mutable_data(), g.depth.data(), g.depth.size() * sizeof(float));
    d["depth"] = z;
  }
  d["normal"] = planes_array({&g.nx, &g.ny, &g.nz}, h, w);
  d["uv0"] = planes_array({&g.u0, &g.v0}, h, w);
  if (g.has_uv1()) d["uv1"] = planes_array({&g.u1, &g.v1}, h, w);
  if (g.has_tangents()) d["tangent"] = planes_array({&g.tx, &g.ty, &g.tz, &g.tw}, h, w);
  py::array_t<std::int32_t> m({py::ssize_t(h), py::ssize_t(w)});
  std::memcpy(m.mutable_data(), g.material.data(), g.material.size() * sizeof(std::int32_t));
  d["material"] = m;
  return d;
}

py::array image_array(PixelFormat format, int width, int height, const py::object& out, const char* key,
                      bool writeable) {
  const char* dtype = format == PixelFormat::RGBA16F ? "float16" : format == PixelFormat::SRGBA8 ? "uint8" : "float32";
  if (out.is_none()) return py::array(py::dtype(dtype), {py::ssize_t(height), py::ssize_t(width), py::ssize_t(4)});
  py::array a = checked_array(out, key, dtype);
  if (!has_shape(a, {height, width, 4}))
    throw InputError("", key, "shape " + shape_text(a) + ", expected (" + std::to_string(height) + ", " +
                                    std::to_string(width) + ", 4)");
  if (writeable && !a.writeable()) throw InputError("", key, "read-only");
  return a;
}

ImageD image_from_array(const py::object& obj, const std::string& key) {
  if (!py::isinstance<py::array>(obj)) throw InputError("", key, "expected a numpy array (height, width, 4)");
  py::array a = py::reinterpret_borrow<py::array>(obj);
  if (a.ndim() != 3 || a.shape(2) != 4 || a.shape(0) < 1 || a.shape(1) < 1)
    throw InputError("", key, "shape " + shape_text(a) + ", expected (height, width, 4)");
  const std::string t = dtype_name(a);
  const bool u8 = t == "uint8";
  if (!u8 && t != "float16" && t != "float32" && t != "float64")
    throw InputError("", key, "dtype " + t + ", expected float16, float32, float64 or uint8");
  // Any layout: numpy converts (the figures are computed in double anyway).
  py::array_t<double, py::array::c_style | py::array::forcecast> v(a);
  ImageD img(int(a.shape(1)), int(a.shape(0)));
  std::memcpy(img.rgba.data(), v.data(), img.rgba.size() * sizeof(double));
  if (u8)
    for (double& x : img.rgba) x /= 255.0;
  return img;
}

py::object from_json(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

Scene with_overrides(const Scene& scene, const py::dict& overrides) {
  static const std::set<std::string> allowed = {"eye", "camera", "ambient", "background", "lights", "materials"};
  nlohmann::json j = nlohmann::json::parse(scene_to_json(scene));
  const py::object dumps = py::module_::import("json").attr("dumps");
  for (const auto& item : overrides) {
    const std::string key = py::str(item.first).cast<std::string>();
    if (!allowed.count(key))
      throw InputError(scene.source, key, "not a frame's change: expected eye, camera, ambient, background, lights or materials");
    try {
      j[key] = nlohmann::json::parse(dumps(item.second, py::arg("allow_nan") = false).cast<std::string>());
    } catch (const py::error_already_set& e) {
      throw InputError(scene.source, key, std::string("not a JSON value: ") + e.what());
    }
  }
  // Textures filled in code have no path, which a scene file needs; their texels are the
  // scene's own either way.
  for (nlohmann::json& t : j["textures"])
    if (t.value("path", std::string()).empty()) t["path"] = "(texels)";
  Scene s = parse_scene(j.dump(), scene.source, "", false);
  s.textures = scene.textures;
  s.gbuffer = scene.gbuffer;
  s.source = scene.source;
  validate_scene(s);
  return s;
}

}  // namespace clshade::python
