#!/usr/bin/env bash
# CI: static analysis of host/ (docs/ROBUSTNESS.md): clang-tidy with the checked-in .clang-tidy and
# cppcheck with scripts/static/cppcheck-suppressions.txt, both over the compile commands of a
# configure in ./build-static (nothing is compiled). Exits non-zero on any warning of either.
set -euo pipefail
cd "$(dirname "$0")/.."

# The build's own dependencies (their headers), then the two tools, from Debian 12, if missing.
bash scripts/setup.sh clang-tidy cppcheck

cmake -S . -B build-static -G "Unix Makefiles" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DCLSHADE_BUILD_TESTS=OFF -DCLSHADE_BUILD_BENCH=OFF -DCLSHADE_INSTALL=OFF >/dev/null
# compile_commands.json names the generated kernel source; make it (the one custom command).
make -s -C build-static -f CMakeFiles/clshade.dir/build.make generated/embedded_kernels.cpp >/dev/null

status=0
echo "check_static: cppcheck"
cppcheck --project=build-static/compile_commands.json -i build-static --std=c++20 \
  --enable=warning,performance,portability --inline-suppr \
  --suppressions-list=scripts/static/cppcheck-suppressions.txt \
  --error-exitcode=1 -j"$(nproc)" --quiet --template='{file}:{line}: {severity} {id}: {message}' || status=1

echo "check_static: clang-tidy"
# -quiet keeps the per-file command lines out; the warnings (errors, WarningsAsErrors) stay.
run-clang-tidy -p build-static -j"$(nproc)" -quiet "$PWD/host/" >build-static/clang-tidy.log 2>&1 || status=1
grep -E "(warning|error): " build-static/clang-tidy.log | sed -r 's/\x1b\[[0-9;]*m//g' | sort -u || true

[ $status -eq 0 ] && echo "check_static: clean" || echo "check_static: FINDINGS (see above; full log build-static/clang-tidy.log)"
exit $status
