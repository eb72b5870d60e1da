#include "options.hpp"

#include <fmt/format.h>

#include <charconv>
#include <iostream>

#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"

namespace odilab::cli {

std::string flag_name(const std::string& flag) {
  return "--" + flag;
}

bool parse_args(const Args& args, const po::options_description& options, po::variables_map& vm,
                const std::string& usage, const po::positional_options_description* positional) {
  po::options_description all = options;
  all.add_options()("help,h", "show this help and exit");
  auto parser = po::command_line_parser(args).options(all);
  if (positional != nullptr) {
    parser.positional(*positional);
  } else {
    parser.positional(po::positional_options_description());
  }
  po::store(parser.run(), vm);
  if (vm.count("help") != 0U) {
    std::cout << usage << "\n\n" << all << "\n";
    return false;
  }
  po::notify(vm);
  return true;
}

double number(const po::variables_map& vm, const std::string& flag) {
  return core::parse_number(flag_name(flag), vm[flag].as<std::string>());
}

double number_or(const po::variables_map& vm, const std::string& flag, double fallback) {
  return vm.count(flag) != 0U ? number(vm, flag) : fallback;
}

std::vector<double> range_or(const po::variables_map& vm, const std::string& flag,
                             const std::string& fallback) {
  const std::string text = vm.count(flag) != 0U ? vm[flag].as<std::string>() : fallback;
  return core::parse_range(flag_name(flag), text);
}

long integer_or(const po::variables_map& vm, const std::string& flag, long fallback, long lo,
                long hi) {
  if (vm.count(flag) == 0U) {
    return fallback;
  }
  const std::string text = vm[flag].as<std::string>();
  long value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || value < lo ||
      value > hi) {
    throw core::InvalidInput(flag_name(flag), fmt::format("'{}'", text),
                             fmt::format("a whole number from {} to {}", lo, hi));
  }
  return value;
}

Format format(const po::variables_map& vm) {
  const std::string text = vm.count("format") != 0U ? vm["format"].as<std::string>() : "text";
  if (text == "text") {
    return Format::Text;
  }
  if (text == "json") {
    return Format::Json;
  }
  throw core::InvalidInput("--format", fmt::format("'{}'", text), "text or json");
}

}  // namespace odilab::cli
