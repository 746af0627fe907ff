#pragma once
// The on-disk cache of built programs: one file per (device, driver, kernel source, options),
// holding the device binary. Two processes may share the folder: entries are written to a
// temporary name and renamed, so a reader sees a whole entry or none. A reader checks an entry's
// header, key and checksum before trusting it; a corrupt or stale entry is rebuilt and replaced.
#include <optional>
#include <string>
#include <vector>

namespace clshade::detail {

// The cache folder: $CLSHADE_CACHE_DIR, else $XDG_CACHE_HOME/clshade, else $HOME/.cache/clshade.
// Empty (no disk cache) when CLSHADE_CACHE_DIR is "off" or no folder can be named.
std::string program_cache_dir();

// The binary stored under `key`, if a whole and matching entry exists.
std::optional<std::vector<unsigned char>> load_cached_binary(const std::string& dir, const std::string& key);

// Stores `binary` under `key`; failures (a read-only folder, a full disk) are ignored: the cache
// only saves time.
void store_cached_binary(const std::string& dir, const std::string& key, const std::vector<unsigned char>& binary);

// 64-bit FNV-1a, stable across runs and machines (std::hash is not).
unsigned long long fnv1a(const void* data, size_t size, unsigned long long h = 0xcbf29ce484222325ull);

}  // namespace clshade::detail
