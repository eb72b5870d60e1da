// Fuzz target: the text syntax of time-varying bounds (studies/bound_schedule.hpp). A parsed
// schedule must print canonically (to_text) and read back to the same schedule, and at() must
// give finite values for a piecewise-linear or constant bound.

#include <cmath>
#include <string>

#include "fuzz_support.hpp"
#include "odilab/core/error.hpp"
#include "odilab/studies/bound_schedule.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using odilab::fuzz::require;
  using odilab::studies::BoundKind;
  using odilab::studies::BoundSchedule;
  BoundSchedule schedule;
  try {
    schedule = BoundSchedule::parse(odilab::fuzz::as_text(data, size));
  } catch (const odilab::core::InvalidInput&) {
    return 0;
  }
  const std::string text = schedule.to_text();
  BoundSchedule again;
  try {
    again = BoundSchedule::parse(text);
  } catch (const odilab::core::InvalidInput&) {
    require(false, "to_text() does not parse");
  }
  require(again.to_text() == text, "to_text() of the reparsed schedule differs");
  require(again.kind() == schedule.kind(), "reparsed schedule has another kind");
  require(again.knots().size() == schedule.knots().size(), "reparsed knots differ in number");
  for (std::size_t i = 0; i < again.knots().size(); ++i) {
    require(again.knots()[i].t_s == schedule.knots()[i].t_s, "reparsed knot time differs");
    require(again.knots()[i].value_m == schedule.knots()[i].value_m, "reparsed knot value differs");
  }
  for (const double t : {-1.0, 0.0, 0.25, 1.0, 1e3}) {
    const auto sample = schedule.at(t);
    const auto sample_again = again.at(t);
    require(sample.value_m == sample_again.value_m ||
                (std::isnan(sample.value_m) && std::isnan(sample_again.value_m)),
            "at() differs after reparsing");
    if (schedule.kind() != BoundKind::Sine) {
      require(std::isfinite(sample.value_m), "piecewise-linear bound not finite");
    }
  }
  return 0;
}
