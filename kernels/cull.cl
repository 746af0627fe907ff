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
// their loops are 16 pixels (a tile's row) or 16 lights wide, and they cost a fraction of one
// light's pass over the frame. Their helpers are always inlined (ALWAYS_INLINE): left to
// itself, PoCL's compiler called row_segment, row_surface and point_group out of line, with
// their 16-lane vectors passed through the stack (`perf`: row_segment took as long as the rest
// of tile_bounds).

// The depth cell of a distance d in [zmin, zmax]: the same operations in tile_bounds (a
// pixel's) and tile_lights (a light interval's ends, widened there by a fraction of a cell for
// any rounding the two kernels' code may not share).
#define DEPTH_CELL_F(d, zmin, scale) (((d) - (zmin)) * (scale))

// A tile row's 16 values of plane p from pixel i on, `count` of them in the frame (the lanes
// past them repeat the last one; the caller leaves them out).
inline ALWAYS_INLINE float16 row_plane(__global const gplane* restrict p, size_t i, int count) {
#if GSTRIDE == 1
#if HALF_GBUFFER
  if (count == CULL_TILE) return vload_half16(0, p + i);
#else
  if (count == CULL_TILE) return vload16(0, p + i);
#endif
#endif
  float a[CULL_TILE];
  for (int k = 0; k < CULL_TILE; ++k) a[k] = GLOAD1(GAT(i + (size_t)min(k, count - 1)), p);
  return vload16(0, a);
}

// Reductions of 16 lanes: the halves folded, four steps; lane by lane with -DNO_VECTOR_REDUCE=1,
// since oclgrind 21.10 takes a vector's .hi half as uninitialised (packet.cl's count_lanes).
#define OR_OP(a, b) ((a) | (b))
#define ADD_OP(a, b) ((a) + (b))
#if defined(NO_VECTOR_REDUCE) && NO_VECTOR_REDUCE
#define REDUCE16(T, v, OP)                          \
  T a_[16];                                         \
  vstore16(v, 0, a_);                               \
  T r_ = a_[0];                                     \
  for (int k_ = 1; k_ < 16; ++k_) r_ = OP(r_, a_[k_]); \
  return r_
#else
#define REDUCE16(T, v, OP)                           \
  const CLS_CAT(T, 8) a_ = OP((v).lo, (v).hi);       \
  const CLS_CAT(T, 4) b_ = OP(a_.lo, a_.hi);         \
  const CLS_CAT(T, 2) c_ = OP(b_.lo, b_.hi);         \
  return OP(c_.x, c_.y)
#endif
inline ALWAYS_INLINE float min16(float16 v) { REDUCE16(float, v, fmin); }
inline ALWAYS_INLINE float max16(float16 v) { REDUCE16(float, v, fmax); }
inline ALWAYS_INLINE uint or16(uint16 v) { REDUCE16(uint, v, OR_OP); }
inline ALWAYS_INLINE uint sum16(uint16 v) { REDUCE16(uint, v, ADD_OP); }
#define float16_SUFFIX 16  // FINITE_T (gbuffer.cl) on a row

// The lanes of a 16-lane comparison (each 0 or -1) as 16 bits, lane k in bit k: on AVX-512 the
// mask register the comparison already is (vpmovd2m), elsewhere the bits ORed over the lanes.
#if defined(__AVX512F__) && defined(__has_builtin) && !(defined(NO_VECTOR_REDUCE) && NO_VECTOR_REDUCE)
#if __has_builtin(__builtin_ia32_cvtd2mask512)
typedef int cls_v16si __attribute__((vector_size(64)));
#define LANE_BITS16(m) ((uint)__builtin_ia32_cvtd2mask512((cls_v16si)(m)))
#endif
#endif
#ifndef LANE_BITS16
#define LANE_BITS16(m)                                                                                \
  or16(select((uint16)(0u), (uint16)(1u) << (uint16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15), \
              (int16)(m)))
#endif

// Row y's positions from pixel x0 on (count of them in the frame) and its surface lanes: SPEC
// s.1's background (no light reaches it) and the lanes past the frame are not surface.
inline ALWAYS_INLINE int16 row_surface(__global const gplane* restrict px, __global const gplane* restrict py,
                                       __global const gplane* restrict pz, __global const gplane* restrict nx,
                                       __global const gplane* restrict ny, __global const gplane* restrict nz,
                                       int width, int x0, int y, int count, float4 eye_hi, float4 eye_lo,
                                       float16 recon_hi, float16 recon_lo, int row0, int frame_height, float16* p_x_out,
                                       float16* p_y_out, float16* p_z_out) {
  const int16 lane = (int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const size_t i = (size_t)y * (size_t)width + (size_t)x0;
  float16 p_x, p_y, p_z;
#if POSITION_FROM == 0
  p_x = row_plane(px, i, count), p_y = row_plane(py, i, count), p_z = row_plane(pz, i, count);
  const int16 depth_bg = (int16)(0);
#else
  // Position from depth: the shading kernel's operations, lane by lane (gbuffer.cl).
  float rh[16], rl[16];
  vstore16(recon_hi, 0, rh);
  vstore16(recon_lo, 0, rl);
  const float16 z = row_plane(px, i, count);
  const float16 xs = convert_float16((int16)(x0) + min(lane, count - 1)), ys = (float16)((float)(y + row0));
  DEPTH_POSITION(float16, z, xs, ys, (float)width, (float)frame_height, rh, rl, eye_hi, eye_lo, p_x, p_y, p_z);
  const int16 depth_bg = DEPTH_BACKGROUND(float16, z);
#endif
  const float16 n_x = row_plane(nx, i, count), n_y = row_plane(ny, i, count);
#if OCT_NORMALS
  // A finite pair is a surface's normal (the encoding has no zero); the test below needs only
  // that.
  const float16 n_z = (float16)(1.0f);
#else
  const float16 n_z = row_plane(nz, i, count);
#endif
  const int16 finite = FINITE_T(float16, p_x) & FINITE_T(float16, p_y) & FINITE_T(float16, p_z) &
                       FINITE_T(float16, n_x) & FINITE_T(float16, n_y) & FINITE_T(float16, n_z);
  const int16 background = (finite == 0) | ((n_x == 0.0f) & (n_y == 0.0f) & (n_z == 0.0f)) | depth_bg;
  *p_x_out = p_x, *p_y_out = p_y, *p_z_out = p_z;
  return (lane < count) & (background == 0);
}

// Software prefetch (x86 CPU devices, whose global pointers are plain addresses): a tile reads
// 16 rows of 6 planes, 96 lines of 64 bytes at a row's stride apart, and the next work-items'
// tiles read the lines after them. The hardware prefetcher keeps ahead of few of those streams,
// so each row's lines are fetched CULL_PF_AHEAD tiles ahead (docs/PERFORMANCE.md).
#ifndef CULL_PREFETCH
#if defined(__x86_64__)
#define CULL_PREFETCH 1
#else
#define CULL_PREFETCH 0
#endif
#endif
#ifndef CULL_PF_AHEAD
#define CULL_PF_AHEAD 2
#endif
inline ALWAYS_INLINE void prefetch_row(__global const gplane* px, __global const gplane* py, __global const gplane* pz,
                                       __global const gplane* nx, __global const gplane* ny, __global const gplane* nz,
                                       size_t i) {
#if CULL_PREFETCH
  const size_t j = i + (size_t)(CULL_PF_AHEAD * CULL_TILE);
  __builtin_prefetch((const void*)(size_t)(px + GAT(j)));
  __builtin_prefetch((const void*)(size_t)(py + GAT(j)));
  __builtin_prefetch((const void*)(size_t)(pz + GAT(j)));
  __builtin_prefetch((const void*)(size_t)(nx + GAT(j)));
  __builtin_prefetch((const void*)(size_t)(ny + GAT(j)));
  __builtin_prefetch((const void*)(size_t)(nz + GAT(j)));
#endif
}

// A row's segment (layout.h's planes from CULL_ROW_SEGMENT on): from A, its first surface
// pixel's position, to B, its last's, and e, the largest distance of its surface pixels from the
// segment, written at r, CULL_TILE floats apart. The row's pixels lie along the line where the row's plane of view meets the
// surface, so for a smooth surface e is small, and a light reaches none of them where its
// distance from the segment passes e and its reach (row_hits): a box around a slanted row, as
// the box test has, holds far more than the row. e is an upper bound: the distance is taken to
// a point of the segment (the nearest as rounded), and 4e-6 of the row's size covers its
// rounding (a few ulp of the coordinates). A row without a surface pixel writes zeros.
inline ALWAYS_INLINE void row_segment(float16 p_x, float16 p_y, float16 p_z, int16 surface, float3 row_lo,
                                      float3 row_hi, __global float* r) {
  const uint bits = LANE_BITS16(surface);
  float a[7] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f}, e = 0.0f;
  if (bits != 0u) {
    const int first = 31 - (int)clz(bits & (0u - bits)), last = 31 - (int)clz(bits);
    float xs[16], ys[16], zs[16];
    vstore16(p_x, 0, xs), vstore16(p_y, 0, ys), vstore16(p_z, 0, zs);
    const float3 A = (float3)(xs[first], ys[first], zs[first]);
    const float3 AB = (float3)(xs[last], ys[last], zs[last]) - A;
    const float l2 = dot(AB, AB);
    const float inv_l2 = l2 > 1e-30f ? 1.0f / l2 : 0.0f;
    const float16 ax = p_x - A.x, ay = p_y - A.y, az = p_z - A.z;
    const float16 t = clamp(fma(ax, AB.x, fma(ay, AB.y, az * AB.z)) * inv_l2, 0.0f, 1.0f);
    const float16 ox = fma(-t, AB.x, ax), oy = fma(-t, AB.y, ay), oz = fma(-t, AB.z, az);
    // The largest squared distance, then one square root (monotone and correctly rounded: the
    // same as the largest of the roots).
    const float16 dev2 = fma(ox, ox, fma(oy, oy, oz * oz));
    const float size = fmax(fmax(fmax(fabs(row_lo.x), fabs(row_lo.y)), fabs(row_lo.z)),
                            fmax(fmax(fabs(row_hi.x), fabs(row_hi.y)), fabs(row_hi.z)));
    // A segment or a deviation past float's range (a row spanning 1e38) bounds nothing: FLT_MAX
    // (not an infinity, for the fast mode's finite-math-only) keeps every light for the row.
    const float m = max16(select((float16)(0.0f), dev2, surface));
    e = l2 <= FLT_MAX && m <= FLT_MAX ? sqrt(m) * (1.0f + 1e-6f) + 4e-6f * size : FLT_MAX;
    a[0] = A.x, a[1] = A.y, a[2] = A.z, a[3] = AB.x, a[4] = AB.y, a[5] = AB.z, a[6] = inv_l2;
  }
  for (int c = 0; c < 7; ++c) r[c * CULL_TILE] = a[c];
  r[7 * CULL_TILE] = e;
}

// One work-item per tile, a row of 16 pixels at a time (as the shading kernel's packets).
__kernel void tile_bounds(BOUNDS_ARG_LIST(ARG_PARAM, ARG_COMMA)) {
  const int tiles_x = (width - 1) / CULL_TILE + 1, tiles_y = (height - 1) / CULL_TILE + 1;
  const size_t item = get_global_id(0);
  if (item >= (size_t)tiles_x * (size_t)tiles_y) return;
  const int tile = (int)item;
  const int x0 = (tile % tiles_x) * CULL_TILE, y0 = (tile / tiles_x) * CULL_TILE;
  const int x1 = min(x0 + CULL_TILE, width), y1 = min(y0 + CULL_TILE, height);
  const int count = x1 - x0;
  CHANNELS_OF(py, pz);
  CHANNELS_OF(ny, nz);
  // Each row's distances from the eye and its surface lanes, for the cells' pass after the range.
  float16 dist[CULL_TILE];
  int16 surface_of[CULL_TILE];
  float row_zmin[CULL_TILE], row_zmax[CULL_TILE];
  // FLT_MAX rather than infinities: the fast mode's finite-math-only may assume no infinity.
  float3 lo = (float3)(FLT_MAX), hi = (float3)(-FLT_MAX);
  int pixels = 0;
  float zmin = FLT_MAX, zmax = -FLT_MAX;
  __global float* b = bounds + CULL_BOX_FLOATS * tile;
  __global int* head = heads + CULL_HEAD_INTS * tile;
  for (int y = y0; y < y1; ++y) {
    prefetch_row(px, py, pz, nx, ny, nz, (size_t)y * (size_t)width + (size_t)x0);
    float16 p_x, p_y, p_z;
    const int16 surface = row_surface(px, py, pz, nx, ny, nz, width, x0, y, count, eye_hi, eye_lo, recon_hi, recon_lo,
                                      row0, frame_height, &p_x, &p_y, &p_z);
    // The row's box (CULL_ROW_BOX): the fill pass marks which rows each listed light reaches.
    const float16 big = (float16)(FLT_MAX), small = (float16)(-FLT_MAX);
    float3 row_lo = (float3)(min16(select(big, p_x, surface)), min16(select(big, p_y, surface)),
                             min16(select(big, p_z, surface)));
    float3 row_hi = (float3)(max16(select(small, p_x, surface)), max16(select(small, p_y, surface)),
                             max16(select(small, p_z, surface)));
    const int row_pixels = (int)popcount(LANE_BITS16(surface));
    const float16 vx = (p_x - eye_hi.x) - eye_lo.x, vy = (p_y - eye_hi.y) - eye_lo.y;
    const float16 vz = (p_z - eye_hi.z) - eye_lo.z;
    const float16 d = sqrt(fma(vx, vx, fma(vy, vy, vz * vz)));
    dist[y - y0] = d;
    surface_of[y - y0] = surface;
    row_zmin[y - y0] = min16(select(big, d, surface));
    row_zmax[y - y0] = max16(select(small, d, surface));
    zmin = fmin(zmin, row_zmin[y - y0]);
    zmax = fmax(zmax, row_zmax[y - y0]);
    lo = fmin(lo, row_lo);
    hi = fmax(hi, row_hi);
    pixels += row_pixels;
    // A row without a surface pixel keeps a box at the origin: its cells (none) leave it out.
    if (row_pixels == 0) row_lo = row_hi = (float3)(0.0f);
    __global float* r = b + CULL_ROW_BOX + (y - y0);
    r[0] = row_lo.x, r[CULL_TILE] = row_lo.y, r[2 * CULL_TILE] = row_lo.z;
    r[3 * CULL_TILE] = row_hi.x, r[4 * CULL_TILE] = row_hi.y, r[5 * CULL_TILE] = row_hi.z;
    row_segment(p_x, p_y, p_z, surface, row_lo, row_hi, r + CULL_ROW_SEGMENT * CULL_TILE);
    head[H_ROW_PIXELS + (y - y0)] = row_pixels;
  }
  // One cell where the range is within rounding of its distance: the cells would not separate
  // anything there, and the scale stays far from float's limits.
  const float scale = zmax - zmin > 1e-6f * zmax ? (float)CULL_CELLS / (zmax - zmin) : 0.0f;
  uint cells = 0;
  for (int y = y0; y < y1; ++y) {
    const float16 d = dist[y - y0];
    const int16 surface = surface_of[y - y0];
    const int16 c = min(convert_int16(DEPTH_CELL_F(fmax(d, zmin), zmin, scale)), CULL_CELLS - 1);
    cells |= or16(select((uint16)(0u), (uint16)(1u) << as_uint16(c), surface));
    // The row's own cells, of its own range (0 and one cell in a row without a surface pixel).
    const bool any_pixel = row_zmin[y - y0] <= row_zmax[y - y0];
    const float z0 = any_pixel ? row_zmin[y - y0] : 0.0f, z1 = any_pixel ? row_zmax[y - y0] : 0.0f;
    const float row_scale = z1 - z0 > 1e-6f * z1 ? (float)CULL_CELLS / (z1 - z0) : 0.0f;
    const int16 rc = min(convert_int16(DEPTH_CELL_F(fmax(d, z0), z0, row_scale)), CULL_CELLS - 1);
    head[H_ROW_CELLS + (y - y0)] = (int)or16(select((uint16)(0u), (uint16)(1u) << as_uint16(rc), surface));
    __global float* r = b + CULL_ROW_BOX + (y - y0);
    r[6 * CULL_TILE] = z0, r[7 * CULL_TILE] = z1, r[8 * CULL_TILE] = row_scale;
  }
  // Rows past the frame's last: no surface pixel.
  for (int y = y1; y < y0 + CULL_TILE; ++y) {
    __global float* r = b + CULL_ROW_BOX + (y - y0);
    for (int c = 0; c < CULL_ROW_PLANES; ++c) r[c * CULL_TILE] = 0.0f;
    head[H_ROW_PIXELS + (y - y0)] = 0;
    head[H_ROW_CELLS + (y - y0)] = 0;
  }
  b[0] = lo.x, b[1] = lo.y, b[2] = lo.z, b[3] = hi.x, b[4] = hi.y, b[5] = hi.z;
  head[H_PIXELS] = pixels;
  b[6] = zmin, b[7] = zmax, b[8] = scale;
  head[H_CELLS] = (int)cells;
}

// Per tile, a header of CULL_HEAD_INTS ints (layout.h's H_ slots) and its lists in one buffer:
//   fill 0: heads[H_POINTS], heads[H_SPOTS] = the point lights and spots that reach the tile
//   tile_offsets: heads[H_OFFSET] = the sum of the counts of the tiles before it
//   fill 1: lists + heads[H_OFFSET]: the point lights' indices, then the spots', each in light
//           order, then each entry's row mark (layout.h); the counts written again as filled
//           (never past the room counted).
//
// `planes` holds, each padded to a multiple of 16 (light_culler.cpp pads with lights that reach
// nothing): the point lights' x, y, z and 1/reach (0: no reach) as four planes of n_point
// rounded up, then the spots' x, y, z, 1/reach, D.x, D.y, D.z, cos w and sin w as nine planes
// of n_spot rounded up, then each group of 16's sphere (CULL_GROUP_FLOATS: group_misses). A
// reach is a light's range, or the distance its --light-cutoff budget gives (light_culler.cpp);
// w is the spot's cutoff widened by the kernel's rounding of its cone test (light_culler.cpp),
// so that a spot the cone test leaves out adds exactly +0.
//
// The frame's statistics (the fill pass's) go to the shading kernel's counter lines (layout.h's
// C_ slots) of line tile & (COUNTER_LINES - 1).

// Keeps lights whose sphere of radius `reach` reaches the box [lo, hi]: the distance from the
// light to the box, less a slack for the rounding of the light's and the box's coordinates
// (each within 2^-23 of their size) and of the length (a few ulp), against the reach with
// 1e-5 to spare, so the shading kernel's q = d^2 / r^2 is at least 1 wherever a light is left
// out.
inline ALWAYS_INLINE int16 sphere_reaches(float3 lo, float3 hi, float box_size, float16 qx, float16 qy, float16 qz,
                                          float16 inv_r) {
  const float16 ox = fmax(fmax(lo.x - qx, qx - hi.x), 0.0f), oy = fmax(fmax(lo.y - qy, qy - hi.y), 0.0f);
  const float16 oz = fmax(fmax(lo.z - qz, qz - hi.z), 0.0f);
  const float16 dist = sqrt(fma(ox, ox, fma(oy, oy, oz * oz)));
  const float16 q_size = fmax(fmax(fabs(qx), fabs(qy)), fabs(qz));
  const float16 slack = 4e-7f * (q_size + box_size);
  return (inv_r == 0.0f) | ((dist - slack) * inv_r <= 1.0f + 1e-5f);
}

// Whether the box [lo, hi] lies beyond a group's sphere (CULL_GROUP_FLOATS at gs: centre,
// radius; light_culler.cpp): then every light of the group fails sphere_reaches for it, since a
// light's distance to the box is at least the centre's less its own distance from the centre,
// which the radius holds with the light's reach. The slack, 1e-6 of the sizes involved, holds
// each light's own slack (4e-7 of its and the box's size) and this test's rounding.
inline ALWAYS_INLINE bool group_misses(float3 lo, float3 hi, float box_size, __global const float* gs) {
  const float cx = gs[0], cy = gs[1], cz = gs[2], R = gs[3];
  const float ox = fmax(fmax(lo.x - cx, cx - hi.x), 0.0f), oy = fmax(fmax(lo.y - cy, cy - hi.y), 0.0f);
  const float oz = fmax(fmax(lo.z - cz, cz - hi.z), 0.0f);
  const float dist = sqrt(fma(ox, ox, fma(oy, oy, oz * oz)));
  const float slack = 1e-6f * (fmax(fmax(fabs(cx), fabs(cy)), fabs(cz)) + fabs(R) + box_size);
  return dist - slack > R;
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
// The lights' depth intervals [z0, z1] go to *span, for the rows' test (row_hits).
typedef struct {
  float16 z0, z1;
} DepthSpan;
inline ALWAYS_INLINE int16 depth_meets(const TileDepth* t, float16 qx, float16 qy, float16 qz, float16 inv_r,
                                       DepthSpan* span_out) {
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
  span_out->z0 = z0, span_out->z1 = z1;
  return (inv_r == 0.0f) | (overlaps & ((span & (uint16)(t->cells)) != (uint16)(0u)));
}

// The lanes of `keep` as bits (bit k: light first + k), those below n only.
inline ALWAYS_INLINE uint kept_bits(int16 keep, int first, int n) {
  const uint bits = LANE_BITS16(keep);
  const int valid = n - first;
  return valid >= 16 ? bits : valid <= 0 ? 0u : bits & ((1u << valid) - 1u);
}

// Counts the lanes of `keep` (lights first + k, those below n).
inline ALWAYS_INLINE int count_kept(int16 keep, int first, int n, int count) {
  return count + (int)popcount(kept_bits(keep, first, n));
}

// A tile's rows (CULL_ROW_BOX): each row's box of surface positions, and its own depth cells
// (CULL_CELLS of its pixels' distances [zmin, zmax], as a tile's).
typedef struct {
  float16 lo_x, lo_y, lo_z, hi_x, hi_y, hi_z, zmin, zmax, scale;
  float16 a_x, a_y, a_z, ab_x, ab_y, ab_z, inv_l2, dev;  // the row's segment (row_segment)
  uint16 cells;  // 0: the row has no surface pixel
} TileRows;

// The rows of the tile that a listed light (at q, 1/reach inv_r, its depth interval [z0, z1])
// reaches, as a lane per row: the sphere test against the row's box, with the slack of the
// tile's box (whose largest coordinate bounds the row's), the same against the row's segment
// widened by its pixels' largest distance from it (row_segment), and the light's interval
// against the row's cells. A light left out of a row is left out by the tile's own argument
// (above) applied to the row's pixels, so the row's packets would take +0 from it. A light
// without a reach reaches every row with a surface pixel.
inline ALWAYS_INLINE int16 row_hits(const TileRows* r, float box_size, float qx, float qy, float qz, float inv_r,
                                    float z0, float z1) {
  const int16 surface = r->cells != (uint16)(0u);
  if (inv_r == 0.0f) return surface;
  const float16 ox = fmax(fmax(r->lo_x - qx, qx - r->hi_x), 0.0f), oy = fmax(fmax(r->lo_y - qy, qy - r->hi_y), 0.0f);
  const float16 oz = fmax(fmax(r->lo_z - qz, qz - r->hi_z), 0.0f);
  const float16 dist = sqrt(fma(ox, ox, fma(oy, oy, oz * oz)));
  const float q_size = fmax(fmax(fabs(qx), fabs(qy)), fabs(qz));
  const float slack = 4e-7f * (q_size + box_size);
  // The segment: a pixel p of the row lies within dev of it, so |q - p| >= dist(q, segment) -
  // dev. The distance is taken to the segment's point at the rounded t, which passes the nearest
  // point's distance by at most the rounding of t times |B - A| (a few ulp of |q - A|), and is
  // rounded itself: 4e-6 of the sizes holds both.
  const float16 sx = qx - r->a_x, sy = qy - r->a_y, sz = qz - r->a_z;
  const float16 t = clamp(fma(sx, r->ab_x, fma(sy, r->ab_y, sz * r->ab_z)) * r->inv_l2, 0.0f, 1.0f);
  const float16 wx = fma(-t, r->ab_x, sx), wy = fma(-t, r->ab_y, sy), wz = fma(-t, r->ab_z, sz);
  const float16 w2 = fma(wx, wx, fma(wy, wy, wz * wz));
  const float16 seg = sqrt(w2) - r->dev - 4e-6f * (q_size + box_size);
  // Left out by the segment only where its distance is a finite number past the reach: a
  // distance past float's range (a light 1e38 from the row's first pixel) or not a number (an
  // infinite B - A times t = 0) keeps the light, as the box test decides alone.
  const int16 seg_misses = (w2 <= FLT_MAX) & (seg * inv_r > 1.0f + 1e-5f);
  // The cells as depth_meets takes them, a row's in each lane.
  const int16 overlaps = (z1 >= r->zmin) & (z0 <= r->zmax);
  const float16 f0 = DEPTH_CELL_F(fmax(z0, r->zmin), r->zmin, r->scale) - 1e-4f;
  const float16 f1 = DEPTH_CELL_F(fmin(z1, r->zmax), r->zmin, r->scale) + 1e-4f;
  const int16 c0 = convert_int16(fmax(f0, 0.0f)), c1 = convert_int16(fmin(f1, (float)(CULL_CELLS - 1)));
  const uint16 span =
      ((uint16)(0xFFFFFFFFu) >> as_uint16((CULL_CELLS - 1) - c1)) & ((uint16)(0xFFFFFFFFu) << as_uint16(c0));
  return surface & ((dist - slack) * inv_r <= 1.0f + 1e-5f) & (seg_misses == 0) & overlaps &
         ((r->cells & span) != (uint16)(0u));
}

// Appends the lanes of `keep` (lights first + k, those below n; q: the first of their planes,
// `padded` apart) to `list` up to `room` entries, and each one's row mark (bit y: it reaches row
// y, row_hits) to `rows`; *row_lights counts per row the lights marked. Returns the new count,
// which never passes room.
inline ALWAYS_INLINE int append_rows(int16 keep, const DepthSpan* span, __global const float* q, int padded, int first,
                                     int n, int count, int room, __global int* list, __global ushort* rows,
                                     const TileRows* r, float box_size, int16* row_lights) {
  float z0[16], z1[16];
  vstore16(span->z0, 0, z0);
  vstore16(span->z1, 0, z1);
  // The kept lanes in ascending order, by their bits: one branch a kept light, not one a lane
  // whose outcome follows the tests.
  for (uint bits = kept_bits(keep, first, n); bits != 0; bits &= bits - 1) {
    if (count >= room) break;
    const int k = 31 - (int)clz(bits & (0u - bits));
    const int16 hit = row_hits(r, box_size, q[k], q[padded + k], q[2 * padded + k], q[3 * padded + k], z0[k], z1[k]);
    *row_lights -= hit;  // a lane of a comparison is -1 where it holds
    rows[count] = (ushort)LANE_BITS16(hit);
    list[count] = first + k;
    ++count;
  }
  return count;
}

// A tile's tests of 16 lights (point lights first + 0 .. 15, or spots).
typedef struct {
  float3 lo, hi, c;  // the box, its centre
  float box_size, R;  // its largest coordinate, its bounding sphere's radius
  TileDepth depth;
} TileTest;

inline ALWAYS_INLINE int16 point_group(const TileTest* t, __global const float* planes, int padded, int i,
                                       DepthSpan* span) {
  const float16 qx = vload16(0, planes + i), qy = vload16(0, planes + padded + i);
  const float16 qz = vload16(0, planes + 2 * padded + i), inv_r = vload16(0, planes + 3 * padded + i);
  const int16 keep = sphere_reaches(t->lo, t->hi, t->box_size, qx, qy, qz, inv_r);
  if (!any(keep)) return keep;  // int16 whatever LANES is
  return keep & depth_meets(&t->depth, qx, qy, qz, inv_r, span);
}

// Spots: the sphere as for point lights, and the cone. The box's bounding sphere (centre c,
// radius R) is outside the cone of half-angle w when the distance from c to the cone's
// surface, |V| sin(theta - w) = y cos w - x sin w with V = c - Q, x = V.D, y = |V x D|,
// passes R: true for any w up to 180 degrees (beyond the apex it underestimates the distance,
// which only keeps more). y is taken as |V x D|, not sqrt(|V|^2 - x^2), which cancels.
inline ALWAYS_INLINE int16 spot_group(const TileTest* t, __global const float* sp, int padded, int i, DepthSpan* span) {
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
  return keep & depth_meets(&t->depth, qx, qy, qz, inv_r, span);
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
  __global const float* spheres = sp + CULL_SPOT_PLANES * padded_spot;
  const int point_groups = padded_point / 16, all_groups = point_groups + padded_spot / 16;
  __global uint* marks = groups + (size_t)block * (size_t)((all_groups + 31) / 32);
  const bool empty = !(lo.x <= hi.x);  // no surface pixel in the block: nothing to mark
  const float box_size =
      fmax(fmax(fmax(fabs(lo.x), fabs(lo.y)), fabs(lo.z)), fmax(fmax(fabs(hi.x), fabs(hi.y)), fabs(hi.z)));
  uint word = 0;
  for (int g = 0; g < all_groups; ++g) {
    if (!empty && !group_misses(lo, hi, box_size, spheres + CULL_GROUP_FLOATS * g)) {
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
  __global const float* spheres = sp + CULL_SPOT_PLANES * padded_spot;
  const int point_groups = padded_point / 16, all_groups = point_groups + padded_spot / 16;
  __global uint* marks = groups + (size_t)tile * (size_t)((all_groups + 31) / 32);
  int n = 0, m = 0;
  const int words = (all_groups + 31) / 32;
  if (!fill) {
    const int blocks_x = (tiles_x - 1) / CULL_BLOCK + 1;
    const int block = (tile / tiles_x) / CULL_BLOCK * blocks_x + (tile % tiles_x) / CULL_BLOCK;
    __global const uint* coarse = block_groups + (size_t)block * (size_t)words;
    DepthSpan span;  // not needed here
    for (int w = 0; w < words; ++w) {
      uint word = 0;
      for (uint bits = coarse[w]; bits != 0; bits &= bits - 1) {
        const int j = 31 - (int)clz(bits & (0u - bits)), g = 32 * w + j;
        if (group_misses(t.lo, t.hi, t.box_size, spheres + CULL_GROUP_FLOATS * g)) continue;
        const int16 keep = g < point_groups ? point_group(&t, planes, padded_point, 16 * g, &span)
                                            : spot_group(&t, sp, padded_spot, 16 * (g - point_groups), &span);
        if (!any(keep)) continue;
        word |= 1u << j;
        if (g < point_groups)
          n = count_kept(keep, 16 * g, n_point, n);
        else
          m = count_kept(keep, 16 * (g - point_groups), n_spot, m);
      }
      marks[w] = word;
    }
    head[H_POINTS] = n;
    head[H_SPOTS] = m;
    return;
  }
  // Within the room its count pass found, from the tile's offset; the row marks after the
  // entries (CULL_LIST_INTS).
  const int room = head[H_POINTS] + head[H_SPOTS];
  __global int* list = lists + head[H_OFFSET];
  __global ushort* rows = (__global ushort*)(list + room);
  TileRows r;
  r.lo_x = vload16(0, b + CULL_ROW_BOX), r.lo_y = vload16(0, b + CULL_ROW_BOX + CULL_TILE);
  r.lo_z = vload16(0, b + CULL_ROW_BOX + 2 * CULL_TILE), r.hi_x = vload16(0, b + CULL_ROW_BOX + 3 * CULL_TILE);
  r.hi_y = vload16(0, b + CULL_ROW_BOX + 4 * CULL_TILE), r.hi_z = vload16(0, b + CULL_ROW_BOX + 5 * CULL_TILE);
  r.zmin = vload16(0, b + CULL_ROW_BOX + 6 * CULL_TILE), r.zmax = vload16(0, b + CULL_ROW_BOX + 7 * CULL_TILE);
  r.scale = vload16(0, b + CULL_ROW_BOX + 8 * CULL_TILE);
  __global const float* seg = b + CULL_ROW_BOX + CULL_ROW_SEGMENT * CULL_TILE;  // row_segment's order
  r.a_x = vload16(0, seg), r.a_y = vload16(1, seg), r.a_z = vload16(2, seg);
  r.ab_x = vload16(3, seg), r.ab_y = vload16(4, seg), r.ab_z = vload16(5, seg);
  r.inv_l2 = vload16(6, seg), r.dev = vload16(7, seg);
  r.cells = as_uint16(vload16(0, head + H_ROW_CELLS));
  int16 row_lights = (int16)(0);
  for (int w = 0; w < words; ++w) {
    for (uint bits = marks[w]; bits != 0; bits &= bits - 1) {
      const int g = 32 * w + (31 - (int)clz(bits & (0u - bits)));
      DepthSpan span = {(float16)(0.0f), (float16)(0.0f)};
      if (g < point_groups) {
        const int i = 16 * g;
        const int16 keep = point_group(&t, planes, padded_point, i, &span);
        n = append_rows(keep, &span, planes + i, padded_point, i, n_point, n, room, list, rows, &r, t.box_size,
                        &row_lights);
      } else {
        const int i = 16 * (g - point_groups);
        const int16 keep = spot_group(&t, sp, padded_spot, i, &span);
        m = append_rows(keep, &span, sp + i, padded_spot, i, n_spot, m, room - n, list + n, rows + n, &r, t.box_size,
                        &row_lights);
      }
    }
  }
  head[H_POINTS] = n;
  head[H_SPOTS] = m;
  __global int* line = counters + COUNTER_STRIDE * (tile & (COUNTER_LINES - 1));
  atomic_add(&line[C_LISTED], n + m);
  atomic_add(&line[C_SURFACE_TILES], 1);
  atomic_max(&line[C_FEWEST], C_FEWEST_BIAS - (n + m));
  atomic_max(&line[C_MOST], n + m);
  const int pixels = head[H_PIXELS];
  // Each row's marked lights times its surface pixels: fewer than 2^24 lights (layout.h) times at
  // most 256 pixels, within 32 bits unsigned.
  const uint shaded = sum16(as_uint16(row_lights) * as_uint16(vload16(0, head + H_ROW_PIXELS)));
  atomic_add(&line[C_SURFACE_PIXELS], pixels);
  // In two parts, the low 16 bits and the rest, each a sum that stays within 31 bits over a
  // line's tiles, with no branch on an atomic's result.
  atomic_add(&line[C_SHADED_LO], (int)(shaded & 0xffffu));
  atomic_add(&line[C_SHADED_HI], (int)(shaded >> 16));
}

// The tiles' offsets: an exclusive prefix sum of their lists' ints (CULL_LIST_INTS of their
// counts), in one work-group of up to
// CULL_SCAN_GROUP work-items, each summing a run of consecutive tiles; the total goes to
// heads[CULL_HEAD_INTS n_tiles] for the host, which sizes the list buffer by it before the fill.
// The list buffer stays below 2^31 ints (the host's slices keep a slice's worst case there).
__kernel void tile_offsets(SCAN_ARG_LIST(ARG_PARAM, ARG_COMMA)) {
  __local int part[CULL_SCAN_GROUP];
  const int g = (int)get_local_size(0), k = (int)get_local_id(0);
  const int run = (n_tiles + g - 1) / g;
  const int t0 = min(k * run, n_tiles), t1 = min(t0 + run, n_tiles);
  int sum = 0;
  for (int t = t0; t < t1; ++t)
    sum += CULL_LIST_INTS(heads[CULL_HEAD_INTS * t + H_POINTS] + heads[CULL_HEAD_INTS * t + H_SPOTS]);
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
    offset += CULL_LIST_INTS(h[H_POINTS] + h[H_SPOTS]);
  }
}

// A statistics pass (Renderer::set_cull_efficiency), after a slice's shading and outside its
// timed kernels: per surface pixel, the lights that reach it, counted over its row's entries of
// its tile's list (which leave out no light that reaches a pixel of the row): a point light
// within its reach of the pixel, a spot also with the pixel inside its cone (both as the culling
// planes hold them: a range's own 1/r, the cutoff widened by the culling's 1e-5), a light
// without a reach everywhere. Summed into the counter lines' C_REACH_ slots.
__kernel void pixel_reach(REACH_ARG_LIST(ARG_PARAM, ARG_COMMA)) {
  const int tiles_x = (width - 1) / CULL_TILE + 1, tiles_y = (height - 1) / CULL_TILE + 1;
  const size_t item = get_global_id(0);
  if (item >= (size_t)tiles_x * (size_t)tiles_y) return;
  const int tile = (int)item;
  const int x0 = (tile % tiles_x) * CULL_TILE, y0 = (tile / tiles_x) * CULL_TILE;
  const int x1 = min(x0 + CULL_TILE, width), y1 = min(y0 + CULL_TILE, height);
  const int count = x1 - x0;
  CHANNELS_OF(py, pz);
  CHANNELS_OF(ny, nz);
  __global const int* head = heads + CULL_HEAD_INTS * tile;
  const int n = head[H_POINTS], m = head[H_SPOTS];
  __global const int* list = lists + head[H_OFFSET];
  __global const ushort* marks = (__global const ushort*)(list + n + m);
  const int padded_point = (n_point + CULL_PAD - 1) / CULL_PAD * CULL_PAD;
  const int padded_spot = (n_spot + CULL_PAD - 1) / CULL_PAD * CULL_PAD;
  __global const float* sp = planes + CULL_POINT_PLANES * padded_point;
  uint reached = 0;
  for (int y = y0; y < y1; ++y) {
    prefetch_row(px, py, pz, nx, ny, nz, (size_t)y * (size_t)width + (size_t)x0);
    float16 p_x, p_y, p_z;
    const int16 surface = row_surface(px, py, pz, nx, ny, nz, width, x0, y, count, eye_hi, eye_lo, recon_hi, recon_lo,
                                      row0, frame_height, &p_x, &p_y, &p_z);
    if (!any(surface)) continue;
    const uint bit = 1u << (y - y0);
    int16 lights = (int16)(0);
    for (int k = 0; k < n + m; ++k) {
      if ((marks[k] & bit) == 0u) continue;
      const bool spot = k >= n;
      const int padded = spot ? padded_spot : padded_point;
      __global const float* q = (spot ? sp : planes) + list[k];
      const float inv_r = q[3 * padded];
      const float16 vx = p_x - q[0], vy = p_y - q[padded], vz = p_z - q[2 * padded];
      const float16 d2 = fma(vx, vx, fma(vy, vy, vz * vz));
      int16 in = inv_r == 0.0f ? (int16)(-1) : d2 * (inv_r * inv_r) < 1.0f;
      // Inside the cone: the way from the spot to the pixel within w of its axis D.
      if (spot) in &= fma(vx, q[4 * padded], fma(vy, q[5 * padded], vz * q[6 * padded])) >= q[7 * padded] * sqrt(d2);
      lights -= in & surface;  // a lane of a comparison is -1 where it holds
    }
    reached += sum16(as_uint16(lights));
  }
  // Fewer than 2^24 lights times 256 pixels: within 32 bits unsigned; summed in two parts as the
  // fill pass's C_SHADED_ slots.
  __global int* line = counters + COUNTER_STRIDE * (tile & (COUNTER_LINES - 1));
  atomic_add(&line[C_REACH_LO], (int)(reached & 0xffffu));
  atomic_add(&line[C_REACH_HI], (int)(reached >> 16));
}
