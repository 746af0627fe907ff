// The numerical-stability catalogue (clshade/stability.hpp, docs/NUMERICS.md) on PoCL: every
// named case in the general and specialised kernels and in each precision mode, within the bound
// its conditioning gives (the argument is beside each case in host/tools/stability_cases.cpp), finite,
// with every alpha right; random scenes (seed printed) under the stated bound; what the device
// does with denormals; and the stable formulations against their naive forms, which also shows
// that the catalogue's bounds would catch a kernel that went back to a naive form.
#include <cmath>
#include <cstdio>
#include <set>

#include "common.hpp"

namespace clshade::test {
namespace {

void print(const StabilityResult& r) {
  std::printf("[ case     ] %-4s %-11s %-12s error %.3g bound %.3g (error/bound %.3g), max rel %.3g, %zu of %zu "
              "checked, %zu skipped, %zu non-finite, %zu alpha wrong: %s\n",
              r.id.c_str(), r.variant == Variant::General ? "general" : "specialised", precision_name(r.precision),
              r.worst_error, r.worst_bound, r.worst_ratio, r.max_rel, r.checked, r.pixels, r.skipped, r.nonfinite,
              r.alpha_wrong, r.pass ? "pass" : "FAIL");
}

void check(const StabilityCase& c, Variant v, Precision p) {
  const StabilityResult r = run_stability_case(context(), c, v, p);
  print(r);
  if (!r.judged) return;  // outside the mode's domain: printed above
  EXPECT_TRUE(r.pass) << c.id << " " << c.name << " (" << precision_name(p) << ")";
  EXPECT_EQ(r.alpha_wrong, 0u) << c.id;
  if (p != Precision::Fast) {
    EXPECT_EQ(r.nonfinite, 0u) << c.id;
  }
  // The cases are built away from the model's discontinuities, or exactly on them (8b): at most
  // one pixel in 20 may be skipped (measured: none but a few of 1's grazing Blinn-Phong pixels).
  EXPECT_LE(r.skipped * 20, r.pixels) << c.id << ": too many pixels skipped";
  EXPECT_GT(r.checked, 0u) << c.id;
}

TEST(Stability, CatalogueCoversTheIssuesCases) {
  std::set<int> numbers;
  for (const StabilityCase& c : stability_catalogue()) {
    numbers.insert(c.number);
    EXPECT_FALSE(c.argument.empty()) << c.id;
    EXPECT_FALSE(c.condition.empty()) << c.id;
    EXPECT_TRUE(c.absolute_pixel.empty() || c.absolute_pixel.size() == c.gbuffer.pixels()) << c.id;
    EXPECT_NO_THROW(validate_scene(c.scene)) << c.id;
    EXPECT_NO_THROW(validate_gbuffer(c.gbuffer, c.scene, c.id)) << c.id;
  }
  // Case 10 is the variants and modes themselves (the tests below); every other is named (12: the
  // glTF falloff, 13: the texture roles).
  EXPECT_EQ(numbers, (std::set<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13}));
}

TEST(Stability, CataloguePrecise) {
  for (const StabilityCase& c : stability_catalogue())
    for (Variant v : {Variant::General, Variant::Specialised}) check(c, v, Precision::Precise);
}

// The other modes in the general variant (one kernel build per mode): the specialised variant
// in every mode would build some 80 kernels, half an hour on a 2-core machine; the modes change
// only the power and the build options, which test_precision checks in both variants.
TEST(Stability, CatalogueEachMode) {
  for (const StabilityCase& c : stability_catalogue())
    for (Precision p : {Precision::Fast, Precision::PolyPow, Precision::SchlickPow, Precision::HalfGBuffer,
                        Precision::Fp64})
      if (precision_supported(context(), p)) check(c, Variant::General, p);
}

TEST(Stability, RandomScenes) {
  for (const StabilityCase& c : random_stability_cases(seed(), 3))
    for (Variant v : {Variant::General, Variant::Specialised}) check(c, v, Precision::Precise);
}

// A zero bound must fail: the runner compares something (float and double differ somewhere).
TEST(Stability, ZeroBoundFails) {
  StabilityCase c = stability_catalogue()[1];  // 2: shininess
  c.relative = c.absolute = 0;
  const StabilityResult r = run_stability_case(context(), c, Variant::General, Precision::Precise);
  EXPECT_FALSE(r.pass);
  EXPECT_GT(r.max_abs, 0);
}

// What the device does with a denormal, with and without -cl-denorms-are-zero (printed; the
// measured figures are in docs/NUMERICS.md). A device that reports CL_FP_DENORM must keep them
// by default (OpenCL 1.2 s.5.6.4.2), and case 9 needs that.
TEST(Stability, Denormals) {
  const DenormalProbe p = probe_denormals(context());
  std::printf("[ denormal ] %s\n", p.describe().c_str());
  if (p.reported) {
    EXPECT_TRUE(p.kept_default);
  }
}

// Each stable formulation is better than its naive form, and within a few u (relative) or
// 1e-5 where the formulation's own inputs carry more (the weight's W u); the naive forms of
// the formulations the catalogue's cases stress are beyond those cases' bounds, so a kernel
// that went back to them would fail the catalogue.
TEST(Stability, FormulationsBeforeAndAfter) {
  const std::vector<FormulationFigure> f = formulation_figures();
  ASSERT_GE(f.size(), 8u);
  for (const FormulationFigure& x : f) {
    std::printf("[ formula  ] %s: before %.3g, after %.3g (%s)\n", x.name.c_str(), x.before, x.after, x.inputs.c_str());
    EXPECT_LT(x.after, x.before) << x.name;
    EXPECT_LE(x.after, 2e-5) << x.name;
    EXPECT_GT(x.before, 2e-5) << x.name << ": the naive form would pass the stated bound";
  }
}

}  // namespace
}  // namespace clshade::test
