#pragma once
// Files a run writes. Everything goes through write_file_atomically, so a killed run never
// leaves a half-written file under its final name.
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace tiltbox {

/// Writes `content` to `path` via a temporary file in the same folder and a rename.
void write_file_atomically(const std::string& path, const std::string& content);

void write_json_atomically(const std::string& path, const nlohmann::json& value);

/// Formats a double so it reads back bitwise (17 significant digits).
std::string exact(double x);

/// A CSV written row by row and flushed per row: what was written before a crash stays
/// valid lines. Named NAME.partial while open, renamed to NAME on close().
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::string& header);
  /// Continues NAME.partial of a run resumed from a checkpoint: keeps its header (which
  /// must be `header`) and its first `keep_rows` rows, drops any written after the
  /// checkpoint, and appends from there. Throws std::runtime_error if it holds fewer.
  CsvWriter(const std::string& path, const std::string& header, std::size_t keep_rows);
  ~CsvWriter();
  void row(const std::string& line);
  void close();
  std::size_t rows() const { return rows_; }  ///< below the header, kept ones included

 private:
  std::string path_;
  std::ofstream out_;
  std::size_t rows_ = 0;
  bool closed_ = false;
};

}  // namespace tiltbox
