#!/usr/bin/env bash
# Hashes the renderer's images of a fixed set of frames (bench/hash_images.cpp) and writes the
# list, sorted, to OUT: one line per frame,
#   CASE VARIANT PRECISION FORMAT LAYOUT PATH CULL PIXELS HASH
# and '#' lines for what the device cannot run. Equal lists on two commits mean the change
# between them alters no image on this device, bit for bit.
#
# Usage: scripts/hash_images.sh BUILD_DIR OUT.txt [hash_images options: --case S, --path P]
#
# Comparing two commits (a refactoring that must change no output):
#   git worktree add /tmp/before <old-commit>
#   cmake -S /tmp/before -B /tmp/before/build -DCMAKE_BUILD_TYPE=Release
#   cmake --build /tmp/before/build -j2 --target hash_images
#   scripts/hash_images.sh /tmp/before/build /tmp/before.txt
#   cmake --build build -j2 --target hash_images
#   scripts/hash_images.sh build /tmp/after.txt
#   diff /tmp/before.txt /tmp/after.txt && echo "no image changed"
# Run both on the same machine: the hashes are of the device's own float results (the packet
# width, PoCL's code generation and the CPU's instructions are part of them). The first run after
# a kernel change rebuilds every configuration (minutes on two cores); later runs take the
# programs from the disk cache.
set -euo pipefail

if [[ $# -lt 2 ]]; then
  echo "usage: $0 BUILD_DIR OUT.txt [--case SUBSTRING] [--path host|device|enqueue]" >&2
  exit 2
fi
build=$1
out=$2
shift 2
exe=$build/bench/hash_images
if [[ ! -x $exe ]]; then
  echo "$0: $exe not found; build it: cmake --build $build --target hash_images" >&2
  exit 1
fi
src=$(cd "$(dirname "$0")/.." && pwd)

# The kernel's schedule knobs change the float results: the list is of the defaults.
unset CLSHADE_LANES CLSHADE_RSQRT

tmp=$(mktemp "${out}.XXXXXX")
trap 'rm -f "$tmp"' EXIT
start=$(date +%s)
"$exe" --source "$src" "$@" >"$tmp"
# A fixed collation, so that the order does not depend on the caller's locale.
LC_ALL=C sort "$tmp" >"$out"
lines=$(grep -vc '^#' "$out" || true)
echo "$0: $lines frames hashed in $(($(date +%s) - start)) s, written to $out" >&2
