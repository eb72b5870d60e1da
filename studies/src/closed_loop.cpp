#include "odilab/studies/closed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "odilab/core/csv_writer.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"

namespace odilab::studies {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr long kMaxTicks = 100'000'000;
/// Band around the bound for the settling time [m].
constexpr double kSettlingBand = 1e-3;

constexpr FormulationKind kKinds[] = {
    FormulationKind::AdaptiveOdi,    FormulationKind::VelocityOdi,
    FormulationKind::VelocityDamper, FormulationKind::VelocityDamperAuto,
    FormulationKind::Viability,      FormulationKind::ExponentialCbf};

/// A whole number in [lo, hi]: integer text, or a number with no fractional part (as a sweep
/// range writes it, e.g. "2" or "2.0"; exact up to 2^53).
template <typename Int>
Int parse_whole(std::string_view name, std::string_view text, Int lo, Int hi) {
  const auto fail = [&]() {
    return core::InvalidInput(std::string(name), std::string(text),
                              fmt::format("a whole number in [{}, {}]", lo, hi));
  };
  Int value{};
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc() && ptr == text.data() + text.size()) {
    if (value < lo || value > hi) {
      throw fail();
    }
    return value;
  }
  double number = 0.0;
  try {
    number = core::parse_number(std::string(name), text);
  } catch (const core::InvalidInput&) {
    throw fail();
  }
  if (number != std::floor(number) || number < static_cast<double>(lo) ||
      number > static_cast<double>(hi) || std::abs(number) > 9007199254740992.0) {
    throw fail();
  }
  return static_cast<Int>(number);
}

std::string text_of(double v) {
  return core::format_number(v);
}

// --- the parameter table ------------------------------------------------------------------

using Setter = void (*)(ClosedLoopConfig&, std::string_view name, std::string_view text);
using Getter = std::string (*)(const ClosedLoopConfig&);
using Checker = void (*)(const ClosedLoopConfig&);

struct Parameter {
  std::string_view name;
  Setter set;
  Getter get;
  Checker check;
};

double num(std::string_view name, std::string_view text) {
  return core::parse_number(std::string(name), text);
}

void positive(const char* name, double v) {
  core::require_positive(name, v);
}
void nonnegative(const char* name, double v) {
  core::require_in_range(name, v, 0.0, kInf, std::string(name) + " >= 0");
}
void finite(const char* name, double v) {
  core::require_finite(name, v);
}

#define ODILAB_NUMBER_PARAMETER(field, check_fn)                                            \
  Parameter {                                                                               \
#field, [](ClosedLoopConfig& c, std::string_view n, std::string_view t) {                 \
      c.field = num(n, t);                                                                    \
    },                                                                                        \
        [](const ClosedLoopConfig& c) { return text_of(c.field); },                           \
        [](const ClosedLoopConfig& c) { check_fn(#field, c.field); } \
  }

void check_xi(const ClosedLoopConfig& c) {
  if (c.allow_underdamped) {
    core::require_positive("xi", c.xi);
  } else {
    core::require_in_range("xi", c.xi, 1.0, kInf, "xi >= 1 (set allow_underdamped = 1 for xi < 1)");
  }
}

const std::vector<Parameter>& parameter_table() {
  static const std::vector<Parameter> table = {
      {"formulation",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) {
         c.formulation = parse_formulation(t, std::string(n));
       },
       [](const ClosedLoopConfig& c) { return std::string(to_string(c.formulation)); },
       [](const ClosedLoopConfig&) {}},
      {"xi", [](ClosedLoopConfig& c, std::string_view n, std::string_view t) { c.xi = num(n, t); },
       [](const ClosedLoopConfig& c) { return text_of(c.xi); },
       [](const ClosedLoopConfig& c) { core::require_positive("xi", c.xi); }},
      ODILAB_NUMBER_PARAMETER(phi_p, nonnegative),
      ODILAB_NUMBER_PARAMETER(phi_v, nonnegative),
      ODILAB_NUMBER_PARAMETER(h_d, positive),
      {"allow_underdamped",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) {
         c.allow_underdamped = core::parse_bool(std::string(n), t);
       },
       [](const ClosedLoopConfig& c) { return std::string(c.allow_underdamped ? "1" : "0"); },
       [](const ClosedLoopConfig&) {}},
      ODILAB_NUMBER_PARAMETER(kv_min, positive),
      ODILAB_NUMBER_PARAMETER(kv_max, positive),
      ODILAB_NUMBER_PARAMETER(gamma, positive),
      ODILAB_NUMBER_PARAMETER(v_bound, finite),
      ODILAB_NUMBER_PARAMETER(alpha, positive),
      ODILAB_NUMBER_PARAMETER(d_i, finite),
      ODILAB_NUMBER_PARAMETER(d_s, finite),
      ODILAB_NUMBER_PARAMETER(offset, nonnegative),
      ODILAB_NUMBER_PARAMETER(a_dec, nonnegative),
      ODILAB_NUMBER_PARAMETER(p1, positive),
      ODILAB_NUMBER_PARAMETER(p2, positive),
      ODILAB_NUMBER_PARAMETER(h0, finite),
      ODILAB_NUMBER_PARAMETER(hd0, finite),
      ODILAB_NUMBER_PARAMETER(kp_task, nonnegative),
      ODILAB_NUMBER_PARAMETER(kd_task, nonnegative),
      ODILAB_NUMBER_PARAMETER(h_target, finite),
      {"dt", [](ClosedLoopConfig& c, std::string_view n, std::string_view t) { c.dt = num(n, t); },
       [](const ClosedLoopConfig& c) { return text_of(c.dt); },
       [](const ClosedLoopConfig& c) { core::require_in_range("dt", c.dt, 1e-6, 1.0); }},
      ODILAB_NUMBER_PARAMETER(t_end, positive),
      ODILAB_NUMBER_PARAMETER(a_max, nonnegative),
      ODILAB_NUMBER_PARAMETER(noise_sigma, nonnegative),
      ODILAB_NUMBER_PARAMETER(quantum, nonnegative),
      {"delay",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) {
         c.delay = parse_whole<int>(n, t, 0, plants::kMaxDelayTicks);
       },
       [](const ClosedLoopConfig& c) { return std::to_string(c.delay); },
       [](const ClosedLoopConfig& c) {
         if (c.delay < 0 || c.delay > plants::kMaxDelayTicks) {
           throw core::InvalidInput(
               "delay", std::to_string(c.delay),
               fmt::format("a whole number in [0, {}]", plants::kMaxDelayTicks));
         }
       }},
      {"seed",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) {
         c.seed = parse_whole<std::uint64_t>(n, t, 0, std::numeric_limits<std::uint64_t>::max());
       },
       [](const ClosedLoopConfig& c) { return std::to_string(c.seed); },
       [](const ClosedLoopConfig&) {}},
      {"velocity",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) {
         if (t == "fd") {
           c.finite_difference = true;
         } else if (t == "exact") {
           c.finite_difference = false;
         } else {
           throw core::InvalidInput(std::string(n), std::string(t),
                                    "fd (finite difference of the measured position) or exact");
         }
       },
       [](const ClosedLoopConfig& c) { return std::string(c.finite_difference ? "fd" : "exact"); },
       [](const ClosedLoopConfig&) {}},
      {"bound",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) {
         c.bound = BoundSchedule::parse(t, std::string(n));
       },
       [](const ClosedLoopConfig& c) { return c.bound.to_text(); }, [](const ClosedLoopConfig&) {}},
      {"stepping",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) {
         c.stepping = plants::parse_stepping(t, std::string(n));
       },
       [](const ClosedLoopConfig& c) { return std::string(plants::to_string(c.stepping)); },
       [](const ClosedLoopConfig&) {}},
      {"rtol",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) { c.rtol = num(n, t); },
       [](const ClosedLoopConfig& c) { return text_of(c.rtol); },
       [](const ClosedLoopConfig& c) { core::require_in_range("rtol", c.rtol, 1e-14, 1e-2); }},
      {"atol",
       [](ClosedLoopConfig& c, std::string_view n, std::string_view t) { c.atol = num(n, t); },
       [](const ClosedLoopConfig& c) { return text_of(c.atol); },
       [](const ClosedLoopConfig& c) { core::require_in_range("atol", c.atol, 1e-20, 1e-2); }},
  };
  return table;
}

#undef ODILAB_NUMBER_PARAMETER

std::string normalised(std::string_view name) {
  std::string n(name);
  std::replace(n.begin(), n.end(), '-', '_');
  return n;
}

const Parameter& find_parameter(std::string_view name) {
  const std::string n = normalised(name);
  for (const Parameter& p : parameter_table()) {
    if (p.name == n) {
      return p;
    }
  }
  std::string allowed = "one of";
  for (const Parameter& p : parameter_table()) {
    allowed += " ";
    allowed += p.name;
  }
  throw core::InvalidInput("parameter", std::string(name), allowed);
}

ClosedLoopConfig validated(const ClosedLoopConfig& config) {
  config.validate();
  return config;
}

plants::SensorParameters sensor_parameters(const ClosedLoopConfig& c) {
  plants::SensorParameters p;
  p.dt_s = c.dt;
  p.noise_sigma_m = c.noise_sigma;
  p.quantum_m = c.quantum;
  p.delay_ticks = c.delay;
  p.seed = c.seed;
  p.finite_difference = c.finite_difference;
  return p;
}

core::IntegratorSettings plant_settings(const ClosedLoopConfig& c) {
  core::IntegratorSettings s;
  s.rtol = c.rtol;
  s.atol = c.atol;
  return s;
}

}  // namespace

std::string_view to_string(FormulationKind kind) {
  switch (kind) {
    case FormulationKind::AdaptiveOdi:
      return "adaptive";
    case FormulationKind::VelocityOdi:
      return "velocity-odi";
    case FormulationKind::VelocityDamper:
      return "damper";
    case FormulationKind::VelocityDamperAuto:
      return "damper-auto";
    case FormulationKind::Viability:
      return "viability";
    case FormulationKind::ExponentialCbf:
      return "cbf";
  }
  return "adaptive";
}

FormulationKind parse_formulation(std::string_view text, const std::string& parameter) {
  for (FormulationKind k : kKinds) {
    if (text == to_string(k)) {
      return k;
    }
  }
  throw core::InvalidInput(parameter, std::string(text),
                           "adaptive, velocity-odi, damper, damper-auto, viability or cbf");
}

// --- ClosedLoopConfig -----------------------------------------------------------------------

const std::vector<std::string>& ClosedLoopConfig::parameter_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Parameter& p : parameter_table()) {
      n.emplace_back(p.name);
    }
    return n;
  }();
  return names;
}

void ClosedLoopConfig::set(std::string_view name, std::string_view value) {
  const Parameter& p = find_parameter(name);
  ClosedLoopConfig copy = *this;
  p.set(copy, p.name, value);
  p.check(copy);
  *this = std::move(copy);
}

std::string ClosedLoopConfig::get(std::string_view name) const {
  return find_parameter(name).get(*this);
}

void ClosedLoopConfig::validate() const {
  for (const Parameter& p : parameter_table()) {
    p.check(*this);
  }
  if (formulation == FormulationKind::AdaptiveOdi) {
    check_xi(*this);
  }
  if (kv_max < kv_min) {
    throw core::InvalidInput("kv_max", text_of(kv_max),
                             fmt::format("kv_max >= kv_min = {}", text_of(kv_min)));
  }
  if (!(d_i > d_s) || !std::isfinite(d_i - d_s)) {
    throw core::InvalidInput("d_i", text_of(d_i),
                             fmt::format("d_i > d_s = {} (finite)", text_of(d_s)));
  }
  const double k = t_end / dt;
  if (!(std::llround(k) >= 1 && k <= static_cast<double>(kMaxTicks))) {
    throw core::InvalidInput(
        "t_end", text_of(t_end),
        fmt::format("t_end / dt between 1 and {} ticks (dt = {})", kMaxTicks, text_of(dt)));
  }
}

long ClosedLoopConfig::ticks() const {
  return static_cast<long>(std::llround(t_end / dt));
}

// --- metrics and trace ---------------------------------------------------------------------

const std::array<std::string_view, ClosedLoopMetrics::kCount>& ClosedLoopMetrics::names() {
  static const std::array<std::string_view, kCount> n = {"min_h_m",
                                                         "max_violation_m",
                                                         "time_in_violation_s",
                                                         "final_h_m",
                                                         "settling_time_s",
                                                         "peak_abs_hdd_mps2",
                                                         "chattering_mps3",
                                                         "activations",
                                                         "active_ticks",
                                                         "infeasible_ticks",
                                                         "max_velocity_violation_mps",
                                                         "completed"};
  return n;
}

std::array<double, ClosedLoopMetrics::kCount> ClosedLoopMetrics::values() const {
  return {min_h_m,
          max_violation_m,
          time_in_violation_s,
          final_h_m,
          settling_time_s,
          peak_abs_hdd_mps2,
          chattering_mps3,
          static_cast<double>(activations),
          static_cast<double>(active_ticks),
          static_cast<double>(infeasible_ticks),
          max_velocity_violation_mps,
          completed ? 1.0 : 0.0};
}

const std::vector<std::string>& trace_columns() {
  static const std::vector<std::string> c = {
      "t_s",       "h_m",          "hd_mps",   "h_est_m", "hd_est_mps", "bound_m",   "active",
      "activated", "hdd_min_mps2", "hdd_mps2", "kp",      "kv",         "infeasible"};
  return c;
}

void append_trace_line(std::string& out, const TraceSample& s) {
  core::append_csv_line(out, {s.t_s, s.h_m, s.hd_mps, s.h_est_m, s.hd_est_mps, s.bound_m, s.active,
                              s.activated, s.hdd_min_mps2, s.hdd_mps2, s.kp, s.kv, s.infeasible});
}

// --- ClosedLoop -----------------------------------------------------------------------------

ClosedLoop::Formulation ClosedLoop::make_formulation(const ClosedLoopConfig& c) {
  switch (c.formulation) {
    case FormulationKind::AdaptiveOdi: {
      analysis::AdaptiveOdiParameters p;
      p.xi = c.xi;
      p.h_d = c.h_d;
      p.phi_p = c.phi_p;
      p.phi_v = c.phi_v;
      p.policy.kv_min = c.kv_min;
      p.policy.kv_max = c.kv_max;
      p.policy.allow_underdamped = c.allow_underdamped;
      return analysis::AdaptiveOdiFormulation(p);
    }
    case FormulationKind::VelocityOdi:
      return analysis::VelocityOdiFormulation(c.gamma);
    case FormulationKind::VelocityDamper:
    case FormulationKind::VelocityDamperAuto: {
      analysis::VelocityDamperParameters p;
      p.dt = c.dt;
      p.alpha = c.alpha;
      p.h_i = c.d_i - c.d_s;
      p.automatic_damping = c.formulation == FormulationKind::VelocityDamperAuto;
      p.offset = c.offset;
      return analysis::VelocityDamperFormulation(p);
    }
    case FormulationKind::Viability: {
      analysis::ViabilityParameters p;
      p.dt = c.dt;
      p.a_max = c.a_dec;
      p.h_d = c.h_d;
      return analysis::ViabilityFormulation(p);
    }
    case FormulationKind::ExponentialCbf: {
      analysis::ExponentialCbfParameters p;
      p.p1 = c.p1;
      p.p2 = c.p2;
      p.h_d = c.h_d;
      return analysis::ExponentialCbfFormulation(p);
    }
  }
  throw std::logic_error("odilab::studies: unknown formulation kind");
}

ClosedLoop::ClosedLoop(const ClosedLoopConfig& config)
    : config_(validated(config)),
      formulation_(make_formulation(config_)),
      sensor_(sensor_parameters(config_)),
      plant_(config_.stepping, plant_settings(config_)) {}

void ClosedLoop::configure(const ClosedLoopConfig& config) {
  ClosedLoopConfig c = validated(config);
  Formulation f = make_formulation(c);
  plants::Sensor s(sensor_parameters(c));
  const bool same_plant =
      c.stepping == config_.stepping && c.rtol == config_.rtol && c.atol == config_.atol;
  if (!same_plant) {
    plant_ = plants::DoubleIntegrator(c.stepping, plant_settings(c));
  }
  config_ = std::move(c);
  formulation_ = f;
  sensor_ = std::move(s);
}

ClosedLoopMetrics ClosedLoop::run(std::vector<TraceSample>* trace) {
  const ClosedLoopConfig& c = config_;
  const long K = c.ticks();
  const double dt = c.dt;
  const bool velocity_odi = c.formulation == FormulationKind::VelocityOdi;
  const bool limited = c.a_max > 0;

  std::visit([](auto& f) { f.reset(); }, formulation_);
  sensor_.reset();
  const BoundSample b0 = c.bound.at(0.0);
  plant_.reset(0.0, {c.h0 + b0.value_m, c.hd0 + b0.rate_mps});
  const core::IntegratorCounters counters_before = plant_.counters();
  if (trace != nullptr) {
    trace->clear();
    trace->reserve(static_cast<std::size_t>(K));
  }

  ClosedLoopMetrics m;
  m.min_h_m = kInf;
  long violation_ticks = 0;
  long last_unsettled = -1;  // last tick with |h| > band
  bool previous_active = false;
  double previous_u = 0.0;
  double total_variation = 0.0;
  double max_velocity_violation = 0.0;

  // Metrics of the true state at tick k (also k = K, the final state).
  auto record_state = [&](long k, double h) {
    m.min_h_m = std::min(m.min_h_m, h);
    if (h < 0.0) {
      ++violation_ticks;
    }
    if (!(std::abs(h) <= kSettlingBand)) {
      last_unsettled = k;
    }
  };

  long k = 0;
  for (; k < K; ++k) {
    // 1. sense
    const double t = static_cast<double>(k) * dt;
    const BoundSample b = c.bound.at(t);
    const plants::DoubleIntegratorState x = plant_.state();
    const double h = x.x_m - b.value_m;
    const double hd = x.xd_mps - b.rate_mps;
    if (!std::isfinite(h) || !std::isfinite(hd)) {
      m.completed = false;
      break;
    }
    record_state(k, h);
    if (velocity_odi) {
      max_velocity_violation = std::max(max_velocity_violation, c.v_bound - x.xd_mps);
    }
    const plants::Measurement y = sensor_.measure(x.x_m, x.xd_mps);
    const double h_est = y.x_m - b.value_m;
    const double hd_est = y.xd_mps - b.rate_mps;

    // 2. control: the scalar QP min (u - u_task)^2 s.t. u >= lo, |u| <= a_max
    const analysis::ConstraintState state{h_est, y.xd_mps, t,
                                          velocity_odi ? c.v_bound : b.rate_mps};
    const analysis::RowBound row =
        std::visit([&state](auto& f) { return f.update(state); }, formulation_);
    const double u_task = -c.kp_task * (h_est - c.h_target) - c.kd_task * hd_est;
    const double lo = row.active ? row.hdd_min + (velocity_odi ? 0.0 : b.accel_mps2) : -kInf;
    double u = std::max(u_task, lo);
    bool infeasible = false;
    if (limited) {
      if (lo > c.a_max) {
        infeasible = true;  // fallback: the largest acceleration allowed
        u = c.a_max;
        ++m.infeasible_ticks;
      } else {
        u = std::clamp(u, -c.a_max, c.a_max);
      }
    }
    if (!std::isfinite(u)) {
      m.completed = false;
      break;
    }
    m.peak_abs_hdd_mps2 = std::max(m.peak_abs_hdd_mps2, std::abs(u));
    if (row.activated) {
      ++m.activations;
    }
    if (row.active) {
      ++m.active_ticks;
      if (previous_active) {
        total_variation += std::abs(u - previous_u);
      }
    }
    previous_active = row.active;
    previous_u = u;
    // Interior minimum of the tick's quadratic margin.
    const double a = u - b.accel_mps2;
    if (hd < 0.0 && hd + a * dt > 0.0) {
      const double s = -hd / a;
      m.min_h_m = std::min(m.min_h_m, h + hd * s + 0.5 * a * s * s);
    }
    if (trace != nullptr) {
      trace->push_back({t, h, hd, h_est, hd_est, b.value_m, row.active, row.activated, lo, u,
                        row.kp, row.kv, infeasible});
    }

    // 3-4. hold u over the tick and integrate the plant
    if (!plant_.step_to(static_cast<double>(k + 1) * dt, u)) {
      m.completed = false;
      break;
    }
  }
  if (m.completed) {
    const double t = static_cast<double>(K) * dt;
    const BoundSample b = c.bound.at(t);
    const plants::DoubleIntegratorState x = plant_.state();
    const double h = x.x_m - b.value_m;
    record_state(K, h);
    if (velocity_odi) {
      max_velocity_violation = std::max(max_velocity_violation, c.v_bound - x.xd_mps);
    }
    m.final_h_m = h;
  } else {
    m.final_h_m = plant_.state().x_m - c.bound.at(plant_.time()).value_m;
  }

  m.max_violation_m = std::max(0.0, -m.min_h_m);
  m.time_in_violation_s = dt * static_cast<double>(violation_ticks);
  m.settling_time_s = (m.completed && last_unsettled < K)
                          ? static_cast<double>(last_unsettled + 1) * dt
                          : std::numeric_limits<double>::quiet_NaN();
  m.chattering_mps3 =
      m.active_ticks > 0 ? total_variation / (dt * static_cast<double>(m.active_ticks)) : 0.0;
  m.max_velocity_violation_mps = max_velocity_violation;

  const core::IntegratorCounters after = plant_.counters();
  plant_counters_ = {
      after.steps - counters_before.steps, after.rhs_evals - counters_before.rhs_evals,
      after.event_evals - counters_before.event_evals,
      after.failed_steps - counters_before.failed_steps, after.restarts - counters_before.restarts};
  return m;
}

ClosedLoopMetrics run_closed_loop(const ClosedLoopConfig& config, std::vector<TraceSample>* trace) {
  ClosedLoop loop(config);
  return loop.run(trace);
}

}  // namespace odilab::studies
