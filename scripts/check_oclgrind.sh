#!/usr/bin/env bash
# Runs a fixed list of kernel variants under oclgrind (Debian's 21.10) with its data-race,
# uninitialised-value and API checks, on 24 x 16 frames, and fails on any report
# (docs/ROBUSTNESS-CHECKS.md). Usage: scripts/check_oclgrind.sh [BUILD_DIR] (default: build;
# its `clshade` is built there if missing).
#
# oclgrind exits 0 whatever it reports, so its log is read: any report in it fails the check,
# but for one kind that is oclgrind's own error (docs/ROBUSTNESS-CHECKS.md): its
# clEnqueueFillBuffer does not mark the filled bytes initialised (a 4-byte pattern over a larger
# buffer; the values are right), so the atomic updates of the counters that clshade zeroes that
# way read as "Uninitialized value written". Those reports (atomic_add or atomic_max in shade or
# tile_lights) are counted and left out; any other report, a branch on an uninitialised count
# included, still fails.
# Build options added to clshade's own (through oclgrind's --build-options):
#   -cl-opt-disable      the optimised kernels call LLVM intrinsics oclgrind cannot run, and
#                        oclgrind flags stores of vectors built up from undef lanes in optimised
#                        code as uninitialised (every pixel at LANES = 1)
#   -DNO_ALWAYS_INLINE=1 no always_inline: inlining a function with restrict or struct-return
#                        parameters leaves llvm.experimental.noalias.scope.decl calls even
#                        unoptimised
#   -DNO_VECTOR_REDUCE=1 ANY()/ALL() by any()/all(), not __builtin_reduce_or/and
#                        (llvm.vector.reduce.*)
#   -DNO_CONSTANT_P=1    the constant-shininess power by its loop, not __builtin_constant_p
#                        (llvm.is.constant); the same steps and result
#   -DNO_ELEMENTWISE=1   floor() for packets, not __builtin_elementwise_floor (llvm.floor on
#                        vectors); the same result
#   -DNO_SHUFFLE_TRANSPOSE=1 texels gathered lane by lane, not transposed in registers
#                        (--uninitialized crashes on that code); the same texels
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
scenes=tests/oclgrind

bash scripts/setup.sh oclgrind
if [ ! -x "$build/clshade" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" -j"$(nproc)" --target clshade-cli
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build_options="-cl-opt-disable -DNO_ALWAYS_INLINE=1 -DNO_VECTOR_REDUCE=1 -DNO_CONSTANT_P=1 -DNO_ELEMENTWISE=1 -DNO_SHUFFLE_TRANSPOSE=1"
export CLSHADE_CACHE_DIR=off   # build every variant through oclgrind, never from a stored binary
export CLSHADE_DEVICE=oclgrind

# name | environment | scene | clshade options [| output extension, exr by default]. Together
# the variants set every HAS_* switch of kernel_config.cpp both ways where a scene can (HAS_GLTF
# with the gltf scene, whose lights mix both falloffs), every precision mode, culling on and off
# (and its statistics pass, --stats), the general variant, LANES 1 and 16, and the three output
# formats (the pipeline: docs/ROBUSTNESS-CHECKS.md), and custom shading models (N_CUSTOM) in
# the float and the fp64 kernel.
runs=(
  "point_phong_l16|CLSHADE_LANES=16|point_phong|"
  "point_phong_l1|CLSHADE_LANES=1|point_phong|"
  "directional_texture|CLSHADE_LANES=16|directional_texture|"
  "spot_textures_l16|CLSHADE_LANES=16|spot_textures|"
  "spot_textures_l1_copy|CLSHADE_LANES=1 CLSHADE_HOST_BUFFERS=copy|spot_textures|"
  "mixed_precise|CLSHADE_LANES=16|mixed|"
  "mixed_fast|CLSHADE_LANES=16|mixed|--precision fast"
  "mixed_poly_pow|CLSHADE_LANES=16|mixed|--precision poly-pow"
  "mixed_schlick_pow|CLSHADE_LANES=16|mixed|--precision schlick-pow"
  "mixed_half_gbuffer|CLSHADE_LANES=16|mixed|--precision half-gbuffer"
  "mixed_fp64|CLSHADE_LANES=16|mixed|--precision fp64"
  "mixed_culling_off|CLSHADE_LANES=16|mixed|--culling off"
  "mixed_stats|CLSHADE_LANES=16|mixed|--stats"
  "mixed_general|CLSHADE_LANES=16|mixed|--variant general"
  "mixed_general_l1|CLSHADE_LANES=1|mixed|--variant general --culling off"
  "mixed_rsqrt_newton|CLSHADE_LANES=16 CLSHADE_RSQRT=newton|mixed|"
  "mixed_srgb8|CLSHADE_LANES=16|mixed|--pixel-format srgb8|png"
  "mixed_srgb8_l1|CLSHADE_LANES=1|mixed|--pixel-format srgb8|png"
  "mixed_half_out|CLSHADE_LANES=16|mixed|--pixel-format half"
  "gltf_l16|CLSHADE_LANES=16|gltf|"
  "gltf_fp64|CLSHADE_LANES=16|gltf|--precision fp64"
  "custom_models|CLSHADE_LANES=16|custom|"
  "custom_models_fp64|CLSHADE_LANES=16|custom|--precision fp64"
  "roles_l16|CLSHADE_LANES=16|roles|"
  "roles_l1|CLSHADE_LANES=1|roles|"
)

failed=0
start=$SECONDS
for run in "${runs[@]}"; do
  IFS='|' read -r name envs scene opts ext <<<"$run"
  ext=${ext:-exr}
  log=$work/$name.log
  t0=$SECONDS
  # shellcheck disable=SC2086  # envs and opts are word lists
  if ! env $envs oclgrind --build-options "$build_options" --data-races --uninitialized --check-api \
      --log "$log" "$build/clshade" render "$scenes/$scene.json" -o "$work/$name.$ext" $opts \
      >"$work/$name.out" 2>"$work/$name.err"; then
    echo "check_oclgrind: $name: clshade failed"
    cat "$work/$name.err" "$log" 2>/dev/null | head -40
    failed=1
    continue
  fi
  # The log's reports are blocks separated by blank lines.
  touch "$log"
  filled=$(awk -v RS= '/^Uninitialized value written to global memory/ && /Kernel: (shade|tile_lights|pixel_reach)\n/ &&
                       /@_Z10atomic_(add|max)PU3AS1Vii/ { n++ } END { print n + 0 }' "$log")
  awk -v RS= -v ORS='\n\n' '!(/^Uninitialized value written to global memory/ && /Kernel: (shade|tile_lights|pixel_reach)\n/ &&
                             /@_Z10atomic_(add|max)PU3AS1Vii/)' "$log" >"$log.rest"
  # Any other report, in the log or on stderr (clshade itself prints nothing there on success
  # but the line that says a kernel variant was built).
  grep -v '^clshade: built a new kernel variant in ' "$work/$name.err" >"$work/$name.err.rest" || true
  if [ -s "$log.rest" ] || [ -s "$work/$name.err.rest" ]; then
    echo "check_oclgrind: $name: oclgrind reported errors"
    cat "$log.rest" "$work/$name.err.rest" | head -60
    failed=1
    continue
  fi
  echo "check_oclgrind: $name: clean ($((SECONDS - t0)) s; $filled counter-fill reports left out)"
done
echo "check_oclgrind: ${#runs[@]} runs in $((SECONDS - start)) s"
exit $failed
