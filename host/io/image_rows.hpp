#pragma once
// Reading an image in bands of rows (G-buffers, textures): memory grows with what the file
// really holds, not with what its header claims. A 100-byte file whose header says 30000 x 30000
// fails on its first missing band instead of first allocating the whole frame
// (docs/ROBUSTNESS.md). Only the first subimage and MIP level are read.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstddef>

namespace clshade::detail {

// About this many bytes of pixels per band (at least one row, or one row of tiles).
constexpr std::size_t kBandBytes = std::size_t(16) << 20;

// The rows of a band for rows of `row_bytes` bytes: a multiple of the tile height in tiled files.
inline int band_rows(const OIIO::ImageSpec& spec, std::size_t row_bytes) {
  const std::size_t fit = std::max<std::size_t>(1, kBandBytes / std::max<std::size_t>(1, row_bytes));
  int rows = int(std::min<std::size_t>(fit, std::size_t(std::max(1, spec.height))));
  if (spec.tile_width > 0 && spec.tile_height > 0)
    rows = std::max(1, rows / spec.tile_height) * spec.tile_height;
  return rows;
}

// Reads rows [y0, y1) of the data window (0: its top row), channels [chbegin, chend), as `type`,
// into `data` (contiguous, (y1 - y0) * width pixels). y0 must start a band (band_rows()).
inline bool read_rows(OIIO::ImageInput& in, int y0, int y1, int chbegin, int chend, const OIIO::TypeDesc& type,
                      void* data) {
  const OIIO::ImageSpec& s = in.spec();
  if (s.tile_width > 0)
    return in.read_tiles(0, 0, s.x, s.x + s.width, s.y + y0, s.y + y1, s.z, s.z + 1, chbegin, chend, type, data);
  return in.read_scanlines(0, 0, s.y + y0, s.y + y1, s.z, chbegin, chend, type, data);
}

}  // namespace clshade::detail
