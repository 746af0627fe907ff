#include "program_cache.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace clshade::detail {
namespace {

constexpr char kMagic[8] = {'C', 'L', 'S', 'H', 'B', 'I', 'N', '1'};

std::string hex(unsigned long long v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", v);
  return buf;
}

std::string entry_path(const std::string& dir, const std::string& key) {
  return dir + "/" + hex(fnv1a(key.data(), key.size())) + ".bin";
}

void put_u64(std::string& out, unsigned long long v) {
  for (int i = 0; i < 8; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
}
bool get_u64(const std::string& in, size_t& at, unsigned long long& v) {
  if (at + 8 > in.size()) return false;
  v = 0;
  for (int i = 0; i < 8; ++i) v |= (unsigned long long)(unsigned char)in[at + size_t(i)] << (8 * i);
  at += 8;
  return true;
}

}  // namespace

unsigned long long fnv1a(const void* data, size_t size, unsigned long long h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string program_cache_dir() {
  if (const char* d = std::getenv("CLSHADE_CACHE_DIR"); d && *d) return std::strcmp(d, "off") == 0 ? "" : d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/clshade";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/clshade";
  return "";
}

bool driver_caches_builds(const std::string& platform) {
  if (platform.find("Portable Computing Language") == std::string::npos) return false;
  const char* cache = std::getenv("POCL_KERNEL_CACHE");
  return !(cache && std::strcmp(cache, "0") == 0);
}

// Entry: magic, key length, key, binary length, binary checksum, binary.
std::optional<std::vector<unsigned char>> load_cached_binary(const std::string& dir, const std::string& key) {
  if (dir.empty()) return std::nullopt;
  std::error_code ec;
  const std::string path = entry_path(dir, key);
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > (1ull << 30)) return std::nullopt;
  std::ifstream f(path, std::ios::binary);
  std::string data(size, '\0');
  if (!f.read(data.data(), std::streamsize(size))) return std::nullopt;
  size_t at = sizeof kMagic;
  unsigned long long key_len = 0, bin_len = 0, sum = 0;
  if (data.size() < at || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0) return std::nullopt;
  if (!get_u64(data, at, key_len) || key_len > data.size() - at || data.compare(at, key_len, key) != 0 ||
      key_len != key.size())
    return std::nullopt;
  at += key_len;
  if (!get_u64(data, at, bin_len) || !get_u64(data, at, sum) || bin_len != data.size() - at) return std::nullopt;
  if (fnv1a(data.data() + at, bin_len) != sum) return std::nullopt;
  return std::vector<unsigned char>(data.begin() + std::ptrdiff_t(at), data.end());
}

void store_cached_binary(const std::string& dir, const std::string& key, const std::vector<unsigned char>& binary) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::string data(kMagic, sizeof kMagic);
  put_u64(data, key.size());
  data += key;
  put_u64(data, binary.size());
  put_u64(data, fnv1a(binary.data(), binary.size()));
  data.append(reinterpret_cast<const char*>(binary.data()), binary.size());
  const std::string path = entry_path(dir, key);
  std::random_device rd;
  const std::string tmp = path + "." + std::to_string(getpid()) + "." + hex((unsigned long long)rd() << 32 | rd()) + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f.write(data.data(), std::streamsize(data.size())) || !f.flush()) {
      f.close();
      std::filesystem::remove(tmp, ec);
      return;
    }
  }
  std::filesystem::rename(tmp, path, ec);  // atomic: readers see the old entry or the new one
  if (ec) std::filesystem::remove(tmp, ec);
}

}  // namespace clshade::detail
