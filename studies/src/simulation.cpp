#include "odilab/studies/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <system_error>

#include "odilab/controller/base_estimator.hpp"
#include "odilab/core/atomic_file.hpp"
#include "odilab/core/csv_writer.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/json_writer.hpp"
#include "odilab/studies/keys.hpp"
#include "odilab/studies/recorder.hpp"

namespace odilab::studies {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

/// One row: its accumulator and its true margin at this tick.
struct RowState {
  MarginAccumulator metrics;
  double h_true = 0;
};

SimulationSettings checked(const SimulationSettings& s) {
  (void)core::parse_value(shared_key("dt"), core::format_number(s.dt_s), "dt");
  (void)core::parse_value(shared_key("t_end"), core::format_number(s.t_end_s), "t_end");
  require_tick_count(s.t_end_s, s.dt_s);
  SimulationSettings c = s;
  c.plant.dt_s = s.dt_s;
  c.sensor.dt_s = s.dt_s;
  c.controller.dt_s = s.dt_s;
  c.controller.output = s.plant.servo.mode == plants::ServoMode::kPosition
                            ? controller::OutputMode::kPosition
                            : controller::OutputMode::kTorque;
  plants::require_valid(c.sensor);
  if (c.imu) {
    plants::require_valid(*c.imu);
    if (c.plant.contacts.model == plants::ContactModel::kNone || c.plant.contacts.feet.empty()) {
      throw core::InvalidInput("imu", "an IMU without feet contacts",
                               "the base estimator needs feet in contact (contacts: weld, "
                               "compliant or unilateral, with feet)");
    }
  }
  return c;
}

std::unique_ptr<plants::SimbodyRobotModel> controller_model(const plants::KinematicTree& tree,
                                                            const SimulationSettings& s) {
  if (s.model_perturbation) {
    return std::make_unique<plants::SimbodyRobotModel>(tree, *s.model_perturbation);
  }
  return std::make_unique<plants::SimbodyRobotModel>(tree);
}

int joint_count(const plants::KinematicTree& tree) {
  return tree.floating_base ? tree.nv - 6 : tree.nv;
}

}  // namespace

std::string_view to_string(PositionReference reference) {
  return reference == PositionReference::kIntegrated ? "integrated" : "measured";
}

struct Simulation::Impl {
  Impl(const plants::KinematicTree& tree, const SimulationSettings& s)
      : settings(checked(s)),
        plant(tree, settings.plant),
        model(controller_model(tree, settings)),
        truth(std::make_unique<plants::SimbodyRobotModel>(tree)),
        sensor(std::max(1, joint_count(tree)), settings.sensor),
        control(*model, settings.controller),
        floating(tree.floating_base),
        joints(joint_count(tree)),
        ticks(std::llround(settings.t_end_s / settings.dt_s)) {
    if (settings.imu) {
      if (!floating) {
        throw core::InvalidInput("imu", "a fixed-base robot",
                                 "a floating-base robot (the IMU feeds the base estimator)");
      }
      imu.emplace(plant, *settings.imu);
      controller::BaseEstimatorSettings e;
      e.imu_link = settings.imu->link;
      e.imu_mounting = imu->mounting();
      e.feet = settings.plant.contacts.feet;
      estimator.emplace(*model, e);
      in_contact.assign(e.feet.size(), true);
    }
  }

  /// The ground's wrench on each foot at the current state (before the tick's integration).
  void record_contacts() {
    const int feet = plant.contact_count();
    contact_wrenches.resize(static_cast<std::size_t>(feet));
    const bool unilateral = settings.plant.contacts.model == plants::ContactModel::kUnilateral;
    foot_contacts.resize(unilateral ? static_cast<std::size_t>(feet) : 0U);
    for (int i = 0; i < feet; ++i) {
      const auto f = static_cast<std::size_t>(i);
      if (unilateral) {
        foot_contacts[f] = plant.foot_contact(i);
        contact_wrenches[f] = foot_contacts[f].wrench;
      } else {
        contact_wrenches[f] = plant.contact_wrench(i);
      }
    }
  }

  /// Replaces the base of (q_meas, v_meas) by the estimate and measures its error.
  void estimate_base(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    if (settings.plant.contacts.model == plants::ContactModel::kUnilateral) {
      for (std::size_t i = 0; i < in_contact.size(); ++i) {
        in_contact[i] = plant.foot_contact(static_cast<int>(i)).in_contact;
      }
    }
    const plants::ImuReading& m = imu->measure(plant);
    controller::InertialMeasurement reading;
    reading.orientation = m.orientation;
    reading.angular_velocity_radps = m.angular_velocity_radps;
    estimator->estimate(reading, q_meas, v_meas, in_contact);
    q_meas.head(7) = estimator->q().head(7);
    v_meas.head(6) = estimator->v().head(6);
    est_error.position_m = (q_meas.segment<3>(4) - q.segment<3>(4)).norm();
    est_error.orientation_rad = controller::orientation_error_rad(q.head<4>(), q_meas.head<4>());
    est_error.velocity_mps = (v_meas.segment<3>(3) - v.segment<3>(3)).norm();
    est_max.position_m = std::max(est_max.position_m, est_error.position_m);
    est_max.orientation_rad = std::max(est_max.orientation_rad, est_error.orientation_rad);
    est_max.velocity_mps = std::max(est_max.velocity_mps, est_error.velocity_mps);
  }

  SimulationSettings settings;
  plants::MultibodyPlant plant;
  std::unique_ptr<plants::SimbodyRobotModel> model;
  std::unique_ptr<plants::SimbodyRobotModel> truth;
  plants::JointSensor sensor;
  controller::TaskSpaceController control;
  bool floating;
  int joints;
  long ticks;
  std::optional<plants::Imu> imu;
  std::optional<controller::KinematicInertialEstimator> estimator;
  std::vector<bool> in_contact;                    // per foot, for the estimator
  std::vector<core::Vector6d> contact_wrenches;    // per foot, at the start of the last tick
  std::vector<plants::FootContact> foot_contacts;  // per foot (unilateral model)
  // Whether step() evaluates them (a weld's reaction costs an acceleration solve): off only
  // while run() writes no files, where nothing reads them.
  bool contacts_wanted = true;
  BaseEstimationError est_error, est_max;

  std::vector<std::string> constraint_units;
  std::vector<std::size_t> constraint_group;
  std::vector<std::string> groups;
  std::vector<MarginMetrics> group_metrics;
  std::vector<MarginAccumulator> group_margins;  // margins of every row of the group
  std::vector<std::string> task_units;
  bool started = false;
  long k = 0;
  bool finished = false;
  std::string message;

  Eigen::VectorXd q_meas, v_meas;
  Eigen::VectorXd q_ref, v_ref;  // position servo reference (joints)
  std::vector<std::vector<controller::RowEvaluation>> eval_rows;
  std::vector<std::vector<RowState>> rows;
  std::vector<MarginMetrics> constraint_metrics;
  std::vector<std::vector<MarginMetrics>> row_metrics;  // filled by collect()
  std::vector<MarginAccumulator> constraint_margins;    // margins of every row of the constraint
  std::vector<double> controller_times;
  std::vector<double> task_final, task_max;
  QpStatistics qp;
  WallTimes wall;
  double last_integration_s = 0;

  void evaluate_truth(double t) {
    truth->set_state(plant.q(), plant.v());
    const auto& constraints = control.constraints();
    for (std::size_t c = 0; c < constraints.size(); ++c) {
      if (!control.constraint_enabled(static_cast<int>(c))) {
        continue;  // removed by an event: no margin while it is not enforced
      }
      constraints[c]->evaluate(*truth, t, eval_rows[c]);
      const bool velocity = constraints[c]->kind() == controller::RowKind::kVelocity;
      MarginAccumulator& group = group_margins[constraint_group[c]];
      for (std::size_t r = 0; r < rows[c].size(); ++r) {
        const controller::RowEvaluation& e = eval_rows[c][r];
        RowState& s = rows[c][r];
        s.h_true = (velocity ? e.rate : e.value) - e.bound.value;
        s.metrics.observe(s.h_true, e.value);
        s.metrics.end_tick();
        if (!velocity) {
          s.metrics.observe_rate(e.rate - e.bound.rate);
        }
        constraint_margins[c].observe(s.h_true, e.value);
        group.observe(s.h_true, e.value);
      }
      constraint_margins[c].end_tick();
    }
    for (MarginAccumulator& g : group_margins) {
      g.end_tick();
    }
  }

  /// Commanded margin accelerations of the active rows (the controller's model holds the
  /// measured state the controller used).
  void record_commands(double t) {
    const auto& constraints = control.constraints();
    const Eigen::VectorXd& vdot = control.output().vdot;
    for (std::size_t c = 0; c < constraints.size(); ++c) {
      const std::span<const controller::RowRecord> records = control.rows(static_cast<int>(c));
      const bool any_active = std::any_of(records.begin(), records.end(),
                                          [](const controller::RowRecord& r) { return r.active; });
      const bool velocity = constraints[c]->kind() == controller::RowKind::kVelocity;
      if (any_active) {
        constraints[c]->evaluate(*model, t, eval_rows[c]);
      }
      for (std::size_t r = 0; r < rows[c].size(); ++r) {
        const controller::RowRecord& record = records[r];
        double u = 0;
        if (record.active) {
          const controller::RowEvaluation& e = eval_rows[c][r];
          u = e.jacobian.dot(vdot) + e.drift - (velocity ? e.bound.rate : e.bound.acceleration);
        }
        rows[c][r].metrics.command(record.activated, record.active, u);
      }
    }
  }

  void collect_row_metrics() {
    const double dt = settings.dt_s;
    row_metrics.resize(rows.size());
    constraint_metrics.resize(rows.size());
    std::vector<MarginAccumulator> group_totals = group_margins;
    for (std::size_t c = 0; c < rows.size(); ++c) {
      row_metrics[c].clear();
      MarginAccumulator total = constraint_margins[c];
      for (const RowState& s : rows[c]) {
        row_metrics[c].push_back(s.metrics.result(dt));
        total.merge_commands(s.metrics);
        group_totals[constraint_group[c]].merge_commands(s.metrics);
      }
      constraint_metrics[c] = total.result(dt);
    }
    group_metrics.clear();
    for (const MarginAccumulator& g : group_totals) {
      group_metrics.push_back(g.result(dt));
    }
  }
};

Simulation::Simulation(const plants::KinematicTree& tree, const SimulationSettings& settings)
    : impl_(std::make_unique<Impl>(tree, settings)) {}

Simulation::~Simulation() = default;

core::RobotModel& Simulation::model() noexcept {
  return *impl_->model;
}
const core::RobotModel& Simulation::truth() const noexcept {
  return *impl_->truth;
}
controller::TaskSpaceController& Simulation::controller() noexcept {
  return impl_->control;
}
const controller::TaskSpaceController& Simulation::controller() const noexcept {
  return impl_->control;
}
const plants::MultibodyPlant& Simulation::plant() const noexcept {
  return impl_->plant;
}
const SimulationSettings& Simulation::settings() const noexcept {
  return impl_->settings;
}

controller::Task& Simulation::add_task(std::unique_ptr<controller::Task> task, std::string unit) {
  controller::Task& t = impl_->control.add_task(std::move(task));
  impl_->task_units.push_back(std::move(unit));
  return t;
}

controller::Constraint& Simulation::add_constraint(
    std::unique_ptr<controller::Constraint> constraint, analysis::FormulationParameters formulation,
    std::string unit, std::string group) {
  analysis::set_period(formulation, impl_->settings.dt_s);
  controller::Constraint& c = impl_->control.add_constraint(std::move(constraint), formulation);
  Impl& I = *impl_;
  I.constraint_units.push_back(std::move(unit));
  if (group.empty()) {
    group = c.name();
  }
  const auto it = std::find(I.groups.begin(), I.groups.end(), group);
  I.constraint_group.push_back(static_cast<std::size_t>(it - I.groups.begin()));
  if (it == I.groups.end()) {
    I.groups.push_back(std::move(group));
  }
  return c;
}

void Simulation::reset(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0) {
  Impl& I = *impl_;
  if (q0.size() != I.plant.nq() || !q0.allFinite()) {
    throw core::InvalidInput("q0", fmt::format("{} entries", q0.size()),
                             fmt::format("{} finite entries", I.plant.nq()));
  }
  if (v0.size() != I.plant.nv() || !v0.allFinite()) {
    throw core::InvalidInput("v0", fmt::format("{} entries", v0.size()),
                             fmt::format("{} finite entries", I.plant.nv()));
  }
  I.plant.reset(q0, v0, 0.0);
  I.record_contacts();
  I.sensor.reset();
  if (I.estimator) {
    I.imu->reset();
    I.estimator->reset(I.plant.q(), I.plant.v());
    I.est_error = {};
    I.est_max = {};
  }
  I.control.reset();
  I.q_meas = q0;
  I.v_meas = v0;
  I.q_ref = q0.tail(I.joints);
  I.v_ref = v0.tail(I.joints);
  if (I.settings.plant.servo.mode == plants::ServoMode::kPosition) {
    // The robot starts held by its servos: the reference is offset by the static deflection
    // N(q0, v0) / kp that makes the servo torque balance gravity at q0 (a robot standing
    // still under position control), instead of letting the arm sag from an unloaded servo.
    I.truth->set_state(q0, v0);
    Eigen::VectorXd N(I.plant.nv());
    I.truth->bias_forces(N);
    const Eigen::VectorXd& kp = I.settings.plant.servo.kp;
    const auto& js = I.truth->joints();
    for (Eigen::Index j = 0; j < I.joints; ++j) {
      const double k = kp.size() == 1 ? kp[0] : kp[j];
      if (k > 0) {
        I.q_ref[j] += N[js[static_cast<std::size_t>(j)].v_index] / k;
      }
    }
  }
  const int nv = I.plant.nv();
  const auto& constraints = I.control.constraints();
  I.eval_rows.assign(constraints.size(), {});
  I.rows.assign(constraints.size(), {});
  for (std::size_t c = 0; c < constraints.size(); ++c) {
    const auto n = static_cast<std::size_t>(constraints[c]->size());
    I.eval_rows[c].resize(n);
    for (auto& e : I.eval_rows[c]) {
      e.jacobian = Eigen::RowVectorXd::Zero(nv);
    }
    I.rows[c].assign(n, RowState{});
  }
  I.constraint_margins.assign(constraints.size(), MarginAccumulator{});
  I.group_margins.assign(I.groups.size(), MarginAccumulator{});
  I.controller_times.clear();
  I.controller_times.reserve(static_cast<std::size_t>(I.ticks));
  I.task_final.assign(I.control.tasks().size(), 0.0);
  I.task_max.assign(I.control.tasks().size(), 0.0);
  I.qp = QpStatistics{};
  I.wall = {};
  I.last_integration_s = 0;
  I.k = 0;
  I.finished = false;
  I.message.clear();
  I.started = true;
  I.collect_row_metrics();
}

std::string conflict_text(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) {
    text += (text.empty() ? "" : "+") + name;
  }
  return text;
}

bool Simulation::step() {
  Impl& I = *impl_;
  if (!I.started) {
    throw std::logic_error("odilab::studies::Simulation: step() before reset()");
  }
  const double t = static_cast<double>(I.k) * I.settings.dt_s;
  const auto t0 = Clock::now();
  // 2. sense
  const Eigen::VectorXd& q = I.plant.q();
  const Eigen::VectorXd& v = I.plant.v();
  const Eigen::Index n = I.joints;
  const plants::JointMeasurement& y = I.sensor.measure(q.tail(n), v.tail(n));
  if (I.floating) {
    I.q_meas.head(7) = q.head(7);
    I.v_meas.head(6) = v.head(6);
  }
  I.q_meas.tail(n) = y.q;
  I.v_meas.tail(n) = y.v;
  if (I.estimator) {
    I.estimate_base(q, v);
  }
  // 3. control
  const controller::ControllerOutput& out = I.control.update(t, I.q_meas, I.v_meas);
  const auto t1 = Clock::now();
  // 4. record
  I.record_commands(t);
  if (I.contacts_wanted) {
    I.record_contacts();
  }
  I.evaluate_truth(t);
  const double controller_s = out.timing.model_s + out.timing.build_s + out.timing.solve_s;
  I.controller_times.push_back(controller_s);
  ++I.qp.status_ticks[static_cast<std::size_t>(out.status)];
  if (out.status != controller::qp::Status::Optimal) {
    ++I.qp.failures;
  }
  if (!out.conflict.empty()) {
    ++I.qp.conflicts[conflict_text(out.conflict)];
  }
  if (out.fallback) {
    ++I.qp.fallback_ticks;
  }
  I.qp.max_iterations = std::max<long>(I.qp.max_iterations, out.iterations);
  I.qp.total_iterations += out.iterations;
  I.qp.max_active_rows = std::max(I.qp.max_active_rows, out.active_rows);
  for (std::size_t i = 0; i < I.task_final.size(); ++i) {
    const double e = I.control.task_error(static_cast<int>(i));
    I.task_final[i] = e;
    I.task_max[i] = std::max(I.task_max[i], e);
  }
  const auto t2 = Clock::now();
  // 5. hold and integrate
  plants::StepStatus status = plants::StepStatus::kOk;
  if (I.settings.plant.servo.mode == plants::ServoMode::kTorque) {
    status = I.plant.step(out.command);
  } else if (I.settings.position_reference == PositionReference::kMeasured) {
    status = I.plant.step(out.command, out.v_star);
  } else {
    const double dt = I.settings.dt_s;
    const auto& js = I.truth->joints();
    for (Eigen::Index j = 0; j < n; ++j) {
      const double a = out.vdot[js[static_cast<std::size_t>(j)].v_index];
      I.q_ref[j] += dt * I.v_ref[j] + 0.5 * dt * dt * a;
      I.v_ref[j] += dt * a;
    }
    status = I.plant.step(I.q_ref, I.v_ref);
  }
  const auto t3 = Clock::now();
  I.last_integration_s = seconds(t3 - t2);
  I.wall.model_s += out.timing.model_s;
  I.wall.build_s += out.timing.build_s;
  I.wall.solve_s += out.timing.solve_s;
  I.wall.integration_s += I.last_integration_s;
  I.wall.recording_s += std::max(0.0, seconds(t1 - t0) - controller_s) + seconds(t2 - t1);
  if (status != plants::StepStatus::kOk) {
    I.message = I.plant.message();
    return false;
  }
  ++I.k;
  return true;
}

void Simulation::finish() {
  Impl& I = *impl_;
  if (!I.started || I.finished) {
    return;
  }
  if (I.k == I.ticks) {
    I.evaluate_truth(static_cast<double>(I.k) * I.settings.dt_s);
  }
  I.finished = true;
  I.collect_row_metrics();
}

long Simulation::tick() const noexcept {
  return impl_->k;
}
long Simulation::ticks() const noexcept {
  return impl_->ticks;
}
double Simulation::time() const noexcept {
  return static_cast<double>(impl_->k) * impl_->settings.dt_s;
}
const std::string& Simulation::message() const noexcept {
  return impl_->message;
}

const std::vector<std::string>& Simulation::constraint_units() const noexcept {
  return impl_->constraint_units;
}
const std::vector<std::size_t>& Simulation::constraint_groups() const noexcept {
  return impl_->constraint_group;
}
const std::vector<std::string>& Simulation::task_units() const noexcept {
  return impl_->task_units;
}
double Simulation::true_margin(std::size_t c, std::size_t r) const {
  return impl_->rows.at(c).at(r).h_true;
}
const std::vector<double>& Simulation::task_final_errors() const noexcept {
  return impl_->task_final;
}
const std::vector<double>& Simulation::task_max_errors() const noexcept {
  return impl_->task_max;
}
const Simulation::QpStatistics& Simulation::qp_statistics() const noexcept {
  return impl_->qp;
}
bool Simulation::estimates_base() const noexcept {
  return impl_->estimator.has_value();
}
const Simulation::BaseEstimationError& Simulation::base_estimation_error() const noexcept {
  return impl_->est_error;
}
const Simulation::BaseEstimationError& Simulation::max_base_estimation_error() const noexcept {
  return impl_->est_max;
}
double Simulation::last_integration_s() const noexcept {
  return impl_->last_integration_s;
}
const std::vector<core::Vector6d>& Simulation::contact_wrenches() const noexcept {
  return impl_->contact_wrenches;
}
const std::vector<plants::FootContact>& Simulation::foot_contacts() const noexcept {
  return impl_->foot_contacts;
}

const std::vector<MarginMetrics>& Simulation::constraint_metrics() const noexcept {
  return impl_->constraint_metrics;
}
const std::vector<std::vector<MarginMetrics>>& Simulation::row_metrics() const noexcept {
  return impl_->row_metrics;
}
const std::vector<MarginMetrics>& Simulation::group_metrics() const noexcept {
  return impl_->group_metrics;
}
const std::vector<std::string>& Simulation::group_names() const noexcept {
  return impl_->groups;
}
std::size_t Simulation::group_index(std::string_view name) const {
  const auto& g = impl_->groups;
  const auto it = std::find(g.begin(), g.end(), name);
  if (it == g.end()) {
    throw std::out_of_range("odilab::studies::Simulation: no constraint group " +
                            std::string(name));
  }
  return static_cast<std::size_t>(it - g.begin());
}
long Simulation::qp_failures() const noexcept {
  return impl_->qp.failures;
}
const std::vector<double>& Simulation::controller_times() const noexcept {
  return impl_->controller_times;
}
const Simulation::WallTimes& Simulation::wall_times() const noexcept {
  return impl_->wall;
}

double Simulation::real_time_factor() const noexcept {
  const double wall = impl_->wall.total();
  return wall > 0 ? time() / wall : 0.0;
}

SimulationOutcome Simulation::run(const SimulationRunOptions& options) {
  Impl& I = *impl_;
  if (!I.started) {
    throw std::logic_error("odilab::studies::Simulation: run() before reset()");
  }
  SimulationOutcome outcome;
  outcome.ticks = I.ticks;
  const bool files = !options.out_dir.empty();
  I.contacts_wanted = files;
  // step() outside run() evaluates them again, also after an exception.
  const std::unique_ptr<bool, void (*)(bool*)> again(&I.contacts_wanted,
                                                     [](bool* wanted) { *wanted = true; });
  const SimulationRecorder recorder(*this);
  std::optional<core::CsvWriter> csv;
  if (files) {
    core::ensure_directory(options.out_dir, options.parameter);
    csv.emplace(options.out_dir / "simulation.csv", recorder.columns(), options.parameter);
  }
  std::string line;
  line.reserve(32 * recorder.columns().size());
  const auto start = Clock::now();
  while (I.k < I.ticks) {
    if ((options.cancel != nullptr && options.cancel->requested()) ||
        (options.stop_after > 0 && I.k >= options.stop_after)) {
      outcome.interrupted = true;
      break;
    }
    if (options.before_tick) {
      options.before_tick(time());
    }
    if (!step()) {
      outcome.integrator_failed = true;
      outcome.message = I.message;
      break;
    }
    if (csv) {
      const auto t0 = Clock::now();
      line.clear();
      recorder.append_row(line);
      csv->write_lines(line);
      I.wall.recording_s += seconds(Clock::now() - t0);
    }
    if (options.progress != nullptr) {
      options.progress->advance();
    }
  }
  finish();
  outcome.wall_time_s = seconds(Clock::now() - start);
  outcome.ticks_done = I.k;
  if (files) {
    const bool complete = I.k == I.ticks;
    const fs::path csv_path =
        options.out_dir / (complete ? "simulation.csv" : "simulation.partial.csv");
    const fs::path summary_path =
        options.out_dir / (complete ? "summary.json" : "summary.partial.json");
    std::error_code ignored;
    fs::remove(options.out_dir / (complete ? "simulation.partial.csv" : "simulation.csv"), ignored);
    fs::remove(options.out_dir / (complete ? "summary.partial.json" : "summary.json"), ignored);
    csv->commit_as(csv_path);
    json s = recorder.summary();
    s["interrupted"] = outcome.interrupted;
    s["integrator_failure"] = outcome.message;
    s["csv"] = csv_path.filename().string();
    if (options.extra.is_object()) {
      for (const auto& [key, value] : options.extra.items()) {
        s[key] = value;
      }
    }
    if (options.amend_summary) {
      options.amend_summary(s);
    }
    core::write_json_file(summary_path, s, options.parameter);
    outcome.csv = csv_path;
    outcome.summary = summary_path;
  }
  return outcome;
}

}  // namespace odilab::studies
