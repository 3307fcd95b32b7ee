#include "core/json_reader.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace tiltbox {
namespace {

std::string type_name(const nlohmann::json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

std::string shown(const nlohmann::json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string describe(const Range& r) {
  const bool has_lo = std::isfinite(r.lo);
  const bool has_hi = std::isfinite(r.hi);
  if (has_lo && has_hi) {
    return std::string("must be in ") + (r.lo_open ? "(" : "[") + format_number(r.lo) + ", " +
           format_number(r.hi) + (r.hi_open ? ")" : "]");
  }
  if (has_lo) return std::string("must be ") + (r.lo_open ? "> " : ">= ") + format_number(r.lo);
  if (has_hi) return std::string("must be ") + (r.hi_open ? "< " : "<= ") + format_number(r.hi);
  return "must be finite";
}

bool inside(const Range& r, double x) {
  if (!std::isfinite(x)) return false;
  if (r.lo_open ? !(x > r.lo) : !(x >= r.lo)) return false;
  if (r.hi_open ? !(x < r.hi) : !(x <= r.hi)) return false;
  return true;
}

}  // namespace

std::string format_number(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

JsonReader::JsonReader(const nlohmann::json& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

nlohmann::json JsonReader::parse_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "cannot open file");
  try {
    return nlohmann::json::parse(in, nullptr, true, /*ignore_comments=*/false);
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann's message starts with "[json.exception.parse_error.101] parse error at line..."
    std::string what = e.what();
    const auto pos = what.find("] ");
    throw InputError(file, "", "malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
}

void JsonReader::fail(const std::string& message) const {
  throw InputError(file_, path_.empty() ? "/" : path_, message);
}

void JsonReader::require_object() const {
  if (!value_->is_object()) fail("must be an object (got " + type_name(*value_) + ")");
}

double JsonReader::as_number(Range range) const {
  if (!value_->is_number()) fail("must be a number (got " + type_name(*value_) + " " + shown(*value_) + ")");
  const double x = value_->get<double>();
  if (!inside(range, x)) fail(describe(range) + " (got " + format_number(x) + ")");
  return x;
}

long long JsonReader::as_integer(long long lo, long long hi) const {
  if (!value_->is_number_integer()) {
    fail("must be an integer (got " + type_name(*value_) + " " + shown(*value_) + ")");
  }
  const long long x = value_->get<long long>();
  if (x < lo || x > hi) {
    fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + std::to_string(x) + ")");
  }
  return x;
}

bool JsonReader::as_bool() const {
  if (!value_->is_boolean()) fail("must be true or false (got " + type_name(*value_) + ")");
  return value_->get<bool>();
}

std::string JsonReader::as_string() const {
  if (!value_->is_string()) fail("must be a string (got " + type_name(*value_) + ")");
  return value_->get<std::string>();
}

std::string JsonReader::as_choice(const std::vector<std::string>& choices) const {
  const std::string s = as_string();
  for (const auto& c : choices) {
    if (s == c) return s;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
  fail("must be one of " + list + " (got \"" + s + "\")");
}

std::vector<JsonReader> JsonReader::as_array(std::size_t min_size, std::size_t max_size) const {
  if (!value_->is_array()) fail("must be an array (got " + type_name(*value_) + ")");
  if (value_->size() < min_size || value_->size() > max_size) {
    std::string bound = max_size == std::numeric_limits<std::size_t>::max()
                            ? "at least " + std::to_string(min_size)
                            : (min_size == max_size ? "exactly " + std::to_string(min_size)
                                                    : std::to_string(min_size) + " to " + std::to_string(max_size));
    fail("must have " + bound + " elements (got " + std::to_string(value_->size()) + ")");
  }
  std::vector<JsonReader> out;
  out.reserve(value_->size());
  for (std::size_t i = 0; i < value_->size(); ++i) {
    out.emplace_back((*value_)[i], file_, path_ + "/" + std::to_string(i));
  }
  return out;
}

bool JsonReader::has(const std::string& key) {
  require_object();
  known_.insert(key);
  return value_->contains(key);
}

JsonReader JsonReader::at(const std::string& key) {
  require_object();
  known_.insert(key);
  const auto it = value_->find(key);
  if (it == value_->end()) throw InputError(file_, path_ + "/" + key, "required field is missing");
  return JsonReader(*it, file_, path_ + "/" + key);
}

std::optional<JsonReader> JsonReader::find(const std::string& key) {
  if (!has(key)) return std::nullopt;
  return at(key);
}

double JsonReader::number(const std::string& key, Range range) { return at(key).as_number(range); }

double JsonReader::number_or(const std::string& key, double fallback, Range range) {
  auto v = find(key);
  return v ? v->as_number(range) : fallback;
}

long long JsonReader::integer(const std::string& key, long long lo, long long hi) {
  return at(key).as_integer(lo, hi);
}

long long JsonReader::integer_or(const std::string& key, long long fallback, long long lo, long long hi) {
  auto v = find(key);
  return v ? v->as_integer(lo, hi) : fallback;
}

bool JsonReader::boolean_or(const std::string& key, bool fallback) {
  auto v = find(key);
  return v ? v->as_bool() : fallback;
}

std::string JsonReader::string(const std::string& key) { return at(key).as_string(); }

std::string JsonReader::string_or(const std::string& key, const std::string& fallback) {
  auto v = find(key);
  return v ? v->as_string() : fallback;
}

std::string JsonReader::choice_or(const std::string& key, const std::string& fallback,
                                  const std::vector<std::string>& choices) {
  auto v = find(key);
  return v ? v->as_choice(choices) : fallback;
}

void JsonReader::finish() const {
  require_object();
  for (const auto& [key, _] : value_->items()) {
    if (known_.count(key)) continue;
    std::string list;
    for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
    throw InputError(file_, path_ + "/" + key, "unknown key (this object takes: " + list + ")");
  }
}

}  // namespace tiltbox
