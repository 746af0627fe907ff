find_package(GTest REQUIRED)

# Each test binary gets the source and golden folders as definitions, so it runs from anywhere.
function(clshade_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE clshade::tools GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    CLSHADE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CLSHADE_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/data/golden"
    CLSHADE_CLI="$<TARGET_FILE:clshade-cli>")
  add_test(NAME ${name} COMMAND ${name})
endfunction()

clshade_test(test_scene_io test_scene_io.cpp)
clshade_test(test_files test_files.cpp)
clshade_test(test_reference test_reference.cpp)
clshade_test(test_texture test_texture.cpp)
clshade_test(test_kernel test_kernel.cpp)
clshade_test(test_cli test_cli.cpp)
clshade_test(test_frames test_frames.cpp)
clshade_test(test_precision test_precision.cpp)
clshade_test(test_degenerate test_degenerate.cpp)

# `clshade --version` prints the project's version (from the generated clshade/version.hpp).
add_test(NAME cli_version COMMAND clshade-cli --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "^clshade ${PROJECT_VERSION}\n$")
clshade_test(test_cache test_cache.cpp)
