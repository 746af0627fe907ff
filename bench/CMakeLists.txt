find_package(benchmark REQUIRED)
add_executable(bench_shade bench_shade.cpp)
target_link_libraries(bench_shade PRIVATE clshade::tools benchmark::benchmark)
target_compile_definitions(bench_shade PRIVATE CLSHADE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
