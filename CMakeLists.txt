cmake_minimum_required(VERSION 3.20)
project(clshade VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# The reference and the texel-index code must not have a*b+c fused into an FMA:
# SPEC s.2 asks the nearest filter's index to be computed in float32 exactly as written.
add_compile_options(-Wall -Wextra -ffp-contract=off)

option(CLSHADE_BUILD_TESTS "Build the tests" ON)
option(CLSHADE_BUILD_BENCH "Build the benchmarks" ON)

find_package(OpenCL REQUIRED)
find_package(nlohmann_json REQUIRED)
# Debian 12's OpenImageIO CMake config names /usr/include/opencv4; its pkg-config file works
# (docs/DECISIONS.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

# Kernels: the .cl files are embedded as strings at build time; no file lookup at run time.
set(CLSHADE_KERNELS
  kernels/packet.cl
  kernels/numerics.cl
  kernels/texture.cl
  kernels/brdf.cl
  kernels/shade.cl)
set(EMBEDDED_CPP ${CMAKE_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBEDDED_CPP} -DSRC_DIR=${CMAKE_SOURCE_DIR}
          "-DFILES=${CLSHADE_KERNELS}" -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${CLSHADE_KERNELS} cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)

add_library(clshade
  host/src/error.cpp
  host/src/scene_io.cpp
  host/src/texture_io.cpp
  host/src/gbuffer_io.cpp
  host/src/image_io.cpp
  host/src/write_whole.cpp
  host/src/raycast.cpp
  host/src/reference.cpp
  host/src/compare.cpp
  host/src/context.cpp
  host/src/kernel_config.cpp
  host/src/renderer.cpp
  ${EMBEDDED_CPP})
target_include_directories(clshade PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/host/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(clshade PUBLIC OpenCL::OpenCL PRIVATE nlohmann_json::nlohmann_json PkgConfig::OIIO)

add_executable(clshade-cli host/cli/main.cpp)
set_target_properties(clshade-cli PROPERTIES OUTPUT_NAME clshade)
target_link_libraries(clshade-cli PRIVATE clshade nlohmann_json::nlohmann_json)

if(CLSHADE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CLSHADE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
