// layout.h: the records the host writes and the kernels read, written once. This file is
// compiled both as OpenCL C (the kernels #include it) and as C++ (host/core/layout.hpp includes
// it inside namespace clshade::layout), so it holds only enumerators, one size macro, the
// kernels' parameter lists as X-macros, and the checks below: no types, no functions.
//
// Every scene array is float32 (an index, model id or flag is stored as a float holding a small
// integer, exact below 2^24); lights come sorted by type into three arrays of fixed-stride
// records. Positions are float pairs hi + lo of the scene's doubles (hi = fl(x), lo = fl(x - hi)):
// the kernels form Q - P as (hi - P) + lo.
#ifndef CLSHADE_LAYOUT_H
#define CLSHADE_LAYOUT_H

enum {
  // --- A point light: POINT_STRIDE floats ------------------------------------------------------
  LP_POS_HI = 0,      // [3] position, hi parts
  LP_POS_LO = 3,      // [3] position, lo parts
  // Intensity and attenuation are divided by a power of two 2^e, the values of f_att multiplied
  // by it (e = 0 for lights of ordinary size; device_scene.cpp's record_scale), so the product
  // of the two is Ip f_att.
  LP_IP = 6,          // [3] intensity Ip / 2^e (R, G, B)
  LP_ATT = 9,         // [3] attenuation c1, c2, c3, each / 2^e
  LP_F_CONST = 12,    // 2^e min(1 / c1, 1), f_att scaled where c2 = c3 = 0 (2^e where c1 = 0); -1: a gltf light
  LP_IS_CONST = 13,   // +2^e where c2 = c3 = 0 (f_att is LP_F_CONST), else -2^e; the magnitude bounds f_att
  // A gltf light (SPEC s.1's falloff "gltf") is written as c1 = c2 = 0, c3 = 1 with the bound
  // 1e4 (both in its scale 2^e), which is min(1 / d^2, 1e4) = 1 / max(d^2, 1e-4); LP_F_CONST = -1
  // marks it, for its window w_g = max(1 - (d/r)^4, 0), not squared. The kernels read the mark
  // only where the scene has a gltf light (HAS_GLTF); a lecture light's record is unchanged.
  LP_INV_RANGE = 14,  // 1 / range (0: no range, the window is 1)
  LP_INV_RANGE2 = 15, // 1 / range^2
  POINT_STRIDE = 16,

  // --- A spot light: a point light's record, then its cone: SPOT_STRIDE floats -----------------
  LS_DIR = 16,        // [3] unit travel direction D
  LS_T_CUT = 19,      // 1 - cos(cutoff) as 2 sin^2(cutoff / 2): inside where 1 - cos_a <= this
  LS_EXPONENT = 20,   // the cone's exponent
  // A gltf spot: LS_T_CUT is 1 - cos(outer), and its factor min(max(s (LS_T_CUT - t), 0), 1)^2
  // with t = 1 - cos_a is SPEC's min(max(cos_a s + o, 0), 1)^2; 0 for a lecture spot.
  LS_SLOPE = 21,      // s = 1 / max(1e-3, cos(inner) - cos(outer))
  SPOT_STRIDE = 24,

  // --- A directional light: DIRECTIONAL_STRIDE floats ------------------------------------------
  LD_L = 0,           // [3] unit direction toward the light, L = -D / |D|
  LD_IP = 3,          // [3] intensity
  DIRECTIONAL_STRIDE = 8,

  // --- A material: MAT_STRIDE floats -----------------------------------------------------------
  M_KA = 0,           // [3] ka
  M_KD = 3,           // [3] kd
  M_KS = 6,           // [3] ks
  M_S = 9,            // shininess s
  M_MODEL = 10,       // specular model id (SPEC_ below); SPEC_NONE where ks = 0
  M_TEX0 = 11,        // texture index of slot 0 (-1: none)
  M_TEX1 = 12,        // texture index of slot 1 (-1: none)
  M_MIX = 13,         // weight of slot 1: mix with both textures, 1 with slot 1 alone, else 0
  M_LIT = 14,         // 1 lit, 0 unlit (the output is T alone)
  M_INV_M2 = 15,      // Cook-Torrance: 1 / m^2
  M_CT_NORM = 16,     // Cook-Torrance: 1 / (pi m^2)
  M_F0 = 17,          // [3] Cook-Torrance: Fresnel reflectance at normal incidence
  M_CASE = 20,        // the light loop compiled for this material (0: shininess read at run time)
  // SPEC s.3's roles (-1: none; an unlit material's are written as none).
  M_LM_TEX = 21,      // light map: texture index
  M_LM_UV = 22,       // light map: its uv set, 0 or 1
  M_LM_STRENGTH = 23, // light map: strength
  M_PARAMS = 24,      // [8] a custom model's parameters (missing ones 0)
  M_NM_TEX = 32,      // normal or bump map: texture index
  M_NM_KIND = 33,     // ROLE_NORMAL or ROLE_BUMP
  M_NM_SCALE = 34,    // the map's scale
  M_NM_GREEN = 35,    // normal map: +1 for "+y", -1 for "-y"
  MAT_STRIDE = 40,
  ROLE_NORMAL = 1,
  ROLE_BUMP = 2,

  // --- Specular model ids (M_MODEL) ------------------------------------------------------------
  SPEC_NONE = 0,
  SPEC_PHONG = 1,
  SPEC_BLINN_PHONG = 2,
  SPEC_COOK_TORRANCE = 3,
  // A custom model: SPEC_CUSTOM + k for the scene's k-th model (in name order), whatever its ks.
  SPEC_CUSTOM = 4,
  MAX_CUSTOM_MODELS = 8,

  // --- A texture: an int4 (width, height, offset of its first float4 texel, flags) ---------------
  TEX_LINEAR = 1,     // flag: bilinear filter (else nearest)
  TEX_WRAP_SHIFT = 1, // flags >> TEX_WRAP_SHIFT & TEX_WRAP_MASK: the wrap mode
  TEX_WRAP_MASK = 3,
  TEX_REPEAT = 0,
  TEX_CLAMP = 1,
  TEX_MIRROR = 2,
  TEX_FLIP_Y = 8,     // flag: v is flipped (v' = 1 - v)

  // --- Light culling (cull.cl) -----------------------------------------------------------------
  CULL_TILE = 16,     // tiles of CULL_TILE x CULL_TILE pixels
  // A tile's box: lo.x, lo.y, lo.z, hi.x, hi.y, hi.z; then its surface pixels' distances from the
  // eye, zmin and zmax, and the depth cells' scale CULL_CELLS / (zmax - zmin) (0: one cell); from
  // CULL_ROW_BOX on, its rows' boxes and depth ranges as nine planes of CULL_TILE floats (lo.x of
  // rows 0 .. 15, lo.y, lo.z, hi.x, hi.y, hi.z, zmin, zmax, scale), then each row's segment from
  // its first surface pixel's position A to its last's, as A.x, A.y, A.z, (B - A).x, .y, .z,
  // 1 / |B - A|^2 (0 for a point) and the largest distance of a surface pixel from it: eight
  // planes more (cull.cl, row_hits). A row without a surface pixel has them all 0.
  CULL_ROW_BOX = 16,
  CULL_ROW_SEGMENT = 9,  // the first of the segment's planes, after the box's nine
  CULL_ROW_PLANES = CULL_ROW_SEGMENT + 8,
  CULL_BOX_FLOATS = CULL_ROW_BOX + CULL_ROW_PLANES * CULL_TILE,
  CULL_PAD = 16,      // the culling planes' light count is padded to a multiple of this (16-wide tests)
  // A tile's header: CULL_HEAD_INTS ints. Its lists are its point lights' indices from
  // H_OFFSET on, then its spots', each in ascending light order, then a 16-bit row mark per
  // entry, in the same order (bit y: the light reaches row y of the tile), packed two to an int:
  // CULL_LIST_INTS(entries) ints.
  CULL_HEAD_INTS = 5 + 2 * CULL_TILE,
  H_OFFSET = 0,       // the tile's first entry in the list buffer
  H_POINTS = 1,       // point lights listed
  H_SPOTS = 2,        // spots listed
  H_PIXELS = 3,       // the tile's surface pixels
  H_CELLS = 4,        // bit k: a surface pixel lies in depth cell k of [zmin, zmax] (CULL_CELLS cells)
  H_ROW_CELLS = 5,    // [CULL_TILE] each row's cells of its own [zmin, zmax] (0: no surface pixel in it)
  H_ROW_PIXELS = 5 + CULL_TILE, // [CULL_TILE] each row's surface pixels
  CULL_CELLS = 32,
  CULL_SCAN_GROUP = 64, // work-items of the list offsets' scan (one work-group)
  CULL_BLOCK = 4,     // blocks of CULL_BLOCK x CULL_BLOCK tiles mark the light groups their tiles test

  // --- The light sum (shade.cl) ------------------------------------------------------------------
  // Lights are summed in blocks of SUM_BLOCK consecutive indices of the scene's arrays, then the
  // blocks: at most (SUM_BLOCK - 1 + n / SUM_BLOCK) u of the total lost over n lights, against
  // (n - 1) u for the plain sum (host/tools/stability_cases.cpp states the bound from it).
  SUM_BLOCK = 64,

  // --- A frame's counters: COUNTER_LINES lines of COUNTER_STRIDE ints -----------------------------
  // Work-item (shading) or tile (culling) k adds to line k & (COUNTER_LINES - 1), so that the
  // device's threads do not fight over one cache line with their atomic adds.
  COUNTER_LINES = 64,
  COUNTER_STRIDE = 16,
  C_BACKGROUND = 0,   // background pixels
  C_BAD_MATERIAL = 1, // surface pixels whose material index is out of range
  C_LISTED = 2,       // culling: list entries, over the surface tiles
  C_SURFACE_TILES = 3,// culling: tiles with a surface pixel
  C_FEWEST = 4,       // culling: C_FEWEST_BIAS minus the fewest lights a surface tile's pixels take (max)
  C_MOST = 5,         // culling: the most lights a surface tile's pixels take (max)
  C_SHADED_LO = 6,    // culling: pixel-lights the lists give (a tile's lights times its surface
  C_SHADED_HI = 7,    //   pixels), summed as its low 16 bits and the rest (>> 16) apart
  C_SURFACE_PIXELS = 8,// culling: surface pixels of the listed tiles
  C_REACH_LO = 9,     // culling's statistics pass (pixel_reach): pixel-lights that reach, as C_SHADED_
  C_REACH_HI = 10,
  // The fewest lights are kept as a maximum (one atomic kind for both extremes) of this bias
  // minus the count; the bias passes any light count a buffer can hold.
  C_FEWEST_BIAS = 1 << 30,

  // --- Culling planes (renderer.cpp writes, cull.cl reads) ----------------------------------------
  // Planes of the lights padded to a multiple of 16: the point lights' x, y, z, 1/reach, then the
  // spots' x, y, z, 1/reach, D.x, D.y, D.z, cos w, sin w.
  CULL_POINT_PLANES = 4,
  CULL_SPOT_PLANES = 9,
  // After the planes, per group of 16 (the point lights' groups, then the spots'): a sphere that
  // holds every light's sphere of its reach, x, y, z, radius (FLT_MAX: a light without a reach).
  CULL_GROUP_FLOATS = 4,

  // --- Output formats (the shading kernel's out_format argument) ----------------------------------
  OUT_FLOAT4 = 0,     // float RGBA, 16 bytes a pixel
  OUT_HALF4 = 1,      // half RGBA (binary16, round to nearest even), 8 bytes; above 65504 clamped
  OUT_SRGB8 = 2,      // 8-bit RGBA, RGB sRGB-encoded, alpha linear, 4 bytes: the host's PNG bytes
  OUT_FLOAT4_BYTES = 16, OUT_HALF4_BYTES = 8, OUT_SRGB8_BYTES = 4  // a pixel's bytes in each
};

// The ints of a tile's lists of `entries` entries: the indices and their row marks (above).
#define CULL_LIST_INTS(entries) ((entries) + ((entries) + 1) / 2)

// --- The kernels' parameters ----------------------------------------------------------------------
// One list per kernel, in order: P(type, name) for each parameter, S() between two. entry.cl and
// cull.cl make the kernels' parameter lists of them (OpenCL C types); the host makes an
// enumerator per argument (host/core/layout.hpp: SA_name, BA_name, LA_name) and sets each
// argument by its enumerator, so the two sides cannot drift apart in order or count.
#define SHADE_ARG_LIST(P, S)                                                                                          \
  P(const int, n_pixels) S() P(__global const gplane* restrict, px) S() P(__global const gplane* restrict, py) S()   \
  P(__global const gplane* restrict, pz) S() P(__global const gplane* restrict, nx) S()                             \
  P(__global const gplane* restrict, ny) S() P(__global const gplane* restrict, nz) S()                             \
  P(__global const gplane* restrict, u0) S() P(__global const gplane* restrict, v0) S()                             \
  P(__global const gplane* restrict, u1) S() P(__global const gplane* restrict, v1) S()                             \
  P(__global const int* restrict, mat) S() P(__global uchar* restrict, out) S()                                     \
  P(__global const float* restrict, point_lights) S() P(const int, n_point_all) S()                                 \
  P(__global const float* restrict, directional_lights) S() P(const int, n_directional) S()                         \
  P(__global const float* restrict, spot_lights) S() P(const int, n_spot_all) S()                                   \
  P(__global const float* restrict, materials) S() P(const int, n_materials) S()                                    \
  P(__global const int4* restrict, tex_info) S() P(__global const float4* restrict, texels) S()                     \
  P(const float4, eye_hi) S() P(const float4, eye_lo) S() P(const float4, ambient) S()                              \
  P(const float4, background) S() P(__global int* restrict, counters) S() P(const int, width) S()                   \
  P(const int, culled) S() P(__global const int* restrict, tile_heads) S()                                          \
  P(__global const int* restrict, tile_lists) S()                                                                   \
  P(const int, out_format) S() P(__global const float* restrict, srgb_table) S() P(const float16, recon_hi) S()     \
  P(const float16, recon_lo) S() P(const int, row0) S() P(const int, frame_height) S()                           \
  P(__global const gplane* restrict, tx) S() P(__global const gplane* restrict, ty) S()                             \
  P(__global const gplane* restrict, tz) S() P(__global const gplane* restrict, tw)
// tile_bounds: each tile's box of surface positions.
#define BOUNDS_ARG_LIST(P, S)                                                                                         \
  P(const int, width) S() P(const int, height) S() P(__global const gplane* restrict, px) S()                       \
  P(__global const gplane* restrict, py) S() P(__global const gplane* restrict, pz) S()                             \
  P(__global const gplane* restrict, nx) S() P(__global const gplane* restrict, ny) S()                             \
  P(__global const gplane* restrict, nz) S() P(__global float* restrict, bounds) S()                                \
  P(__global int* restrict, heads) S() P(const float4, eye_hi) S()                                                  \
  P(const float4, eye_lo) S() P(const float16, recon_hi) S() P(const float16, recon_lo) S() P(const int, row0) S()  \
  P(const int, frame_height)
// tile_lights: each tile's count (fill 0) or lists (fill 1) of the lights that reach its box;
// `groups` a bit per group of 16 lights and tile, the groups the count pass kept any of;
// `block_groups` the tile's block's (block_marks), the only groups the count pass tests.
#define LISTS_ARG_LIST(P, S)                                                                                          \
  P(const int, n_tiles) S() P(__global const float* restrict, bounds) S()                                           \
  P(__global const float* restrict, planes) S() P(const int, n_point) S() P(const int, n_spot) S()                  \
  P(const float4, eye_hi) S() P(const float4, eye_lo) S() P(const int, fill) S()                                    \
  P(__global int* restrict, heads) S() P(__global uint* restrict, groups) S()                                        \
  P(__global const uint* restrict, block_groups) S() P(const int, tiles_x) S()                                      \
  P(__global int* restrict, lists) S() P(__global int* restrict, counters)
// block_marks: per block of CULL_BLOCK x CULL_BLOCK tiles, a bit per group of 16 lights that
// reaches the block's box.
#define BLOCK_ARG_LIST(P, S)                                                                                          \
  P(const int, tiles_x) S() P(const int, tiles_y) S() P(__global const float* restrict, bounds) S()                \
  P(__global const float* restrict, planes) S() P(const int, n_point) S() P(const int, n_spot) S()                  \
  P(__global uint* restrict, groups)
// pixel_reach: per surface pixel, the lights of its tile's list that reach it (a statistics pass).
#define REACH_ARG_LIST(P, S)                                                                                          \
  P(const int, width) S() P(const int, height) S() P(__global const gplane* restrict, px) S()                       \
  P(__global const gplane* restrict, py) S() P(__global const gplane* restrict, pz) S()                             \
  P(__global const gplane* restrict, nx) S() P(__global const gplane* restrict, ny) S()                             \
  P(__global const gplane* restrict, nz) S() P(const float4, eye_hi) S() P(const float4, eye_lo) S()                \
  P(const float16, recon_hi) S() P(const float16, recon_lo) S() P(const int, row0) S()                              \
  P(const int, frame_height) S() P(__global const int* restrict, heads) S()                                         \
  P(__global const int* restrict, lists) S() P(__global const float* restrict, planes) S()                          \
  P(const int, n_point) S() P(const int, n_spot) S() P(__global int* restrict, counters)
// tile_offsets: the tiles' list offsets, the prefix sum of their counts, and the total.
#define SCAN_ARG_LIST(P, S) P(const int, n_tiles) S() P(__global int* restrict, heads)

#ifdef __cplusplus
static_assert(LP_POS_LO == LP_POS_HI + 3 && LP_IP == LP_POS_LO + 3 && LP_ATT == LP_IP + 3 &&
                  LP_F_CONST == LP_ATT + 3 && LP_INV_RANGE2 < POINT_STRIDE,
              "point light fields overlap");
static_assert(LS_DIR >= POINT_STRIDE && LS_EXPONENT < LS_SLOPE && LS_SLOPE < SPOT_STRIDE,
              "a spot's record is a point's, then its cone");
static_assert(LD_IP == LD_L + 3 && LD_IP + 3 <= DIRECTIONAL_STRIDE, "directional light fields overlap");
static_assert(M_F0 + 3 <= M_CASE && M_CASE < M_LM_TEX && M_LM_STRENGTH < M_PARAMS && M_PARAMS + 8 <= M_NM_TEX &&
                  M_NM_GREEN < MAT_STRIDE,
              "material fields overlap");
static_assert((COUNTER_LINES & (COUNTER_LINES - 1)) == 0 && C_REACH_HI < COUNTER_STRIDE, "counter lines");
static_assert(SUM_BLOCK >= 1, "a block of the light sum holds at least one light");
static_assert(CULL_TILE == 16 && CULL_ROW_BOX >= 9, "a tile's rows are 16 lanes, its row marks 16 bits");
#endif

#endif  // CLSHADE_LAYOUT_H
