#include "input_file.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <utility>
#include <vector>

#include "clshade/error.hpp"

namespace clshade::detail {

namespace {

std::string bytes_text(std::uintmax_t n) {
  if (n >= kMiB && n % kMiB == 0) return std::to_string(n / kMiB) + " MiB";
  return std::to_string(n) + " bytes";
}

// Sequential reading of a file whose size is known, for the structure checks.
class Reader {
 public:
  Reader(const std::string& path, std::uintmax_t size) : in_(path, std::ios::binary), size_(size) {}
  bool ok() const { return bool(in_); }
  std::uintmax_t offset() const { return offset_; }
  std::uintmax_t left() const { return size_ - offset_; }
  // Reads n bytes; false when the file has fewer left.
  bool read(void* out, std::uintmax_t n) {
    if (n > left() || !in_.read(static_cast<char*>(out), std::streamsize(n))) return false;
    offset_ += n;
    return true;
  }
  bool skip(std::uintmax_t n) {
    if (n > left() || !in_.seekg(std::streamoff(n), std::ios::cur)) return false;
    offset_ += n;
    return true;
  }
  // A NUL-terminated string of at most `max` characters; false if longer or past the end.
  bool cstring(std::string& s, std::size_t max) {
    s.clear();
    char c = 0;
    while (read(&c, 1)) {
      if (c == '\0') return true;
      if (s.size() == max) return false;
      s += c;
    }
    return false;
  }

 private:
  std::ifstream in_;
  std::uintmax_t size_;
  std::uintmax_t offset_ = 0;
};

std::uint32_t le32(const unsigned char* b) {
  return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
}
std::uint32_t be32(const unsigned char* b) {
  return std::uint32_t(b[3]) | std::uint32_t(b[2]) << 8 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[0]) << 24;
}

// The limits on what an EXR header may claim (check_exr); the readers have the same side and
// pixel limits (gbuffer_io.cpp, texture_io.cpp).
constexpr long long kMaxImageSide = 65536;
constexpr long long kMaxImagePixels = 1LL << 30;
constexpr std::uintmax_t kMaxRowBytes = 16 * kMiB;
constexpr std::uintmax_t kMaxTileBytes = 256 * kMiB;

// A box2i's width and height, in 64 bits (xmax - xmin + 1 overflows an int).
std::pair<long long, long long> window_size(const std::vector<unsigned char>& v, std::int32_t size) {
  if (size < 16) return {0, 0};
  auto at = [&](std::size_t i) { return (long long)std::int32_t(le32(v.data() + 4 * i)); };
  return {at(2) - at(0) + 1, at(3) - at(1) + 1};
}

// The entries of a chlist: name, NUL, then 16 bytes each; a NUL name ends the list.
std::size_t channel_count(const std::vector<unsigned char>& v, std::int32_t size) {
  std::size_t n = 0, i = 0;
  const auto end = std::size_t(size);
  while (i < end && v[i] != 0) {
    while (i < end && v[i] != 0) ++i;
    i += 1 + 16;
    ++n;
  }
  return n;
}

// OpenEXR's layout: magic, version and flags, then headers of attributes (name, type, int32
// size, value), each header ended by an empty name; a multi-part file's list of headers is ended
// by an empty header. Names are at most 255 characters (31 without the long-names flag).
void check_exr(Reader& r, const std::string& path) {
  auto fail = [&](const std::string& key, const std::string& why) {
    throw InputError(path, key, "malformed EXR header: " + why);
  };
  unsigned char head[8];
  if (!r.read(head, 8)) fail("", "the file ends inside the magic number and version");
  const bool multipart = (le32(head + 4) & 0x1000) != 0;
  for (int part = 0;; ++part) {
    bool empty = true;
    std::string name, type;
    std::pair<long long, long long> window{0, 0};
    std::pair<std::uint32_t, std::uint32_t> tile{0, 0};
    std::size_t channels = 0;
    const std::string part_text = multipart ? " of part " + std::to_string(part) : "";
    while (true) {
      const std::uintmax_t at = r.offset();
      if (!r.cstring(name, 255))
        fail("", "attribute name at byte " + std::to_string(at) + " is not NUL-terminated within 255 bytes");
      if (name.empty()) break;  // the end of this header
      empty = false;
      if (!r.cstring(type, 255)) fail(name, "the type name of attribute \"" + name + "\" is not NUL-terminated");
      unsigned char size_bytes[4];
      if (!r.read(size_bytes, 4)) fail(name, "the file ends before the size of attribute \"" + name + "\"");
      const auto size = std::int32_t(le32(size_bytes));
      if (size < 0 || std::uintmax_t(size) > r.left())
        fail(name, "attribute \"" + name + "\" (" + type + ")" + part_text + " claims " + std::to_string(size) +
                       " bytes; the file has " + std::to_string(r.left()) + " bytes left");
      if ((name == "dataWindow" && type == "box2i") || (name == "channels" && type == "chlist") ||
          (name == "tiles" && type == "tiledesc")) {
        std::vector<unsigned char> value(std::size_t(size) + 1, 0);  // + 1: a NUL ends a chlist
        if (!r.read(value.data(), std::uintmax_t(size))) fail(name, "cannot read attribute \"" + name + "\"");
        if (name == "dataWindow") window = window_size(value, size);
        else if (name == "channels") channels = channel_count(value, size);
        else if (size >= 8) tile = {le32(value.data()), le32(value.data() + 4)};
      } else {
        r.skip(std::uintmax_t(size));
      }
    }
    // OpenEXR sizes its line and tile buffers from these before reading any pixel: a header that
    // claims a frame far beyond SPEC's (65536 a side, 2^30 pixels) is refused here.
    if (!empty) {
      const auto [w, h] = window;
      if (w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels)
        fail("dataWindow", "the data window" + part_text + " is " + std::to_string(w) + "x" + std::to_string(h) +
                               "; expected 1 to " + std::to_string(kMaxImageSide) +
                               " pixels each way and at most 2^30 pixels");
      // 4 bytes a channel (float) and pixel: one row of all channels.
      if (std::uintmax_t(w) * std::uintmax_t(channels) * 4 > kMaxRowBytes)
        fail("channels", std::to_string(channels) + " channels" + part_text + " of " + std::to_string(w) +
                             " pixels make rows of more than " + bytes_text(kMaxRowBytes));
      if (tile.first > std::uint32_t(kMaxImageSide) || tile.second > std::uint32_t(kMaxImageSide) ||
          std::uintmax_t(tile.first) * tile.second * std::uintmax_t(channels) * 4 > kMaxTileBytes)
        fail("tiles", "tiles" + part_text + " of " + std::to_string(tile.first) + "x" + std::to_string(tile.second) +
                          " pixels of " + std::to_string(channels) + " channels are larger than " +
                          bytes_text(kMaxTileBytes));
    }
    // A single-part file has one header; a multi-part file's list ends with an empty header.
    if (!multipart || empty) return;
  }
}

// PNG: the signature, then chunks (big-endian length < 2^31, type, data, CRC) up to IEND.
void check_png(Reader& r, const std::string& path) {
  r.skip(8);  // the signature, already matched
  unsigned char head[8];
  while (true) {
    const std::uintmax_t at = r.offset();
    if (!r.read(head, 8))
      throw InputError(path, "IEND", "truncated PNG: the file ends at byte " + std::to_string(at) +
                                         " without an IEND chunk");
    const std::uint32_t length = be32(head);
    const std::string type(reinterpret_cast<const char*>(head + 4), 4);
    if (length > 0x7fffffffu || std::uintmax_t(length) + 4 > r.left())
      throw InputError(path, type, "truncated PNG: chunk \"" + type + "\" at byte " + std::to_string(at) +
                                       " claims " + std::to_string(length) + " bytes; the file has " +
                                       std::to_string(r.left() < 4 ? 0 : r.left() - 4) + " left");
    r.skip(std::uintmax_t(length) + 4);
    if (type == "IEND") return;
  }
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

void check_image_structure(const std::string& path, const char* kind) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(path, "", std::string("cannot open ") + kind + ": " + std::strerror(errno));
  Reader r(path, static_cast<std::uintmax_t>(st.st_size));
  if (!r.ok()) throw InputError(path, "", std::string("cannot open ") + kind + ": " + std::strerror(errno));
  std::array<unsigned char, 8> magic{};
  if (r.left() < magic.size()) return;  // too short for either; OpenImageIO will say what it is not
  Reader peek(path, r.left());
  if (!peek.read(magic.data(), magic.size())) return;
  static constexpr std::array<unsigned char, 4> kExr = {0x76, 0x2f, 0x31, 0x01};
  static constexpr std::array<unsigned char, 8> kPng = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::equal(kExr.begin(), kExr.end(), magic.begin())) check_exr(r, path);
  else if (std::equal(kPng.begin(), kPng.end(), magic.begin())) check_png(r, path);
}

bool has_exr_magic(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 4> magic{};
  return in.read(magic.data(), magic.size()) && magic == std::array<char, 4>{0x76, 0x2f, 0x31, 0x01};
}

}  // namespace clshade::detail
