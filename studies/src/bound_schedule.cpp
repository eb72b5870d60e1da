#include "odilab/studies/bound_schedule.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"

namespace odilab::studies {
namespace {

constexpr const char* kSyntax =
    "a number (constant bound [m]), knots t:v;t:v;... with times strictly increasing "
    "(piecewise linear) or sine:offset:amplitude:frequency";

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> split(std::string_view s, bool (*is_sep)(char)) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || is_sep(s[i])) {
      parts.push_back(trim(s.substr(start, i - start)));
      start = i + 1;
    }
  }
  return parts;
}

/// A finite number, or InvalidInput naming `parameter` with the whole text.
double number_in(std::string_view token, const std::string& parameter, std::string_view text) {
  try {
    return core::parse_number(parameter, token);
  } catch (const core::InvalidInput&) {
    throw core::InvalidInput(parameter, std::string(text), kSyntax);
  }
}

}  // namespace

BoundSchedule BoundSchedule::constant(double value_m, const std::string& parameter) {
  core::require_finite(parameter, value_m);
  BoundSchedule b;
  b.knots_ = {{0.0, value_m}};
  return b;
}

BoundSchedule BoundSchedule::piecewise_linear(std::vector<BoundKnot> knots,
                                              const std::string& parameter) {
  if (knots.empty()) {
    throw core::InvalidInput(parameter, "no knots", "at least one knot t:v");
  }
  for (std::size_t i = 0; i < knots.size(); ++i) {
    core::require_finite(parameter, knots[i].t_s);
    core::require_finite(parameter, knots[i].value_m);
    if (i > 0 && !(knots[i].t_s > knots[i - 1].t_s)) {
      throw core::InvalidInput(parameter,
                               fmt::format("knot times {} then {}", knots[i - 1].t_s, knots[i].t_s),
                               "knot times strictly increasing");
    }
  }
  BoundSchedule b;
  b.kind_ = knots.size() == 1 ? BoundKind::Constant : BoundKind::PiecewiseLinear;
  b.knots_ = std::move(knots);
  return b;
}

BoundSchedule BoundSchedule::sine(double offset_m, double amplitude_m, double frequency_hz,
                                  const std::string& parameter) {
  core::require_finite(parameter, offset_m);
  core::require_finite(parameter, amplitude_m);
  core::require_in_range(parameter, frequency_hz, 0.0, std::numeric_limits<double>::infinity(),
                         "a sine frequency >= 0 [Hz]");
  BoundSchedule b;
  b.kind_ = BoundKind::Sine;
  b.knots_.clear();
  b.offset_m_ = offset_m;
  b.amplitude_m_ = amplitude_m;
  b.frequency_hz_ = frequency_hz;
  return b;
}

BoundSchedule BoundSchedule::parse(std::string_view text, const std::string& parameter) {
  const std::string_view t = trim(text);
  if (t.empty()) {
    throw core::InvalidInput(parameter, std::string(text), kSyntax);
  }
  if (t.starts_with("sine")) {
    const auto fields = split(t, [](char c) { return c == ':'; });
    if (fields.size() != 4 || fields[0] != "sine") {
      throw core::InvalidInput(parameter, std::string(text), kSyntax);
    }
    return sine(number_in(fields[1], parameter, text), number_in(fields[2], parameter, text),
                number_in(fields[3], parameter, text), parameter);
  }
  if (t.find(':') == std::string_view::npos) {
    if (t.find(',') != std::string_view::npos || t.find(';') != std::string_view::npos) {
      throw core::InvalidInput(parameter, std::string(text), kSyntax);
    }
    return constant(number_in(t, parameter, text), parameter);
  }
  std::vector<BoundKnot> knots;
  for (std::string_view knot : split(t, [](char c) { return c == ';' || c == ','; })) {
    const auto fields = split(knot, [](char c) { return c == ':'; });
    if (fields.size() != 2) {
      throw core::InvalidInput(parameter, std::string(text), kSyntax);
    }
    knots.push_back({number_in(fields[0], parameter, text), number_in(fields[1], parameter, text)});
  }
  return piecewise_linear(std::move(knots), parameter);
}

BoundSample BoundSchedule::at(double t_s) const noexcept {
  if (kind_ == BoundKind::Sine) {
    const double w = 2.0 * std::numbers::pi * frequency_hz_;
    const double s = std::sin(w * t_s);
    return {offset_m_ + amplitude_m_ * s, amplitude_m_ * w * std::cos(w * t_s),
            -amplitude_m_ * w * w * s};
  }
  if (t_s < knots_.front().t_s || knots_.size() == 1) {
    return {knots_.front().value_m, 0.0, 0.0};
  }
  if (t_s >= knots_.back().t_s) {
    return {knots_.back().value_m, 0.0, 0.0};
  }
  // First knot with time > t_s; t_s lies in [k[i-1], k[i]).
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t_s,
                                   [](double t, const BoundKnot& k) { return t < k.t_s; });
  const BoundKnot& b = *it;
  const BoundKnot& a = *(it - 1);
  const double slope = (b.value_m - a.value_m) / (b.t_s - a.t_s);
  return {a.value_m + slope * (t_s - a.t_s), slope, 0.0};
}

std::string BoundSchedule::to_text() const {
  if (kind_ == BoundKind::Sine) {
    return fmt::format("sine:{}:{}:{}", offset_m_, amplitude_m_, frequency_hz_);
  }
  if (knots_.size() == 1 && knots_.front().t_s == 0.0) {
    return fmt::format("{}", knots_.front().value_m);
  }
  std::string out;
  for (std::size_t i = 0; i < knots_.size(); ++i) {
    out += fmt::format("{}{}:{}", i == 0 ? "" : ";", knots_[i].t_s, knots_[i].value_m);
  }
  return out;
}

}  // namespace odilab::studies
