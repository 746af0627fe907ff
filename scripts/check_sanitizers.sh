#!/usr/bin/env bash
# Builds the library, the CLI and the tests with AddressSanitizer and UndefinedBehaviorSanitizer
# (GCC) in build-asan, without the benchmarks, and runs the test suite with every report fatal
# (docs/ROBUSTNESS-CHECKS.md). Usage: scripts/check_sanitizers.sh [BUILD_DIR] (default: build-asan).
#
# The subset: every test binary runs, those labelled `slow` in tests/CMakeLists.txt (minutes each
# under the sanitizers, mostly PoCL compiling kernel variants inside the process and the double
# reference on large frames) as NAME_quick --gtest_filter subsets defined there, which keep every
# host path of the renderer and the CLI (host and device G-buffers, in place and copied planes,
# culling, frame loops, asynchronous frames and their counters, the error paths) and drop their
# repetition over kernel variants. test_degenerate has no subset and is not built here. The
# kernels themselves run uninstrumented in PoCL; their variety is scripts/check_oclgrind.sh's
# business.
#
# The random scenes come from CLSHADE_TEST_SEED when it is set: .ci/run sets one for its plain
# ctest run and this one, so that the scenes here are the ones shaded there and their kernels
# come from the program caches instead of PoCL compiling them again under ASan. Unset, each
# binary draws a fresh seed (printed) and builds its random scenes' kernels.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-asan}
jobs=${CLSHADE_JOBS:-$(nproc)}
flags="-fsanitize=address,undefined -fno-omit-frame-pointer"

start=$SECONDS
# The Python module is left out: an extension built with ASan loads into python only with the
# sanitizer's runtime preloaded; its tests run in the plain build (python_tests).
# RelWithDebInfo at -O1 -g1 (line tables): 2.6 times faster to compile than its -O2 -g with the
# sanitizers (host/io/test_scene_io.cpp: 48 s against 124 s of CPU), with the same file:line
# stacks; -O1 is what ASan's documentation suggests.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCLSHADE_BUILD_BENCH=OFF -DCLSHADE_INSTALL=OFF -DCLSHADE_TEST_SUBSETS=ON -DCLSHADE_PYTHON=OFF -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$build" -j"$jobs"
built=$SECONDS

# Any report fails: ASan stops at the first error (halt_on_error), LeakSanitizer runs at exit
# with the suppressions of PoCL's and LLVM's own allocations and one OpenImageIO leak
# (tests/lsan.supp), UBSan
# stops at the first error with a stack.
export ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1
export LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# The program caches (clshade's and PoCL's) are the user's: after CI's plain ctest run with the
# same CLSHADE_TEST_SEED they hold every kernel the subset builds; cold, every kernel is built
# here, inside the instrumented processes.
# The bounded budget: the `slow` label is left out, and each test has at most 240 s. One per core
# at a time (-j): a test spends most of its time on one thread (PoCL's LLVM, the host code under
# ASan), so a second one uses the other core; the COST of each (tests/CMakeLists.txt) starts the
# longest first.
# LeakSanitizer's exit-time tracer itself crashes now and then while it suspends the process's
# threads ("Tracer caught signal 11" then "LeakSanitizer has encountered a fatal error", after a
# test whose body passed: google/sanitizers#1353; seen once here, in model_oren_nayar, among
# PoCL's worker threads). A failed run whose log holds that and no report of any sanitizer's
# own (an ASan error, a leak, a UBSan runtime error) reruns its failed tests once; anything
# else fails as it stands.
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! ctest --test-dir "$build" --output-on-failure -LE slow --timeout 240 -j"$jobs" 2>&1 | tee "$log"; then
  if grep -q "LeakSanitizer has encountered a fatal error" "$log" &&
     ! grep -qE "ERROR: (AddressSanitizer|LeakSanitizer: detected)|runtime error:" "$log"; then
    echo "check_sanitizers: LeakSanitizer's tracer failed (not a report); the failed tests once more"
    ctest --test-dir "$build" --output-on-failure --rerun-failed --timeout 240 -j"$jobs"
  else
    exit 1
  fi
fi
echo "check_sanitizers: build $((built - start)) s, tests $((SECONDS - built)) s"
