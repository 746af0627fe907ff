#!/bin/bash
# Alternates two bench_frame binaries (each embeds its kernels, so a copy of a build keeps the
# kernel it was built with) and prints ns per pixel-light (or ms with --ms) of each run, then
# the min and median of each column over the rounds:
#   cp build/bench/bench_frame /tmp/before; (edit, build); scripts/alternate.sh FILTER /tmp/before build/bench/bench_frame 3
# e.g. FILTER='clshade.*lights:128/' or, with --ms, 'clshade.*lights:0/'. Timings on a shared
# machine drift by 30% over an hour: compare only within one alternation. The rounds are
# scripts/alternate_many.sh's, which takes more than two binaries.
set -euo pipefail
ms=()
if [ "${1:-}" = "--ms" ]; then ms=(--ms); shift; fi
filter=$1 a=$2 b=$3 rounds=${4:-3}
exec "$(dirname "$0")/alternate_many.sh" "${ms[@]}" "$filter" "$rounds" "$a" "$b"
