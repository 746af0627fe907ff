#!/bin/bash
# Alternates two bench_frame binaries (each embeds its kernels, so a copy of a build keeps the
# kernel it was built with) and prints ns per pixel-light (or ms with --ms) of each run:
#   cp build/bench/bench_frame /tmp/before; (edit, build); scripts/alternate.sh FILTER /tmp/before build/bench/bench_frame 3
# e.g. FILTER='clshade.*lights:128/' or, with --ms, 'clshade.*lights:0/'. Timings on a shared
# machine drift by 30% over an hour: compare only within one alternation.
set -euo pipefail
field=ns_per_pixel_light
if [ "${1:-}" = "--ms" ]; then field=ms; shift; fi
filter=$1 a=$2 b=$3 rounds=${4:-3}
for _ in $(seq "$rounds"); do
  for x in "$a" "$b"; do
    r=$(nice -n -19 "$x" --benchmark_filter="$filter" 2>&1 | grep -E '^Frame' |
        sed -E "s/.* $field=([0-9.]+).*/\1/" | tr '\n' ' ')
    echo "$x: $r"
  done
done
