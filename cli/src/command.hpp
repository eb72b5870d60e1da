#pragma once

/// @file
/// The subcommands of the `odilab` executable.
///
/// Each subcommand parses its own arguments with Boost.Program_options and returns the
/// process exit code (0 success, 1 a requested check failed). Bad input is reported by
/// throwing core::InvalidInput or a boost::program_options::error before any output file
/// is created; main() prints it as one line on stderr and exits with code 2.

#include <string>
#include <vector>

namespace odilab::cli {

using Args = std::vector<std::string>;

int run_gains(const Args& args);
int run_viable_map(const Args& args);
int run_portrait(const Args& args);
int run_qp(const Args& args);
int run_verify(const Args& args);
int run_sweep(const Args& args);
int run_tune(const Args& args);
int run_notebook(const Args& args);
int run_plot(const Args& args);
int run_robot_info(const Args& args);
int run_simulate_plant(const Args& args);
int run_study(const Args& args);

}  // namespace odilab::cli
