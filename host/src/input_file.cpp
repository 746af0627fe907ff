#include "input_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "clshade/error.hpp"

namespace clshade::detail {

namespace {

std::string bytes_text(std::uintmax_t n) {
  if (n >= kMiB && n % kMiB == 0) return std::to_string(n / kMiB) + " MiB";
  return std::to_string(n) + " bytes";
}

}  // namespace

void check_input_file(const std::string& path, const char* kind, std::uintmax_t min_bytes, std::uintmax_t max_bytes) {
  struct stat st {};
  // stat follows symbolic links: a link to a regular file is one.
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(path, "", std::string("cannot open ") + kind + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    throw InputError(path, "", std::string("not a regular file (a directory, device or pipe); expected a ") + kind);
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size < min_bytes)
    throw InputError(path, "", std::string("is ") + bytes_text(size) + "; a " + kind + " has at least " +
                                   bytes_text(min_bytes));
  if (size > max_bytes)
    throw InputError(path, "", std::string("is ") + bytes_text(size) + "; a " + kind + " is at most " +
                                   bytes_text(max_bytes) + " here");
}

}  // namespace clshade::detail
