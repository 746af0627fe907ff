#pragma once
#include <string_view>

namespace clshade::detail {
// kernels/*.cl concatenated, embedded at build time (cmake/embed_kernels.cmake).
std::string_view kernel_source();
}  // namespace clshade::detail
