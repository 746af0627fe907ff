#pragma once
// Shared by the kernel tests: fresh random inputs (seed printed, CLSHADE_TEST_SEED repeats a
// run), random scenes and G-buffers that use every SPEC feature, and the kernel-against-
// reference check with the stated bound (the library's judge, clshade/judge.hpp) as gtest
// failures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "clshade/clshade.hpp"

namespace clshade::test {

// One seed per test binary run, fresh unless CLSHADE_TEST_SEED is set; printed so a failure can
// be repeated.
inline uint64_t seed() {
  static const uint64_t s = [] {
    uint64_t v;
    if (const char* env = std::getenv("CLSHADE_TEST_SEED")) {
      v = std::strtoull(env, nullptr, 10);
    } else {
      std::random_device rd;
      v = (uint64_t(rd()) << 32) ^ rd();
    }
    std::cout << "[ seed     ] CLSHADE_TEST_SEED=" << v << "\n";
    return v;
  }();
  return s;
}

// A generator for one test: the run's seed mixed with the test's own name.
inline std::mt19937_64 rng_for(const std::string& name) {
  std::seed_seq seq{seed(), uint64_t(std::hash<std::string>{}(name))};
  return std::mt19937_64(seq);
}

inline Context& context() {
  static Context c;
  return c;
}

// A device image of `pixels` RGBA floats filled with NaN, so that a pixel the kernel misses
// shows; and its contents read back.
inline cl::Buffer poisoned_output(size_t pixels) {
  cl_int err = CL_SUCCESS;
  cl::Buffer out(context().context(), CL_MEM_READ_WRITE, pixels * 16, nullptr, &err);
  EXPECT_EQ(err, CL_SUCCESS);
  const cl_float nan = NAN;
  EXPECT_EQ(context().queue().enqueueFillBuffer(out, nan, 0, pixels * 16), CL_SUCCESS);
  return out;
}
inline std::vector<float> read_back(const cl::Buffer& out, size_t pixels) {
  std::vector<float> v(pixels * 4);
  EXPECT_EQ(context().queue().enqueueReadBuffer(out, CL_TRUE, 0, v.size() * 4, v.data()), CL_SUCCESS);
  return v;
}

// A host G-buffer copied into device buffers, as a caller that rasterises on the device holds it.
inline DeviceGBuffer upload_gbuffer(const GBuffer& g) {
  const cl::Context& ctx = context().context();
  auto buffer = [&](const auto& v) {
    cl_int err = CL_SUCCESS;
    cl::Buffer b(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * sizeof(v[0]),
                 const_cast<void*>(static_cast<const void*>(v.data())), &err);
    EXPECT_EQ(err, CL_SUCCESS);
    return b;
  };
  DeviceGBuffer d;
  d.width = g.width;
  d.height = g.height;
  d.px = buffer(g.px), d.py = buffer(g.py), d.pz = buffer(g.pz);
  d.nx = buffer(g.nx), d.ny = buffer(g.ny), d.nz = buffer(g.nz);
  d.u0 = buffer(g.u0), d.v0 = buffer(g.v0);
  if (g.has_uv1()) d.u1 = buffer(g.u1), d.v1 = buffer(g.v1);  // else null: uv1 = uv0, as empty planes mean
  if (g.has_tangents()) d.tx = buffer(g.tx), d.ty = buffer(g.ty), d.tz = buffer(g.tz), d.tw = buffer(g.tw);
  d.material = buffer(g.material);
  return d;
}

struct Random {
  std::mt19937_64 g;
  explicit Random(const std::string& name) : g(rng_for(name)) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(g); }
  bool chance(double p) { return uniform(0, 1) < p; }
  Vec3 vec(double a, double b) { return {uniform(a, b), uniform(a, b), uniform(a, b)}; }
  Vec3 unit() {
    for (;;) {
      Vec3 v = vec(-1, 1);
      const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (l > 0.1 && l <= 1) return {v[0] / l, v[1] / l, v[2] / l};
    }
  }
};

// A texture made in code: random linear texels, W x H.
inline Texture random_texture(Random& r, int w, int h) {
  Texture t;
  t.path = "random";
  t.width = w;
  t.height = h;
  t.filter = r.chance(0.5) ? Filter::Nearest : Filter::Linear;
  const int wrap = r.integer(0, 2);
  t.wrap = wrap == 0 ? Wrap::Repeat : wrap == 1 ? Wrap::Clamp : Wrap::Mirror;
  t.flip_y = r.chance(0.5);
  t.texels.resize(size_t(w) * size_t(h) * 4);
  for (auto& v : t.texels) v = r.uniform(0, 1);
  return t;
}

inline Light random_light(Random& r) {
  Light l;
  const int type = r.integer(0, 2);
  l.type = type == 0 ? LightType::Point : type == 1 ? LightType::Directional : LightType::Spot;
  l.intensity = r.vec(0, 1);
  if (l.type != LightType::Directional) {
    l.position = r.vec(-4, 4);
    l.attenuation = {r.uniform(0, 1.5), r.chance(0.7) ? r.uniform(0, 0.3) : 0.0,
                     r.chance(0.7) ? r.uniform(0, 0.1) : 0.0};
  }
  if (l.type != LightType::Point) l.direction = r.unit();
  // A third of point and spot lights reach only so far (SPEC s.1's window): ranges from inside
  // the scene's extent to beyond it.
  if (l.type != LightType::Directional && r.chance(0.33)) l.range = r.uniform(1.0, 10.0);
  if (l.type == LightType::Spot) {
    l.cutoff_deg = r.chance(0.2) ? 180 : r.uniform(5, 90);
    l.exponent = r.chance(0.2) ? 0 : r.uniform(0, 40);
    // Aim the spot at the scene's middle so that its cone covers some pixels.
    if (r.chance(0.7)) {
      Vec3 d{-l.position[0], -l.position[1], -l.position[2]};
      const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (n > 0) l.direction = {d[0] / n, d[1] / n, d[2] / n};
    }
  }
  return l;
}

inline Material random_material(Random& r, int n_textures) {
  Material m;
  m.ka = r.vec(0, 1);
  m.kd = r.vec(0, 1);
  m.ks = r.vec(0, 1);
  m.shininess = r.chance(0.1) ? 0 : r.uniform(1, 200);
  const int model = r.integer(0, 3);
  m.specular = model == 0   ? SpecularModel::Phong
               : model == 1 ? SpecularModel::BlinnPhong
               : model == 2 ? SpecularModel::CookTorrance
                            : SpecularModel::None;
  m.roughness = r.uniform(0.05, 1);
  m.f0 = r.vec(0.02, 0.9);
  m.lit = !r.chance(0.1);
  if (n_textures > 0) {
    m.texture0 = r.chance(0.7) ? r.integer(0, n_textures - 1) : -1;
    m.texture1 = r.chance(0.5) ? r.integer(0, n_textures - 1) : -1;
  }
  m.mix = r.uniform(0, 1);
  return m;
}

inline Scene random_scene(Random& r, int n_lights, int n_materials = 4, int n_textures = 3) {
  Scene s;
  s.eye = r.vec(-3, 3);
  s.eye[2] += 6;
  s.ambient = r.vec(0, 0.3);
  s.background = r.vec(0, 1);
  for (int i = 0; i < n_textures; ++i) s.textures.push_back(random_texture(r, r.integer(1, 40), r.integer(1, 40)));
  for (int i = 0; i < n_materials; ++i) s.materials.push_back(random_material(r, n_textures));
  for (int i = 0; i < n_lights; ++i) s.lights.push_back(random_light(r));
  return s;
}

// Random surface points near the origin with random (unnormalised) normals facing the eye half
// the time, uvs in [-3, 3], random materials, and ~5% background pixels of every kind.
inline GBuffer random_gbuffer(Random& r, int w, int h, int n_materials) {
  GBuffer g(w, h);
  g.add_uv1();
  const float inf = INFINITY, nan = NAN;
  for (size_t i = 0; i < g.pixels(); ++i) {
    g.px[i] = float(r.uniform(-2, 2));
    g.py[i] = float(r.uniform(-2, 2));
    g.pz[i] = float(r.uniform(-1, 1));
    const Vec3 n = r.unit();
    const double len = r.chance(0.2) ? r.uniform(0.01, 100) : 1.0;
    g.nx[i] = float(n[0] * len);
    g.ny[i] = float(n[1] * len);
    g.nz[i] = float(std::abs(n[2]) * len * (r.chance(0.8) ? 1 : -1));
    g.u0[i] = float(r.uniform(-3, 3));
    g.v0[i] = float(r.uniform(-3, 3));
    g.u1[i] = float(r.uniform(-3, 3));
    g.v1[i] = float(r.uniform(-3, 3));
    g.material[i] = r.integer(0, n_materials - 1);
    if (r.chance(0.05)) {
      switch (r.integer(0, 3)) {
        case 0: g.nx[i] = g.ny[i] = g.nz[i] = 0; break;
        case 1: g.px[i] = nan; break;
        case 2: g.ny[i] = inf; break;
        default: g.pz[i] = -inf; g.material[i] = 12345; break;  // a background pixel's index is not read
      }
    }
  }
  return g;
}

// The stated bound (kStatedRelative, kStatedAbsolute) and its judge, judge_image(), are the
// library's (clshade/judge.hpp argues the figures): the tests, the stability catalogue and
// `clshade selftest` judge alike. Here its verdict becomes gtest failures.

// The bound of a check that does not ask the reference for sizes: relative |ref| + absolute
// times the image's largest value (at least 1) + extra.
inline Bound bound_of(double relative = kStatedRelative, double absolute = kStatedAbsolute, double extra = 0) {
  Bound b;
  b.relative = relative;
  b.absolute = absolute;
  b.extra = extra;
  return b;
}

// Skipping every pixel the reference marks as near a discontinuity (no jumps known).
inline JudgeInputs skipping(const std::vector<uint8_t>& near) {
  JudgeInputs in;
  in.near = &near;
  return in;
}

// The judgement as failures: the bound, finiteness and alpha each on its own, the worst pixel
// described.
inline void expect_pass(const Judgement& a, const ImageD& ref, const Image& k, const std::string& what) {
  EXPECT_LE(a.worst_ratio, 1.0) << what << ": " << a.describe(ref, k);
  EXPECT_EQ(a.nonfinite, 0u) << what << ": non-finite pixels";
  EXPECT_EQ(a.alpha_wrong, 0u) << what << ": pixels with a wrong alpha (written wrongly or not at all)";
}

// The kernel's image `k` against the reference of `scene` on `g`, with the stated bound and the
// share of skipped pixels held (below); `g` is the planar G-buffer the kernel's input means (the
// same one, or the one a layout encodes).
inline Judgement expect_within_bound(const Scene& scene, const GBuffer& g, const Image& k, const std::string& what) {
  std::vector<uint8_t> near;
  std::vector<double> sizes, jumps;
  ReferenceOptions opt;
  opt.near_discontinuity = &near;
  opt.term_size = &sizes;
  opt.jump = &jumps;
  const ImageD ref = reference_shade(scene, g, opt);
  JudgeInputs in;
  in.near = &near;
  in.jumps = &jumps;
  in.sizes = &sizes;
  const Judgement a = judge_image(ref, k, Bound{}, in);
  expect_pass(a, ref, k, what);
  // The skipped share must stay small for the check to mean something. Only pixels whose jump
  // could pass their bound are skipped (judge_image()). Each light puts a pixel that near one of
  // its discontinuities with a probability of about 1e-4 in these random scenes (measured: 24 of
  // 253 pixels at 1000 lights, 19 of 1769 at 64, 8 of 307039 at 7; printed below), except a
  // spot's cone edge: a narrow cone's band of `margin` in cos is a larger share of the pixels it
  // lights (measured up to 4.3e-3: a 12.5 degree cone, 6 of 1403 pixels, CLSHADE_TEST_SEED=
  // 17737411668120475709, Precision.RsqrtMethodsKeepTheBound). Allowed are about twice those:
  // 2e-4 per light, 1e-2 per lecture spot with a cone, 0.2% and 3 pixels. A margin ten times too
  // wide still fails (that seed's 17 skipped pixels become 143, against 123 allowed).
  double per_pixel = 0.002;
  for (const Light& l : scene.lights)
    per_pixel += l.type == LightType::Spot && l.falloff == Falloff::Lecture && l.cutoff_deg != 180 ? 1e-2 : 2e-4;
  const double allowed = per_pixel * double(g.pixels()) + 3;
  EXPECT_LE(double(a.skipped), allowed) << what << ": too many pixels near discontinuities";
  std::printf("[ agree    ] %s: max abs %.3g, max rel %.3g, worst error / bound %.3g, %zu of %zu pixels skipped\n",
              what.c_str(), a.max_abs, a.max_rel, a.worst_ratio, a.skipped, g.pixels());
  return a;
}

// Shades `scene` with an existing renderer into `k` (NaN-poisoned first) and the reference, and
// checks the bound. The renderer must hold `scene` (constructor or update()); a caller that
// shades many frames passes the same image each time, as a frame loop would.
inline Judgement expect_agreement(Renderer& renderer, const Scene& scene, const GBuffer& g, Image& k,
                                  const std::string& what) {
  k.width = g.width;
  k.height = g.height;
  k.rgba.resize(g.pixels() * 4);
  std::fill(k.rgba.begin(), k.rgba.end(), NAN);  // poison: every pixel must be written
  renderer.shade(g, k);
  const Judgement a = expect_within_bound(scene, g, k, what);
  size_t bg = 0;
  for (size_t i = 0; i < g.pixels(); ++i) bg += is_background(g, i);
  EXPECT_EQ(renderer.stats().frame.background_pixels, bg) << what;
  return a;
}

// The same with a renderer made for the scene (with `config` if given).
inline Judgement expect_agreement(const Scene& scene, const GBuffer& g, const std::string& what,
                                  const KernelConfig* config = nullptr) {
  Renderer renderer = config ? Renderer(context(), scene, *config) : Renderer(context(), scene);
  Image k;
  return expect_agreement(renderer, scene, g, k, what);
}

}  // namespace clshade::test
