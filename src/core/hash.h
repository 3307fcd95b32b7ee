#pragma once
// FNV-1a, 64 bit: a short, stable name for a long text (cache file names, build
// fingerprints). It names, it never decides: whoever compares keeps the full text too.
#include <cstdint>
#include <string_view>

namespace tiltbox {

inline std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace tiltbox
