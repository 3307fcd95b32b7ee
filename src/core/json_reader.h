#pragma once
// A strict reader for scene files: every value is read through a JsonReader that knows its
// file and JSON path, checks type and range, and refuses keys nobody asked for. Every error
// is an InputError "file: /path: message".
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/errors.h"

namespace tiltbox {

/// Admissible range of a number; open or closed at either end.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  static Range any() { return {}; }
};

/// A number as a person writes it ("100", "0.0545"; up to 10 significant digits), for messages.
std::string format_number(double x);

/// Reads one JSON value at a known path of a known file.
class JsonReader {
 public:
  JsonReader(const nlohmann::json& value, std::string file, std::string path);

  /// Parses a whole file; a missing file or malformed JSON is an InputError.
  static nlohmann::json parse_file(const std::string& file);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const nlohmann::json& raw() const { return *value_; }
  [[noreturn]] void fail(const std::string& message) const;

  // --- this value itself
  double as_number(Range range = Range::any()) const;
  long long as_integer(long long lo, long long hi) const;
  bool as_bool() const;
  std::string as_string() const;
  std::string as_choice(const std::vector<std::string>& choices) const;
  std::vector<JsonReader> as_array(std::size_t min_size = 0,
                                   std::size_t max_size = std::numeric_limits<std::size_t>::max()) const;
  bool is_object() const { return value_->is_object(); }
  bool is_string() const { return value_->is_string(); }
  bool is_null() const { return value_->is_null(); }

  // --- members of this object (each access marks the key as known)
  bool has(const std::string& key);
  JsonReader at(const std::string& key);                      ///< required member
  std::optional<JsonReader> find(const std::string& key);     ///< optional member
  double number(const std::string& key, Range range = Range::any());
  double number_or(const std::string& key, double fallback, Range range = Range::any());
  long long integer(const std::string& key, long long lo, long long hi);
  long long integer_or(const std::string& key, long long fallback, long long lo, long long hi);
  bool boolean_or(const std::string& key, bool fallback);
  std::string string(const std::string& key);
  std::string string_or(const std::string& key, const std::string& fallback);
  std::string choice_or(const std::string& key, const std::string& fallback,
                        const std::vector<std::string>& choices);

  /// Refuses any member key that was not read or declared known. Call once per object.
  void finish() const;
  /// Declares a key as known without reading it (read elsewhere).
  void allow(const std::string& key) { known_.insert(key); }

 private:
  void require_object() const;
  const nlohmann::json* value_;  // owned by the caller, outlives the reader
  std::string file_;
  std::string path_;
  std::set<std::string> known_;
};

}  // namespace tiltbox
