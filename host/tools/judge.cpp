// The one judge of a kernel image against the reference (judge.hpp): the bound, the skip rule
// and the worst pixel, for the tests, the stability catalogue and `clshade selftest` alike.
#include "clshade/judge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "clshade/error.hpp"

namespace clshade {

Judgement judge_image(const ImageD& ref, const Image& k, const Bound& b, const JudgeInputs& in) {
  const std::size_t n = ref.pixels();
  if (k.width != ref.width || k.height != ref.height || k.rgba.size() != ref.rgba.size() || ref.rgba.size() != 4 * n)
    throw Error("judge_image: the kernel image is " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                ", the reference " + std::to_string(ref.width) + "x" + std::to_string(ref.height));
  const bool have_near = in.near && !in.near->empty();
  if ((have_near && in.near->size() != n) || (in.jumps && have_near && in.jumps->size() != n) ||
      (in.sizes && in.sizes->size() != 3 * n) || (b.absolute_pixel && !b.absolute_pixel->empty() && b.absolute_pixel->size() != n))
    throw Error("judge_image: the reference's per-pixel data do not match its " + std::to_string(n) + " pixels");

  Judgement a;
  a.pixels = n;
  // The floor without sizes: the image's largest value, at least 1.
  double scale = 1;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) scale = std::max(scale, std::abs(ref.rgba[4 * i + std::size_t(c)]));
  bool bad_pixel = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double* r = &ref.rgba[4 * i];
    const float* v = &k.rgba[4 * i];
    if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]))) {
      ++a.nonfinite;
      bad_pixel = true;
      a.worst_pixel = i;
      continue;
    }
    if (double(v[3]) != r[3]) {
      ++a.alpha_wrong;
      bad_pixel = true;
      a.worst_pixel = i;
      continue;
    }
    const double absolute =
        b.absolute + (b.absolute_pixel && !b.absolute_pixel->empty() ? (*b.absolute_pixel)[i] : 0.0);
    auto floor_of = [&](int c) { return in.sizes ? (*in.sizes)[3 * i + std::size_t(c)] : scale; };
    auto bound_of = [&](int c) { return b.relative * std::abs(r[c]) + absolute * floor_of(c) + b.extra; };
    if (have_near && (*in.near)[i]) {
      // A pixel whose jump stays within its smallest channel bound is checked like any other:
      // either side of the discontinuity holds the bound.
      const bool skip = !in.jumps || (*in.jumps)[i] > std::min({bound_of(0), bound_of(1), bound_of(2)});
      if (skip) {
        ++a.skipped;
        continue;
      }
    }
    ++a.checked;
    for (int c = 0; c < 3; ++c) {
      const double err = std::abs(double(v[c]) - r[c]), bound = bound_of(c);
      if (in.log_over && err > bound)
        std::fprintf(in.log_over, "pixel %zu ch %d ref %.9g kernel %.9g bound %.3g\n", i, c, r[c], double(v[c]), bound);
      a.max_abs = std::max(a.max_abs, err);
      if (std::abs(r[c]) > 1e-3 * scale) a.max_rel = std::max(a.max_rel, err / std::abs(r[c]));
      if (std::abs(r[c]) > 0 && std::abs(r[c]) >= 1e-3 * floor_of(c))
        a.max_rel_own = std::max(a.max_rel_own, err / std::abs(r[c]));
      const double ratio = bound > 0 ? err / bound : (err > 0 ? INFINITY : 0);
      // >= so that an exact image still reports a bound (the last pixel's).
      if (ratio >= a.worst_finite) {
        a.worst_finite = ratio;
        a.worst_error = err;
        a.worst_bound = bound;
        a.worst_channel = c;
        if (!bad_pixel) a.worst_pixel = i;
      }
    }
  }
  a.worst_ratio = bad_pixel ? INFINITY : a.worst_finite;
  a.pass = a.worst_finite <= 1.0 && a.alpha_wrong == 0 && (a.nonfinite == 0 || !in.finite_required);
  return a;
}

std::string Judgement::describe(const ImageD& ref, const Image& k) const {
  const std::size_t i = worst_pixel;
  const std::size_t w = std::size_t(std::max(ref.width, 1));
  char buf[640];
  if (4 * i + 3 >= ref.rgba.size() || 4 * i + 3 >= k.rgba.size()) {
    std::snprintf(buf, sizeof buf, "checked %zu pixels of %zu, skipped %zu near discontinuities", checked, pixels,
                  skipped);
    return buf;
  }
  std::snprintf(buf, sizeof buf,
                "checked %zu pixels, skipped %zu near discontinuities; max abs %.3g, max rel %.3g, worst "
                "err/bound %.3g at pixel %zu (x %zu, y %zu): reference (%.9g %.9g %.9g %g) kernel (%.9g %.9g %.9g "
                "%g); nonfinite %zu, alpha wrong %zu",
                checked, skipped, max_abs, max_rel, worst_ratio, i, i % w, i / w, ref.rgba[4 * i], ref.rgba[4 * i + 1],
                ref.rgba[4 * i + 2], ref.rgba[4 * i + 3], double(k.rgba[4 * i]), double(k.rgba[4 * i + 1]),
                double(k.rgba[4 * i + 2]), double(k.rgba[4 * i + 3]), nonfinite, alpha_wrong);
  return buf;
}

}  // namespace clshade
