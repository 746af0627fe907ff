// cull.cl: light culling by reach. A light with SPEC s.1's range r reaches nothing farther than
// r: its window is exactly 0 there. A light without a range may be given a reach by the error
// budget of --light-cutoff (renderer.cpp): beyond it, it adds less than the budget. Per screen
// tile of CULL_TILE x CULL_TILE pixels, tile_bounds takes the box of the tile's surface
// positions and the depth cells they occupy, and tile_lights lists, in light order, the point
// lights whose sphere of radius reach meets that box and those cells, and the spots whose sphere
// and cone both do (lights without a reach are always listed). The lists have no cap:
// tile_lights counts (fill 0), tile_offsets turns the counts into offsets in one buffer, and
// tile_lights fills it (fill 1). shade() then takes each packet's tile lists instead of every
// light.
//
// Depth cells (2.5D culling): a tile's surface pixels' distances from the eye span [zmin, zmax],
// cut into CULL_CELLS equal cells; the tile keeps a mask of the cells that hold a surface pixel.
// A light whose sphere reaches a pixel has that pixel's distance from the eye within its reach
// of its own distance from the eye (the triangle inequality), so its depth interval's cells meet
// the pixel's. A tile whose pixels lie on a near object and a far one thereby drops the lights
// between and beyond them that its box alone would keep.
//
// Exactness: a light left out of a tile for its range is farther than r (1 + 1e-5) from every
// position of it, with a slack for the rounding of the light's and the box's coordinates (by the
// box; by the depth cells, its distance from the eye differs from each surface pixel's by more
// than r (1 + 1e-5) and a slack for the distances' rounding), so the kernel's own q = d^2 / r^2
// is at least 1 at every pixel there and its window exactly 0; a spot left out by its cone has
// the kernel's cone test fail at every pixel (its cutoff is widened for the test by the kernel's
// rounding). Either way the light would have added +0. The culled image therefore equals the
// unculled one bit for bit, except where a left-out light 1e15 or more away would have sent the
// packet down the exact path. A light left out for a budget's reach adds less than the budget at
// each pixel: the image moves by at most the number of such lights left out times the budget.
//
#include "layout.h"  // CULL_TILE, the culling planes, the counter lines
#include "packet.cl"  // gplane, GLOAD1, GAT, FINITE1
#include "gbuffer.cl"  // the input layouts
#include "entry.cl"  // ARG_PARAM, ARG_COMMA: the parameter lists of layout.h

// tile_bounds and tile_lights run one work-item per tile: a few thousand per frame; on a CPU
// their loops are scalar or 16 lights wide, and they cost a fraction of one light's pass over
// the frame.

// The depth cell of a distance d in [zmin, zmax]: the same operations in tile_bounds (a
// pixel's) and tile_lights (a light interval's ends, widened there by a fraction of a cell for
// any rounding the two kernels' code may not share).
#define DEPTH_CELL_F(d, zmin, scale) (((d) - (zmin)) * (scale))

__kernel void tile_bounds(BOUNDS_ARG_LIST(ARG_PARAM, ARG_COMMA)) {
  const int tiles_x = (width - 1) / CULL_TILE + 1, tiles_y = (height - 1) / CULL_TILE + 1;
  const size_t item = get_global_id(0);
  if (item >= (size_t)tiles_x * (size_t)tiles_y) return;
  const int tile = (int)item;
  const int x0 = (tile % tiles_x) * CULL_TILE, y0 = (tile / tiles_x) * CULL_TILE;
  const int x1 = min(x0 + CULL_TILE, width), y1 = min(y0 + CULL_TILE, height);
  CHANNELS_OF(py, pz);
  CHANNELS_OF(ny, nz);
  const float3 e_hi = eye_hi.xyz, e_lo = eye_lo.xyz;
  // Each pixel's distance from the eye (-1: background), for the cells' pass after the range.
  float dist[CULL_TILE * CULL_TILE];
  // FLT_MAX rather than infinities: the fast mode's finite-math-only may assume no infinity.
  float3 lo = (float3)(FLT_MAX), hi = (float3)(-FLT_MAX);
  int pixels = 0;
  float zmin = FLT_MAX, zmax = -FLT_MAX;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const size_t i = (size_t)y * (size_t)width + (size_t)x;
#if POSITION_FROM == 0
      const float3 p = (float3)(GLOAD1(GAT(i), px), GLOAD1(GAT(i), py), GLOAD1(GAT(i), pz));
      const bool depth_bg = false;
#else
      // Position from depth: the shading kernel's operations, one pixel at a time (gbuffer.cl).
      float rh[16], rl[16];
      vstore16(recon_hi, 0, rh);
      vstore16(recon_lo, 0, rl);
      const float z = GLOAD1(GAT(i), px);
      float3 p;
      DEPTH_POSITION(float, z, (float)x, (float)(y + row0), (float)width, (float)frame_height, rh, rl, eye_hi, eye_lo,
                     p.x, p.y, p.z);
      const bool depth_bg = DEPTH_BACKGROUND(float, z);
#endif
#if OCT_NORMALS
      // A finite pair is a surface's normal (the encoding has no zero); the test below needs
      // only that.
      const float3 n = (float3)(GLOAD1(GAT(i), nx), GLOAD1(GAT(i), ny), 1.0f);
#else
      const float3 n = (float3)(GLOAD1(GAT(i), nx), GLOAD1(GAT(i), ny), GLOAD1(GAT(i), nz));
#endif
      // SPEC s.1's background: no light reaches it, so it does not widen the box.
      const bool background = !(FINITE1(p.x) && FINITE1(p.y) && FINITE1(p.z) && FINITE1(n.x) &&
                                FINITE1(n.y) && FINITE1(n.z)) ||
                              (n.x == 0.0f && n.y == 0.0f && n.z == 0.0f) || depth_bg;
      const int k = (y - y0) * CULL_TILE + (x - x0);
      dist[k] = -1.0f;
      if (background) continue;
      lo = fmin(lo, p);
      hi = fmax(hi, p);
      ++pixels;
      const float3 v = (p - e_hi) - e_lo;
      const float d = sqrt(fma(v.x, v.x, fma(v.y, v.y, v.z * v.z)));
      dist[k] = d;
      zmin = fmin(zmin, d);
      zmax = fmax(zmax, d);
    }
  }
  // One cell where the range is within rounding of its distance: the cells would not separate
  // anything there, and the scale stays far from float's limits.
  const float scale = zmax - zmin > 1e-6f * zmax ? (float)CULL_CELLS / (zmax - zmin) : 0.0f;
  uint cells = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const float d = dist[(y - y0) * CULL_TILE + (x - x0)];
      if (d < 0.0f) continue;
      cells |= 1u << min((int)DEPTH_CELL_F(d, zmin, scale), CULL_CELLS - 1);
    }
  }
  __global float* b = bounds + CULL_BOX_FLOATS * tile;
  b[0] = lo.x, b[1] = lo.y, b[2] = lo.z, b[3] = hi.x, b[4] = hi.y, b[5] = hi.z;
  heads[CULL_HEAD_INTS * tile + H_PIXELS] = pixels;
  b[6] = zmin, b[7] = zmax, b[8] = scale;
  heads[CULL_HEAD_INTS * tile + H_CELLS] = (int)cells;
}

// Per tile, a header of CULL_HEAD_INTS ints (layout.h's H_ slots) and its lists in one buffer:
//   fill 0: heads[H_POINTS], heads[H_SPOTS] = the point lights and spots that reach the tile
//   tile_offsets: heads[H_OFFSET] = the sum of the counts of the tiles before it
//   fill 1: lists + heads[H_OFFSET]: the point lights' indices, then the spots', each in light
//           order; the counts written again as filled (never past the room counted).
//
// `planes` holds, each padded to a multiple of 16 (renderer.cpp pads with lights that reach
// nothing): the point lights' x, y, z and 1/reach (0: no reach) as four planes of n_point
// rounded up, then the spots' x, y, z, 1/reach, D.x, D.y, D.z, cos w and sin w as nine planes
// of n_spot rounded up. A reach is a light's range, or the distance its --light-cutoff budget
// gives (renderer.cpp); w is the spot's cutoff widened by the kernel's rounding of its cone
// test (renderer.cpp), so that a spot the cone test leaves out adds exactly +0.
//
// The frame's statistics (the fill pass's) go to the shading kernel's counter lines (layout.h's
// C_ slots) of line tile & (COUNTER_LINES - 1).

// Keeps lights whose sphere of radius `reach` reaches the box [lo, hi]: the distance from the
// light to the box, less a slack for the rounding of the light's and the box's coordinates
// (each within 2^-23 of their size) and of the length (a few ulp), against the reach with
// 1e-5 to spare, so the shading kernel's q = d^2 / r^2 is at least 1 wherever a light is left
// out.
inline int16 sphere_reaches(float3 lo, float3 hi, float box_size, float16 qx, float16 qy, float16 qz,
                            float16 inv_r) {
  const float16 ox = fmax(fmax(lo.x - qx, qx - hi.x), 0.0f), oy = fmax(fmax(lo.y - qy, qy - hi.y), 0.0f);
  const float16 oz = fmax(fmax(lo.z - qz, qz - hi.z), 0.0f);
  const float16 dist = sqrt(fma(ox, ox, fma(oy, oy, oz * oz)));
  const float16 q_size = fmax(fmax(fabs(qx), fabs(qy)), fabs(qz));
  const float16 slack = 4e-7f * (q_size + box_size);
  return (inv_r == 0.0f) | ((dist - slack) * inv_r <= 1.0f + 1e-5f);
}

// A tile's depth cells (tile_bounds).
typedef struct {
  float zmin, zmax, scale;
  uint cells;
  float3 e_hi, e_lo;
  float slack;  // the rounding of the pixels' distances and the eye's, 2e-6 (box size + eye size)
} TileDepth;

// Keeps lights whose depth interval, their distance from the eye plus or minus the reach (with
// the sphere test's 1e-5 and a slack for the rounding of both distances, several ulp of the
// coordinates' sizes), meets a cell of the tile's that holds a surface pixel. The interval's
// ends go to cells a ten-thousandth of a cell wider, so that a pixel's distance inside the
// interval is in its cells whatever rounding the two kernels' cell arithmetic differs by.
inline int16 depth_meets(const TileDepth* t, float16 qx, float16 qy, float16 qz, float16 inv_r) {
  const float16 vx = (qx - t->e_hi.x) - t->e_lo.x, vy = (qy - t->e_hi.y) - t->e_lo.y;
  const float16 vz = (qz - t->e_hi.z) - t->e_lo.z;
  const float16 dq = sqrt(fma(vx, vx, fma(vy, vy, vz * vz)));
  const float16 q_size = fmax(fmax(fabs(qx), fabs(qy)), fabs(qz));
  const float16 r = (1.0f + 1e-5f) / fmax(inv_r, 1e-30f) + t->slack + 2e-6f * q_size;
  const float16 z0 = dq - r, z1 = dq + r;
  const int16 overlaps = (z1 >= t->zmin) & (z0 <= t->zmax);
  const float16 f0 = DEPTH_CELL_F(fmax(z0, t->zmin), t->zmin, t->scale) - 1e-4f;
  const float16 f1 = DEPTH_CELL_F(fmin(z1, t->zmax), t->zmin, t->scale) + 1e-4f;
  const int16 c0 = convert_int16(fmax(f0, 0.0f)), c1 = convert_int16(fmin(f1, (float)(CULL_CELLS - 1)));
  const uint16 span =
      ((uint16)(0xFFFFFFFFu) >> as_uint16((CULL_CELLS - 1) - c1)) & ((uint16)(0xFFFFFFFFu) << as_uint16(c0));
  return (inv_r == 0.0f) | (overlaps & ((span & (uint16)(t->cells)) != (uint16)(0u)));
}

// Counts the lanes of `keep` (lights first + k, those below n), appending them to `list` where
// `fill`, up to `room` entries; returns the new count, which the fill pass never lets pass room.
inline int append(int16 keep, int first, int n, int count, int fill, int room, __global int* list) {
  int r[16];
  vstore16(keep, 0, r);
  for (int k = 0; k < 16; ++k) {
    if (r[k] && first + k < n) {
      if (fill) {
        if (count >= room) break;
        list[count] = first + k;
      }
      ++count;
    }
  }
  return count;
}

// A tile's tests of 16 lights (point lights first + 0 .. 15, or spots).
typedef struct {
  float3 lo, hi, c;  // the box, its centre
  float box_size, R;  // its largest coordinate, its bounding sphere's radius
  TileDepth depth;
} TileTest;

inline int16 point_group(const TileTest* t, __global const float* planes, int padded, int i) {
  const float16 qx = vload16(0, planes + i), qy = vload16(0, planes + padded + i);
  const float16 qz = vload16(0, planes + 2 * padded + i), inv_r = vload16(0, planes + 3 * padded + i);
  const int16 keep = sphere_reaches(t->lo, t->hi, t->box_size, qx, qy, qz, inv_r);
  if (!any(keep)) return keep;  // int16 whatever LANES is
  return keep & depth_meets(&t->depth, qx, qy, qz, inv_r);
}

// Spots: the sphere as for point lights, and the cone. The box's bounding sphere (centre c,
// radius R) is outside the cone of half-angle w when the distance from c to the cone's
// surface, |V| sin(theta - w) = y cos w - x sin w with V = c - Q, x = V.D, y = |V x D|,
// passes R: true for any w up to 180 degrees (beyond the apex it underestimates the distance,
// which only keeps more). y is taken as |V x D|, not sqrt(|V|^2 - x^2), which cancels.
inline int16 spot_group(const TileTest* t, __global const float* sp, int padded, int i) {
  const float16 qx = vload16(0, sp + i), qy = vload16(0, sp + padded + i);
  const float16 qz = vload16(0, sp + 2 * padded + i), inv_r = vload16(0, sp + 3 * padded + i);
  const float16 dx = vload16(0, sp + 4 * padded + i), dy = vload16(0, sp + 5 * padded + i);
  const float16 dz = vload16(0, sp + 6 * padded + i), cos_w = vload16(0, sp + 7 * padded + i);
  const float16 sin_w = vload16(0, sp + 8 * padded + i);
  const float16 vx = t->c.x - qx, vy = t->c.y - qy, vz = t->c.z - qz;
  const float16 x = fma(vx, dx, fma(vy, dy, vz * dz));
  const float16 cx = fma(vy, dz, -vz * dy), cy = fma(vz, dx, -vx * dz), cz = fma(vx, dy, -vy * dx);
  const float16 y = sqrt(fma(cx, cx, fma(cy, cy, cz * cz)));
  const float16 q_size = fmax(fmax(fabs(qx), fabs(qy)), fabs(qz));
  const float16 slack = 2e-6f * (q_size + t->box_size);
  const int16 in_cone = fma(y, cos_w, -x * sin_w) - slack <= t->R;
  const int16 keep = sphere_reaches(t->lo, t->hi, t->box_size, qx, qy, qz, inv_r) & in_cone;
  if (!any(keep)) return keep;
  return keep & depth_meets(&t->depth, qx, qy, qz, inv_r);
}

// Blocks of CULL_BLOCK x CULL_BLOCK tiles: the box around their tiles' boxes, and a bit per
// group of 16 lights (point lights' groups, then the spots') where the sphere test keeps any of
// them for that box. A light the test keeps for a tile it keeps for the tile's block (the
// block's box holds the tile's, so its distance is no longer and its slack no smaller), so the
// count pass tests only the marked groups and lists the same lights.
__kernel void block_marks(BLOCK_ARG_LIST(ARG_PARAM, ARG_COMMA)) {
  const int blocks_x = (tiles_x - 1) / CULL_BLOCK + 1, blocks_y = (tiles_y - 1) / CULL_BLOCK + 1;
  const size_t item = get_global_id(0);
  if (item >= (size_t)blocks_x * (size_t)blocks_y) return;
  const int block = (int)item;
  const int tx0 = (block % blocks_x) * CULL_BLOCK, ty0 = (block / blocks_x) * CULL_BLOCK;
  float3 lo = (float3)(FLT_MAX), hi = (float3)(-FLT_MAX);
  for (int ty = ty0; ty < min(ty0 + CULL_BLOCK, tiles_y); ++ty) {
    for (int tx = tx0; tx < min(tx0 + CULL_BLOCK, tiles_x); ++tx) {
      __global const float* b = bounds + CULL_BOX_FLOATS * (ty * tiles_x + tx);
      lo = fmin(lo, (float3)(b[0], b[1], b[2]));
      hi = fmax(hi, (float3)(b[3], b[4], b[5]));
    }
  }
  const int padded_point = (n_point + CULL_PAD - 1) / CULL_PAD * CULL_PAD;
  const int padded_spot = (n_spot + CULL_PAD - 1) / CULL_PAD * CULL_PAD;
  __global const float* sp = planes + CULL_POINT_PLANES * padded_point;
  const int point_groups = padded_point / 16, all_groups = point_groups + padded_spot / 16;
  __global uint* marks = groups + (size_t)block * (size_t)((all_groups + 31) / 32);
  const bool empty = !(lo.x <= hi.x);  // no surface pixel in the block: nothing to mark
  const float box_size =
      fmax(fmax(fmax(fabs(lo.x), fabs(lo.y)), fabs(lo.z)), fmax(fmax(fabs(hi.x), fabs(hi.y)), fabs(hi.z)));
  uint word = 0;
  for (int g = 0; g < all_groups; ++g) {
    if (!empty) {
      __global const float* q = g < point_groups ? planes + 16 * g : sp + 16 * (g - point_groups);
      const int padded = g < point_groups ? padded_point : padded_spot;
      const float16 qx = vload16(0, q), qy = vload16(0, q + padded), qz = vload16(0, q + 2 * padded);
      const float16 inv_r = vload16(0, q + 3 * padded);
      if (any(sphere_reaches(lo, hi, box_size, qx, qy, qz, inv_r))) word |= 1u << (g & 31);
    }
    if ((g & 31) == 31 || g == all_groups - 1) {
      marks[g / 32] = word;
      word = 0;
    }
  }
}

// The count pass tests the groups of 16 lights its block marked (block_marks) and marks those
// it keeps any of in the tile's bits of `groups` (the point lights' groups, then the spots');
// the fill pass tests the tile's marked groups alone, in ascending order, with the same code and
// so the same outcome.
__kernel void tile_lights(LISTS_ARG_LIST(ARG_PARAM, ARG_COMMA)) {
  const size_t item = get_global_id(0);
  if (item >= (size_t)n_tiles) return;
  const int tile = (int)item;
  __global const float* b = bounds + CULL_BOX_FLOATS * tile;
  __global int* head = heads + CULL_HEAD_INTS * tile;
  TileTest t;
  t.lo = (float3)(b[0], b[1], b[2]), t.hi = (float3)(b[3], b[4], b[5]);
  if (!(t.lo.x <= t.hi.x)) {  // no surface pixel: nothing is shaded here
    head[H_POINTS] = head[H_SPOTS] = 0;
    return;
  }
  t.box_size = fmax(fmax(fmax(fabs(t.lo.x), fabs(t.lo.y)), fabs(t.lo.z)),
                    fmax(fmax(fabs(t.hi.x), fabs(t.hi.y)), fabs(t.hi.z)));
  t.c = 0.5f * (t.lo + t.hi);
  t.R = 0.5f * length(t.hi - t.lo) * (1.0f + 1e-6f);
  t.depth.zmin = b[6], t.depth.zmax = b[7], t.depth.scale = b[8];
  t.depth.cells = (uint)head[H_CELLS];
  t.depth.e_hi = eye_hi.xyz, t.depth.e_lo = eye_lo.xyz;
  t.depth.slack = 2e-6f * (t.box_size + fmax(fmax(fabs(eye_hi.x), fabs(eye_hi.y)), fabs(eye_hi.z)));
  const int padded_point = (n_point + CULL_PAD - 1) / CULL_PAD * CULL_PAD;
  const int padded_spot = (n_spot + CULL_PAD - 1) / CULL_PAD * CULL_PAD;
  __global const float* sp = planes + CULL_POINT_PLANES * padded_point;
  const int point_groups = padded_point / 16, all_groups = point_groups + padded_spot / 16;
  __global uint* marks = groups + (size_t)tile * (size_t)((all_groups + 31) / 32);
  int n = 0, m = 0;
  const int words = (all_groups + 31) / 32;
  if (!fill) {
    const int blocks_x = (tiles_x - 1) / CULL_BLOCK + 1;
    const int block = (tile / tiles_x) / CULL_BLOCK * blocks_x + (tile % tiles_x) / CULL_BLOCK;
    __global const uint* coarse = block_groups + (size_t)block * (size_t)words;
    for (int w = 0; w < words; ++w) {
      uint word = 0;
      for (uint bits = coarse[w]; bits != 0; bits &= bits - 1) {
        const int j = 31 - (int)clz(bits & (0u - bits)), g = 32 * w + j;
        const int16 keep = g < point_groups ? point_group(&t, planes, padded_point, 16 * g)
                                            : spot_group(&t, sp, padded_spot, 16 * (g - point_groups));
        if (!any(keep)) continue;
        word |= 1u << j;
        if (g < point_groups)
          n = append(keep, 16 * g, n_point, n, 0, 0, lists);
        else
          m = append(keep, 16 * (g - point_groups), n_spot, m, 0, 0, lists);
      }
      marks[w] = word;
    }
  } else {
    // Within the room its count pass found, from the tile's offset.
    const int room = head[H_POINTS] + head[H_SPOTS];
    __global int* list = lists + head[H_OFFSET];
    for (int w = 0; w < words; ++w) {
      for (uint bits = marks[w]; bits != 0; bits &= bits - 1) {
        const int g = 32 * w + (31 - (int)clz(bits & (0u - bits)));
        if (g < point_groups) {
          n = append(point_group(&t, planes, padded_point, 16 * g), 16 * g, n_point, n, 1, room, list);
        } else {
          const int i = 16 * (g - point_groups);
          m = append(spot_group(&t, sp, padded_spot, i), i, n_spot, m, 1, room - n, list + n);
        }
      }
    }
  }

  head[H_POINTS] = n;
  head[H_SPOTS] = m;
  if (!fill) return;
  __global int* line = counters + COUNTER_STRIDE * (tile & (COUNTER_LINES - 1));
  atomic_add(&line[C_LISTED], n + m);
  atomic_add(&line[C_SURFACE_TILES], 1);
  atomic_max(&line[C_FEWEST], C_FEWEST_BIAS - (n + m));
  atomic_max(&line[C_MOST], n + m);
  const int pixels = head[H_PIXELS];
  // Fewer than 2^24 lights (layout.h) times at most 256 pixels: within 32 bits unsigned.
  const uint shaded = (uint)(n + m) * (uint)pixels;
  atomic_add(&line[C_SURFACE_PIXELS], pixels);
  // In two parts, the low 16 bits and the rest, each a sum that stays within 31 bits over a
  // line's tiles, with no branch on an atomic's result.
  atomic_add(&line[C_SHADED_LO], (int)(shaded & 0xffffu));
  atomic_add(&line[C_SHADED_HI], (int)(shaded >> 16));
}

// The tiles' offsets: an exclusive prefix sum of their counts, in one work-group of up to
// CULL_SCAN_GROUP work-items, each summing a run of consecutive tiles; the total goes to
// heads[CULL_HEAD_INTS n_tiles] for the host, which sizes the list buffer by it before the fill.
// The list buffer stays below 2^31 entries (the host's slices keep a slice's worst case there).
__kernel void tile_offsets(SCAN_ARG_LIST(ARG_PARAM, ARG_COMMA)) {
  __local int part[CULL_SCAN_GROUP];
  const int g = (int)get_local_size(0), k = (int)get_local_id(0);
  const int run = (n_tiles + g - 1) / g;
  const int t0 = min(k * run, n_tiles), t1 = min(t0 + run, n_tiles);
  int sum = 0;
  for (int t = t0; t < t1; ++t) sum += heads[CULL_HEAD_INTS * t + H_POINTS] + heads[CULL_HEAD_INTS * t + H_SPOTS];
  part[k] = sum;
  barrier(CLK_LOCAL_MEM_FENCE);
  if (k == 0) {
    int total = 0;
    for (int j = 0; j < g; ++j) {
      const int c = part[j];
      part[j] = total;
      total += c;
    }
    heads[CULL_HEAD_INTS * n_tiles] = total;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  int offset = part[k];
  for (int t = t0; t < t1; ++t) {
    __global int* h = heads + CULL_HEAD_INTS * t;
    h[H_OFFSET] = offset;
    offset += h[H_POINTS] + h[H_SPOTS];
  }
}
