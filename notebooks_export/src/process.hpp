#pragma once

/// @file
/// Running helper programs (jupyter, gnuplot) and finding them on PATH (internal).

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace odilab::notebooks_export::detail {

/// The first executable file named `name` in the folders of $PATH.
std::optional<std::filesystem::path> find_on_path(const std::string& name);

struct ProcessResult {
  bool exited = false;  ///< terminated normally
  int code = -1;        ///< exit status when exited
  std::string output;   ///< stdout and stderr, interleaved
};

/// Runs `program` with `args` in folder `cwd` (stdin from /dev/null), with `env` added to
/// the environment, and waits for it. Throws std::runtime_error if it cannot be started.
ProcessResult run_process(const std::filesystem::path& program,
                          const std::vector<std::string>& args, const std::filesystem::path& cwd,
                          const std::vector<std::pair<std::string, std::string>>& env = {});

/// The last non-empty line of `text` (trimmed), or "" if there is none.
std::string last_line(const std::string& text);

}  // namespace odilab::notebooks_export::detail
