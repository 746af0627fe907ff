#!/bin/bash
# Alternates bench_frame binaries: each round runs every binary once in turn and prints its ns
# per pixel-light (or ms with --ms), then the min and median of each column per binary, e.g. to
# bisect a change over binaries built at several commits:
#   scripts/alternate_many.sh 'Frame/clshade_(specialised|general)/lights:(128|1024)/' 4 BIN1 BIN2 ...
# scripts/alternate.sh is its two-binary form. Timings on a shared machine drift: compare only
# within one run.
set -euo pipefail
field=ns_per_pixel_light
if [ "${1:-}" = "--ms" ]; then field=ms; shift; fi
filter=$1 rounds=$2
shift 2
declare -A runs
for _ in $(seq "$rounds"); do
  for bin in "$@"; do
    r=$(nice -n -19 "$bin" --benchmark_filter="$filter" 2>&1 | grep -E '^(Frame|Culling)' |
        sed -E "s/.* $field=([0-9.]+).*/\1/" | tr '\n' ' ')
    echo "$bin: $r"
    runs[$bin]+="$r;"
  done
done
for bin in "$@"; do
  python3 -c '
import statistics, sys
rows = [list(map(float, r.split())) for r in sys.argv[2].split(";") if r.strip()]
print(sys.argv[1] + ":", "  ".join("min %.4g median %.4g" % (min(c), statistics.median(c)) for c in zip(*rows)))
' "$bin" "${runs[$bin]}"
done
