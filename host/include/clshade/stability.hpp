#pragma once
// The numerical-stability catalogue (docs/NUMERICS.md): named stiff and extreme cases, each a
// small scene and G-buffer built in code with a bound derived from its conditioning, checked
// against the double reference (reference_shade) and for finiteness on any device, kernel
// variant and precision mode. `clshade selftest` and host/tools/test_stability.cpp both run it.
//
// The bound of a case, per pixel and channel (the stated bound of clshade/judge.hpp and
// docs/MODEL.md, with the case's own coefficients where its conditioning asks for more):
//   |kernel - reference| <= relative |reference| + (absolute + absolute_pixel[i]) size + c L
// `size` the pixel's own terms' size (ReferenceOptions::term_size), L the specular sum of the
// precision mode's bound (precision_bound). Pixels the reference marks as near a
// discontinuity of the model are skipped only where their jump could pass that bound. The
// runner judges with judge_image() (judge.hpp), as the kernel tests do.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "clshade/gbuffer.hpp"
#include "clshade/judge.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/scene.hpp"

namespace clshade {

class Context;

struct StabilityCase {
  std::string id;         // "1", "3b", ...: the case number and a part letter
  int number = 0;         // the catalogue's case (docs/NUMERICS.md)
  std::string name;       // what it holds
  std::string condition;  // its condition number, short (the table's column)
  std::string argument;   // why the bound is what it is
  Scene scene;
  GBuffer gbuffer;
  double relative = kStatedRelative, absolute = kStatedAbsolute;
  std::vector<double> absolute_pixel;  // empty, or one extra coefficient of size per pixel
  // Skip pixels the reference marks as near a discontinuity (where their jump could pass the
  // bound). Off where the case is built so that float32 cannot take the other side: its
  // directions exact in float (a light on the axis, the point at the origin), so every pixel
  // is checked.
  bool skip_near = true;
  // False where the case's intermediates leave float's finite range (d^2 of a light 1e20 away):
  // outside the fast mode's domain (-cl-fast-relaxed-math assumes finite values), where that
  // mode is run and reported but not judged.
  bool fast_math_domain = true;
};

// The named cases, deterministic (no seed).
std::vector<StabilityCase> stability_catalogue();
// `count` random scenes and G-buffers with every feature (lights, models, textures, ranges),
// from `seed`; the precise bound.
std::vector<StabilityCase> random_stability_cases(std::uint64_t seed, int count);

// A precision mode's bound (host/core/test_precision.cpp argues each): relative and absolute
// coefficients, and per_light times L (sum of the lights' largest intensity, times their largest
// f_att, times the largest ks).
struct PrecisionBound {
  double relative, absolute, per_light;
  bool finite;  // does the mode promise finite results (docs/MODEL.md: precise and the pow modes)
};
PrecisionBound precision_bound(Precision p);
double specular_sum(const Scene& scene);

struct StabilityResult {
  std::string id, name;
  Variant variant = Variant::General;
  Precision precision = Precision::Precise;
  double max_abs = 0;      // largest |kernel - reference|
  double max_rel = 0;      // largest relative error where |reference| >= 1e-3 size
  double worst_ratio = 0;  // largest error / bound (infinite: a non-finite value or a wrong alpha)
  double worst_error = 0, worst_bound = 0;  // at that pixel and channel
  std::size_t pixels = 0, checked = 0, skipped = 0, nonfinite = 0, alpha_wrong = 0;
  bool pass = false;
  bool judged = true;  // false: outside the mode's domain (StabilityCase::fast_math_domain)
};

// Shades the case with a renderer of `variant` and `precision` on `context` (image poisoned
// with NaN first) and checks it. The half-gbuffer mode is checked against the reference on the
// half-rounded inputs (rounded_to_half).
StabilityResult run_stability_case(Context& context, const StabilityCase& c, Variant variant, Precision precision);

// CLSHADE_STABILITY_DEBUG set: each pixel and channel over its bound is printed to stderr.

// What the device does with a float32 denormal (1e-40f): kept or flushed, by a small kernel of
// its own built without and with -cl-denorms-are-zero (clshade's kernels take no extra build
// options). `reported` is CL_FP_DENORM in CL_DEVICE_SINGLE_FP_CONFIG.
struct DenormalProbe {
  bool reported = false;
  bool kept_default = false, kept_daz = false;  // x * 1 and x == 0 both saw the denormal
  std::string describe() const;
};
DenormalProbe probe_denormals(Context& context);

// The stable formulations of the kernels against their naive forms, both in float32 on the
// host against double (docs/NUMERICS.md's second table): the largest relative error of each
// over a sweep of inputs where the naive form is ill-conditioned.
struct FormulationFigure {
  std::string name;     // the kernel's formulation
  std::string naive;    // what it replaces
  std::string inputs;   // the sweep
  double before = 0, after = 0;  // largest relative error (infinite: non-finite results)
};
std::vector<FormulationFigure> formulation_figures();

}  // namespace clshade
