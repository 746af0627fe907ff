// entry.cl: the shade kernel's parameters, one definition for the float kernel (shade.cl) and the
// fp64 kernel (shade_fp64.cl), which the host launches with one argument list (renderer.cpp),
// and the kernel itself around a kernel file's per-packet function.
//
// A work-item shades PACKETS_PER_ITEM consecutive packets of LANES pixels (a schedule choice,
// KernelConfig::packets_per_item): several on a CPU, 1 on a GPU. On PoCL's CPU device a kernel
// with loops is a loop over the group's work-items whose private arrays live in per-work-item
// slots of one stack array; a group of one-packet items advances dozens of pointers to those
// slots per item, read-modify-writes that queue behind the image's stores, and its counters'
// atomic adds (each a full fence on x86) wait for those stores to drain. One item of many packets
// per group does neither: its arrays are plain locals, and its counts are summed in registers
// and added once (docs/PERFORMANCE.md, packets_per_item).

#include "layout.h"
#include "packet.cl"  // gplane

#define SHADE_PARAMS                                                                                                    \
  const int n_pixels, __global const gplane *restrict px, __global const gplane *restrict py,                         \
      __global const gplane *restrict pz, __global const gplane *restrict nx, __global const gplane *restrict ny,      \
      __global const gplane *restrict nz, __global const gplane *restrict u0, __global const gplane *restrict v0,      \
      __global const gplane *restrict u1, __global const gplane *restrict v1, __global const int *restrict mat,        \
      __global uchar *restrict out, __global const float *restrict point_lights, const int n_point_all,                \
      __global const float *restrict directional_lights, const int n_directional,                                      \
      __global const float *restrict spot_lights, const int n_spot_all, __global const float *restrict materials,      \
      const int n_materials, __global const int4 *restrict tex_info, __global const float4 *restrict texels,           \
      const float4 eye_hi, const float4 eye_lo, const float4 ambient, const float4 background,                         \
      __global int *restrict counters, const int width, const int culled, __global const int *restrict tile_counts,    \
      __global const int *restrict tile_lists, const int tile_stride, const int spot_offset, const int out_format,     \
      __global const float *restrict srgb_table, const float16 recon_hi, const float16 recon_lo, const int row0,       \
      const int frame_height
#define SHADE_ARGS                                                                                                      \
  n_pixels, px, py, pz, nx, ny, nz, u0, v0, u1, v1, mat, out, point_lights, n_point_all, directional_lights,           \
      n_directional, spot_lights, n_spot_all, materials, n_materials, tex_info, texels, eye_hi, eye_lo, ambient,       \
      background, counters, width, culled, tile_counts, tile_lists, tile_stride, spot_offset, out_format, srgb_table,  \
      recon_hi, recon_lo, row0, frame_height

// What a packet adds to the host's statistics: background pixels, and surface pixels whose
// material index is out of range (an error the host raises).
typedef struct {
  int background, bad_material;
} PacketCounts;

#ifndef PACKETS_PER_ITEM
#define PACKETS_PER_ITEM 1
#endif

// The kernel: packets [item PACKETS_PER_ITEM, (item + 1) PACKETS_PER_ITEM) by
// packet_fn(packet, &counts, SHADE_ARGS), which returns at once for a packet past the frame's last
// (the global size is padded). The counts go to one of COUNTER_LINES cache lines by work-item:
// with one shared line the threads' atomic adds bounced it between cores.
#define SHADE_KERNEL(packet_fn)                                                                                        \
  __kernel void shade(SHADE_PARAMS) {                                                                                  \
    PacketCounts counts = {0, 0};                                                                                      \
    const size_t first = get_global_id(0) * (size_t)PACKETS_PER_ITEM;                                                  \
    for (int k = 0; k < PACKETS_PER_ITEM; ++k) packet_fn(first + (size_t)k, &counts, SHADE_ARGS);                     \
    __global int *line = counters + COUNTER_STRIDE * (int)(get_global_id(0) & (COUNTER_LINES - 1));                   \
    if (counts.background) atomic_add(&line[C_BACKGROUND], counts.background);                                         \
    if (counts.bad_material) atomic_add(&line[C_BAD_MATERIAL], counts.bad_material);                                   \
  }
