#!/bin/bash
# Alternates two bench_frame binaries (each embeds its kernels, so a copy of a build keeps the
# kernel it was built with) and prints ns per pixel-light (or ms with --ms) of each run, then
# the min and median of each column over the rounds:
#   cp build/bench/bench_frame /tmp/before; (edit, build); scripts/alternate.sh FILTER /tmp/before build/bench/bench_frame 3
# e.g. FILTER='clshade.*lights:128/' or, with --ms, 'clshade.*lights:0/'. Timings on a shared
# machine drift by 30% over an hour: compare only within one alternation.
set -euo pipefail
field=ns_per_pixel_light
if [ "${1:-}" = "--ms" ]; then field=ms; shift; fi
filter=$1 a=$2 b=$3 rounds=${4:-3}
declare -A runs=([a]="" [b]="")
for _ in $(seq "$rounds"); do
  for x in a b; do
    bin=${!x}
    r=$(nice -n -19 "$bin" --benchmark_filter="$filter" 2>&1 | grep -E '^(Frame|Culling)' |
        sed -E "s/.* $field=([0-9.]+).*/\1/" | tr '\n' ' ')
    echo "$bin: $r"
    runs[$x]+="$r;"
  done
done
for x in a b; do
  python3 -c '
import statistics, sys
rows = [list(map(float, r.split())) for r in sys.argv[2].split(";") if r.strip()]
cols = list(zip(*rows))
print(sys.argv[1] + ":", "  ".join("min %.4g median %.4g" % (min(c), statistics.median(c)) for c in cols))
' "${!x}" "${runs[$x]}"
done
