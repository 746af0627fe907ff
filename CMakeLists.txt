cmake_minimum_required(VERSION 3.21)  # PROJECT_IS_TOP_LEVEL
project(clshade VERSION 0.1.0 LANGUAGES CXX)

# Three libraries (README "Targets"):
#   clshade        (clshade::clshade) the renderer: OpenCL only
#   clshade_io     (clshade::io)      scene, texture, G-buffer and image files: OpenImageIO, JSON
#   clshade_tools  (clshade::tools)   ray-caster, double reference, error figures, the judge of the
#                                     stated bound, stability catalogue
# and the `clshade` command over all three. Static unless BUILD_SHARED_LIBS is set.

if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo)
  endif()
endif()
# Directory-scoped, so a parent project that add_subdirectory()s clshade does not get them.
# The reference and the texel-index code must not have a*b+c fused into an FMA:
# SPEC s.2 asks the nearest filter's index to be computed in float32 exactly as written.
add_compile_options(-Wall -Wextra -ffp-contract=off)

# Fuzzing build (fuzz/, docs/ROBUSTNESS.md): clang only, in its own build folder. Every source of
# this directory, the libraries included, gets libFuzzer's coverage and ASan + UBSan (UB aborts);
# the fuzz targets alone link libFuzzer itself (-fsanitize=fuzzer).
option(CLSHADE_FUZZ "Build the libFuzzer targets in fuzz/ (clang; sanitizes everything built)" OFF)
if(CLSHADE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CLSHADE_FUZZ needs clang (libFuzzer); configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

option(CLSHADE_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(CLSHADE_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(CLSHADE_INSTALL "Install the libraries, headers, CLI and CMake package" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(OpenCL REQUIRED)
find_package(nlohmann_json REQUIRED)
# Debian 12's OpenImageIO CMake config names /usr/include/opencv4; its pkg-config file works
# (docs/DECISIONS.md). clshadeConfig.cmake re-creates the same PkgConfig::OIIO for consumers.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

# The version header: clshade/version.hpp, from project(VERSION).
set(CLSHADE_GENERATED_INCLUDE ${PROJECT_BINARY_DIR}/generated/include)
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${CLSHADE_GENERATED_INCLUDE}/clshade/version.hpp @ONLY)

# Kernels: the .cl files are embedded as one string at build time, their #include lines resolved
# (cmake/embed_kernels.cmake); no file lookup at run time. CLSHADE_KERNEL_ROOTS hold the
# __kernel functions and include the rest; kernels/layout.h is also the host's (renderer.cpp).
set(CLSHADE_KERNEL_ROOTS shade.cl shade_fp64.cl cull.cl)
file(GLOB CLSHADE_KERNEL_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/kernels/*.cl ${PROJECT_SOURCE_DIR}/kernels/*.h)
set(EMBEDDED_CPP ${PROJECT_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBEDDED_CPP} -DSRC_DIR=${PROJECT_SOURCE_DIR}
          "-DROOTS=${CLSHADE_KERNEL_ROOTS}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${CLSHADE_KERNEL_FILES} cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)

# Common settings of the three libraries: C++20 for consumers too, the public headers (source
# tree and generated version header while building, include/ once installed), versioned names.
function(clshade_library target export_name)
  add_library(${target} ${ARGN})
  add_library(clshade::${export_name} ALIAS ${target})
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/host/include>
    $<BUILD_INTERFACE:${CLSHADE_GENERATED_INCLUDE}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES
    EXPORT_NAME ${export_name}
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR})
endfunction()

# Core: context and program cache, kernel configuration, renderer, and the plain-data helpers
# the public core headers declare (validate_scene, GBuffer::resize, the pinhole camera and
# positions_from_depth, image conversions).
clshade_library(clshade clshade
  host/core/error.cpp
  host/core/scene.cpp
  host/core/custom_models.cpp
  host/core/gbuffer.cpp
  host/core/camera.cpp
  host/core/image.cpp
  host/core/context.cpp
  host/core/program_cache.cpp
  host/core/kernel_config.cpp
  host/core/device_array.cpp
  host/core/device_scene.cpp
  host/core/device_frame.cpp
  host/core/frame_geometry.cpp
  host/core/frame_ring.cpp
  host/core/host_frame.cpp
  host/core/light_culler.cpp
  host/core/shading_kernel.cpp
  host/core/renderer.cpp
  ${EMBEDDED_CPP})
target_link_libraries(clshade PUBLIC OpenCL::OpenCL)
# kernels/layout.h, the scene arrays' records, is the host's as well; not installed.
target_include_directories(clshade PRIVATE ${PROJECT_SOURCE_DIR}/kernels)

# Files: scenes (JSON), textures, G-buffer EXRs, output images. OpenImageIO and nlohmann_json are
# private (no public header names them); a static build still needs them at the consumer's link.
clshade_library(clshade_io io
  host/io/scene_io.cpp
  host/io/gltf_io.cpp
  host/io/texture_io.cpp
  host/io/gbuffer_io.cpp
  host/io/image_io.cpp
  host/io/input_file.cpp
  host/io/write_whole.cpp
  host/io/stats_io.cpp
  host/io/manifest.cpp)
target_link_libraries(clshade_io PUBLIC clshade PRIVATE nlohmann_json::nlohmann_json PkgConfig::OIIO)
# The scene checks shared with the core (host/core/scene_check.hpp); not installed.
target_include_directories(clshade_io PRIVATE ${PROJECT_SOURCE_DIR}/host/core)

# Tools: raycast.cpp's scene_gbuffer() reads a scene's G-buffer file, hence io; compare.cpp
# writes its JSON figures with nlohmann_json.
clshade_library(clshade_tools tools
  host/tools/raycast.cpp
  host/tools/reference.cpp
  host/tools/reference_texture.cpp
  host/tools/compare.cpp
  host/tools/judge.cpp
  host/tools/stability.cpp
  host/tools/stability_cases.cpp
  host/tools/stability_roles.cpp
  host/tools/stability_random.cpp
  host/tools/formulations.cpp
  host/tools/sequence_render.cpp
  host/tools/model_test.cpp)
target_link_libraries(clshade_tools PUBLIC clshade_io PRIVATE nlohmann_json::nlohmann_json)
# stability_cases.cpp states the light sum's bound from kernels/layout.h's SUM_BLOCK.
target_include_directories(clshade_tools PRIVATE ${PROJECT_SOURCE_DIR}/kernels)

# The model harness as GoogleTest assertions (clshade/testing.hpp), apart from the tools so
# that they do not link GoogleTest; built where GoogleTest is found.
find_package(GTest QUIET)
if(GTest_FOUND)
  clshade_library(clshade_testing testing host/testing/testing.cpp)
  target_link_libraries(clshade_testing PUBLIC clshade_tools GTest::gtest)
endif()

add_executable(clshade-cli
  host/cli/main.cpp
  host/cli/cmd_render.cpp
  host/cli/cmd_render_seq.cpp
  host/cli/cmd_images.cpp
  host/cli/cmd_devices.cpp
  host/cli/cmd_selftest.cpp
  host/cli/cmd_model.cpp)
set_target_properties(clshade-cli PROPERTIES OUTPUT_NAME clshade)
target_link_libraries(clshade-cli PRIVATE clshade_tools nlohmann_json::nlohmann_json)
if(BUILD_SHARED_LIBS)
  set_target_properties(clshade-cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# The Python module (python/, docs/PYTHON.md): on where pybind11 and Python's headers are found
# (Debian's pybind11-dev, python3-dev). The libraries are then position-independent, as a shared
# extension module that links them statically needs.
# Debian's python3 (with python3-numpy), not another one first on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
set(clshade_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND AND NOT CLSHADE_FUZZ)
  set(clshade_python_default ${PROJECT_IS_TOP_LEVEL})
endif()
option(CLSHADE_PYTHON "Build the Python module (pybind11)" ${clshade_python_default})
# Debian's layout for a prefix's packages; with the default prefix, /usr/local/lib/python3/dist-packages.
set(CLSHADE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the Python package, relative to the prefix")
if(CLSHADE_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "CLSHADE_PYTHON needs pybind11 (apt-get install pybind11-dev python3-dev)")
  endif()
  set_target_properties(clshade clshade_io clshade_tools PROPERTIES POSITION_INDEPENDENT_CODE ON)
  set(CLSHADE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
  add_subdirectory(python)
endif()

if(CLSHADE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CLSHADE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CLSHADE_FUZZ)
  add_subdirectory(fuzz)
endif()

# Install: libraries, headers, the CLI, and the CMake package (find_package(clshade)).
if(CLSHADE_INSTALL)
  set(CLSHADE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/clshade)
  install(TARGETS clshade clshade_io clshade_tools EXPORT clshadeTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(TARGETS clshade-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/host/include/clshade ${CLSHADE_GENERATED_INCLUDE}/clshade
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT clshadeTargets NAMESPACE clshade:: DESTINATION ${CLSHADE_CMAKE_DIR})
  # clshade::testing in an export of its own: the package loads it (and GoogleTest) only for
  # find_package(clshade COMPONENTS testing).
  if(TARGET clshade_testing)
    install(TARGETS clshade_testing EXPORT clshadeTestingTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
      RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(EXPORT clshadeTestingTargets NAMESPACE clshade:: DESTINATION ${CLSHADE_CMAKE_DIR})
  endif()
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/clshadeConfig.cmake.in
    ${PROJECT_BINARY_DIR}/clshadeConfig.cmake
    INSTALL_DESTINATION ${CLSHADE_CMAKE_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/clshadeConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/clshadeConfig.cmake ${PROJECT_BINARY_DIR}/clshadeConfigVersion.cmake
    DESTINATION ${CLSHADE_CMAKE_DIR})
endif()
