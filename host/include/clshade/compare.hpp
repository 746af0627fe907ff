#pragma once
// SPEC section 2's error figures of a test image against a reference image.
#include <cstddef>
#include <string>

#include "clshade/image.hpp"

namespace clshade {

struct ErrorStats {
  std::size_t pixels = 0;
  int width = 0, height = 0;  // of the images compared: worst_pixel as (x, y) in to_text()
  double max_abs = 0;         // over R, G, B
  double max_rel = 0;         // |t - r| / |r| over channels where |r| > rel_floor
  double rel_floor = 1e-3;
  double rmse = 0;            // over R, G, B
  double psnr = 0;            // 20 log10(peak / rmse), peak = 1 (the displayable range); inf if rmse = 0
  std::size_t srgb8_differ = 0;  // pixels whose 8-bit sRGB value differs in any channel
  int srgb8_max_steps = 0;       // the largest such difference, in 8-bit steps
  std::size_t srgb8_steps_hist[4] = {0, 0, 0, 0};  // pixels differing by 1, 2, 3, >= 4 steps
  std::size_t alpha_differ = 0;  // pixels whose alpha (surface or background) differs
  std::size_t worst_pixel = 0;   // index of the pixel with max_abs
  std::size_t nonfinite = 0;     // test values that are NaN or infinite

  std::string to_text() const;  // several lines for people
  std::string to_json() const;  // one JSON object
};

// Throws Error when the sizes differ.
ErrorStats compare_images(const ImageD& reference, const ImageD& test, double rel_floor = 1e-3);

}  // namespace clshade
