/// `odilab sweep --config FILE.ini`: batch sweep of the single-constraint closed loop over a
/// product of parameters, resumable after Ctrl-C (docs/sweep.md).

#include <fmt/format.h>

#include <filesystem>
#include <limits>
#include <string>

#include "command.hpp"
#include "odilab/core/cancellation.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/parallel.hpp"
#include "odilab/core/progress.hpp"
#include "odilab/studies/sweep.hpp"
#include "options.hpp"

namespace odilab::cli {

namespace fs = std::filesystem;

int run_sweep(const Args& args) {
  po::options_description options("odilab sweep");
  options.add_options()                                                                     //
      ("config", po::value<std::string>(), "sweep configuration (INI, see docs/sweep.md)")  //
      ("out", po::value<std::string>(),
       "results folder (default results/sweep/CONFIG_NAME); rerunning with the same folder "
       "and config resumes")                                                                  //
      ("threads", po::value<std::string>(), "worker threads, 0 = all cores (default 0)")      //
      ("progress", po::value<std::string>()->default_value("auto"), "auto, always or never")  //
      ("stop-after", po::value<std::string>(),
       "for tests: stop as if interrupted once exactly N cases are kept");
  po::variables_map vm;
  if (!parse_args(args, options, vm, "usage: odilab sweep --config FILE.ini [OPTIONS]")) {
    return 0;
  }
  if (vm.count("config") == 0U) {
    throw core::InvalidInput("--config", "missing", "the path of a sweep INI file");
  }
  const fs::path config_path = vm["config"].as<std::string>();
  const unsigned threads = static_cast<unsigned>(integer_or(vm, "threads", 0, 0, 256));
  const core::ProgressMode progress =
      core::parse_progress_mode(vm["progress"].as<std::string>(), "--progress");
  const auto stop_after = static_cast<std::size_t>(
      integer_or(vm, "stop-after", 0, 1, std::numeric_limits<long>::max()));
  const fs::path out_dir = vm.count("out") != 0U
                               ? fs::path(vm["out"].as<std::string>())
                               : fs::path("results") / "sweep" / config_path.stem();

  // Everything is validated (the config and every case) before any file is created.
  const studies::SweepConfig config = studies::read_sweep_config(config_path, "--config", threads);
  studies::JournalOptions run;
  run.threads = threads;
  run.progress = progress;
  run.stop_after = stop_after;
  core::install_interrupt_handler();
  const studies::JournalOutcome outcome = studies::run_sweep(config, out_dir, run, "--out");

  if (outcome.was_complete) {
    fmt::print("sweep: already complete: {} cases in {}\n", outcome.cases, outcome.csv.string());
    return 0;
  }
  if (!outcome.complete) {
    fmt::print(stderr,
               "odilab sweep: interrupted: kept {} of {} cases in {}; rerun the same command "
               "to resume\n",
               outcome.done, outcome.cases, outcome.csv.string());
    return 130;
  }
  const std::size_t ran = outcome.done - outcome.resumed;
  fmt::print("sweep: {} cases ({} resumed, {} run on {} threads in {:.3g} s) -> {}\n",
             outcome.cases, outcome.resumed, ran, core::resolve_thread_count(threads),
             outcome.wall_time_s, outcome.csv.string());
  return 0;
}

}  // namespace odilab::cli
