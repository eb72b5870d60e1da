#include "odilab/core/atomic_file.hpp"

#include <fmt/format.h>
#include <fmt/std.h>

#include <stdexcept>
#include <system_error>

#include "odilab/core/error.hpp"

namespace odilab::core {

AtomicFile::AtomicFile(std::filesystem::path target, const std::string& parameter)
    : target_(std::move(target)) {
  std::error_code ec;
  if (std::filesystem::is_directory(target_, ec)) {
    throw InvalidInput(parameter, target_.string(), "a file path, not a directory");
  }
  temporary_ = target_;
  temporary_ += ".tmp";
  stream_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!stream_) {
    throw InvalidInput(parameter, target_.string(), "a path in an existing, writable folder");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
  }
}

void AtomicFile::commit() {
  commit_as(target_);
}

void AtomicFile::commit_as(const std::filesystem::path& other) {
  stream_.flush();
  const bool ok = static_cast<bool>(stream_);
  stream_.close();
  if (!ok || stream_.fail()) {
    throw std::runtime_error(fmt::format("writing {} failed (disk full?)", target_));
  }
  std::error_code ec;
  std::filesystem::rename(temporary_, other, ec);
  if (ec) {
    throw std::runtime_error(
        fmt::format("renaming {} to {} failed: {}", temporary_, other, ec.message()));
  }
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target, std::string_view content,
                           const std::string& parameter) {
  AtomicFile file(target, parameter);
  file.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  file.commit();
}

void ensure_directory(const std::filesystem::path& dir, const std::string& parameter) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec)) {
    if (!std::filesystem::is_directory(dir, ec)) {
      throw InvalidInput(parameter, dir.string(), "a directory (the path exists and is a file)");
    }
    return;
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw InvalidInput(parameter, dir.string(),
                       fmt::format("a directory that can be created ({})", ec.message()));
  }
}

}  // namespace odilab::core
