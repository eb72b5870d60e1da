#pragma once

/// @file
/// Runs bin/odilab (or mpirun with it) in a scratch folder for the end-to-end tests of the
/// studies: exit code, stdout and stderr.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "scratch.hpp"

namespace odilab::studies::testing {

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

/// `s` in single quotes for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string q(1, '\'');
  for (const char c : s) {
    if (c == '\'') {
      q.append("'\\''");
    } else {
      q.push_back(c);
    }
  }
  q.push_back('\'');
  return q;
}

inline std::filesystem::path odilab_binary() {
  return std::filesystem::path(ODILAB_BINARY_DIR) / "bin" / "odilab";
}

/// Runs the /bin/sh `script` in `dir`, its output captured.
inline CliRun run_shell(const std::string& script, const Scratch& dir) {
  const std::string command = "cd " + shell_quote(dir.path().string()) + " && { " + script +
                              "\n} >" + shell_quote((dir / "stdout").string()) + " 2>" +
                              shell_quote((dir / "stderr").string()) + " </dev/null";
  const int status = std::system(command.c_str());
  CliRun r;
  r.code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(dir / "stdout");
  r.err = read_text(dir / "stderr");
  std::filesystem::remove(dir / "stdout");
  std::filesystem::remove(dir / "stderr");
  return r;
}

/// Runs `prefix` (e.g. "mpirun -n 2") then bin/odilab with `args` in `dir`.
inline CliRun run_command(const std::string& prefix, const std::vector<std::string>& args,
                          const Scratch& dir) {
  std::string command =
      prefix + (prefix.empty() ? "" : " ") + shell_quote(odilab_binary().string());
  for (const auto& a : args) {
    command += ' ';
    command += shell_quote(a);
  }
  return run_shell(command, dir);
}

/// bin/odilab with `args` in `dir`.
inline CliRun odilab(const std::vector<std::string>& args, const Scratch& dir) {
  return run_command("", args, dir);
}

/// "mpirun -n N --oversubscribe" (with --allow-run-as-root as root, as under CI), or "" when
/// mpirun is not on the PATH.
///
/// Under scripts/test --sanitize (ASAN_OPTIONS set), the ranks get ASAN_OPTIONS with
/// detect_leaks=0: Open MPI 4.1 (Debian 12) leaves its init-time blocks unfreed at
/// MPI_Finalize (ompi_op_base_op_select and blocks of its MCA components, which are unloaded
/// before LeakSanitizer reports, so that their frames read "<unknown module>" and no
/// suppression can name them), and LeakSanitizer's exit code would fail every MPI run. The
/// address and undefined-behaviour checks stay on in the ranks; odilab's leaks are checked by
/// the same sweeps run in one process (ScenarioSweep, SweepCli, ...).
inline std::string mpirun(int ranks, const std::string& extra = "") {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) {
    return {};
  }
  std::string m = "mpirun -n " + std::to_string(ranks) + " --oversubscribe";
  if (::geteuid() == 0) {
    m += " --allow-run-as-root";
  }
  if (const char* asan = std::getenv("ASAN_OPTIONS"); asan != nullptr && *asan != '\0') {
    m += " -x 'ASAN_OPTIONS=" + std::string(asan) + ":detect_leaks=0'";
  }
  return extra.empty() ? m : m + " " + extra;
}

}  // namespace odilab::studies::testing
