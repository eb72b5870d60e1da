/// `odilab viable-map`: viability of a grid of initial states for a grid of gains, in
/// closed form for linear gains and numerically (core's integrator) for nonlinear ones. The
/// evaluation of one point is analysis::ViableMapEvaluator; here are the flags, the grid, the
/// parallel loop and the files.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "gain_source.hpp"
#include "odilab/analysis/adaptive_gains.hpp"
#include "odilab/analysis/plausibility.hpp"
#include "odilab/analysis/viable_map.hpp"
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

const std::vector<std::string> kColumns = {
    "xi",     "kp",      "kv",      "phi_p",   "phi_v",  "h_d_m",      "h0_m",        "hd0_mps",
    "viable", "min_h_m", "t_min_s", "minimum", "method", "gains_rule", "tolerance_m", "dt_s"};

/// The map's shared settings and its grid, validated before any file is created.
struct MapSetup {
  analysis::ViableMapSettings settings;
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

/// The inputs of grid point `index`.
analysis::ViableMapPoint map_point(const MapSetup& s, std::size_t index) {
  analysis::ViableMapPoint p;
  if (s.settings.source == GainSource::Fixed) {
    p.kp = s.grid.coordinate(index, s.first_gain_axis);
    p.kv = s.grid.coordinate(index, s.first_gain_axis + 1);
  } else {
    p.xi = s.grid.coordinate(index, s.first_gain_axis);
  }
  p.phi_p = s.grid.coordinate(index, s.phi_p_axis);
  p.phi_v = s.grid.coordinate(index, s.phi_v_axis);
  p.h_d_m = s.grid.coordinate(index, s.h_d_axis);
  p.h0_m = s.grid.coordinate(index, s.h0_axis);
  p.hd0_mps = s.grid.coordinate(index, s.hd0_axis);
  return p;
}

/// Evaluates grid point `index` with `evaluator` (one per chunk: its integrator's SUNDIALS
/// memory is reused for every nonlinear point), appends its CSV line to `out` and returns its
/// viability. The flags were validated before any file was created, so an InvalidInput raised
/// by the analysis for one grid point is an internal failure (exit code 1), not bad input (2).
bool evaluate_point(const MapSetup& s, std::size_t index, analysis::ViableMapEvaluator& evaluator,
                    std::string& out) {
  const analysis::ViableMapPoint p = map_point(s, index);
  analysis::ViableMapResult r;
  try {
    r = evaluator.evaluate(p);
  } catch (const core::InvalidInput& e) {
    throw std::runtime_error(
        fmt::format("at h0 = {} m, hd0 = {} m/s: {}", p.h0_m, p.hd0_mps, e.what()));
  }
  core::append_csv_line(
      out, {r.xi, r.gains.kp, r.gains.kv, p.phi_p, p.phi_v, p.h_d_m, p.h0_m, p.hd0_mps, r.viable,
            r.min_h_m, r.t_min_s, to_string(r.minimum), to_string(r.method),
            analysis::gains_rule_name(r.rule), r.tolerance_m, s.settings.dt_s});
  return r.viable;
}

MapSetup read_setup(const po::variables_map& vm) {
  MapSetup s;
  analysis::ViableMapSettings& m = s.settings;
  m.source = gain_source(vm);
  m.policy = policy(vm);
  m.h0_nominal_m = number_or(vm, "h0-nominal", 0.04);
  m.hd0_nominal_mps = number_or(vm, "hd0-nominal", -0.2);
  m.t_end_s = number_or(vm, "t-end", 5.0);
  core::require_positive("--t-end", m.t_end_s);
  m.integrator.method = core::parse_integrator_method(
      vm.count("integrator") != 0U ? vm["integrator"].as<std::string>() : "cvode-adams",
      "--integrator");
  if (vm.count("dt") != 0U) {
    m.dt_s = number(vm, "dt");
    core::require_in_range("--dt", m.dt_s, 1e-6, 1.0, "--dt in [1e-6, 1] s");
  }
  m.policy.sampled = !vm["no-sampled-gains"].as<bool>();
  if (!m.policy.sampled && m.dt_s == 0.0) {
    throw core::InvalidInput("--no-sampled-gains", "given", "--no-sampled-gains only with --dt");
  }
  m.integrator.rtol = number_or(vm, "rtol", 1e-8);
  m.integrator.atol = number_or(vm, "atol", 1e-12);
  core::require_in_range("--rtol", m.integrator.rtol, 1e-14, 1e-2);
  core::require_in_range("--atol", m.integrator.atol, 1e-20, 1e-2);

  if (m.source == GainSource::Fixed) {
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
    analysis::AdaptiveGainsPolicy sampled_policy = m.policy;
    sampled_policy.dt = m.dt_s;
    for (double v : xi) {
      require_valid_xi(v, sampled_policy);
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
       "cvode-adams, cvode-bdf, arkode-erk or arkode-dirk (default cvode-adams)")  //
      ("dt", po::value<std::string>(),
       "control period [s]: map the sampled viable region of the row acting alone under the "
       "zero-order hold (default: continuous time)")  //
      ("no-sampled-gains", po::bool_switch(),
       "with --dt: eq. 27 and kv_max as in continuous time instead of the sampled rule")      //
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

  const std::vector<double>& margins = setup.grid.axes()[setup.h_d_axis].values;
  if (const auto w = analysis::margin_warning(
          "--hd", *std::max_element(margins.begin(), margins.end()), "m")) {
    fmt::print(stderr, "odilab viable-map: warning: {}\n", *w);
  }

  // Everything is validated: from here on files may be created. Ctrl-C from now on stops the
  // workers after their chunk instead of killing the process with a temporary file behind.
  core::install_interrupt_handler();
  core::ensure_directory(out_dir, "--out");
  const fs::path csv_path = out_dir / "viable_map.csv";
  core::CsvWriter csv(csv_path, kColumns, "--out");
  const std::size_t n = setup.grid.size();
  core::ProgressBar progress("viable-map", n, progress_mode, "cells");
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
        analysis::ViableMapEvaluator evaluator(setup.settings);
        const std::size_t c = begin / parallel.chunk;
        lines[c].reserve((end - begin) * 128);
        for (std::size_t i = begin; i < end; ++i) {
          viable_in_chunk[c] += evaluate_point(setup, i, evaluator, lines[c]) ? 1 : 0;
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
                        {"gains", to_string(setup.settings.source)},
                        {"axes", axes},
                        {"points", n},
                        {"points_done", done},
                        {"viable", viable_count},
                        {"interrupted", interrupted},
                        {"threads", core::resolve_thread_count(threads)},
                        {"wall_time_s", wall},
                        {"csv", interrupted ? "viable_map.partial.csv" : "viable_map.csv"}};
  run["dt_s"] = setup.settings.dt_s;
  run["sampled_gains"] = setup.settings.policy.sampled;
  if (setup.settings.source == GainSource::AdaptiveAt) {
    run["h0_nominal_m"] = setup.settings.h0_nominal_m;
    run["hd0_nominal_mps"] = setup.settings.hd0_nominal_mps;
  }
  const std::string phi_note =
      default_phi_note(vm, setup.grid.axes()[setup.phi_p_axis].values.front(),
                       setup.grid.axes()[setup.phi_v_axis].values.front());
  if (!phi_note.empty()) {
    run["phi_note"] = phi_note;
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
  fmt::print("viable-map: {} points ({} viable) in {:.3g} s -> {}{}\n", n, viable_count, wall,
             csv_path.string(), phi_note.empty() ? "" : "; " + phi_note);
  return 0;
}

}  // namespace odilab::cli
