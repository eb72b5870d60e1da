/// `odilab portrait`: trajectories of the saturated ODE (linear or nonlinear gains) from a
/// grid of initial states, and the two eigenvector directions of the linear gains, whose
/// fast one bounds the viable region (h0 > 0, hd0 >= lambda_2 h0).

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.hpp"
#include "gain_source.hpp"
#include "odilab/analysis/adaptive_gains.hpp"
#include "odilab/analysis/nonlinear_gains.hpp"
#include "odilab/analysis/plausibility.hpp"
#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/analysis/trajectory.hpp"
#include "odilab/core/csv_writer.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"
#include "odilab/core/json_writer.hpp"
#include "odilab/core/progress.hpp"
#include "options.hpp"

namespace odilab::cli {

int run_portrait(const Args& args) {
  po::options_description options("odilab portrait");
  options.add_options()  //
      ("gains", po::value<std::string>()->default_value("adaptive-at"),
       "gain source: fixed (--kp, --kv) or adaptive-at (eq. 27 at --h0-nominal, --hd0-nominal)")  //
      ("xi", po::value<std::string>(), "damping ratio (adaptive-at; default 1.2)")                //
      ("kp", po::value<std::string>(), "Kp [1/s^2] (fixed)")                                      //
      ("kv", po::value<std::string>(), "Kv [1/s] (fixed)")                                        //
      ("h0-nominal", po::value<std::string>(), "activation h0 [m] (adaptive-at; default 0.04)")   //
      ("hd0-nominal", po::value<std::string>(),
       "activation hd0 [m/s] (adaptive-at; default -0.2)")                                 //
      ("phi-p", po::value<std::string>(), "phi_p [1/m] (eq. 28; default 12.5 = 0.5/h_d)")  //
      ("phi-v", po::value<std::string>(), "phi_v [1/m] (eq. 29; default 12.5)")            //
      ("hd", po::value<std::string>(), "safety margin h_d [m] (default 0.04)")             //
      ("h0", po::value<std::string>(), "initial h0 range [m] (default 0.01:0.06:6)")       //
      ("hd0", po::value<std::string>(), "initial hd0 range [m/s] (default -0.5:0.1:7)")    //
      ("t-end", po::value<std::string>(), "duration of each trajectory [s] (default 2)")   //
      ("dt", po::value<std::string>(), "sample period [s] (default 0.005)")                //
      ("integrator", po::value<std::string>(),
       "cvode-adams, cvode-bdf, arkode-erk or arkode-dirk (nonlinear gains)")                 //
      ("rtol", po::value<std::string>(), "relative tolerance (default 1e-10)")                //
      ("progress", po::value<std::string>()->default_value("auto"), "auto, always or never")  //
      ("out", po::value<std::string>()->default_value("results/portrait"),
       "output folder (portrait.csv, trajectories.csv, eigenvectors.csv, run.json)");
  add_policy_options(options);
  po::variables_map vm;
  if (!parse_args(args, options, vm, "usage: odilab portrait [OPTIONS]")) {
    return 0;
  }
  const GainSource source = gain_source(vm, /*allow_adaptive=*/false);
  const analysis::AdaptiveGainsPolicy gains_policy = policy(vm);
  analysis::Gains gains{};
  std::string rule = "given";
  if (source == GainSource::Fixed) {
    if (vm.count("kp") == 0U || vm.count("kv") == 0U) {
      throw core::InvalidInput("--gains", "fixed", "fixed together with --kp and --kv");
    }
    if (vm.count("xi") != 0U) {
      throw core::InvalidInput(
          "--xi", vm["xi"].as<std::string>(),
          "--xi only with --gains adaptive-at (fixed gains use --kp and --kv)");
    }
    gains = {number(vm, "kp"), number(vm, "kv")};
    core::require_positive("--kp", gains.kp);
    core::require_in_range("--kv", gains.kv, 0.0, std::numeric_limits<double>::infinity());
  } else {
    if (vm.count("kp") != 0U || vm.count("kv") != 0U) {
      throw core::InvalidInput(vm.count("kp") != 0U ? "--kp" : "--kv", "given",
                               "--kp and --kv only with --gains fixed");
    }
    const double xi = number_or(vm, "xi", 1.2);
    require_valid_xi(xi, gains_policy);  // names --xi (also for a Kp that would underflow)
    const auto adaptive = analysis::adaptive_gains(
        number_or(vm, "h0-nominal", 0.04), number_or(vm, "hd0-nominal", -0.2), xi, gains_policy);
    gains = adaptive.gains;
    rule = analysis::to_string(adaptive.rule);
  }
  const double phi_p = number_or(vm, "phi-p", 12.5);
  const double phi_v = number_or(vm, "phi-v", 12.5);
  const double h_d = number_or(vm, "hd", 0.04);
  core::require_in_range("--phi-p", phi_p, 0.0, std::numeric_limits<double>::infinity());
  core::require_in_range("--phi-v", phi_v, 0.0, std::numeric_limits<double>::infinity());
  core::require_in_range("--hd", h_d, 0.0, std::numeric_limits<double>::infinity());
  const double t_end = number_or(vm, "t-end", 2.0);
  const double dt = number_or(vm, "dt", 0.005);
  core::require_positive("--t-end", t_end);
  core::require_positive("--dt", dt);
  long samples = 0;
  try {
    samples = analysis::sample_count(t_end, dt);
  } catch (const core::InvalidInput& e) {  // name the flags, not analysis' "samples"
    throw core::InvalidInput("--t-end/--dt", e.value(), e.allowed());
  }
  core::Grid states;
  states.add_axis("h0", range_or(vm, "h0", "0.01:0.06:6"));
  states.add_axis("hd0", range_or(vm, "hd0", "-0.5:0.1:7"));
  if (static_cast<double>(states.size()) * static_cast<double>(samples + 1) > 5e7) {
    throw core::InvalidInput(
        "--h0/--hd0/--dt", fmt::format("{} trajectories of {} samples", states.size(), samples + 1),
        "at most 5e7 samples in all");
  }
  core::IntegratorSettings settings;
  settings.method = core::parse_integrator_method(
      vm.count("integrator") != 0U ? vm["integrator"].as<std::string>() : "cvode-adams",
      "--integrator");
  settings.rtol = number_or(vm, "rtol", 1e-10);
  settings.atol = 1e-14;
  core::require_in_range("--rtol", settings.rtol, 1e-14, 1e-2);
  const analysis::NonlinearGains nonlinear{gains, phi_p, phi_v, h_d};
  analysis::require_valid(nonlinear);

  const core::ProgressMode progress_mode =
      core::parse_progress_mode(vm["progress"].as<std::string>(), "--progress");

  if (const auto w = analysis::margin_warning("--hd", h_d, "m")) {
    fmt::print(stderr, "odilab portrait: warning: {}\n", *w);
  }

  // Everything is validated: from here on files may be created.
  const std::filesystem::path out_dir = vm["out"].as<std::string>();
  core::ensure_directory(out_dir, "--out");
  core::CsvWriter portrait(out_dir / "portrait.csv", {"traj", "t_s", "h_m", "hd_mps", "hdd_mps2"},
                           "--out");
  core::CsvWriter index(out_dir / "trajectories.csv",
                        {"traj", "h0_m", "hd0_mps", "viable", "min_h_m", "t_min_s", "method"},
                        "--out");
  const bool linear = nonlinear.is_linear();
  analysis::TrajectoryIntegrator integrator(nonlinear, settings);
  std::vector<double> state(2);
  core::ProgressBar progress("portrait", states.size(), progress_mode, "trajectories");
  for (std::size_t k = 0; k < states.size(); ++k) {
    states.point(k, state);
    const double h0 = state[0];
    const double hd0 = state[1];
    std::vector<analysis::TrajectorySample> samples_k;
    bool viable = false;
    double min_h = 0.0;
    double t_min = 0.0;
    // The flags are validated: an InvalidInput from the analysis here is an internal failure
    // (exit code 1), not bad input.
    try {
      if (linear) {
        samples_k = analysis::closed_form_trajectory(gains, h0, hd0, t_end, dt);
        const analysis::SaturatedOde ode(gains, h0, hd0);
        const analysis::Minimum m = ode.minimum();
        viable = ode.viable();
        min_h = m.value_m;
        t_min = m.t_s;
      } else {
        analysis::SampledTrajectory sampled = integrator.sample(h0, hd0, t_end, dt);
        const analysis::NumericalMinimum m = integrator.minimum(h0, hd0, t_end);
        if (!sampled.completed || !m.completed) {
          throw std::runtime_error(fmt::format("integration failed at h0 = {} m, hd0 = {} m/s: {}",
                                               h0, hd0, sampled.message + m.message));
        }
        samples_k = std::move(sampled.samples);
        viable = m.viable;
        min_h = m.value_m;
        t_min = m.t_s;
      }
    } catch (const core::InvalidInput& e) {
      throw std::runtime_error(
          fmt::format("trajectory from h0 = {} m, hd0 = {} m/s: {}", h0, hd0, e.what()));
    }
    for (const auto& sample : samples_k) {
      portrait.write_row({k, sample.t_s, sample.h_m, sample.hd_mps, sample.hdd_mps2});
    }
    index.write_row({k, h0, hd0, viable, min_h, t_min, linear ? "closed_form" : "numerical"});
    progress.advance();
  }
  progress.finish();

  // Eigenvector directions of the linear gains: (h, hd) along (1, lambda) / |(1, lambda)|.
  // The fast one (lambda_2) is the boundary of the viable region for h > 0.
  core::CsvWriter eigen(out_dir / "eigenvectors.csv", {"direction", "lambda_1ps", "h_m", "hd_mps"},
                        "--out");
  const analysis::Poles p = analysis::poles(gains);
  if (p.regime != analysis::DampingRegime::Underdamped) {
    for (const auto& [name, lambda] :
         {std::pair{"slow", p.lambda_1.real()}, std::pair{"fast", p.lambda_2.real()}}) {
      const double norm = std::hypot(1.0, lambda);
      eigen.write_row({name, lambda, 1.0 / norm, lambda / norm});
    }
  }
  portrait.commit();
  index.commit();
  eigen.commit();
  nlohmann::json run = {
      {"command", "portrait"},
      {"arguments", args},
      {"gains", to_string(source)},
      {"kp", gains.kp},
      {"kv", gains.kv},
      {"xi", analysis::damping_ratio(gains)},
      {"gains_rule", rule},
      {"phi_p", phi_p},
      {"phi_v", phi_v},
      {"h_d_m", h_d},
      {"trajectories", states.size()},
      {"t_end_s", t_end},
      {"dt_s", dt},
      {"method", linear ? "closed_form" : "numerical"},
      {"eigenvectors", linear ? "of Kp, Kv: the fast one bounds the viable region"
                              : "of the base gains Kp, Kv (the ODE for h >= h_d); with "
                                "nonlinear gains they do not bound the viable region"}};
  const std::string phi_note = default_phi_note(vm, phi_p, phi_v);
  if (!phi_note.empty()) {
    run["phi_note"] = phi_note;
  }
  core::write_json_file(out_dir / "run.json", run);
  fmt::print("portrait: {} trajectories (Kp = {:.6g} 1/s^2, Kv = {:.6g} 1/s) -> {}{}\n",
             states.size(), gains.kp, gains.kv, (out_dir / "portrait.csv").string(),
             phi_note.empty() ? "" : "; " + phi_note);
  return 0;
}

}  // namespace odilab::cli
