#pragma once

/// @file
/// Shared helpers of the subcommands: parsing numbers and ranges from Boost.Program_options
/// values with odilab's error messages, and common flags.

#include <boost/program_options.hpp>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"

namespace odilab::cli {

namespace po = boost::program_options;

/// Output format of commands that print a result.
enum class Format { Text, Json };

/// Parses `args` against `options` (no positional arguments unless `positional` is given);
/// returns false after printing the help text if --help was given.
bool parse_args(const Args& args, const po::options_description& options, po::variables_map& vm,
                const std::string& usage,
                const po::positional_options_description* positional = nullptr);

/// A flag's value as one finite number ("--xi 1.2"); `flag` is the name without dashes.
double number(const po::variables_map& vm, const std::string& flag);
/// Same, or `fallback` when the flag was not given.
double number_or(const po::variables_map& vm, const std::string& flag, double fallback);
/// A flag's value as a range (see core/grid.hpp); `fallback` when not given.
std::vector<double> range_or(const po::variables_map& vm, const std::string& flag,
                             const std::string& fallback);
/// A whole number in [lo, hi].
long integer_or(const po::variables_map& vm, const std::string& flag, long fallback, long lo,
                long hi);
/// "text" or "json".
Format format(const po::variables_map& vm);

/// The option name as shown in error messages: "--xi".
std::string flag_name(const std::string& flag);

}  // namespace odilab::cli
