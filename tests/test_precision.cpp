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
//  - precise: 2e-5 and 1e-6 (common.hpp's argument), per_light 0.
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
#include <algorithm>
#include <cmath>
#include <cstring>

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
                            mode_bound(Precision::HalfGBuffer)};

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
      const bool half = m.precision == Precision::HalfGBuffer;
      const KernelConfig config = kernel_config(s, context(), variant, m.precision);
      Renderer renderer(context(), s, config);
      Image k(g.width, g.height);
      std::fill(k.rgba.begin(), k.rgba.end(), std::nanf(""));
      renderer.shade(g, k);
      const double extra = m.per_light * specular_sum(s);
      const Agreement a = agreement(half ? ref_half : ref, k, half ? near_half : near, m.relative, m.absolute, extra);
      const std::string what = std::string(precision_name(m.precision)) + ", round " + std::to_string(round);
      EXPECT_LE(a.worst_ratio, 1.0) << what << ": " << describe(a, half ? ref_half : ref, k);
      EXPECT_EQ(a.nonfinite, 0u) << what;
      EXPECT_EQ(a.unwritten, 0u) << what;
      std::printf("[ mode     ] %s: max abs %.3g, max rel %.3g, worst error / bound %.3g\n", what.c_str(), a.max_abs,
                  a.max_rel, a.worst_ratio);
      EXPECT_NE(renderer.stats().build_options.find(m.precision == Precision::Fast ? "-cl-fast-relaxed-math"
                                                    : half                          ? "-DHALF_GBUFFER=1"
                                                                                    : "-DFAST_MATH=0"),
                std::string::npos);
      if (half) {  // what the mode costs: against the reference on the float inputs
        const Agreement f = agreement(ref, k, near, m.relative, m.absolute, extra);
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
      if (m.precision == Precision::SchlickPow && specular_sum(s) > 0 && has_power) {
        EXPECT_NE(std::memcmp(k.rgba.data(), precise.rgba.data(), k.rgba.size() * sizeof(float)), 0) << what;
      }
    }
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
  EXPECT_EQ(renderer.stats().background_pixels, bg);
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
