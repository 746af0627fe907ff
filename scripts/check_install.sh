#!/usr/bin/env bash
# Installs a clshade build into a temporary prefix and uses it as another project would, through
# find_package(clshade) and CMAKE_PREFIX_PATH: builds and runs examples/embed (checks its PNG),
# checks that the package gives clshade::clshade, clshade::io and clshade::tools, and that a
# program linking clshade::clshade alone (OpenCL only) links and runs; and the Python package.
#   scripts/check_install.sh [BUILD_DIR]     (default: build; it must be built already)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=$(mktemp -d "${TMPDIR:-/tmp}/clshade-install.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" >/dev/null
echo "check_install: installed into $prefix: $("$prefix/bin/clshade" --version)"

# examples/embed, from its own build folder, against the installed package only.
cmake -S examples/embed -B "$work/embed" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/embed" >/dev/null
"$work/embed/embed" "$work/embed.png"
if [ ! -s "$work/embed.png" ] || [ "$(head -c 4 "$work/embed.png" | tail -c 3)" != PNG ]; then
  echo "check_install: examples/embed wrote no PNG" >&2
  exit 1
fi

# The Python package where the docs say (<prefix>/lib/python3/dist-packages, Debian's layout),
# importable from there alone, shading a frame.
if [ -f "$build/python/clshade/__init__.py" ]; then
  site=$prefix/lib/python3/dist-packages
  test -f "$site/clshade/__init__.py" || { echo "check_install: no clshade package in $site" >&2; exit 1; }
  (cd "$work" && PYTHONPATH=$site /usr/bin/python3 -c '
import clshade, numpy as np
assert clshade.__file__.startswith("'"$site"'"), clshade.__file__
s = clshade.Scene.from_dict({"version": 1, "eye": [0, 0, 3], "materials": [{}], "lights": [{"type": "directional", "direction": [0, 0, -1]}],
                             "geometry": {"width": 8, "height": 4, "objects": [{"type": "sphere", "center": [0, 0, 0]}]}})
img = clshade.Renderer(clshade.Context(), s).shade(clshade.raycast(s))
assert img.shape == (4, 8, 4) and np.isfinite(img).all()
print("check_install: the Python package imports from", clshade.__file__.rsplit("/", 2)[0], "and shades")')
fi

# The package's targets, and the core alone.
mkdir "$work/core-src"
cat > "$work/core-src/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.21)
project(core_only LANGUAGES CXX)
find_package(clshade 0.1 REQUIRED)
foreach(t clshade::clshade clshade::io clshade::tools)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "find_package(clshade) gave no ${t}")
  endif()
endforeach()
add_executable(core_only main.cpp)
target_link_libraries(core_only PRIVATE clshade::clshade)
CMAKE
cat > "$work/core-src/main.cpp" <<'CPP'
#include <clshade/renderer.hpp>
#include <cstdio>
int main(int argc, char**) {
  clshade::Scene scene;
  scene.materials.resize(1);
  clshade::validate_scene(scene);
  clshade::GBuffer g(4, 2);
  if (argc > 1) {  // linked, not run: needs a device
    clshade::Context context;
    clshade::Renderer(context, scene).shade(g);
  }
  std::printf("check_install: clshade::clshade alone links (%zu pixels)\n", g.pixels());
  return clshade::is_background(g, 0) ? 0 : 1;
}
CPP
cmake -S "$work/core-src" -B "$work/core" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/core" >/dev/null
"$work/core/core_only"
echo "check_install: OK"
