#pragma once
// The readers under test take a path: each fuzz input is written to a temporary file, made once
// per process (mkstemps, so parallel fuzzers never share it), reused and removed at exit.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace clshade_fuzz {

// The file's name ends in `suffix` (".exr"), which picks OpenImageIO's reader. `Id` tells apart
// the files of a target that uses several suffixes.
template <int Id = 0>
const std::string& input_path(const char* suffix) {
  static const std::string path = [suffix] {
    const char* dir = std::getenv("TMPDIR");
    std::string templ = std::string(dir && *dir ? dir : "/tmp") + "/clshade-fuzz-XXXXXX" + suffix;
    int fd = mkstemps(templ.data(), int(std::string(suffix).size()));
    if (fd < 0) {
      std::perror("clshade fuzz: mkstemps");
      std::abort();
    }
    close(fd);
    static std::string to_remove = templ;
    std::atexit([] { std::remove(to_remove.c_str()); });
    return templ;
  }();
  return path;
}

// Replaces the file's contents with the input.
template <int Id = 0>
const std::string& write_input(const char* suffix, const uint8_t* data, size_t size) {
  const std::string& path = input_path<Id>(suffix);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror("clshade fuzz: writing the input file");
    std::abort();
  }
  return path;
}

}  // namespace clshade_fuzz
