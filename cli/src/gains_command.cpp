/// `odilab gains`: the adaptive gains of one activation state (eq. 27), their poles (eq. 26),
/// viability, and the nonlinear gains at h = 0 (eqs. 28-30).

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "gain_source.hpp"
#include "odilab/analysis/adaptive_gains.hpp"
#include "odilab/analysis/nonlinear_gains.hpp"
#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/analysis/trajectory.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/json_writer.hpp"
#include "options.hpp"

namespace odilab::cli {

int run_gains(const Args& args) {
  po::options_description options("odilab gains");
  options.add_options()                                                                           //
      ("h0", po::value<std::string>()->required(), "distance to the bound at activation h0 [m]")  //
      ("hd0", po::value<std::string>()->required(), "its rate at activation hd0 [m/s]")           //
      ("xi", po::value<std::string>()->required(), "damping ratio xi [-], >= 1")                  //
      ("phi-p", po::value<std::string>(), "spring density phi_p [1/m] (eq. 28; default 0)")       //
      ("phi-v", po::value<std::string>(), "damper density phi_v [1/m] (eq. 29; default 0)")       //
      ("hd", po::value<std::string>(), "safety margin h_d [m] (default: h0)")                     //
      ("t-end", po::value<std::string>(),
       "horizon of the numerical viability check with nonlinear gains [s] (default 10)")  //
      ("format", po::value<std::string>(), "text or json (default text)");
  add_policy_options(options);
  po::variables_map vm;
  if (!parse_args(args, options, vm,
                  "usage: odilab gains --h0 H --hd0 V --xi X [--phi-p P --phi-v Q --hd D] "
                  "[--format text|json]")) {
    return 0;
  }
  const double h0 = number(vm, "h0");
  const double hd0 = number(vm, "hd0");
  const double xi = number(vm, "xi");
  const double phi_p = number_or(vm, "phi-p", 0.0);
  const double phi_v = number_or(vm, "phi-v", 0.0);
  const double h_d = number_or(vm, "hd", std::max(h0, 0.0));
  const double t_end = number_or(vm, "t-end", 10.0);
  core::require_in_range("--phi-p", phi_p, 0.0, INFINITY);
  core::require_in_range("--phi-v", phi_v, 0.0, INFINITY);
  core::require_in_range("--hd", h_d, 0.0, INFINITY);
  core::require_positive("--t-end", t_end);
  const Format out_format = format(vm);
  const analysis::AdaptiveGainsPolicy gains_policy = policy(vm);
  if (gains_policy.allow_underdamped) {
    core::require_positive("--xi", xi);  // name the flag, not analysis' "xi"
  } else if (!(xi >= 1.0)) {
    throw core::InvalidInput("--xi", core::format_number(xi),
                             "xi >= 1 (the comparison lemma needs a nonnegative impulse "
                             "response); pass --allow-underdamped to study xi < 1");
  }

  const analysis::AdaptiveGains adaptive = analysis::adaptive_gains(h0, hd0, xi, gains_policy);
  const analysis::Poles p = analysis::poles(adaptive.gains);
  const analysis::NonlinearGains nonlinear{adaptive.gains, phi_p, phi_v, h_d};

  nlohmann::json result = {
      {"h0_m", h0},
      {"hd0_mps", hd0},
      {"xi", xi},
      {"kp", adaptive.gains.kp},
      {"kv", adaptive.gains.kv},
      {"rule", analysis::to_string(adaptive.rule)},
      {"regime", analysis::to_string(p.regime)},
      {"lambda_1_1ps", {{"re", p.lambda_1.real()}, {"im", p.lambda_1.imag()}}},
      {"lambda_2_1ps", {{"re", p.lambda_2.real()}, {"im", p.lambda_2.imag()}}},
      {"viable", adaptive.viable_at_activation},
      {"phi_p", phi_p},
      {"phi_v", phi_v},
      {"h_d_m", h_d},
      {"kp_eq_at_0", nonlinear.kp_eq(0.0)},
      {"kv_eq_at_0", nonlinear.kv_eq(0.0)},
      {"xi_eq_at_0", nonlinear.xi_eq(0.0)},
  };
  if (!nonlinear.is_linear()) {
    const analysis::NumericalMinimum m = analysis::numerical_minimum(nonlinear, h0, hd0, t_end);
    if (!m.completed) {
      throw std::runtime_error("integration of the nonlinear ODE failed: " + m.message);
    }
    result["nonlinear"] = {{"viable", m.viable}, {"min_h_m", m.value_m},
                           {"t_min_s", m.t_s},   {"minimum", analysis::to_string(m.location)},
                           {"t_end_s", t_end},   {"method", "numerical"}};
  }

  if (out_format == Format::Json) {
    std::cout << result.dump(2) << "\n";
    return 0;
  }
  fmt::print("activation state   h0 = {} m, hd0 = {} m/s, xi = {}\n", h0, hd0, xi);
  fmt::print("adaptive gains     Kp = {:.10g} 1/s^2, Kv = {:.10g} 1/s   (eq. 27, rule {})\n",
             adaptive.gains.kp, adaptive.gains.kv, analysis::to_string(adaptive.rule));
  auto pole = [](std::complex<double> z) {
    return z.imag() == 0.0 ? fmt::format("{:.10g}", z.real())
                           : fmt::format("{:.10g} {:+.10g}i", z.real(), z.imag());
  };
  fmt::print("poles (eq. 26)     lambda_1 = {} 1/s, lambda_2 = {} 1/s ({})\n", pole(p.lambda_1),
             pole(p.lambda_2), analysis::to_string(p.regime));
  fmt::print("viable             {}\n", adaptive.viable_at_activation ? "yes" : "no");
  fmt::print("at h = 0 (h_d = {} m, phi_p = {} 1/m, phi_v = {} 1/m):\n", h_d, phi_p, phi_v);
  fmt::print("  Kp_eq = {:.10g} 1/s^2, Kv_eq = {:.10g} 1/s, xi_eq = {:.10g}   (eqs. 28-30)\n",
             nonlinear.kp_eq(0.0), nonlinear.kv_eq(0.0), nonlinear.xi_eq(0.0));
  if (result.contains("nonlinear")) {
    const auto& n = result["nonlinear"];
    fmt::print(
        "nonlinear ODE      viable over {} s: {} (min h = {:.6g} m at t = {:.6g} s, {}; "
        "numerical)\n",
        t_end, n["viable"].get<bool>() ? "yes" : "no", n["min_h_m"].get<double>(),
        n["t_min_s"].get<double>(), n["minimum"].get<std::string>());
  }
  return 0;
}

}  // namespace odilab::cli
