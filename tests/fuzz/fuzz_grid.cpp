// Fuzz target: the range and grid syntax of core/grid.hpp (parse_range, parse_number, Grid).
// Input: up to four lines, each a range (one grid axis); the whole input is also read as one
// number and as one range. Documented errors (core::InvalidInput) are expected; anything else,
// or a result that breaks the documented contract, crashes.

#include <cmath>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"

namespace {

using odilab::fuzz::require;

void check_range(const std::vector<double>& values) {
  require(!values.empty(), "parse_range returned no values");
  require(values.size() <= odilab::core::kMaxRangePoints, "parse_range returned too many values");
  for (const double v : values) {
    require(std::isfinite(v), "parse_range returned a non-finite value");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace core = odilab::core;
  const std::string_view text = odilab::fuzz::as_text(data, size);
  if (odilab::fuzz::large_range(text)) {
    return 0;
  }
  try {
    require(std::isfinite(core::parse_number("number", text)), "parse_number: not finite");
  } catch (const core::InvalidInput&) {
  }
  try {
    check_range(core::parse_range("range", text));
  } catch (const core::InvalidInput&) {
  }
  core::Grid grid;
  grid.max_points = 1'000'000;
  constexpr const char* kNames[] = {"a0", "a1", "a2", "a3"};
  std::size_t start = 0;
  for (std::size_t axis = 0; axis < 4 && start <= text.size(); ++axis) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view line = text.substr(start, end - start);
    if (!odilab::fuzz::large_range(line)) {
      try {
        std::vector<double> values = core::parse_range("axis", line);
        check_range(values);
        grid.add_axis(kNames[axis], std::move(values));
      } catch (const core::InvalidInput&) {
      }
    }
    start = end + 1;
  }
  require(grid.size() >= 1 && grid.size() <= grid.max_points, "grid size out of bounds");
  std::vector<double> point(grid.axes().size());
  grid.point(grid.size() - 1, point);
  for (std::size_t a = 0; a < grid.axes().size(); ++a) {
    require(point[a] == grid.axes()[a].values.back(), "last grid point is not the last values");
    require(grid.coordinate(0, a) == grid.axes()[a].values.front(), "first grid point");
  }
  return 0;
}
