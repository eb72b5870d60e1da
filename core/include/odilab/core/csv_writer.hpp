#pragma once

/// @file
/// CSV files with a header row, written atomically.
///
/// Numbers are written in the shortest form that reads back to the same double, so files
/// are byte-for-byte reproducible; column names carry SI units (`h_m`, `hd_mps`, `t_s`).

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "odilab/core/atomic_file.hpp"

namespace odilab::core {

/// One cell: a number, an integer, a boolean (written 0/1) or a text (written as is; it must
/// not contain a comma, quote or newline).
class CsvField {
 public:
  CsvField(double v) : value_(v) {}                                    // NOLINT: implicit by design
  CsvField(int v) : value_(static_cast<std::int64_t>(v)) {}            // NOLINT
  CsvField(long v) : value_(static_cast<std::int64_t>(v)) {}           // NOLINT
  CsvField(long long v) : value_(static_cast<std::int64_t>(v)) {}      // NOLINT
  CsvField(unsigned long v) : value_(static_cast<std::int64_t>(v)) {}  // NOLINT
  CsvField(bool v) : value_(static_cast<std::int64_t>(v ? 1 : 0)) {}   // NOLINT
  CsvField(std::string_view v) : value_(v) {}                          // NOLINT
  CsvField(const char* v) : value_(std::string_view(v)) {}             // NOLINT

  /// Appends the cell's text to `out`.
  void append_to(std::string& out) const;

 private:
  std::variant<double, std::int64_t, std::string_view> value_;
};

/// Appends one CSV line (fields joined by commas, then '\n') to `out`.
void append_csv_line(std::string& out, std::initializer_list<CsvField> fields);

/// Writes a CSV file: the header on construction, rows as they come, renamed into place on
/// commit(). Destroyed without commit(), it leaves no file behind.
class CsvWriter {
 public:
  /// Throws InvalidInput naming `parameter` if the file cannot be created, or if a column
  /// name is empty or contains a comma.
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& columns,
            const std::string& parameter = "out");

  std::size_t columns() const noexcept { return columns_; }

  /// Writes one row; throws std::invalid_argument if it has the wrong number of fields.
  void write_row(std::initializer_list<CsvField> fields);
  /// Writes pre-formatted lines (from append_csv_line), e.g. a chunk computed in parallel.
  void write_lines(std::string_view lines);
  /// Rows written so far.
  std::size_t rows() const noexcept { return rows_; }
  void commit() { file_.commit(); }
  /// Commits under another name (see AtomicFile::commit_as()).
  void commit_as(const std::filesystem::path& other) { file_.commit_as(other); }

 private:
  AtomicFile file_;
  std::size_t columns_;
  std::size_t rows_ = 0;
  std::string line_;
};

}  // namespace odilab::core
