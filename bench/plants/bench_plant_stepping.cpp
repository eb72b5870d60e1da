// Plant stepping: the iiwa14 under a PD servo tracking a slow sine, 10 s at 200 Hz, with each
// SUNDIALS method and with Simbody's Runge-Kutta-Merson, at equal accuracy.
//
// Equal accuracy: for each method the loosest rtol of the grid 1e-3, 10^-3.5, ..., 1e-10
// (atol = rtol / 100) whose largest joint-angle error over the first 2 s, against a reference run
// (RKM at rtol 1e-11), is below kTargetError. Each benchmark then runs the whole 10 s at that rtol
// and reports: wall time per run, rhs evaluations and steps per tick, the rtol used and the
// error over the 10 s (counters "rhs_per_tick", "steps_per_tick", "rtol", "max_error_rad").
// The ratio to RKM is the ratio of the reported times (one run of this program).

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include "odilab/plants/multibody_plant.hpp"
#include "odilab/plants/robot_description.hpp"
#include "odilab/plants/simbody_robot_model.hpp"

namespace odilab::plants {
namespace {

constexpr double kTargetError = 1e-7;  // rad
constexpr int kTicks = 2000;           // 10 s at 200 Hz
constexpr int kTuningTicks = 400;      // 2 s

const KinematicTree& iiwa14() {
  static const KinematicTree tree =
      make_kinematic_tree(load_urdf(std::filesystem::path(ODILAB_SOURCE_DIR) /
                                    "../shared/robots/iiwa14/iiwa14_spheres_collision.urdf"),
                          false);
  return tree;
}

Eigen::VectorXd q0() {
  Eigen::VectorXd q(7);
  q << 0.3, 0.6, -0.2, -1.2, 0.3, 0.7, 0.1;
  return q;
}

/// 5 Hz critically damped per joint from the diagonal of M at q0 (the joint seen alone).
ServoParameters servo() {
  SimbodyRobotModel model(iiwa14());
  model.set_state(q0(), Eigen::VectorXd::Zero(7));
  Eigen::MatrixXd M(7, 7);
  model.mass_matrix(M);
  const double w = 2 * std::numbers::pi * 5.0;
  ServoParameters s;
  s.mode = ServoMode::kPosition;
  s.kp = M.diagonal() * w * w;
  s.kd = 2 * M.diagonal() * w;
  return s;
}

struct Run {
  Eigen::MatrixXd q;  // 7 x ticks
  PlantCounters counters;
};

Run run(PlantIntegrator integrator, double rtol, int ticks) {
  PlantOptions options;
  options.integrator = integrator;
  options.rtol = rtol;
  options.atol = rtol * 1e-2;
  options.servo = servo();
  MultibodyPlant plant(iiwa14(), options);
  plant.reset(q0(), Eigen::VectorXd::Zero(7));
  Run r{Eigen::MatrixXd(7, ticks), {}};
  const double w = 2 * std::numbers::pi * 0.5;
  Eigen::VectorXd q_star(7), v_star(7);
  for (int k = 0; k < ticks; ++k) {
    const double t = plant.time() + options.dt_s;
    for (int j = 0; j < 7; ++j) {
      q_star(j) = q0()(j) + 0.4 * std::sin(w * t + j);
      v_star(j) = 0.4 * w * std::cos(w * t + j);
    }
    if (plant.step(q_star, v_star) != StepStatus::kOk) {
      throw std::runtime_error(plant.message());
    }
    r.q.col(k) = plant.q();
  }
  r.counters = plant.total_counters();
  return r;
}

const Eigen::MatrixXd& reference() {
  static const Eigen::MatrixXd q = run(PlantIntegrator::kSimbodyRungeKuttaMerson, 1e-11, kTicks).q;
  return q;
}

double max_error(const Eigen::MatrixXd& q) {
  return (q - reference().leftCols(q.cols())).cwiseAbs().maxCoeff();
}

/// The loosest rtol of the grid reaching kTargetError over the tuning window.
double equal_accuracy_rtol(PlantIntegrator integrator) {
  for (double rtol = 1e-3; rtol >= 0.99e-10; rtol /= std::sqrt(10.0)) {
    if (max_error(run(integrator, rtol, kTuningTicks).q) <= kTargetError) {
      return rtol;
    }
  }
  return 1e-10;
}

void BM_PlantStepping(benchmark::State& state, PlantIntegrator integrator) {
  const double rtol = equal_accuracy_rtol(integrator);
  Run last;
  for (auto _ : state) {
    last = run(integrator, rtol, kTicks);
    benchmark::DoNotOptimize(last.q.data());
  }
  state.counters["rtol"] = rtol;
  state.counters["max_error_rad"] = max_error(last.q);
  state.counters["rhs_per_tick"] = double(last.counters.rhs_evals) / kTicks;
  state.counters["steps_per_tick"] = double(last.counters.steps) / kTicks;
}

BENCHMARK_CAPTURE(BM_PlantStepping, simbody_rkm, PlantIntegrator::kSimbodyRungeKuttaMerson)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PlantStepping, arkode_erk, PlantIntegrator::kArkodeErk)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PlantStepping, cvode_adams, PlantIntegrator::kCvodeAdams)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PlantStepping, cvode_bdf, PlantIntegrator::kCvodeBdf)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace odilab::plants
