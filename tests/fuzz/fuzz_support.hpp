#pragma once

/// @file
/// Helpers shared by the fuzz targets: the input as text, a check that crashes on purpose, and
/// a scratch folder for the parsers that read files.

#include <unistd.h>

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include "odilab/core/grid.hpp"

namespace odilab::fuzz {

/// The fuzzer's bytes as text.
inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  // libFuzzer hands bytes; viewing them as char is allowed aliasing.
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast)
  return {reinterpret_cast<const char*>(data), size};
}

/// Aborts (a fuzzer finding) with `what` on stderr unless `ok`.
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz check failed: %s\n", what);
    std::abort();
  }
}

/// Whether `text` looks like a range a:b:n (or a:b:nlog) with 10^5 < n <= kMaxRangePoints:
/// legal, but expanding it takes seconds and hundreds of MB under ASan, which the fuzzer reports
/// as a timeout or an out-of-memory although parse_range does what it documents. Targets skip
/// such inputs (counts above the limit are still parsed: they must be refused cheaply).
inline bool large_range(std::string_view text) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos) {
    return false;
  }
  std::string_view count = odilab::core::trim(text.substr(colon + 1));
  if (count.size() > 3 && count.substr(count.size() - 3) == "log") {
    count.remove_suffix(3);
  }
  count = odilab::core::trim(count);
  std::size_t n = 0;
  const auto [ptr, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
  return ec == std::errc() && n > 100'000 && n <= odilab::core::kMaxRangePoints;
}

/// A folder of this process under the temporary directory, created on first use, removed at
/// exit.
inline const std::filesystem::path& scratch_dir() {
  struct Scratch {
    std::filesystem::path path;
    Scratch()
        : path(std::filesystem::temp_directory_path() /
               ("odilab_fuzz_" + std::to_string(::getpid()))) {
      std::filesystem::create_directories(path);
    }
    Scratch(const Scratch&) = delete;
    Scratch& operator=(const Scratch&) = delete;
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Scratch scratch;
  return scratch.path;
}

/// Writes `bytes` to `path` (truncating).
inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  require(static_cast<bool>(out), "cannot write the scratch file");
}

}  // namespace odilab::fuzz
