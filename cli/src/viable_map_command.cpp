/// `odilab viable-map`: viability of a grid of initial states for a grid of gains, in
/// closed form for linear gains and numerically (core's integrator) for nonlinear ones.

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "gain_source.hpp"
#include "odilab/analysis/adaptive_gains.hpp"
#include "odilab/analysis/nonlinear_gains.hpp"
#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/analysis/trajectory.hpp"
#include "odilab/core/cancellation.hpp"
#include "odilab/core/csv_writer.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"
#include "odilab/core/json_writer.hpp"
#include "odilab/core/parallel.hpp"
#include "odilab/core/progress.hpp"
#include "options.hpp"

namespace odilab::cli {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kColumns = {"xi",      "kp",      "kv",      "phi_p",     "phi_v",
                                           "h_d_m",   "h0_m",    "hd0_mps", "viable",    "min_h_m",
                                           "t_min_s", "minimum", "method",  "gains_rule"};

/// Everything one grid point needs, validated before any file is created.
struct MapSetup {
  GainSource source = GainSource::AdaptiveAt;
  analysis::AdaptiveGainsPolicy policy;
  double h0_nominal = 0.0;
  double hd0_nominal = 0.0;
  double t_end = 0.0;
  core::IntegratorSettings integrator;
  core::Grid grid;
  // Axis indices into grid (the gain axes depend on the source).
  std::size_t first_gain_axis = 0;  // kp (fixed) or xi (adaptive, adaptive-at)
  std::size_t phi_p_axis = 0;
  std::size_t phi_v_axis = 0;
  std::size_t h_d_axis = 0;
  std::size_t h0_axis = 0;
  std::size_t hd0_axis = 0;
};

void require_all(const std::vector<double>& values, const std::string& flag, double lo,
                 const std::string& allowed) {
  for (double v : values) {
    core::require_in_range(flag, v, lo, std::numeric_limits<double>::infinity(), allowed);
  }
}

/// Evaluates grid point `index`, appends its CSV line to `out` and returns its viability.
/// `integrator` is created lazily, one per chunk (its SUNDIALS memory is reused for every
/// nonlinear point).
bool evaluate_point_unchecked(const MapSetup& s, std::size_t index,
                              std::optional<analysis::TrajectoryIntegrator>& integrator,
                              std::string& out) {
  const double h0 = s.grid.coordinate(index, s.h0_axis);
  const double hd0 = s.grid.coordinate(index, s.hd0_axis);
  const double phi_p = s.grid.coordinate(index, s.phi_p_axis);
  const double phi_v = s.grid.coordinate(index, s.phi_v_axis);
  const double h_d = s.grid.coordinate(index, s.h_d_axis);

  analysis::Gains gains{};
  std::string_view rule = "given";
  bool viable_by_construction = false;
  if (s.source == GainSource::Fixed) {
    gains = {s.grid.coordinate(index, s.first_gain_axis),
             s.grid.coordinate(index, s.first_gain_axis + 1)};
  } else {
    const double xi = s.grid.coordinate(index, s.first_gain_axis);
    const bool at_state = s.source == GainSource::Adaptive;
    const auto adaptive = analysis::adaptive_gains(at_state ? h0 : s.h0_nominal,
                                                   at_state ? hd0 : s.hd0_nominal, xi, s.policy);
    gains = adaptive.gains;
    rule = analysis::to_string(adaptive.rule);
    // Eq. 27 puts the activation state on the viability boundary; testing it again could
    // flip the verdict by rounding.
    viable_by_construction = at_state && adaptive.rule == analysis::AdaptiveGainsRule::Eq27;
  }
  const double xi = analysis::damping_ratio(gains);
  const analysis::NonlinearGains nonlinear{gains, phi_p, phi_v, h_d};

  bool viable = false;
  double min_h = 0.0;
  double t_min = 0.0;
  std::string_view location;
  std::string_view method;
  if (nonlinear.is_linear() && viable_by_construction) {
    // Eq. 27 from this state (h0 > 0, hd0 < 0): y = h0 exp(lambda_2 t) decreases to its
    // infimum 0 as t -> inf. Written from this exact solution: evaluated, the rounded state
    // lands one ulp on either side of the boundary (a dip of ~1e-20 m or none).
    viable = true;
    min_h = 0.0;
    t_min = std::numeric_limits<double>::infinity();
    location = "asymptotic";
    method = "closed_form";
  } else if (nonlinear.is_linear()) {
    const analysis::SaturatedOde ode(gains, h0, hd0);
    const analysis::Minimum m = ode.minimum();
    viable = ode.viable();
    min_h = m.value_m;
    t_min = m.t_s;
    location = m.kind == analysis::MinimumKind::AtStart    ? "start"
               : m.kind == analysis::MinimumKind::Interior ? "interior"
                                                           : "asymptotic";
    method = "closed_form";
  } else {
    if (!integrator) {
      integrator.emplace(nonlinear, s.integrator);
    } else {
      integrator->set_gains(nonlinear);
    }
    const analysis::NumericalMinimum m = integrator->minimum(h0, hd0, s.t_end);
    if (!m.completed) {
      throw std::runtime_error(
          fmt::format("integration failed at h0 = {} m, hd0 = {} m/s: {}", h0, hd0, m.message));
    }
    viable = m.viable;
    min_h = m.value_m;
    t_min = m.t_s;
    location = analysis::to_string(m.location);
    method = "numerical";
  }
  core::append_csv_line(out, {xi, gains.kp, gains.kv, phi_p, phi_v, h_d, h0, hd0, viable, min_h,
                              t_min, location, method, rule});
  return viable;
}

/// The flags were validated before any file was created, so an InvalidInput raised by the
/// analysis for one grid point is an internal failure (exit code 1), not bad input (2).
bool evaluate_point(const MapSetup& s, std::size_t index,
                    std::optional<analysis::TrajectoryIntegrator>& integrator, std::string& out) {
  try {
    return evaluate_point_unchecked(s, index, integrator, out);
  } catch (const core::InvalidInput& e) {
    throw std::runtime_error(fmt::format("at h0 = {} m, hd0 = {} m/s: {}",
                                         s.grid.coordinate(index, s.h0_axis),
                                         s.grid.coordinate(index, s.hd0_axis), e.what()));
  }
}

MapSetup read_setup(const po::variables_map& vm) {
  MapSetup s;
  s.source = gain_source(vm);
  s.policy = policy(vm);
  s.h0_nominal = number_or(vm, "h0-nominal", 0.04);
  s.hd0_nominal = number_or(vm, "hd0-nominal", -0.2);
  s.t_end = number_or(vm, "t-end", 5.0);
  core::require_positive("--t-end", s.t_end);
  s.integrator.method = core::parse_integrator_method(
      vm.count("integrator") != 0U ? vm["integrator"].as<std::string>() : "cvode-adams",
      "--integrator");
  s.integrator.rtol = number_or(vm, "rtol", 1e-8);
  s.integrator.atol = number_or(vm, "atol", 1e-12);
  core::require_in_range("--rtol", s.integrator.rtol, 1e-14, 1e-2);
  core::require_in_range("--atol", s.integrator.atol, 1e-20, 1e-2);

  if (s.source == GainSource::Fixed) {
    if (vm.count("kp") == 0U || vm.count("kv") == 0U) {
      throw core::InvalidInput("--gains", "fixed", "fixed together with --kp and --kv");
    }
    if (vm.count("xi") != 0U) {
      throw core::InvalidInput("--xi", vm["xi"].as<std::string>(),
                               "--xi only with --gains adaptive or adaptive-at (fixed gains use "
                               "--kp and --kv)");
    }
    auto kp = range_or(vm, "kp", "");
    auto kv = range_or(vm, "kv", "");
    for (double v : kp) {
      core::require_positive("--kp", v);
    }
    require_all(kv, "--kv", 0.0, "--kv >= 0");
    s.first_gain_axis = 0;
    s.grid.add_axis("kp", std::move(kp));
    s.grid.add_axis("kv", std::move(kv));
  } else {
    if (vm.count("kp") != 0U || vm.count("kv") != 0U) {
      throw core::InvalidInput(vm.count("kp") != 0U ? "--kp" : "--kv", "given",
                               "--kp and --kv only with --gains fixed");
    }
    auto xi = range_or(vm, "xi", "1.2");
    for (double v : xi) {
      if (s.policy.allow_underdamped) {
        core::require_positive("--xi", v);
      } else {
        core::require_in_range("--xi", v, 1.0, std::numeric_limits<double>::infinity(),
                               "xi >= 1 (pass --allow-underdamped to study xi < 1)");
      }
    }
    s.first_gain_axis = 0;
    s.grid.add_axis("xi", std::move(xi));
  }
  auto phi_p = range_or(vm, "phi-p", "12.5");
  auto phi_v = range_or(vm, "phi-v", "12.5");
  auto h_d = range_or(vm, "hd", "0.04");
  require_all(phi_p, "--phi-p", 0.0, "--phi-p >= 0");
  require_all(phi_v, "--phi-v", 0.0, "--phi-v >= 0");
  require_all(h_d, "--hd", 0.0, "--hd >= 0");
  s.phi_p_axis = s.grid.axes().size();
  s.grid.add_axis("phi_p", std::move(phi_p));
  s.phi_v_axis = s.grid.axes().size();
  s.grid.add_axis("phi_v", std::move(phi_v));
  s.h_d_axis = s.grid.axes().size();
  s.grid.add_axis("h_d", std::move(h_d));
  s.h0_axis = s.grid.axes().size();
  s.grid.add_axis("h0", range_or(vm, "h0", "-0.01:0.08:91"));
  s.hd0_axis = s.grid.axes().size();
  s.grid.add_axis("hd0", range_or(vm, "hd0", "-0.6:0.2:81"));
  return s;
}

}  // namespace

int run_viable_map(const Args& args) {
  po::options_description options("odilab viable-map");
  options.add_options()  //
      ("gains", po::value<std::string>()->default_value("adaptive-at"),
       "gain source: fixed (--kp, --kv), adaptive (eq. 27 from each initial state) or "
       "adaptive-at (eq. 27 at --h0-nominal, --hd0-nominal, applied to every state)")          //
      ("xi", po::value<std::string>(), "damping ratio range (adaptive sources; default 1.2)")  //
      ("kp", po::value<std::string>(), "Kp range [1/s^2] (fixed)")                             //
      ("kv", po::value<std::string>(), "Kv range [1/s] (fixed)")                               //
      ("h0-nominal", po::value<std::string>(),
       "nominal activation h0 [m] (adaptive-at; default 0.04)")  //
      ("hd0-nominal", po::value<std::string>(),
       "nominal activation hd0 [m/s] (adaptive-at; default -0.2)")                               //
      ("h0", po::value<std::string>(), "initial h0 range [m] (default -0.01:0.08:91)")           //
      ("hd0", po::value<std::string>(), "initial hd0 range [m/s] (default -0.6:0.2:81)")         //
      ("phi-p", po::value<std::string>(), "phi_p range [1/m] (eq. 28; default 12.5 = 0.5/h_d)")  //
      ("phi-v", po::value<std::string>(), "phi_v range [1/m] (eq. 29; default 12.5)")            //
      ("hd", po::value<std::string>(), "safety margin h_d range [m] (default 0.04)")             //
      ("t-end", po::value<std::string>(), "horizon of numerical trajectories [s] (default 5)")   //
      ("integrator", po::value<std::string>(),
       "cvode-adams, cvode-bdf or arkode-erk (default cvode-adams)")                          //
      ("rtol", po::value<std::string>(), "relative tolerance (default 1e-8)")                 //
      ("atol", po::value<std::string>(), "absolute tolerance [m] (default 1e-12)")            //
      ("threads", po::value<std::string>(), "worker threads, 0 = all cores (default 0)")      //
      ("progress", po::value<std::string>()->default_value("auto"), "auto, always or never")  //
      ("out", po::value<std::string>()->default_value("results/viable_map"),
       "output folder (viable_map.csv, run.json)");
  add_policy_options(options);
  po::variables_map vm;
  if (!parse_args(args, options, vm, "usage: odilab viable-map [OPTIONS]")) {
    return 0;
  }
  const MapSetup setup = read_setup(vm);
  const unsigned threads = static_cast<unsigned>(integer_or(vm, "threads", 0, 0, 256));
  const core::ProgressMode progress_mode =
      core::parse_progress_mode(vm["progress"].as<std::string>(), "--progress");
  const fs::path out_dir = vm["out"].as<std::string>();

  // Everything is validated: from here on files may be created. Ctrl-C from now on stops the
  // workers after their chunk instead of killing the process with a temporary file behind.
  core::install_interrupt_handler();
  core::ensure_directory(out_dir, "--out");
  const fs::path csv_path = out_dir / "viable_map.csv";
  core::CsvWriter csv(csv_path, kColumns, "--out");
  const std::size_t n = setup.grid.size();
  core::ProgressBar progress("viable-map", n, progress_mode);
  core::ParallelOptions parallel;
  parallel.threads = threads;
  parallel.chunk = 2048;
  parallel.progress = &progress;
  parallel.cancel = &core::interrupt_token();

  const std::size_t chunks = (n + parallel.chunk - 1) / parallel.chunk;
  std::vector<std::string> lines(chunks);
  std::vector<std::size_t> viable_in_chunk(chunks, 0);
  std::size_t viable_count = 0;
  const auto start = std::chrono::steady_clock::now();
  const std::size_t done = core::parallel_for_chunks(
      n,
      [&](std::size_t begin, std::size_t end) {
        std::optional<analysis::TrajectoryIntegrator> integrator;
        const std::size_t c = begin / parallel.chunk;
        lines[c].reserve((end - begin) * 128);
        for (std::size_t i = begin; i < end; ++i) {
          viable_in_chunk[c] += evaluate_point(setup, i, integrator, lines[c]) ? 1 : 0;
        }
      },
      [&](std::size_t begin, std::size_t) {
        const std::size_t c = begin / parallel.chunk;
        csv.write_lines(lines[c]);
        viable_count += viable_in_chunk[c];
        std::string().swap(lines[c]);  // release the chunk's text once written
      },
      parallel);
  progress.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const bool interrupted = done < n;

  nlohmann::json axes = nlohmann::json::object();
  for (const auto& axis : setup.grid.axes()) {
    axes[axis.name] = {{"count", axis.values.size()},
                       {"first", axis.values.front()},
                       {"last", axis.values.back()}};
  }
  nlohmann::json run = {{"command", "viable-map"},
                        {"arguments", args},
                        {"gains", to_string(setup.source)},
                        {"axes", axes},
                        {"points", n},
                        {"points_done", done},
                        {"viable", viable_count},
                        {"interrupted", interrupted},
                        {"threads", core::resolve_thread_count(threads)},
                        {"wall_time_s", wall},
                        {"csv", interrupted ? "viable_map.partial.csv" : "viable_map.csv"}};
  if (setup.source == GainSource::AdaptiveAt) {
    run["h0_nominal_m"] = setup.h0_nominal;
    run["hd0_nominal_mps"] = setup.hd0_nominal;
  }
  // A file of an earlier run in the same folder must not sit next to this run's run.json
  // looking like its result.
  std::error_code ignored;
  fs::remove(out_dir / (interrupted ? "viable_map.csv" : "viable_map.partial.csv"), ignored);
  if (interrupted) {
    csv.commit_as(out_dir / "viable_map.partial.csv");
    core::write_json_file(out_dir / "run.json", run);
    fmt::print(stderr, "odilab viable-map: interrupted after {} of {} points; kept {}\n", done, n,
               (out_dir / "viable_map.partial.csv").string());
    return 130;
  }
  csv.commit();
  core::write_json_file(out_dir / "run.json", run);
  fmt::print("viable-map: {} points ({} viable) in {:.3g} s -> {}\n", n, viable_count, wall,
             csv_path.string());
  return 0;
}

}  // namespace odilab::cli
