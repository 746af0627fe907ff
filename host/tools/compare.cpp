// The error figures of SPEC section 2: a test image against the double reference.
#include "clshade/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "clshade/error.hpp"
#include "clshade/scene.hpp"

namespace clshade {

namespace {

bool finite3(const double* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// |t - r| with anything non-finite in the test counting as an infinite error (NaN would
// otherwise vanish from max()).
double abs_error(double r, double t) {
  double e = std::fabs(t - r);
  return std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
}

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// A line of to_text(): the label padded so the values line up.
std::string line(const std::string& label, const std::string& value) {
  std::string s = label;
  s.resize(std::max<std::size_t>(s.size() + 1, 16), ' ');
  return s + value + "\n";
}

}  // namespace

ErrorStats compare_images(const ImageD& reference, const ImageD& test, double rel_floor) {
  if (reference.width != test.width || reference.height != test.height)
    throw Error("cannot compare images of different sizes: reference " + std::to_string(reference.width) + "x" +
                std::to_string(reference.height) + ", test " + std::to_string(test.width) + "x" +
                std::to_string(test.height));
  std::size_t n = reference.pixels();
  if (reference.rgba.size() != n * 4 || test.rgba.size() != n * 4)
    throw Error("cannot compare images: the pixel data does not match the image size");

  ErrorStats s;
  s.pixels = n;
  s.width = reference.width;
  s.height = reference.height;
  s.rel_floor = rel_floor;
  double sum_sq = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double* r = &reference.rgba[i * 4];
    const double* t = &test.rgba[i * 4];
    if (!finite3(t)) ++s.nonfinite;
    int steps = 0;
    for (int c = 0; c < 3; ++c) {
      double e = abs_error(r[c], t[c]);
      if (e > s.max_abs) {
        s.max_abs = e;
        s.worst_pixel = i;
      }
      if (std::fabs(r[c]) > rel_floor) s.max_rel = std::max(s.max_rel, e / std::fabs(r[c]));
      sum_sq += e * e;
      steps = std::max(steps, std::abs(encode_srgb8(t[c]) - encode_srgb8(r[c])));
    }
    if (steps > 0) {
      ++s.srgb8_differ;
      ++s.srgb8_steps_hist[std::min(steps, 4) - 1];
      s.srgb8_max_steps = std::max(s.srgb8_max_steps, steps);
    }
    // Alpha is 0 or 1 (background or surface): only a flip counts; NaN counts too.
    if (!(std::fabs(t[3] - r[3]) <= 0.5)) ++s.alpha_differ;
  }
  s.rmse = n == 0 ? 0.0 : std::sqrt(sum_sq / double(3 * n));
  // Peak 1, the displayable range. rmse 0 gives +inf (identical images); an infinite rmse
  // (non-finite test values) gives -inf.
  s.psnr = s.rmse == 0 ? std::numeric_limits<double>::infinity() : 20.0 * std::log10(1.0 / s.rmse);
  return s;
}

std::string ErrorStats::to_text() const {
  std::string where;
  if (width > 0)
    where = " at pixel (" + std::to_string(worst_pixel % std::size_t(width)) + ", " +
            std::to_string(worst_pixel / std::size_t(width)) + ")";
  else
    where = " at pixel " + std::to_string(worst_pixel);
  double share = pixels == 0 ? 0.0 : 100.0 * double(srgb8_differ) / double(pixels);
  std::string s;
  s += line("pixels", std::to_string(pixels) + (width > 0 ? " (" + std::to_string(width) + "x" +
                                                               std::to_string(height) + ")"
                                                         : ""));
  s += line("max abs error", format("%.3g", max_abs) + (max_abs > 0 ? where : ""));
  s += line("max rel error", format("%.3g", max_rel) + format(" (where |reference| > %g)", rel_floor));
  s += line("rmse", format("%.3g", rmse));
  s += line("psnr", std::isinf(psnr) && psnr > 0 ? "inf dB (identical)" : format("%.2f dB", psnr));
  s += line("srgb8 differ", std::to_string(srgb8_differ) + " pixels" + format(" (%.3g%%)", share) +
                                ", max " + std::to_string(srgb8_max_steps) + " steps; by 1: " +
                                std::to_string(srgb8_steps_hist[0]) + ", 2: " + std::to_string(srgb8_steps_hist[1]) +
                                ", 3: " + std::to_string(srgb8_steps_hist[2]) +
                                ", >=4: " + std::to_string(srgb8_steps_hist[3]));
  s += line("alpha differ", std::to_string(alpha_differ) + " pixels");
  s += line("nonfinite", std::to_string(nonfinite) + " pixels with NaN or inf in R, G, B");
  return s;
}

std::string ErrorStats::to_json() const {
  // JSON has no infinity. Non-finite figures are written as null (nlohmann's choice, kept
  // deliberately rather than a made-up large number): "psnr": null with "rmse": 0 means
  // identical images; with "nonfinite" > 0, max_abs, rmse and psnr are null because the
  // test holds NaN or inf. "psnr_infinite" says which without reading other fields.
  nlohmann::json j;
  j["pixels"] = pixels;
  j["width"] = width;
  j["height"] = height;
  j["max_abs"] = max_abs;
  j["max_rel"] = max_rel;
  j["rel_floor"] = rel_floor;
  j["rmse"] = rmse;
  j["psnr"] = psnr;
  j["psnr_infinite"] = std::isinf(psnr) && psnr > 0;
  j["srgb8_differ"] = srgb8_differ;
  j["srgb8_max_steps"] = srgb8_max_steps;
  j["srgb8_steps_hist"] = {srgb8_steps_hist[0], srgb8_steps_hist[1], srgb8_steps_hist[2], srgb8_steps_hist[3]};
  j["alpha_differ"] = alpha_differ;
  j["worst_pixel"] = worst_pixel;
  if (width > 0)
    j["worst_pixel_xy"] = {worst_pixel % std::size_t(width), worst_pixel / std::size_t(width)};
  j["nonfinite"] = nonfinite;
  return j.dump();
}

}  // namespace clshade
