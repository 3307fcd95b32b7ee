#pragma once
// Bytes of a checkpoint: values written as their in-memory bits, so a state read back is
// bitwise the state written (same build, same machine: the file is not a portable format).
// The reader checks every length against what is left and reports a short or corrupt
// file as an InputError naming it, never reads past the end.
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/errors.h"
#include "core/vec.h"

namespace tiltbox {

class BinaryWriter {
 public:
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const char*>(&value);
    bytes_.append(p, sizeof(T));
  }
  void put(const Vec2& v) {
    put(v.x());
    put(v.y());
  }
  template <class T>
  void put_vector(const std::vector<T>& values) {
    put(static_cast<std::uint64_t>(values.size()));
    for (const T& v : values) put(v);
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    bytes_.append(s);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class BinaryReader {
 public:
  /// `source` names the file in error messages.
  BinaryReader(const std::string& bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}

  template <class T>
    requires std::is_trivially_copyable_v<T>
  T get() {
    need(sizeof(T), "a value");
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  Vec2 get_vec2() {
    const double x = get<double>();
    return {x, get<double>()};
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    const std::size_t each = std::is_same_v<T, Vec2> ? 2 * sizeof(double) : sizeof(T);
    if (n > (bytes_.size() - at_) / each) fail("a list longer than the file");
    std::vector<T> out;
    out.reserve(static_cast<std::size_t>(n));
    for (std::uint64_t k = 0; k < n; ++k) {
      if constexpr (std::is_same_v<T, Vec2>) {
        out.push_back(get_vec2());
      } else {
        out.push_back(get<T>());
      }
    }
    return out;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(static_cast<std::size_t>(n), "a string");
    std::string s = bytes_.substr(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  bool at_end() const { return at_ == bytes_.size(); }
  /// Throws the reader's InputError: the checkpoint does not hold what its reader expects.
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(source_, "", "corrupt or incompatible checkpoint: " + what + " at byte " + std::to_string(at_));
  }

 private:
  void need(std::size_t n, const char* what) const {
    if (n > bytes_.size() - at_) fail(std::string("the file ends inside ") + what);
  }
  const std::string& bytes_;
  std::string source_;
  std::size_t at_ = 0;
};

}  // namespace tiltbox
