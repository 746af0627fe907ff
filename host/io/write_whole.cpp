#include "write_whole.hpp"

#include <filesystem>
#include <random>

#include "clshade/error.hpp"

namespace clshade::detail {
namespace {

// A fresh name next to `path` (same folder, so the rename stays on one file system). Not
// mkstemp: its 0600 mode would survive the rename; the writer creates it with the umask.
std::string temporary_beside(const std::string& path) {
  static const char digits[] = "0123456789abcdef";
  std::random_device rd;
  for (;;) {
    std::string tmp = path + ".tmp-";
    for (int k = 0; k < 8; ++k) tmp += digits[rd() % 16];
    std::error_code ec;
    if (!std::filesystem::exists(tmp, ec)) return tmp;
  }
}

}  // namespace

void write_whole(const std::string& path, const std::function<std::string(const std::string& tmp)>& write) {
  namespace fs = std::filesystem;
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw Error("cannot write " + path + ": the folder " + parent.string() + " does not exist");
  const std::string tmp = temporary_beside(path);
  std::string problem = write(tmp);
  if (problem.empty()) {
    fs::rename(tmp, path, ec);
    if (ec) problem = "cannot rename the temporary file over it: " + ec.message();
  }
  if (!problem.empty()) {
    fs::remove(tmp, ec);
    throw Error("cannot write " + path + ": " + problem);
  }
}

void write_image_whole(const std::string& path, const char* format, const OIIO::ImageSpec& spec, const void* data) {
  // OIIO's EXR and TIFF writers stamp the time of writing (capDate, DateTime) where the spec
  // gives none: an empty one keeps the file a function of its pixels, so that the same image
  // gives the same bytes whenever and wherever it is written (a sequence split over machines).
  OIIO::ImageSpec stamped = spec;
  if (!stamped.find_attribute("DateTime")) stamped.attribute("DateTime", "");
  write_whole(path, [&](const std::string& tmp) -> std::string {
    auto out = OIIO::ImageOutput::create(format);
    if (!out) return std::string("no ") + format + " writer: " + OIIO::geterror();
    if (!out->open(tmp, stamped) || !out->write_image(stamped.format, data) || !out->close()) return out->geterror();
    return "";
  });
}

}  // namespace clshade::detail
