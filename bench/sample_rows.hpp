#pragma once
// What the benchmarks share to check a frame against the double reference where the whole frame
// would take it too long: rows 0, k, 2k, ... of a G-buffer, and of an image shaded from it.
#include <algorithm>
#include <cstddef>

#include "clshade/clshade.hpp"

namespace clshade::bench {

// Rows 0, k, 2k, ... of a G-buffer with positions: the sample the double reference is run on.
inline GBuffer every_kth_row(const GBuffer& g, int k) {
  GBuffer rows(g.width, (g.height + k - 1) / k);
  if (g.has_uv1()) rows.add_uv1();
  const size_t w = size_t(g.width);
  for (int y = 0; y < rows.height; ++y) {
    const size_t i = size_t(y) * w, j = size_t(y) * size_t(k) * w;
    for (auto plane : {&GBuffer::px, &GBuffer::py, &GBuffer::pz, &GBuffer::nx, &GBuffer::ny, &GBuffer::nz,
                       &GBuffer::u0, &GBuffer::v0, &GBuffer::u1, &GBuffer::v1})
      if (!(g.*plane).empty())  // empty u1, v1 (uv1 = uv0) stay empty
        std::copy_n((g.*plane).begin() + std::ptrdiff_t(j), w, (rows.*plane).begin() + std::ptrdiff_t(i));
    std::copy_n(g.material.begin() + std::ptrdiff_t(j), w, rows.material.begin() + std::ptrdiff_t(i));
  }
  return rows;
}

// The same rows of an image of the full G-buffer's size.
inline Image every_kth_row(const Image& image, int k) {
  Image rows(image.width, (image.height + k - 1) / k);
  const size_t w4 = size_t(image.width) * 4;
  for (int y = 0; y < rows.height; ++y)
    std::copy_n(image.rgba.begin() + std::ptrdiff_t(size_t(y) * size_t(k) * w4), w4,
                rows.rgba.begin() + std::ptrdiff_t(size_t(y) * w4));
  return rows;
}

}  // namespace clshade::bench
