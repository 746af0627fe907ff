find_package(benchmark REQUIRED)
add_executable(bench_shade bench_shade.cpp)
target_link_libraries(bench_shade PRIVATE clshade::tools benchmark::benchmark)
target_compile_definitions(bench_shade PRIVATE CLSHADE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The lit frame: clshade specialised and general, a float32 OpenMP peer, ceilings, one run.
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_executable(bench_frame bench_frame.cpp omp_shade.cpp)
target_link_libraries(bench_frame PRIVATE clshade::tools benchmark::benchmark OpenMP::OpenMP_CXX)
target_compile_definitions(bench_frame PRIVATE PROJECT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The peer as a careful user builds it: -O3 -march=native, FMA contraction allowed (overriding
# the project's -ffp-contract=off, which comes earlier on the command line), no fast-math.
# -fno-math-errno only lets std::sqrt vectorize; it changes no value.
set(CLSHADE_OMP_OPTIONS -O3 -march=native -fopenmp -ffp-contract=fast -fno-math-errno)
option(CLSHADE_OMP_VEC_REPORT "Report the vectorized loops of bench/omp_shade.cpp (-fopt-info-vec)" OFF)
if(CLSHADE_OMP_VEC_REPORT)
  list(APPEND CLSHADE_OMP_OPTIONS -fopt-info-vec-optimized)
endif()
set_source_files_properties(omp_shade.cpp PROPERTIES COMPILE_OPTIONS "${CLSHADE_OMP_OPTIONS}")

# The image hashes of a fixed set of frames (scripts/hash_images.sh): equal lists on two commits
# say the change between them alters no image.
add_executable(hash_images hash_images.cpp)
target_link_libraries(hash_images PRIVATE clshade::tools)
target_compile_definitions(hash_images PRIVATE PROJECT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Light culling's frames (camera height and depth range), culled against culling off.
add_executable(bench_cull bench_cull.cpp)
target_link_libraries(bench_cull PRIVATE clshade::tools)
