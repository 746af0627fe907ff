// The precision modes (kernel_config.hpp, Precision) against the double reference, each with its
// own stated bound, on random scenes (fresh seed each run, printed); and the fast mode's
// keeping of SPEC's background and non-finite rules, on the bits.
//
// A mode's bound, per channel:
//   |kernel - reference| <= relative |reference| + absolute scale + per_light * L
// with scale the image's largest reference value (at least 1), as for the precise kernels
// (common.hpp), and L = sum over lights of max_c Ip_c times the scene's largest ks: the most
// the specular terms of all lights can add to a pixel (every other factor of a term is at most
// 1; attenuation and window <= 1, cone <= 1). The power approximations' error is a share of a
// term's peak, so it is bounded by a share of L:
//  - precise: 2e-5 and 1e-6 (kStatedRelative, kStatedAbsolute: clshade/judge.hpp's argument),
//    per_light 0.
//  - poly-pow: log2 with relative error 1.3e-5 and exp2 with 2.6e-6 (numerics.cl) give x^s
//    within y (1.3e-5 |ln y| + 2.6e-6) of y = x^s, at most 7.4e-6 over y in [0, 1] (y |ln y| <=
//    1/e): per_light 1e-5.
//  - schlick-pow: |x / (s - s x + x) - x^s| is at most 0.2036 over x in [0, 1] and any s >= 0
//    (0 at s = 1, 0.135 at s = 0.5, 0.188 at 16, 0.2036 as s grows; measured on a grid of 2e5
//    points): per_light 0.21. A bound this loose says what the mode is: a look, not a value.
//  - fast: approximate reciprocals and square roots and reassociation, which may undo the
//    compensated hi + lo positions and Fast2Sum. PoCL's x86 code refines vrcp14ps/vrsqrt14ps by
//    a Newton step, so the measured error is about twice the precise mode's (max rel 4e-6 over
//    random seeds, printed below): relative 2e-4 and absolute 1e-5 scale leave a factor of 25
//    for devices whose native functions are rougher (a GPU's are 2^-22 or so; clshade selftest
//    is the check there).
//  - fp64: relative 1e-5, absolute 6e-8, per_light 0. The kernel is the reference's model in
//    double on the inputs as the host's float arrays carry them: on a scene made of exactly those
//    values the reference, rounded to float, is the kernel's image bit for bit on every channel
//    measured (Fp64IsTheReferenceOnTheFloatInputs). What is left against the scene's own
//    reference is what rounding the inputs to float does (u = 2^-24 each, relative), plus the
//    final rounding (u), each measured alone in Fp64WhatEachFloatInputCosts:
//     * the terms' factors (Ia ka T, f_att Ip kd T, f_att Ip ks S; texels, f0, attenuation
//       coefficients): at most 4 roundings a term, every term non-negative, so 4u + u = 3e-7
//       relative of the pixel (measured 1.6e-7);
//     * the exponents s and e: x^s moves by u |ln x^s| x^s, at most u/e of the term without its
//       power (measured 1.1e-7 relative);
//     * mix: T moves by u w |B - A|, u of the texels' scale (relative u w / (1 - w): 4e-7
//       measured); the window from float 1 / r: by up to 8 u t of the unwindowed term, small
//       but relatively large at the window's edge (2e-7 measured); these and a grazing cosine
//       (below) are the absolute 6e-8 = u of the image's largest value;
//     * the directions of directional lights and spot axes, each within u of the unit vector (the
//       lights' and eye's positions come as hi + lo, within 2^-48: nothing measurable, nor the
//       cone's t_cut, which moves only its edge, where the reference flags pixels): a cosine
//       moves by up to 2u absolute, and a Blinn-Phong or Cook-Torrance highlight of sharpness q
//       (s, or 2 / m^2 for Beckmann) by about q theta u / |L + V| of itself (theta the angle
//       from n to H), relative and without a bound of its own (Phong's is at most 0.61 sqrt(s) u
//       of ks Ip). It is why a is 1e-5: the reference flags a pixel where its estimate of this
//       (with float's 6e-8 for the direction's error, u here too) passes 1e-5 of the pixel's
//       largest channel (reference.cpp, discontinuity_jump), so up to about that stays
//       unflagged.
//    Measured over 1000 random scenes of this file's kind (25 seeds of 40): worst error / bound
//    0.36, a Cook-Torrance highlight of 96 at a grazing view 3.6e-6 off from a directional
//    light's float direction; everything but the directions within 0.12 of the bound; the
//    median of the 25 runs' worst 0.10, max relative error 1e-7 to 6e-6 per run. The bound is
//    half the precise mode's relative one because that part is the inputs', not float32
//    arithmetic's: the float kernels carry it too.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <numbers>

#include "common.hpp"

namespace clshade::test {
namespace {

// The bounds argued above, as the library states them (precision_bound, clshade/stability.hpp:
// one definition, also used by `clshade selftest`).
struct ModeBound {
  Precision precision;
  double relative, absolute, per_light;
};
ModeBound mode_bound(Precision p) {
  const PrecisionBound b = precision_bound(p);
  return {p, b.relative, b.absolute, b.per_light};
}
const ModeBound kModes[] = {mode_bound(Precision::Precise), mode_bound(Precision::Fast),
                            mode_bound(Precision::PolyPow), mode_bound(Precision::SchlickPow),
                            // Against the reference on the same half-rounded inputs
                            // (rounded_to_half): the precise bound.
                            mode_bound(Precision::HalfGBuffer), mode_bound(Precision::Fp64)};

TEST(Precision, NamesRoundTrip) {
  for (const ModeBound& m : kModes) {
    Precision p = Precision::Precise;
    ASSERT_TRUE(parse_precision(precision_name(m.precision), &p)) << precision_name(m.precision);
    EXPECT_EQ(p, m.precision);
  }
  Precision p = Precision::Fast;
  EXPECT_FALSE(parse_precision("exact", &p));
  EXPECT_EQ(p, Precision::Fast);  // unchanged
}

// Each mode within its bound on random scenes (every light type, specular model, texture
// filter and wrap), in the general variant (one build per mode, whatever the scene) and once in
// the specialised one (a build per mode and scene); the power approximations must also be used
// (their images differ from the precise one), or the test would not test them.
// Whether a Phong or Blinn-Phong highlight shows in the reference image: some pixel changes by
// more than 1e-5 of its value (a hundred times float's resolution) when those materials lose
// their ks. A random scene may light no highlight at all (seen: round 2 of
// CLSHADE_TEST_SEED=4939972437246844289, whose one spot light reaches no pixel), and then no
// power approximation can change the image.
bool highlight_seen(const Scene& s, const GBuffer& g, const ImageD& ref) {
  Scene dull = s;
  for (Material& mat : dull.materials)
    if (mat.specular == SpecularModel::Phong || mat.specular == SpecularModel::BlinnPhong) mat.ks = {0, 0, 0};
  const ImageD without = reference_shade(dull, g);
  for (std::size_t i = 0; i < ref.rgba.size(); ++i)
    if (std::fabs(ref.rgba[i] - without.rgba[i]) > 1e-5 * std::fabs(ref.rgba[i])) return true;
  return false;
}

TEST(Precision, EachModeWithinItsBound) {
  Random r("Precision");
  for (int round = 0; round < 5; ++round) {
    const int materials = r.integer(1, 4);
    const Scene s = random_scene(r, r.integer(1, 30), materials, r.integer(0, 2));
    const GBuffer g = random_gbuffer(r, 61, 37, materials);
    const Variant variant = round == 0 ? Variant::Specialised : Variant::General;
    std::vector<uint8_t> near;
    ReferenceOptions opt;
    opt.near_discontinuity = &near;
    const ImageD ref = reference_shade(s, g, opt);
    std::vector<uint8_t> near_half;
    opt.near_discontinuity = &near_half;
    const GBuffer g_half = rounded_to_half(g);
    const ImageD ref_half = reference_shade(s, g_half, opt);
    Image precise;
    for (const ModeBound& m : kModes) {
      if (std::string why; !precision_supported(context(), m.precision, &why)) {
        std::printf("[ mode     ] %s: skipped: %s\n", precision_name(m.precision), why.c_str());
        continue;
      }
      const bool half = m.precision == Precision::HalfGBuffer;
      const KernelConfig config = kernel_config(s, context(), variant, m.precision);
      Renderer renderer(context(), s, config);
      Image k(g.width, g.height);
      std::fill(k.rgba.begin(), k.rgba.end(), std::nanf(""));
      renderer.shade(g, k);
      const double extra = m.per_light * specular_sum(s);
      const Judgement a = judge_image(half ? ref_half : ref, k, bound_of(m.relative, m.absolute, extra),
                                      skipping(half ? near_half : near));
      const std::string what = std::string(precision_name(m.precision)) + ", round " + std::to_string(round);
      expect_pass(a, half ? ref_half : ref, k, what);
      std::printf("[ mode     ] %s: max abs %.3g, max rel %.3g, worst error / bound %.3g\n", what.c_str(), a.max_abs,
                  a.max_rel, a.worst_ratio);
      EXPECT_NE(renderer.stats().kernel.build_options.find(m.precision == Precision::Fast   ? "-cl-fast-relaxed-math"
                                                    : half                            ? "-DHALF_GBUFFER=1"
                                                    : m.precision == Precision::Fp64 ? "-DFP64=1"
                                                                                      : "-DFAST_MATH=0"),
                std::string::npos);
      if (half) {  // what the mode costs: against the reference on the float inputs
        const Judgement f = judge_image(ref, k, bound_of(m.relative, m.absolute, extra), skipping(near));
        std::printf("[ mode     ] %s against the float inputs' reference: max abs %.3g, max rel %.3g\n", what.c_str(),
                    f.max_abs, f.max_rel);
      }
      if (m.precision == Precision::Precise) precise = k;
      // Schlick's power differs from x^s only in a lit Phong or Blinn-Phong highlight with s not
      // 0 or 1 (x^1 = x / (1 - x + x)); a scene without one gives the same image (seen: round 1
      // of CLSHADE_TEST_SEED=1, whose only specular materials were unlit or Cook-Torrance).
      const bool has_power = std::any_of(s.materials.begin(), s.materials.end(), [](const Material& mat) {
        return mat.lit && kernel_model_id(mat) != 0 && mat.specular != SpecularModel::CookTorrance &&
               mat.shininess != 0 && mat.shininess != 1;
      });
      if (m.precision == Precision::SchlickPow && specular_sum(s) > 0 && has_power && highlight_seen(s, g, ref)) {
        EXPECT_NE(std::memcmp(k.rgba.data(), precise.rgba.data(), k.rgba.size() * sizeof(float)), 0) << what;
      }
    }
  }
}

// The scene as the fp64 kernel sees it: every parameter replaced by the value the host's float
// arrays give it (host/core/renderer.cpp's upload_lights, upload_materials, upload_textures and
// set_frame_constants; kernels/shade_fp64.cl's reading of them). The reference on this scene and
// the fp64 kernel then evaluate the same model on the same numbers, both in double. `what`
// picks the kinds of parameter rounded (all by default): 1 colours (ambient, background, ka, kd,
// ks, intensities, f0, texels), 2 attenuation coefficients, 4 directions (directional lights,
// spot axes), 8 ranges (as 1 / float(1 / r)), 16 spot cutoffs (as t_cut = 1 - cos), 32
// exponents (shininess, spot exponent), 64 mix, 128 roughness (as 1 / float(1 / m^2)), 256
// light and eye positions (hi + lo).
//
// Every rounding goes through as_float(), not inlined: GCC 12.2 at -O2 and -O3 vectorises
// `for (k < 3) v[k] = double(float(v[k]))` over pairs and drops the rounding of the first two
// (seen here: x and y of a light's direction kept their double values; renderer.cpp's split()
// met the same, docs/DECISIONS.md).
[[gnu::noinline]] double as_float(double x) { return double(float(x)); }
double to_float_clamped(double x) { return as_float(std::clamp(x, -double(FLT_MAX), double(FLT_MAX))); }
double as_kernel_exponent(double s) {  // renderer.cpp's exponent_to_float
  return s > 0 && s < 2 * double(FLT_MIN) ? 2 * double(FLT_MIN) : to_float_clamped(s);
}
double as_hi_lo(double x) {  // renderer.cpp's split(): the kernel takes (double)hi + (double)lo
  const double hi = as_float(x);
  const double lo = as_float(x - hi);
  return hi + lo;
}
Vec3 unit3(const Vec3& v) {  // renderer.cpp's unit()
  const double m = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  const Vec3 s{v[0] / m, v[1] / m, v[2] / m};
  const double l = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  return {s[0] / l, s[1] / l, s[2] / l};
}
Scene as_fp64_kernel_sees(const Scene& scene, unsigned what = ~0u) {
  Scene s = scene;
  auto rgb = [&](Vec3& v) {
    if (what & 1) for (double& x : v) x = to_float_clamped(x);
  };
  if (what & 256) for (double& x : s.eye) x = as_hi_lo(x);
  rgb(s.ambient);
  rgb(s.background);
  for (Light& l : s.lights) {
    rgb(l.intensity);
    if (l.type == LightType::Directional) {
      // The record's L = -D / |D| in float; the reference normalises -direction, the kernel L.
      const Vec3 L = unit3(l.direction);
      if (what & 4) for (size_t k = 0; k < 3; ++k) l.direction[k] = -as_float(-L[k]);
      continue;
    }
    if (what & 256) for (double& x : l.position) x = as_hi_lo(x);
    if (what & 2) for (double& x : l.attenuation) x = to_float_clamped(x);
    // The window from the record's float 1 / r (0: no range).
    const double inv_r = std::isfinite(l.range) ? to_float_clamped(1.0 / l.range) : 0.0;
    if (what & 8) l.range = inv_r == 0.0 ? INFINITY : 1.0 / inv_r;
    if (l.type == LightType::Point || l.cutoff_deg == 180) continue;
    const Vec3 D = unit3(l.direction);
    if (what & 4) for (size_t k = 0; k < 3; ++k) l.direction[k] = as_float(D[k]);
    // The record's t_cut = 1 - cos(cutoff) in float: the cutoff whose cosine is 1 - t_cut
    // (90 and 0 stay exact, as the reference special-cases them).
    const double half = l.cutoff_deg * std::numbers::pi / 360.0;
    const double t_cut = as_float(2.0 * std::sin(half) * std::sin(half));
    if (what & 16) l.cutoff_deg = t_cut == 1.0 ? 90.0 : t_cut == 0.0 ? 0.0 : std::acos(1.0 - t_cut) * 180.0 / std::numbers::pi;
    if (what & 32) l.exponent = as_kernel_exponent(l.exponent);
  }
  for (Material& m : s.materials) {
    rgb(m.ka);
    rgb(m.kd);
    rgb(m.ks);
    if (what & 32) m.shininess = as_kernel_exponent(m.shininess);
    if (what & 64) m.mix = as_float(m.mix);
    // The kernel's m^2 is 1 / the record's float 1 / m^2.
    if (what & 128) m.roughness = std::sqrt(1.0 / to_float_clamped(1.0 / (m.roughness * m.roughness)));
    if (what & 1) for (double& x : m.f0) x = as_float(x);
  }
  for (Texture& t : s.textures)
    if (what & 1)
      for (double& x : t.texels) x = as_float(x);
  return s;
}

// The fp64 kernel computes the reference's model: on the scene as it sees it (above), the two
// differ only by the kernel's final rounding to float (2^-24 relative, or half the least
// denormal) and by double's own rounding, a few 2^-53 per operation amplified by the model's
// condition numbers (x^s with s up to 200 here: 1e-13 at most); 1e-12 relative is ample for
// that and far below what a mistake in the model gives. No pixel is skipped: the inputs are the
// same numbers, so both sides take the same side of every discontinuity. In every variant and
// several scenes a round; the light count up to 300 (the sum's order differs: the kernel takes
// the lights sorted by type).
TEST(Precision, Fp64IsTheReferenceOnTheFloatInputs) {
  if (std::string why; !precision_supported(context(), Precision::Fp64, &why)) GTEST_SKIP() << why;
  Random r("PrecisionFp64");
  double worst = 0, max_rel = 0;
  size_t same = 0, channels = 0;
  for (int round = 0; round < 6; ++round) {
    const int materials = r.integer(1, 4);
    const Scene s = random_scene(r, round == 5 ? 300 : r.integer(1, 40), materials, r.integer(0, 3));
    const GBuffer g = random_gbuffer(r, 53, 29, materials);
    const Scene seen = as_fp64_kernel_sees(s);
    const ImageD ref = reference_shade(seen, g);
    Renderer renderer(context(), s,
                      kernel_config(s, context(), round % 2 ? Variant::General : Variant::Specialised, Precision::Fp64));
    Image k(g.width, g.height);
    std::fill(k.rgba.begin(), k.rgba.end(), std::nanf(""));
    renderer.shade(g, k);
    const Judgement a = judge_image(ref, k, bound_of(std::ldexp(1.0, -24) + 1e-12, 1e-300, std::ldexp(1.0, -150)));
    const std::string what = "round " + std::to_string(round) + ", " + std::to_string(s.lights.size()) + " lights";
    expect_pass(a, ref, k, what);
    size_t bg = 0;
    for (size_t i = 0; i < g.pixels(); ++i) bg += is_background(g, i);
    EXPECT_EQ(renderer.stats().frame.background_pixels, bg) << what;
    EXPECT_FALSE(renderer.stats().frame.cull.culled) << what;
    worst = std::max(worst, a.worst_ratio);
    max_rel = std::max(max_rel, a.max_rel);
    // Most channels are the reference's double rounded to float, bit for bit: the double parts
    // differ by a few 2^-53 (pow, exp), which changes the float only where the double lies that
    // close to a rounding boundary. A kernel off by more than that anywhere in the model (1e-12
    // of a term) would miss this figure wherever the term counts.
    for (size_t i = 0; i < g.pixels(); ++i)
      for (size_t c = 0; c < 3; ++c) {
        ++channels;
        same += k.rgba[4 * i + c] == float(ref.rgba[4 * i + c]);
      }
    if (round == 0) {
      // The other launch paths give the same bits: the caller's device buffers, and a frame in
      // slices of 16 rows (a context whose launches take at most 16 rows of pixels).
      const DeviceGBuffer d = upload_gbuffer(g);
      const cl::Buffer out = poisoned_output(g.pixels());
      renderer.shade(d, out);
      EXPECT_EQ(read_back(out, g.pixels()), k.rgba) << what << ", device buffers";
      ContextOptions o;
      o.max_launch_pixels = size_t(g.width) * 16;
      Context sliced("", o);
      Renderer r16(sliced, s, kernel_config(s, sliced, Variant::General, Precision::Fp64));
      Image k16(g.width, g.height);
      r16.shade(g, k16);
      EXPECT_GT(r16.stats().frame.slices, 1u) << what;
      EXPECT_EQ(k16.rgba, k.rgba) << what << ", in slices";
    }
    // A surface pixel with a material index out of range is counted on the device, and the
    // host raises it (as with the float kernels).
    GBuffer bad = g;
    for (size_t i = 0; i < bad.pixels(); ++i)
      if (!is_background(bad, i)) {
        bad.material[i] = materials;
        break;
      }
    EXPECT_THROW(renderer.shade(bad, k), InputError) << what;
  }
  EXPECT_GE(double(same), 0.999 * double(channels));
  std::printf("[ fp64     ] against the reference on the kernel's float inputs: max rel %.3g, worst error / bound %.3g, "
              "%zu of %zu channels its float rounding\n",
              max_rel, worst, same, channels);
}

// What each of the kernel's float inputs costs against the scene's own reference (no kernel
// here: the reference on the scene with one kind of parameter rounded as the host rounds it, the
// image rounded to float as the kernel stores it), printed beside the bound they add up to;
// host/core/test_precision.cpp's argument of precision_bound(Precision::Fp64) rests on these. Each
// part alone, and all of them together, within that bound.
TEST(Precision, Fp64WhatEachFloatInputCosts) {
  const char* names[] = {"colours", "attenuation", "directions", "range", "cutoff", "exponents", "mix", "roughness",
                         "positions", "all"};
  const PrecisionBound b = precision_bound(Precision::Fp64);
  double max_rel[10] = {}, worst[10] = {};
  Random r("PrecisionFp64Inputs");
  for (int round = 0; round < 20; ++round) {
    const int materials = r.integer(1, 4);
    const Scene s = random_scene(r, r.integer(1, 30), materials, r.integer(0, 2));
    const GBuffer g = random_gbuffer(r, 61, 37, materials);
    std::vector<uint8_t> near;
    ReferenceOptions opt;
    opt.near_discontinuity = &near;
    const ImageD ref = reference_shade(s, g, opt);
    for (unsigned part = 0; part < 10; ++part) {
      const ImageD d = reference_shade(as_fp64_kernel_sees(s, part == 9 ? ~0u : 1u << part), g);
      Image k(g.width, g.height);
      for (size_t i = 0; i < k.rgba.size(); ++i) k.rgba[i] = float(d.rgba[i]);
      const Judgement a =
          judge_image(ref, k, bound_of(b.relative, b.absolute, b.per_light * specular_sum(s)), skipping(near));
      EXPECT_LE(a.worst_ratio, 1.0) << names[part] << ", round " << round << ": " << a.describe(ref, k);
      max_rel[part] = std::max(max_rel[part], a.max_rel);
      worst[part] = std::max(worst[part], a.worst_ratio);
    }
  }
  for (int part = 0; part < 10; ++part)
    std::printf("[ fp64     ] rounding of %-11s max rel %.3g, worst error / bound %.3g\n", names[part], max_rel[part],
                worst[part]);
}

// The light loop's 1/sqrt is a schedule choice (KernelConfig::rsqrt): the Newton form and the
// AVX-512 estimate with one Newton step keep the precise mode's bound on a random scene of point
// lights and spots (both within 1.25 ulp of 1/sqrt; the divider's two correctly rounded
// operations come to about 1 ulp). The estimate without its Newton step (2^-14) fails the bound.
TEST(Precision, RsqrtMethodsKeepTheBound) {
  Random r("PrecisionRsqrt");
  const Scene s = random_scene(r, 24, 4, 2);
  const GBuffer g = random_gbuffer(r, 61, 23, 4);
  for (KernelConfig::Rsqrt method : {KernelConfig::Rsqrt::Newton, KernelConfig::Rsqrt::Estimate}) {
    KernelConfig config = kernel_config(s, context());
    config.rsqrt = method;
    EXPECT_NE(config.build_options().find("-DRSQRT_METHOD=" + std::to_string(int(method))), std::string::npos);
    expect_agreement(s, g, method == KernelConfig::Rsqrt::Newton ? "rsqrt newton" : "rsqrt estimate", &config);
  }
}

// Without cl_khr_fp64 (a context that takes the device as lacking it), asking for fp64 is an
// Error naming the device and the extension, from kernel_config() and from a Renderer given such
// a configuration by hand; the other modes are unaffected.
TEST(Precision, Fp64RefusedWithoutTheExtension) {
  ContextOptions o;
  o.fp64 = false;
  Context c("", o);
  EXPECT_FALSE(c.limits().fp64);
  std::string why;
  EXPECT_FALSE(precision_supported(c, Precision::Fp64, &why));
  EXPECT_NE(why.find("cl_khr_fp64"), std::string::npos) << why;
  EXPECT_NE(why.find(c.info().name), std::string::npos) << why;
  for (Precision p : {Precision::Precise, Precision::Fast, Precision::PolyPow, Precision::SchlickPow,
                      Precision::HalfGBuffer})
    EXPECT_TRUE(precision_supported(c, p)) << precision_name(p);
  Random r("PrecisionFp64Refused");
  const Scene s = random_scene(r, 3, 1, 0);
  try {
    (void)kernel_config(s, c, Variant::General, Precision::Fp64);
    ADD_FAILURE() << "kernel_config gave an fp64 configuration on a device without cl_khr_fp64";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), why);
  }
  KernelConfig config = kernel_config(s, c, Variant::General, Precision::Precise);
  config.precision = Precision::Fp64;
  try {
    Renderer renderer(c, s, config);
    ADD_FAILURE() << "a Renderer built an fp64 kernel on a device without cl_khr_fp64";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), why);
  }
}

// The fast mode keeps SPEC's rules although -cl-fast-relaxed-math lets the compiler assume
// finite values: a background pixel of each kind (zero N, NaN or infinite P or N) takes exactly
// the background colour with alpha 0 and is counted; a non-finite texture coordinate samples as
// 0, so the pixel's bits equal those of the same pixel with that coordinate 0.
TEST(Precision, FastModeKeepsBackgroundAndNonFiniteRules) {
  Random r("PrecisionFast");
  Scene s = random_scene(r, 8, 2, 2);
  for (Material& m : s.materials) {
    m.texture0 = 0;
    m.lit = true;
  }
  GBuffer g = random_gbuffer(r, 40, 20, 2);
  GBuffer zeroed = g;
  const float nan = NAN, inf = INFINITY;
  std::vector<size_t> background, odd_uv;
  for (size_t i = 0; i < g.pixels(); ++i) {
    if (is_background(g, i)) continue;
    switch (i % 9) {
      case 0: g.nx[i] = g.ny[i] = g.nz[i] = 0; background.push_back(i); break;
      case 1: g.px[i] = nan; background.push_back(i); break;
      case 2: g.nz[i] = -inf; background.push_back(i); break;
      case 3: g.py[i] = inf; background.push_back(i); break;
      case 4: g.u0[i] = nan; zeroed.u0[i] = 0; odd_uv.push_back(i); break;
      case 5: g.v0[i] = -inf; zeroed.v0[i] = 0; odd_uv.push_back(i); break;
      default: break;
    }
    if (i % 9 < 4) zeroed.px[i] = g.px[i], zeroed.py[i] = g.py[i], zeroed.nx[i] = g.nx[i], zeroed.ny[i] = g.ny[i],
                   zeroed.nz[i] = g.nz[i];
  }
  Renderer renderer(context(), s, kernel_config(s, context(), Variant::Specialised, Precision::Fast));
  Image a(g.width, g.height), b(g.width, g.height);
  std::fill(a.rgba.begin(), a.rgba.end(), std::nanf(""));
  std::fill(b.rgba.begin(), b.rgba.end(), std::nanf(""));
  renderer.shade(g, a);
  size_t bg = 0;
  for (size_t i = 0; i < g.pixels(); ++i) bg += is_background(g, i);
  EXPECT_EQ(renderer.stats().frame.background_pixels, bg);
  renderer.shade(zeroed, b);
  for (size_t i : background)
    for (int c = 0; c < 4; ++c) {
      const float want = c < 3 ? float(s.background[size_t(c)]) : 0.0f;
      EXPECT_EQ(std::memcmp(&a.rgba[4 * i + size_t(c)], &want, sizeof want), 0) << "background pixel " << i;
    }
  for (size_t i : odd_uv)
    EXPECT_EQ(std::memcmp(&a.rgba[4 * i], &b.rgba[4 * i], 4 * sizeof(float)), 0) << "pixel " << i;
  for (float v : a.rgba) ASSERT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace clshade::test

namespace clshade::test {
namespace {

// The half conversion of the half-gbuffer mode: round to nearest even at the known edges, and
// every half value round-trips (NaNs stay NaN).
TEST(Precision, HalfConversion) {
  struct Pair {
    float f;
    std::uint16_t h;
  };
  const Pair pairs[] = {{1.0f, 0x3c00},
                        {-2.0f, 0xc000},
                        {-0.0f, 0x8000},
                        {65504.0f, 0x7bff},
                        {65519.996f, 0x7bff},
                        {65520.0f, 0x7c00},  // the tie rounds to even: infinity
                        {1e30f, 0x7c00},
                        {-INFINITY, 0xfc00},
                        {std::ldexp(1.0f, -24), 0x0001},
                        {std::ldexp(1.0f, -25), 0x0000},       // tie: to even 0
                        {3 * std::ldexp(1.0f, -25), 0x0002},   // tie: to even 2
                        {std::ldexp(1.0f, -14), 0x0400},       // the smallest normal
                        {1 + std::ldexp(1.0f, -11), 0x3c00},   // tie: to even
                        {1 + 3 * std::ldexp(1.0f, -11), 0x3c02},
                        {1 + std::ldexp(1.0f, -11) + std::ldexp(1.0f, -20), 0x3c01}};
  for (const Pair& p : pairs) EXPECT_EQ(float_to_half(p.f), p.h) << p.f;
  EXPECT_TRUE(std::isnan(half_to_float(float_to_half(NAN))));
  for (unsigned h = 0; h < 65536; ++h) {
    const float f = half_to_float(std::uint16_t(h));
    if (std::isnan(f)) continue;
    ASSERT_EQ(float_to_half(f), h) << std::hex << h;
  }
}

}  // namespace
}  // namespace clshade::test
