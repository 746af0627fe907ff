#!/bin/bash
# The cost of a custom model beside the built-in one on the same frame: alternates
# `clshade render --repeat N` on two scenes that differ only in the material's model (by default
# bench/scenes/blinn_phong_builtin.json and blinn_phong_custom.json: 640x480, 32 point lights,
# Blinn-Phong as the built-in model and as examples/models/blinn_phong/model.cl) and prints each
# run's median device ms and ns per pixel-light, then the ratio of the medians.
#   scripts/custom_cost.sh [BUILD_DIR] [ROUNDS] [REPEAT] [BUILTIN.json CUSTOM.json]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build} rounds=${2:-3} repeat=${3:-20}
a=${4:-bench/scenes/blinn_phong_builtin.json} b=${5:-bench/scenes/blinn_phong_custom.json}
grep -m1 'model name' /proc/cpuinfo || true
declare -A ms=([a]="" [b]="")
for _ in $(seq "$rounds"); do
  for x in a b; do
    scene=${!x}
    m=$(nice -n -19 "$build/clshade" render "$scene" -o /tmp/custom_cost.$$.exr --repeat "$repeat" --stats 2>/dev/null |
        sed -nE "s/^device time +([0-9.]+) ms \\(median.*/\\1/p")
    echo "$scene: $m ms"
    ms[$x]+="$m "
  done
done
rm -f /tmp/custom_cost.$$.exr
python3 - "$a" "$b" "${ms[a]}" "${ms[b]}" "$build/clshade" <<'PY'
import json, statistics, subprocess, sys
a, b, ma, mb, cli = sys.argv[1:6]
ma = [float(v) for v in ma.split()]; mb = [float(v) for v in mb.split()]
def pixel_lights(scene):
    s = json.load(open(scene))
    out = subprocess.run([cli, "render", scene, "-o", "/tmp/custom_cost_pl.exr", "--stats"], capture_output=True, text=True).stdout
    bg = int([l for l in out.splitlines() if l.startswith("background pixels")][0].split()[2])
    g = s["geometry"]
    return (g["width"] * g["height"] - bg) * len(s["lights"])
pl = pixel_lights(a)
for name, m in ((a, ma), (b, mb)):
    print("%s: median %.3f ms, min %.3f ms, %.3f ns per pixel-light" % (name, statistics.median(m), min(m), statistics.median(m) * 1e6 / pl))
print("custom / built-in: %.3f (medians), %.3f (mins)" % (statistics.median(mb) / statistics.median(ma), min(mb) / min(ma)))
PY
