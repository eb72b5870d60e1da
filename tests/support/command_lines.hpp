#pragma once

/// @file
/// The standard output of a shell command, line by line, for the tests that inspect the
/// built libraries and objects with `nm`.

#include <array>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace odilab::test {

/// The lines `command` prints on standard output (without their line ends), or nullopt when
/// the command cannot be started.
inline std::optional<std::vector<std::string>> command_lines(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), &pclose);
  if (pipe == nullptr) {
    return std::nullopt;
  }
  std::vector<std::string> lines;
  std::array<char, 4096> line{};
  while (std::fgets(line.data(), static_cast<int>(line.size()), pipe.get()) != nullptr) {
    std::string text(line.data());
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) {
      text.pop_back();
    }
    lines.push_back(std::move(text));
  }
  return lines;
}

}  // namespace odilab::test
