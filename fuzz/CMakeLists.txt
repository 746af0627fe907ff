# libFuzzer targets (docs/ROBUSTNESS.md). Built only with -DCLSHADE_FUZZ=ON and clang; the
# top-level CMakeLists.txt has already given every source ASan, UBSan and fuzzer-no-link.
function(clshade_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE clshade::io)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

clshade_fuzzer(fuzz_scene)
clshade_fuzzer(fuzz_gbuffer)
clshade_fuzzer(fuzz_texture)

# The seed generator: tiny valid EXR G-buffers and textures from the project's own writer and
# OpenImageIO (fuzz/corpus/ holds its output, checked in). A plain program, not a fuzzer.
add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE clshade::io PkgConfig::OIIO)
