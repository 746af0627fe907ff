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

// Before OpenImageIO opens an image, the structure its libraries trust is checked
// (docs/ROBUSTNESS.md): an EXR's header attributes must each fit in the file (OpenEXR 3.1
// allocates what an attribute's size field says before reading it: gigabytes for a tiny file),
// and a PNG's chunks must each fit in the file up to IEND (a PNG that ends early leaks in
// OpenImageIO 2.4's libpng read callback). Other formats pass unchecked. Throws InputError
// naming the file, the attribute or chunk, and what was expected.
void check_image_structure(const std::string& path, const char* kind);

// True when the file starts with OpenEXR's magic number (76 2f 31 01).
bool has_exr_magic(const std::string& path);

}  // namespace clshade::detail
