#pragma once
// The on-disk cache of built programs: one file per (device, driver, kernel source, options),
// holding the device binary, or no binary where the driver keeps its own cache of builds (a
// marker: the program was built here before, and the driver's cache holds it). Two processes may share the folder: entries are written to a
// temporary name and renamed, so a reader sees a whole entry or none. A reader checks an entry's
// header, key and checksum before trusting it; a corrupt or stale entry is rebuilt and replaced.
#include <optional>
#include <string>
#include <vector>

namespace clshade::detail {

// The cache folder: $CLSHADE_CACHE_DIR, else $XDG_CACHE_HOME/clshade, else $HOME/.cache/clshade.
// Empty (no disk cache) when CLSHADE_CACHE_DIR is "off" or no folder can be named.
std::string program_cache_dir();

// The binary stored under `key`, if a whole and matching entry exists; an empty vector for a
// marker entry.
std::optional<std::vector<unsigned char>> load_cached_binary(const std::string& dir, const std::string& key);

// Stores `binary` under `key` (empty: a marker); failures (a read-only folder, a full disk) are
// ignored: the cache only saves time.
void store_cached_binary(const std::string& dir, const std::string& key, const std::vector<unsigned char>& binary);

// Whether the driver of `platform` keeps a cache of its own builds that a later process finds:
// PoCL does (its kernel cache, keyed by source, options and device), unless POCL_KERNEL_CACHE=0.
// There a binary in our cache repeats the driver's entry, and asking PoCL for one costs a
// compile of every kernel of the program for a generic work-group size (seconds; a launch
// compiles its own size again).
bool driver_caches_builds(const std::string& platform);

// 64-bit FNV-1a, stable across runs and machines (std::hash is not).
unsigned long long fnv1a(const void* data, size_t size, unsigned long long h = 0xcbf29ce484222325ull);

}  // namespace clshade::detail
