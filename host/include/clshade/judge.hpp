#pragma once
// The stated bound of the float32 kernels against the double reference, and the one judge of
// a kernel image against a reference image under a bound: the kernel tests (tests/common.hpp),
// the stability catalogue (stability.hpp) and `clshade selftest` (through the catalogue) all
// judge with judge_image().
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "clshade/image.hpp"

namespace clshade {

// The stated bound, per pixel and channel:
//   |kernel - reference| <= kStatedRelative |reference| + kStatedAbsolute size
// where size is the pixel's own terms' size without their cosines (ReferenceOptions::term_size:
// Ia ka T + sum of a Ip (kd T + ks (1 + S))), so that one bright pixel (a Cook-Torrance
// highlight, a light of 1e30) gives no slack to the others. A check that does not ask the
// reference for sizes takes the image's largest value (at least 1) instead. Why these figures:
// every term of SPEC's sum is non-negative, so float32's relative rounding (6e-8 per operation)
// stays relative through the sum; the terms' own error is dominated by x^s, whose error grows
// like |log2 x^s| * 6e-8 with the compensated (1 - t)^s of kernels/numerics.cl (about 1e-6 for a
// highlight 1e-6 of its peak), and by the direction of L and V (float32 positions). 2e-5 leaves
// a factor of 10 over what the random tests measured. The absolute floor covers values that are
// sums of large terms times a cosine near zero, where the relative error of the cosine is big:
// a cosine's absolute error is a few float roundings of the unit vectors (1e-7 at most for
// positions of moderate size), which the term's size (its value without the cosine) scales.
inline constexpr double kStatedRelative = 2e-5;
inline constexpr double kStatedAbsolute = 1e-6;

// A bound of the stated form, with what a precision mode or a stiff case adds:
//   relative |reference| + (absolute + absolute_pixel[i]) floor + extra
// floor being the pixel's size (JudgeInputs::sizes) or else the image's largest value (at
// least 1), extra an absolute term (a precision mode's per_light L: stability.hpp).
struct Bound {
  double relative = kStatedRelative;
  double absolute = kStatedAbsolute;
  double extra = 0;
  const std::vector<double>* absolute_pixel = nullptr;  // null, or one more coefficient per pixel
};

// What the reference says beside its image (ReferenceOptions), each optional.
struct JudgeInputs {
  // Pixels near a discontinuity of the model, where float32 may take the other side. With
  // `jumps` a flagged pixel is skipped only where its jump could pass its smallest channel
  // bound (the others are checked like any pixel); without, every flagged pixel is skipped.
  const std::vector<std::uint8_t>* near = nullptr;
  const std::vector<double>* jumps = nullptr;
  const std::vector<double>* sizes = nullptr;  // three per pixel: the bound's floor
  // False for a mode that does not promise finite results (the fast one): its non-finite
  // pixels are counted, not failed, and the rest is judged.
  bool finite_required = true;
  // Where set, each pixel and channel over its bound is printed to it.
  std::FILE* log_over = nullptr;
};

struct Judgement {
  std::size_t pixels = 0, checked = 0, skipped = 0;
  std::size_t nonfinite = 0;    // pixels with a NaN or infinite channel (alpha included)
  std::size_t alpha_wrong = 0;  // pixels whose alpha differs: written wrongly, or not at all
  double max_abs = 0;           // over the checked pixels' R, G, B
  // The largest relative error, two ways: where |reference| > 1e-3 of the image's largest
  // value (at least 1), the tests' figure; and where |reference| > 0 and >= 1e-3 of the
  // channel's own floor (its size, with sizes), the catalogue's.
  double max_rel = 0, max_rel_own = 0;
  // The largest error / bound: infinite where a pixel is non-finite or its alpha is wrong.
  double worst_ratio = 0;
  // The finite pixels' largest error / bound, with its error, bound, pixel and channel.
  double worst_finite = 0, worst_error = 0, worst_bound = 0;
  std::size_t worst_pixel = 0;  // the pixel of worst_ratio: the last non-finite or wrong one if any
  int worst_channel = 0;
  bool pass = false;  // worst finite ratio <= 1, no wrong alpha, no non-finite pixel where required

  // One line: counts, the figures, and the worst pixel's values in both images.
  std::string describe(const ImageD& reference, const Image& kernel) const;
};

// `kernel` against `reference` (same size; alpha checked exactly: 1 surface, 0 background)
// under `bound`. Throws Error when the sizes differ.
Judgement judge_image(const ImageD& reference, const Image& kernel, const Bound& bound = {},
                      const JudgeInputs& inputs = {});

}  // namespace clshade
