#include "core/outputs.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

namespace tiltbox {

void write_file_atomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const fs::path temp = target.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temp.string());
    out << content;
    out.flush();
    if (!out) throw std::runtime_error("write failed: " + temp.string());
  }
  fs::rename(temp, target);
}

void write_json_atomically(const std::string& path, const nlohmann::json& value) {
  write_file_atomically(path, value.dump(2) + "\n");
}

std::string exact(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

CsvWriter::CsvWriter(const std::string& path, const std::string& header) : path_(path) {
  namespace fs = std::filesystem;
  if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path());
  out_.open(path_ + ".partial", std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write " + path_ + ".partial");
  out_ << header << '\n' << std::flush;
}

CsvWriter::CsvWriter(const std::string& path, const std::string& header, std::size_t keep_rows) : path_(path) {
  const std::string partial = path_ + ".partial";
  std::ifstream in(partial);
  if (!in) throw std::runtime_error("cannot resume " + partial + ": it is missing");
  std::string line, kept;
  if (!std::getline(in, line) || line != header) throw std::runtime_error("cannot resume " + partial + ": another header");
  kept = line + '\n';
  std::size_t rows = 0;
  while (rows < keep_rows && std::getline(in, line) && !in.eof()) {  // a row cut by the kill has no newline
    kept += line + '\n';
    ++rows;
  }
  if (rows < keep_rows) {
    throw std::runtime_error("cannot resume " + partial + ": it has " + std::to_string(rows) +
                             " complete rows, the checkpoint " + std::to_string(keep_rows));
  }
  in.close();
  rows_ = rows;
  write_file_atomically(partial, kept);
  out_.open(partial, std::ios::app);
  if (!out_) throw std::runtime_error("cannot write " + partial);
}

CsvWriter::~CsvWriter() {
  if (!closed_) out_.close();  // left as NAME.partial: the run did not finish
}

void CsvWriter::row(const std::string& line) {
  out_ << line << '\n' << std::flush;
  ++rows_;
}

void CsvWriter::close() {
  if (closed_) return;
  out_.close();
  std::filesystem::rename(path_ + ".partial", path_);
  closed_ = true;
}

}  // namespace tiltbox
