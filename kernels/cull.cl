// cull.cl: light culling by SPEC s.1's range. A light with a range r reaches nothing farther
// than r: its window is exactly 0 there. Per screen tile of CULL_TILE x CULL_TILE pixels,
// tile_bounds takes the box of the tile's surface positions and tile_lights lists, in light
// order, the point lights whose sphere of radius r reaches that box (lights without a range are
// always listed). shade() then takes each packet's tile list instead of every point light.
//
// Exactness: a light left out of a tile is farther than r (1 + 1e-5) from every position of it,
// with a slack for the rounding of the light's and the box's coordinates, so the kernel's own
// q = d^2 / r^2 is at least 1 at every pixel there and its window exactly 0: the light would
// have added +0. The culled image therefore equals the unculled one bit for bit, except where a
// left-out light 1e15 or more away would have sent the packet down the exact path.
//
// Both kernels run one work-item per tile: a few thousand per frame; on a CPU their loops are
// scalar, and they cost a fraction of one light's pass over the frame.

__kernel void tile_bounds(const int width, const int height, __global const float* restrict px,
                          __global const float* restrict py, __global const float* restrict pz,
                          __global const float* restrict nx, __global const float* restrict ny,
                          __global const float* restrict nz, __global float* restrict bounds) {
  const int tiles_x = (width - 1) / CULL_TILE + 1, tiles_y = (height - 1) / CULL_TILE + 1;
  const size_t item = get_global_id(0);
  if (item >= (size_t)tiles_x * (size_t)tiles_y) return;
  const int tile = (int)item;
  const int x0 = (tile % tiles_x) * CULL_TILE, y0 = (tile / tiles_x) * CULL_TILE;
  const int x1 = min(x0 + CULL_TILE, width), y1 = min(y0 + CULL_TILE, height);
  float3 lo = (float3)(INFINITY), hi = (float3)(-INFINITY);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const size_t i = (size_t)y * (size_t)width + (size_t)x;
      const float3 p = (float3)(px[i], py[i], pz[i]), n = (float3)(nx[i], ny[i], nz[i]);
      // SPEC s.1's background: no light reaches it, so it does not widen the box.
      const bool background = !(isfinite(p.x) && isfinite(p.y) && isfinite(p.z) && isfinite(n.x) &&
                                isfinite(n.y) && isfinite(n.z)) ||
                              (n.x == 0.0f && n.y == 0.0f && n.z == 0.0f);
      if (background) continue;
      lo = fmin(lo, p);
      hi = fmax(hi, p);
    }
  }
  __global float* b = bounds + 6 * tile;
  b[0] = lo.x, b[1] = lo.y, b[2] = lo.z, b[3] = hi.x, b[4] = hi.y, b[5] = hi.z;
}

// counts[tile]: the number of listed lights, or -1 where more than `capacity` reach the tile
// (its packets then take every light, which is exact too). `planes` holds the point lights' x,
// y, z and 1/r (0: no range) as four planes of n_point rounded up to 16 (renderer.cpp pads
// with lights that reach nothing), tested 16 at a time.
__kernel void tile_lights(const int n_tiles, __global const float* restrict bounds,
                          __global const float* restrict planes, const int n_point, const int capacity,
                          __global int* restrict counts, __global int* restrict lists) {
  const size_t item = get_global_id(0);
  if (item >= (size_t)n_tiles) return;
  const int tile = (int)item;
  __global const float* b = bounds + 6 * tile;
  const float3 lo = (float3)(b[0], b[1], b[2]), hi = (float3)(b[3], b[4], b[5]);
  if (!(lo.x <= hi.x)) {  // no surface pixel: nothing is shaded here
    counts[tile] = 0;
    return;
  }
  const float box_size = fmax(fmax(fmax(fabs(lo.x), fabs(lo.y)), fabs(lo.z)), fmax(fmax(fabs(hi.x), fabs(hi.y)), fabs(hi.z)));
  const int padded = (n_point + 15) / 16 * 16;
  __global int* list = lists + (size_t)tile * (size_t)capacity;
  int n = 0;
  for (int i = 0; i < padded; i += 16) {
    const float16 qx = vload16(0, planes + i), qy = vload16(0, planes + padded + i);
    const float16 qz = vload16(0, planes + 2 * padded + i), inv_r = vload16(0, planes + 3 * padded + i);
    const float16 ox = fmax(fmax(lo.x - qx, qx - hi.x), 0.0f), oy = fmax(fmax(lo.y - qy, qy - hi.y), 0.0f);
    const float16 oz = fmax(fmax(lo.z - qz, qz - hi.z), 0.0f);
    const float16 dist = sqrt(fma(ox, ox, fma(oy, oy, oz * oz)));
    // The slack: the light's float position and the box's float corners are each within 2^-23
    // of their size, and the length within a few ulp of float.
    const float16 q_size = fmax(fmax(fabs(qx), fabs(qy)), fabs(qz));
    const float16 slack = 4e-7f * (q_size + box_size);
    const int16 reaches = (inv_r == 0.0f) | ((dist - slack) * inv_r <= 1.0f + 1e-5f);
    if (!any(reaches)) continue;  // int16 whatever LANES is
    int r[16];
    vstore16(reaches, 0, r);
    for (int k = 0; k < 16; ++k) {
      if (r[k] && i + k < n_point) {
        if (n < capacity) list[n] = i + k;
        ++n;
      }
    }
  }
  counts[tile] = n <= capacity ? n : -1;
}
