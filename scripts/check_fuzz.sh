#!/usr/bin/env bash
# CI: builds the libFuzzer targets (fuzz/, docs/ROBUSTNESS.md) in ./build-fuzz with clang, ASan and
# UBSan, and runs each on a temporary copy of its seed corpus (fuzz/corpus/<target>, left as it
# is) with a fixed seed and number of runs. Exits non-zero on any finding: a crash, an exception
# other than clshade's, a leak, UB, an input slower than 25 s, or an allocation over 2 GiB.
#   scripts/check_fuzz.sh                 the CI run (-seed=1, fixed -runs per target)
#   FUZZ_SECONDS=600 scripts/check_fuzz.sh   each target for 600 s instead (a long run)
# Findings are kept in out/fuzz-findings/<target>/ (crash-*, leak-*, timeout-*, oom-*).
set -euo pipefail
cd "$(dirname "$0")/.."

# The build's dependencies, clang and its sanitizer and libFuzzer runtimes, from Debian 12, if missing.
bash scripts/setup.sh clang libclang-rt-14-dev

CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCLSHADE_FUZZ=ON \
  -DCLSHADE_BUILD_TESTS=OFF -DCLSHADE_BUILD_BENCH=OFF -DCLSHADE_INSTALL=OFF >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_scene fuzz_gbuffer fuzz_texture

# Runs per target: about 20 s each on one core of the CI machine (docs/ROBUSTNESS.md).
declare -A runs=([scene]=30000 [gbuffer]=3000 [texture]=3000)
declare -A extra=([scene]="-dict=fuzz/scene.dict" [gbuffer]="" [texture]="")

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
for t in scene gbuffer texture; do
  cp -r "fuzz/corpus/$t" "$work/$t"
  mkdir -p "$work/findings-$t"
  if [ -n "${FUZZ_SECONDS:-}" ]; then limit=(-max_total_time="$FUZZ_SECONDS"); else limit=(-seed=1 -runs="${runs[$t]}"); fi
  echo "check_fuzz: fuzz_$t ${limit[*]}"
  # shellcheck disable=SC2086  # extra[] is empty or one option
  if ! TMPDIR="$work" "build-fuzz/fuzz/fuzz_$t" "${limit[@]}" -timeout=25 -print_final_stats=1 \
      -artifact_prefix="$work/findings-$t/" ${extra[$t]} "$work/$t" >"$work/$t.log" 2>&1; then
    status=1
    echo "check_fuzz: fuzz_$t FOUND SOMETHING; its log's end:"
    tail -n 60 "$work/$t.log"
    mkdir -p "out/fuzz-findings/$t"
    cp "$work/findings-$t"/* "out/fuzz-findings/$t/" 2>/dev/null || true
    echo "check_fuzz: inputs kept in out/fuzz-findings/$t/"
  else
    grep -E "^stat::number_of_executed_units|^Done" "$work/$t.log" | tr '\n' ' '
    echo
  fi
done
[ $status -eq 0 ] && echo "check_fuzz: no findings"
exit $status
