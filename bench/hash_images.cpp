// Hashes the images the renderer makes for a fixed set of frames, one line per frame:
//
//   CASE VARIANT PRECISION FORMAT LAYOUT PATH CULL PIXELS HASH
//
// HASH is the 64-bit FNV-1a of the output's bytes exactly as the renderer wrote them (float,
// half or 8-bit RGBA), PIXELS the frame's pixel count, so that a change of size shows too. Two
// commits whose lists (scripts/hash_images.sh) are equal make the same images, bit for bit, on
// this device. Lines starting with '#' say what was skipped and on which device.
//
// The cases: the golden scenes (tests/data/golden/*/scene.json), the lecture, the benchmark
// scenes, and 20 random scenes made here from fixed seeds with a generator of its own (the
// tests' random_scene draws a fresh seed each run and needs GoogleTest). The dimensions, each
// covered fully, not as a full cross product: each distinct kernel configuration is a PoCL build
// (seconds; cached on disk, but a changed kernel source misses the cache), so the run is sized by
// its builds:
//  - every variant and precision (fp64 where the device has it): float output, float planes,
//    host memory, culled; for every case;
//  - every output format in both variants (precise), on every path: host memory, a
//    DeviceGBuffer, enqueue()/collect(); and culling off (float, host); for every case;
//  - every input layout (precise, float): octahedral normals, interleaved half targets (device
//    only), position from depth with the scene's camera, NDC depth with an inverse
//    view-projection, and octahedral normals with each of the others; culled on the device path,
//    culled and unculled on the host path; built from the case's planar G-buffer. In the general
//    variant for every case, in the specialised variant for the random scenes that share the
//    common material shape (all but 17 and 18). Cases whose G-buffer is read from a file have no
//    camera: they take only the layouts that need none.
// Only the API that the renderer's refactoring keeps is used: scene loading, the ray-caster,
// Context, kernel_config(), Renderer's constructor, shade() overloads, enqueue()/collect(),
// set_culling(), set_inverse_view_projection() and DeviceGBuffer; no FrameStats field.
//
// Usage: hash_images [--source DIR] [--case SUBSTRING] [--path host|device|enqueue]
// Exits non-zero on any error.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "clshade/clshade.hpp"

namespace {

using namespace clshade;

// --- Hashing ------------------------------------------------------------------------------------

std::uint64_t fnv1a(const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

// --- The fixed random scenes --------------------------------------------------------------------

// Draws from mt19937_64's raw output, whose sequence the standard fixes, rather than from the
// <random> distributions, whose algorithms each standard library chooses: the scenes are the same
// whatever library builds this.
struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double uniform(double a, double b) { return a + (b - a) * double(g() >> 11) * 0x1.0p-53; }
  int integer(int a, int b) { return a + int(g() % std::uint64_t(b - a + 1)); }
  bool chance(double p) { return uniform(0, 1) < p; }
  Vec3 vec(double a, double b) { return {uniform(a, b), uniform(a, b), uniform(a, b)}; }
  Vec3 unit() {
    for (;;) {
      const Vec3 v = vec(-1, 1);
      const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (l > 0.1 && l <= 1) return {v[0] / l, v[1] / l, v[2] / l};
    }
  }
};

Texture random_texture(Rng& r, int k) {
  Texture t;
  t.path = "random";
  t.width = r.integer(1, 40);
  t.height = r.integer(1, 40);
  // Every filter and wrap appears among a scene's three textures.
  t.filter = k % 2 == 0 ? Filter::Nearest : Filter::Linear;
  t.wrap = k == 0 ? Wrap::Repeat : k == 1 ? Wrap::Clamp : Wrap::Mirror;
  t.flip_y = r.chance(0.5);
  t.texels.resize(std::size_t(t.width) * std::size_t(t.height) * 4);
  for (double& v : t.texels) v = r.uniform(0, 1);
  return t;
}

// What of a material the specialised kernel's configuration depends on (kernel_config.cpp): its
// specular model, integer shininess, lit flag, whether ks is zero and which textures it samples.
// Drawn from a shape's own generator, shared by seeds, so that their scenes take the same
// specialised kernels (a PoCL build each, some seconds, not one per seed and mode) while their
// colours, texels, lights and geometry differ. The first four materials take the four specular
// models.
Material material_shape(Rng& r, int k, int n_textures) {
  Material m;
  const int model = k < 4 ? k : r.integer(0, 3);
  m.specular = model == 0   ? SpecularModel::Phong
               : model == 1 ? SpecularModel::BlinnPhong
               : model == 2 ? SpecularModel::CookTorrance
                            : SpecularModel::None;
  // Integer shininess takes the specialised variant's constant loops, a fraction or one beyond
  // kMaxConstantShininess the run-time power, 0 the constant 1.
  const int kind = r.integer(0, 9);
  m.shininess = kind < 5 ? double(r.integer(1, 256)) : kind < 8 ? r.uniform(1, 200) : kind == 8 ? 0.0 : 5000.0;
  m.lit = k == 0 || !r.chance(0.15);
  m.ks = r.chance(0.1) ? Vec3{0, 0, 0} : Vec3{1, 1, 1};
  if (n_textures > 0) {
    m.texture0 = r.chance(0.7) ? r.integer(0, n_textures - 1) : -1;
    m.texture1 = r.chance(0.5) ? r.integer(0, n_textures - 1) : -1;
  }
  return m;
}

// The seed's own values of a material of that shape.
void colour_material(Rng& r, Material& m) {
  m.ka = r.vec(0, 1);
  m.kd = r.vec(0, 1);
  if (m.ks[0] != 0) m.ks = r.vec(0.05, 1);
  m.roughness = r.uniform(0.05, 1);
  m.f0 = r.vec(0.02, 0.9);
  m.mix = r.uniform(0, 1);
}

Light random_light(Rng& r, LightType type, bool constant_attenuation, double ranged) {
  Light l;
  l.type = type;
  l.intensity = r.vec(0, 1);
  if (type != LightType::Directional) {
    l.position = {r.uniform(-4, 4), r.uniform(-0.5, 4), r.uniform(-4, 4)};
    l.attenuation = {r.uniform(0.2, 1.5), 0, 0};
    if (!constant_attenuation) {
      l.attenuation[1] = r.chance(0.7) ? r.uniform(0, 0.3) : 0.0;
      l.attenuation[2] = r.chance(0.7) ? r.uniform(0, 0.1) : 0.0;
    }
    if (r.chance(ranged)) l.range = r.uniform(1.0, 10.0);
  }
  if (type != LightType::Point) l.direction = r.unit();
  if (type == LightType::Spot) {
    l.cutoff_deg = r.chance(0.2) ? 180 : r.uniform(5, 90);
    l.exponent = r.chance(0.2) ? 0 : r.uniform(0, 40);
    // Aimed at the scene's middle most of the time, so that the cone covers some pixels.
    if (r.chance(0.7)) {
      const Vec3 d{-l.position[0], -l.position[1], -l.position[2]};
      const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (n > 0) l.direction = {d[0] / n, d[1] / n, d[2] / n};
    }
  }
  return l;
}

// Seed `seed`'s scene: a ground plane, spheres and boxes seen by a camera, a few dozen lights of
// every type (a third of them ranged), several materials and three textures. Every seed takes
// one material shape (one specialised configuration for all of them) but 17, which has one
// material, and 18, constant attenuation and no spots (each its own configuration); 19 and 20
// have some 300 ranged point lights whose short reaches make culling build tile lists.
Scene random_scene(std::uint64_t seed) {
  Rng r(seed * 0x9E3779B97F4A7C15ull + 1);
  Scene s;
  s.source = "random" + std::to_string(seed);
  const bool many = seed >= 19;
  const bool one_material = seed == 17;
  const bool constant_attenuation = seed == 18;
  const bool no_spots = seed == 18;
  s.eye = {r.uniform(-2, 2), r.uniform(1, 3), r.uniform(5, 8)};
  s.ambient = r.vec(0, 0.3);
  s.background = r.vec(0, 1);
  for (int k = 0; k < 3; ++k) s.textures.push_back(random_texture(r, k));
  Rng shape(one_material ? 1000 : constant_attenuation ? 1001 : 1);
  const int n_materials = one_material ? 1 : shape.integer(4, 7);
  for (int k = 0; k < n_materials; ++k) {
    s.materials.push_back(material_shape(shape, k, 3));
    colour_material(r, s.materials.back());
  }

  const int n_lights = many ? 300 : r.integer(24, 48);
  for (int i = 0; i < n_lights; ++i) {
    LightType type = i % 3 == 0 ? LightType::Point : i % 3 == 1 ? LightType::Directional : LightType::Spot;
    if (no_spots && type == LightType::Spot) type = LightType::Point;
    if (many) type = i < 290 ? LightType::Point : i % 2 ? LightType::Spot : LightType::Directional;
    Light l = random_light(r, type, constant_attenuation, many ? 1.0 : 0.33);
    if (many && type == LightType::Point) {
      l.range = r.uniform(0.4, 2.0);  // short reaches: each tile takes a few
      l.intensity = r.vec(0, 0.3);
    }
    s.lights.push_back(l);
  }

  Geometry geo;
  // Sizes that are not multiples of the 16-pixel tiles; the many-light scenes larger, for more tiles.
  geo.width = many ? 128 + r.integer(0, 30) : 56 + r.integer(0, 24);
  geo.height = many ? 96 + r.integer(0, 20) : 38 + r.integer(0, 14);
  geo.camera.fov_deg = r.uniform(45, 70);
  geo.camera.target = {r.uniform(-0.5, 0.5), 0, r.uniform(-0.5, 0.5)};
  geo.camera.up = {0, 1, 0};
  Object ground;
  ground.type = ObjectType::Plane;
  ground.point = {0, -1, 0};
  ground.normal = {0, 1, 0};
  ground.u_axis = {1, 0, r.uniform(-0.5, 0.5)};
  ground.material = r.integer(0, n_materials - 1);
  geo.objects.push_back(ground);
  const int n_spheres = r.integer(3, 6), n_boxes = r.integer(1, 2);
  for (int i = 0; i < n_spheres; ++i) {
    Object o;
    o.type = ObjectType::Sphere;
    o.radius = r.uniform(0.3, 1.2);
    o.center = {r.uniform(-3, 3), r.uniform(-1, 1.5), r.uniform(-3, 2)};
    o.material = r.integer(0, n_materials - 1);
    geo.objects.push_back(o);
  }
  for (int i = 0; i < n_boxes; ++i) {
    Object o;
    o.type = ObjectType::Box;
    const Vec3 c{r.uniform(-3, 3), r.uniform(-1, 1), r.uniform(-3, 1)};
    for (int k = 0; k < 3; ++k) {
      const double e = r.uniform(0.2, 0.9);
      o.min[std::size_t(k)] = c[std::size_t(k)] - e;
      o.max[std::size_t(k)] = c[std::size_t(k)] + e;
    }
    o.material = r.integer(0, n_materials - 1);
    geo.objects.push_back(o);
  }
  s.geometry = geo;
  validate_scene(s);
  return s;
}

// The ray-caster gives uv1 = uv0; a second mapping makes texture1's lookups differ.
void vary_uv1(GBuffer& g) {
  g.add_uv1();
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    g.u1[i] = 1.7f * g.u0[i] + 0.31f;
    g.v1[i] = -0.6f * g.v0[i] + 0.17f;
  }
}

// --- The inputs of each layout, from the planar G-buffer ----------------------------------------

using Vec = std::array<double, 3>;
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec normalized(const Vec& a) {
  const double l = std::sqrt(dot(a, a));
  return {a[0] / l, a[1] / l, a[2] / l};
}
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

bool surface(const GBuffer& g, std::size_t i) { return !is_background(g, i); }

// SPEC s.5's depth along the camera's forward axis, from the ray-cast positions; background
// pixels get an infinite depth.
std::vector<float> camera_depth(const GBuffer& g, const Vec3& eye, const Camera& cam) {
  const Vec f = normalized({cam.target[0] - eye[0], cam.target[1] - eye[1], cam.target[2] - eye[2]});
  std::vector<float> d(g.pixels());
  for (std::size_t i = 0; i < g.pixels(); ++i)
    d[i] = surface(g, i) ? float(dot({g.px[i] - eye[0], g.py[i] - eye[1], g.pz[i] - eye[2]}, f)) : INFINITY;
  return d;
}

// 4 x 4 inverse by Gauss-Jordan with partial pivoting, in double.
std::array<double, 16> inverse4(std::array<double, 16> a) {
  std::array<double, 16> inv{};
  for (int i = 0; i < 4; ++i) inv[std::size_t(5 * i)] = 1;
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(a[std::size_t(4 * r + c)]) > std::abs(a[std::size_t(4 * p + c)])) p = r;
    for (int k = 0; k < 4; ++k) {
      std::swap(a[std::size_t(4 * c + k)], a[std::size_t(4 * p + k)]);
      std::swap(inv[std::size_t(4 * c + k)], inv[std::size_t(4 * p + k)]);
    }
    const double d = a[std::size_t(5 * c)];
    for (int k = 0; k < 4; ++k) a[std::size_t(4 * c + k)] /= d, inv[std::size_t(4 * c + k)] /= d;
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      const double f = a[std::size_t(4 * r + c)];
      for (int k = 0; k < 4; ++k) {
        a[std::size_t(4 * r + k)] -= f * a[std::size_t(4 * c + k)];
        inv[std::size_t(4 * r + k)] -= f * inv[std::size_t(4 * c + k)];
      }
    }
  }
  return inv;
}

// The game-engine form of the camera: a right-handed look-at times a perspective of the camera's
// field of view, near 0.1 and far 1000; the depth buffer's d of each ray-cast position (NaN for
// background) and the inverse of the view-projection.
struct NdcDepth {
  std::vector<float> d;
  std::array<double, 16> inverse{};
};
NdcDepth ndc_depth(const GBuffer& g, const Vec3& eye, const Camera& cam) {
  const double n = 0.1, f = 1000;
  const double t = std::tan(cam.fov_deg * 3.14159265358979323846 / 360), aspect = double(g.width) / g.height;
  const Vec F = normalized({cam.target[0] - eye[0], cam.target[1] - eye[1], cam.target[2] - eye[2]});
  const Vec R = normalized(cross(F, {cam.up[0], cam.up[1], cam.up[2]}));
  const Vec U = cross(R, F);
  const Vec E{eye[0], eye[1], eye[2]};
  const std::array<double, 16> view = {R[0], R[1], R[2], -dot(R, E), U[0], U[1], U[2], -dot(U, E),
                                       -F[0], -F[1], -F[2], dot(F, E), 0, 0, 0, 1};
  const std::array<double, 16> proj = {1 / (aspect * t), 0, 0, 0, 0, 1 / t, 0, 0,
                                       0, 0, f / (n - f), n * f / (n - f), 0, 0, -1, 0};
  std::array<double, 16> vp{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        vp[std::size_t(4 * i + j)] += proj[std::size_t(4 * i + k)] * view[std::size_t(4 * k + j)];
  NdcDepth out;
  out.inverse = inverse4(vp);
  out.d.resize(g.pixels());
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    if (!surface(g, i)) {
      out.d[i] = NAN;
      continue;
    }
    const double z = dot({g.px[i] - E[0], g.py[i] - E[1], g.pz[i] - E[2]}, F);
    out.d[i] = float((f / (n - f) * -z + n * f / (n - f)) / z);
  }
  return out;
}

// One half RGBA target from three planes and an optional fourth (zeros where null).
std::vector<std::uint16_t> half_target(const std::vector<float>& a, const std::vector<float>& b,
                                       const std::vector<float>* c, const std::vector<float>* d) {
  std::vector<std::uint16_t> t(a.size() * 4);
  for (std::size_t i = 0; i < a.size(); ++i) {
    t[4 * i] = float_to_half(a[i]);
    t[4 * i + 1] = float_to_half(b[i]);
    t[4 * i + 2] = c ? float_to_half((*c)[i]) : 0;
    t[4 * i + 3] = d ? float_to_half((*d)[i]) : 0;
  }
  return t;
}

// --- Device memory ------------------------------------------------------------------------------

Context& context() {
  static Context c;
  return c;
}

template <class T>
cl::Buffer device_copy(const std::vector<T>& v) {
  if (v.empty()) return cl::Buffer();
  cl_int err = CL_SUCCESS;
  cl::Buffer b(context().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * sizeof(T),
               const_cast<T*>(v.data()), &err);
  check(err, "clCreateBuffer(G-buffer plane)");
  return b;
}

// An output buffer filled with the poison of its format: NaN floats, 0xAB bytes. A pixel the
// kernel leaves unwritten keeps it, and the hash shows.
cl::Buffer poisoned_buffer(std::size_t bytes, PixelFormat format) {
  cl_int err = CL_SUCCESS;
  cl::Buffer b(context().context(), CL_MEM_READ_WRITE, bytes, nullptr, &err);
  check(err, "clCreateBuffer(output)");
  if (format == PixelFormat::RGBA32F) {
    const cl_float nan = NAN;
    check(context().queue().enqueueFillBuffer(b, nan, 0, bytes), "clEnqueueFillBuffer(output)");
  } else {
    const cl_uchar poison = 0xAB;
    check(context().queue().enqueueFillBuffer(b, poison, 0, bytes), "clEnqueueFillBuffer(output)");
  }
  check(context().queue().finish(), "clFinish(poison)");
  return b;
}

std::vector<unsigned char> read_back(const cl::Buffer& b, std::size_t bytes) {
  std::vector<unsigned char> v(bytes);
  check(context().queue().enqueueReadBuffer(b, CL_TRUE, 0, bytes, v.data()), "clEnqueueReadBuffer(output)");
  return v;
}

// --- Frames -------------------------------------------------------------------------------------

enum class Path { Host, Device, Enqueue };
const char* path_name(Path p) { return p == Path::Host ? "host" : p == Path::Device ? "device" : "enqueue"; }

// One layout's inputs: the host G-buffer (absent where the layout is device only) and the device one.
struct Inputs {
  std::optional<GBuffer> host;
  DeviceGBuffer device;
  bool ndc = false;
  std::array<double, 16> inverse{};
};

struct Options {
  std::string source = PROJECT_SOURCE_DIR;
  std::string only_case;
  std::string only_path;
};

void emit(const std::string& key, std::size_t pixels, const void* data, std::size_t bytes) {
  std::printf("%s %zu %016llx\n", key.c_str(), pixels, static_cast<unsigned long long>(fnv1a(data, bytes)));
  std::fflush(stdout);
}

std::string variant_name(Variant v) { return v == Variant::Specialised ? "specialised" : "general"; }

struct Frame {
  std::string case_name;
  Variant variant;
  Precision precision;
  std::string layout;
};

class Hasher {
 public:
  explicit Hasher(const Options& opt) : opt_(opt) {}

  // One frame: poisoned output, shaded on `path`, hashed.
  void shade(Renderer& renderer, const Frame& f, const Inputs& in, Path path, PixelFormat format, bool culled) {
    if (!opt_.only_path.empty() && opt_.only_path != path_name(path)) return;
    const std::string key = f.case_name + " " + variant_name(f.variant) + " " + precision_name(f.precision) + " " +
                            pixel_format_name(format) + " " + f.layout + " " + path_name(path) + " " +
                            (culled ? "cull" : "nocull");
    renderer.set_culling(culled);
    if (in.ndc) renderer.set_inverse_view_projection(in.inverse);
    const int w = in.device.width, h = in.device.height;
    const std::size_t pixels = std::size_t(w) * std::size_t(h), bytes = pixels * bytes_per_pixel(format);
    if (path == Path::Host) {
      if (!in.host) throw Error(key + ": no host G-buffer for this layout");
      if (format == PixelFormat::RGBA32F) {
        Image image(w, h);
        std::fill(image.rgba.begin(), image.rgba.end(), NAN);
        renderer.shade(*in.host, image);
        expect_size(key, image.width, image.height, image.rgba.size() * sizeof(float), w, h, bytes);
        emit(key, pixels, image.rgba.data(), bytes);
      } else if (format == PixelFormat::RGBA16F) {
        ImageHalf image(w, h);
        std::fill(image.rgba.begin(), image.rgba.end(), std::uint16_t(0xABAB));
        renderer.shade(*in.host, image);
        expect_size(key, image.width, image.height, image.rgba.size() * sizeof(std::uint16_t), w, h, bytes);
        emit(key, pixels, image.rgba.data(), bytes);
      } else {
        Image8 image(w, h);
        std::fill(image.rgba.begin(), image.rgba.end(), std::uint8_t(0xAB));
        renderer.shade(*in.host, image);
        expect_size(key, image.width, image.height, image.rgba.size(), w, h, bytes);
        emit(key, pixels, image.rgba.data(), bytes);
      }
    } else {
      const cl::Buffer out = poisoned_buffer(bytes, format);
      if (path == Path::Device) {
        renderer.shade(in.device, out, format);
      } else {
        cl::Event done = renderer.enqueue(in.device, out, {}, format);
        renderer.collect();
        check(done.wait(), "clWaitForEvents(frame)");
      }
      const std::vector<unsigned char> v = read_back(out, bytes);
      emit(key, pixels, v.data(), bytes);
    }
    ++frames_;
  }

  void skip(const std::string& what) {
    std::printf("# skipped: %s\n", what.c_str());
    std::fflush(stdout);
  }

  std::size_t frames() const { return frames_; }
  const Options& options() const { return opt_; }

 private:
  static void expect_size(const std::string& key, int iw, int ih, std::size_t ibytes, int w, int h, std::size_t bytes) {
    if (iw != w || ih != h || ibytes != bytes)
      throw Error(key + ": the image is " + std::to_string(iw) + "x" + std::to_string(ih) + ", expected " +
                  std::to_string(w) + "x" + std::to_string(h));
  }
  const Options& opt_;
  std::size_t frames_ = 0;
};

// The planar inputs: the host G-buffer as it is, and its planes on the device.
Inputs planar_inputs(const GBuffer& g) {
  Inputs in;
  in.host = g;
  DeviceGBuffer& d = in.device;
  d.width = g.width;
  d.height = g.height;
  d.px = device_copy(g.px), d.py = device_copy(g.py), d.pz = device_copy(g.pz);
  d.nx = device_copy(g.nx), d.ny = device_copy(g.ny), d.nz = device_copy(g.nz);
  d.u0 = device_copy(g.u0), d.v0 = device_copy(g.v0), d.u1 = device_copy(g.u1), d.v1 = device_copy(g.v1);
  d.material = device_copy(g.material);
  return in;
}

struct Layout {
  std::string name;
  GBufferLayout layout;
  bool host = true;  // the layout takes a host G-buffer (interleaved targets do not)
};

// The layouts hashed: each of GBufferLayout's choices, and octahedral normals with each of the others.
std::vector<Layout> layouts() {
  std::vector<Layout> list;
  auto add = [&](const std::string& name, bool oct, bool interleaved, GBufferLayout::Position pos) {
    Layout l;
    l.name = name;
    l.layout.octahedral_normals = oct;
    l.layout.interleaved_half = interleaved;
    l.layout.position = pos;
    l.host = !interleaved;
    list.push_back(l);
  };
  using P = GBufferLayout::Position;
  add("octahedral", true, false, P::Planes);
  add("interleaved-half", false, true, P::Planes);
  add("interleaved-half+octahedral", true, true, P::Planes);
  add("depth", false, false, P::Depth);
  add("depth+octahedral", true, false, P::Depth);
  add("depth-ndc", false, false, P::DepthNDC);
  add("depth-ndc+octahedral", true, false, P::DepthNDC);
  return list;
}

// The inputs of `layout` built from the planar G-buffer `g` (the camera's for the depth layouts).
Inputs layout_inputs(const GBuffer& g, const Layout& l, const Scene& scene) {
  const GBuffer oct = l.layout.octahedral_normals ? with_octahedral_normals(g) : g;
  Inputs in;
  DeviceGBuffer& d = in.device;
  d.width = g.width;
  d.height = g.height;
  d.u0 = device_copy(g.u0), d.v0 = device_copy(g.v0), d.u1 = device_copy(g.u1), d.v1 = device_copy(g.v1);
  d.material = device_copy(g.material);
  d.nx = device_copy(oct.nx), d.ny = device_copy(oct.ny), d.nz = device_copy(oct.nz);  // nz empty: null

  if (l.layout.interleaved_half) {
    d = DeviceGBuffer{};
    d.width = g.width;
    d.height = g.height;
    d.px = device_copy(half_target(g.px, g.py, &g.pz, nullptr));
    d.nx = device_copy(l.layout.octahedral_normals ? half_target(oct.nx, oct.ny, nullptr, nullptr)
                                                   : half_target(g.nx, g.ny, &g.nz, nullptr));
    const bool own_uv1 = g.has_uv1();  // empty u1 and v1: uv1 = uv0, in the target too
    d.u0 = device_copy(half_target(g.u0, g.v0, own_uv1 ? &g.u1 : &g.u0, own_uv1 ? &g.v1 : &g.v0));
    d.material = device_copy(g.material);
    return in;  // device only
  }

  GBuffer host = oct;
  if (l.layout.position == GBufferLayout::Position::Planes) {
    d.px = device_copy(g.px), d.py = device_copy(g.py), d.pz = device_copy(g.pz);
  } else {
    const Camera& cam = *scene.camera;
    std::vector<float> depth;
    if (l.layout.position == GBufferLayout::Position::Depth) {
      depth = camera_depth(g, scene.eye, cam);
    } else {
      NdcDepth ndc = ndc_depth(g, scene.eye, cam);
      depth = std::move(ndc.d);
      in.ndc = true;
      in.inverse = ndc.inverse;
    }
    host.px.clear();
    host.py.clear();
    host.pz.clear();
    host.depth = depth;
    d.px = device_copy(depth);  // the depth's plane on the device; py and pz are not read
  }
  in.host = std::move(host);
  return in;
}

struct Case {
  std::string name;
  Scene scene;
  GBuffer gbuffer;
};

Case load_case(const std::string& name, const std::string& path) {
  Case c;
  c.name = name;
  c.scene = load_scene(path);
  c.gbuffer = scene_gbuffer(c.scene);
  return c;
}

// The scene as a depth layout's renderer takes it: the ray-caster's camera as the top-level one,
// which belongs with a G-buffer rather than with geometry (validate_scene).
Scene depth_scene(const Scene& s) {
  Scene d = s;
  d.camera = s.geometry->camera;
  d.geometry.reset();
  d.gbuffer = "in-memory";
  return d;
}

// `layouts_specialised`: the layouts in the specialised variant too (the general variant always).
void hash_case(Hasher& hasher, const Case& c, bool layouts_specialised) {
  Context& ctx = context();
  const Inputs planar = planar_inputs(c.gbuffer);
  const Variant variants[] = {Variant::Specialised, Variant::General};
  const Precision precisions[] = {Precision::Precise,    Precision::Fast,        Precision::PolyPow,
                                  Precision::SchlickPow, Precision::HalfGBuffer, Precision::Fp64};
  const PixelFormat formats[] = {PixelFormat::RGBA32F, PixelFormat::RGBA16F, PixelFormat::SRGBA8};
  for (const Variant v : variants) {
    for (const Precision p : precisions) {
      Frame f{c.name, v, p, "planes"};
      std::string why;
      if (!precision_supported(ctx, p, &why)) {
        hasher.skip(c.name + " " + variant_name(v) + " " + precision_name(p) + ": " + why);
        continue;
      }
      Renderer renderer(ctx, c.scene, kernel_config(c.scene, ctx, v, p));
      if (p != Precision::Precise) {
        hasher.shade(renderer, f, planar, Path::Host, PixelFormat::RGBA32F, true);
        continue;
      }
      // Precise: every format on every path, and unculled.
      for (const Path path : {Path::Host, Path::Device, Path::Enqueue})
        for (const PixelFormat format : formats) hasher.shade(renderer, f, planar, path, format, true);
      hasher.shade(renderer, f, planar, Path::Host, PixelFormat::RGBA32F, false);
    }
    if (v == Variant::Specialised && !layouts_specialised) continue;
    for (const Layout& l : layouts()) {
      const bool needs_camera = l.layout.position != GBufferLayout::Position::Planes;
      if (needs_camera && !c.scene.geometry) {
        hasher.skip(c.name + " " + variant_name(v) + " " + l.name + ": no camera (the G-buffer is read from a file)");
        continue;
      }
      const Scene scene = needs_camera ? depth_scene(c.scene) : c.scene;
      KernelConfig config = kernel_config(scene, ctx, v, Precision::Precise);
      config.layout = l.layout;
      Renderer renderer(ctx, scene, config);
      const Inputs in = layout_inputs(c.gbuffer, l, scene);
      Frame f{c.name, v, Precision::Precise, l.name};
      if (l.host) {
        hasher.shade(renderer, f, in, Path::Host, PixelFormat::RGBA32F, true);
        hasher.shade(renderer, f, in, Path::Host, PixelFormat::RGBA32F, false);
      }
      hasher.shade(renderer, f, in, Path::Device, PixelFormat::RGBA32F, true);
    }
  }
}

int run(const Options& opt) {
  namespace fs = std::filesystem;
  const auto start = std::chrono::steady_clock::now();
  const fs::path root(opt.source);
  // The named cases, in a fixed order (the script sorts the list anyway).
  std::vector<std::pair<std::string, std::string>> named;
  std::vector<fs::path> golden;
  for (const auto& e : fs::directory_iterator(root / "tests/data/golden"))
    if (e.is_directory() && fs::exists(e.path() / "scene.json")) golden.push_back(e.path());
  std::sort(golden.begin(), golden.end());
  for (const fs::path& p : golden) named.emplace_back("golden/" + p.filename().string(), (p / "scene.json").string());
  named.emplace_back("lecture", (root / "examples/lecture/scene.json").string());
  std::vector<fs::path> benches;
  for (const auto& e : fs::directory_iterator(root / "bench/scenes"))
    if (e.path().extension() == ".json") benches.push_back(e.path());
  std::sort(benches.begin(), benches.end());
  for (const fs::path& p : benches) named.emplace_back("bench/" + p.stem().string(), p.string());
  if (golden.empty() || benches.empty()) throw Error("no golden or benchmark scenes under " + opt.source);

  Hasher hasher(opt);
  std::printf("# device: %s (%s), %d lanes\n", context().info().name.c_str(), context().info().platform.c_str(),
              kernel_config(random_scene(1), context()).lanes);
  auto timed = [&](const std::string& name, bool layouts_specialised, auto make) {
    if (!opt.only_case.empty() && name.find(opt.only_case) == std::string::npos) return;
    const auto t0 = std::chrono::steady_clock::now();
    Case c = make();
    c.name = name;
    const std::size_t before = hasher.frames();
    hash_case(hasher, c, layouts_specialised);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "hash_images: %s: %zu frames, %.1f s\n", name.c_str(), hasher.frames() - before, s);
  };
  for (const auto& [name, path] : named) timed(name, false, [&, p = path] { return load_case(name, p); });
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    char name[32];
    std::snprintf(name, sizeof name, "random%02llu", static_cast<unsigned long long>(seed));
    timed(name, seed != 17 && seed != 18, [&] {
      Case c;
      c.scene = random_scene(seed);
      c.gbuffer = raycast(c.scene);
      vary_uv1(c.gbuffer);
      return c;
    });
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "hash_images: %zu frames in %.1f s\n", hasher.frames(), total);
  if (hasher.frames() == 0) throw Error("no frame was hashed (check --case and --path)");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--source" || a == "--case" || a == "--path") && i + 1 < argc) {
      const std::string v = argv[++i];
      (a == "--source" ? opt.source : a == "--case" ? opt.only_case : opt.only_path) = v;
    } else {
      std::fprintf(stderr, "usage: %s [--source DIR] [--case SUBSTRING] [--path host|device|enqueue]\n", argv[0]);
      return 2;
    }
  }
  if (!opt.only_path.empty() && opt.only_path != "host" && opt.only_path != "device" && opt.only_path != "enqueue") {
    std::fprintf(stderr, "hash_images: --path must be host, device or enqueue\n");
    return 2;
  }
  try {
    return run(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hash_images: %s\n", e.what());
    return 1;
  }
}
