#pragma once
// Every file clshade reads is checked before it is opened for reading: it must be a regular file
// (a FIFO, a directory or /dev/zero would block or never end) of a size that a real file of its
// kind can have. Throws InputError naming the file and what was expected.
#include <cstdint>
#include <string>

namespace clshade::detail {

constexpr std::uintmax_t kMiB = std::uintmax_t(1) << 20;

// `kind` names the file in the message ("scene file", "G-buffer", "texture", "image").
void check_input_file(const std::string& path, const char* kind, std::uintmax_t min_bytes, std::uintmax_t max_bytes);

}  // namespace clshade::detail
