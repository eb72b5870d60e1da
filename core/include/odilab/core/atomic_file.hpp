#pragma once

/// @file
/// Files that appear complete or not at all.

#include <filesystem>
#include <fstream>

namespace odilab::core {

/// Writes to `TARGET.tmp` and renames it to `TARGET` on commit(); if the object is destroyed
/// without commit() (an exception, an interruption), the temporary file is removed, so an
/// interrupted run never leaves a truncated file that looks finished.
class AtomicFile {
 public:
  /// Opens the temporary file; throws InvalidInput naming `parameter` if it cannot be created
  /// (missing or unwritable folder, the target is a directory).
  explicit AtomicFile(std::filesystem::path target, const std::string& parameter = "out");
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return stream_; }
  const std::filesystem::path& target() const noexcept { return target_; }

  /// Flushes, closes and renames into place; throws std::runtime_error if writing failed.
  void commit();
  /// Same, but renames to `other` instead of the target (e.g. `NAME.partial.csv` for the
  /// finished part of an interrupted job).
  void commit_as(const std::filesystem::path& other);

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::ofstream stream_;
  bool committed_ = false;
};

/// Writes `content` to `target` atomically.
void write_file_atomically(const std::filesystem::path& target, std::string_view content,
                           const std::string& parameter = "out");

/// Creates `dir` (and parents) if needed; throws InvalidInput naming `parameter` if it exists
/// and is not a directory or cannot be created.
void ensure_directory(const std::filesystem::path& dir, const std::string& parameter = "out");

}  // namespace odilab::core
