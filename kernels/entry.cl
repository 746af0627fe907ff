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

// The parameter list and the argument names, from layout.h's SHADE_ARG_LIST (the host sets the
// arguments by the same list's enumerators).
#define ARG_COMMA() ,
#define ARG_PARAM(type, name) type name
#define ARG_NAME(type, name) name
#define SHADE_PARAMS SHADE_ARG_LIST(ARG_PARAM, ARG_COMMA)
#define SHADE_ARGS SHADE_ARG_LIST(ARG_NAME, ARG_COMMA)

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
