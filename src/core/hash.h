#pragma once
// FNV-1a, 64 bit: a short, stable name for a long text (cache file names, build
// fingerprints). It names, it never decides: whoever compares keeps the full text too.
#include <cstdint>
#include <cstdio>
#include <string>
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

/// fnv1a as 16 hexadecimal digits.
inline std::string fnv1a_hex(std::string_view bytes) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(bytes)));
  return hex;
}

}  // namespace tiltbox
