#include "odilab/studies/recorder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <limits>

#include "odilab/core/csv_writer.hpp"
#include "odilab/core/json_writer.hpp"

namespace odilab::studies {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::array<controller::qp::Status, 5> kStatuses = {
    controller::qp::Status::Optimal, controller::qp::Status::Infeasible,
    controller::qp::Status::MaxIterations, controller::qp::Status::NumericalFailure,
    controller::qp::Status::InvalidInput};

std::string joint_unit(core::JointType type, int derivative) {
  const char* base = type == core::JointType::kPrismatic ? "m" : "rad";
  return derivative == 0 ? std::string(base) : std::string(base) + (derivative == 1 ? "ps" : "ps2");
}

}  // namespace

SimulationRecorder::SimulationRecorder(const Simulation& simulation) : simulation_(simulation) {
  const Simulation& sim = simulation_;
  std::vector<std::string>& columns = columns_;
  columns.emplace_back("t_s");
  const auto& js = sim.truth().joints();
  if (sim.truth().floating_base()) {
    for (const char* c : {"qw", "qx", "qy", "qz"}) {
      columns.push_back(fmt::format("q_base_{}_1", c));
    }
    for (const char* c : {"x", "y", "z"}) {
      columns.push_back(fmt::format("q_base_{}_m", c));
    }
  }
  for (const auto& j : js) {
    columns.push_back(fmt::format("q_{}_{}", j.name, joint_unit(j.type, 0)));
  }
  if (sim.truth().floating_base()) {
    for (const char* c : {"wx", "wy", "wz"}) {
      columns.push_back(fmt::format("v_base_{}_radps", c));
    }
    for (const char* c : {"vx", "vy", "vz"}) {
      columns.push_back(fmt::format("v_base_{}_mps", c));
    }
  }
  for (const auto& j : js) {
    columns.push_back(fmt::format("v_{}_{}", j.name, joint_unit(j.type, 1)));
  }
  for (const auto& j : js) {
    columns.push_back(
        fmt::format("tau_{}_{}", j.name, j.type == core::JointType::kPrismatic ? "N" : "Nm"));
  }
  const auto& constraints = sim.controller().constraints();
  for (std::size_t c = 0; c < constraints.size(); ++c) {
    const std::string& u = sim.constraint_units()[c];
    const bool velocity = constraints[c]->kind() == controller::RowKind::kVelocity;
    // Position rows: h = s - bound [u], hd its rate [u/s]; velocity rows: h = sdot - bound
    // [u/s] (no hd column).
    const std::string hu = velocity ? u + "ps" : u;
    const std::string hdu = u + "ps";
    for (int r = 0; r < constraints[c]->size(); ++r) {
      const std::string p = constraints[c]->name() + "_" + constraints[c]->row_name(r);
      columns.push_back(fmt::format("{}_h_{}", p, hu));
      if (!velocity) {
        columns.push_back(fmt::format("{}_hd_{}", p, hdu));
      }
      columns.push_back(fmt::format("{}_bound_{}", p, hu));
      columns.push_back(p + "_active");
      columns.push_back(p + "_kp_1ps2");
      columns.push_back(p + "_kv_1ps");
      columns.push_back(fmt::format("{}_h_true_{}", p, hu));
    }
  }
  for (const char* c :
       {"qp_status", "qp_fallback", "qp_conflict", "qp_iterations", "qp_active_rows",
        "model_time_s", "qp_build_time_s", "qp_solve_time_s", "integration_time_s"}) {
    columns.emplace_back(c);
  }
  const auto& tasks = sim.controller().tasks();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    columns.push_back(fmt::format("{}_error_{}", tasks[i]->name(), sim.task_units()[i]));
  }
  if (sim.estimates_base()) {
    for (const char* c :
         {"base_position_error_m", "base_orientation_error_rad", "base_velocity_error_mps"}) {
      columns.emplace_back(c);
    }
  }
  // Per foot: the ground's wrench at the foot frame's origin (world frame), and with unilateral
  // contacts the centre of pressure, |f_t| / f_n and whether a corner touches.
  const bool unilateral = sim.settings().plant.contacts.model == plants::ContactModel::kUnilateral;
  for (int i = 0; i < sim.plant().contact_count(); ++i) {
    const std::string& foot = sim.settings().plant.contacts.feet[static_cast<std::size_t>(i)];
    for (const char* c :
         {"torque_x_Nm", "torque_y_Nm", "torque_z_Nm", "force_x_N", "force_y_N", "force_z_N"}) {
      columns.push_back(fmt::format("{}_{}", foot, c));
    }
    if (unilateral) {
      for (const char* c : {"cop_x_m", "cop_y_m", "cop_z_m", "ft_over_fn_1", "in_contact"}) {
        columns.push_back(fmt::format("{}_{}", foot, c));
      }
    }
  }
  // Per group: the smallest true margin of its rows this tick (e.g. the collision distance
  // minus delta_min over every checked link).
  for (std::size_t g = 0; g < sim.group_names().size(); ++g) {
    for (std::size_t c = 0; c < constraints.size(); ++c) {
      if (sim.constraint_groups()[c] == g) {
        const bool velocity = constraints[c]->kind() == controller::RowKind::kVelocity;
        columns.push_back(fmt::format("{}_min_h_true_{}", sim.group_names()[g],
                                      sim.constraint_units()[c] + (velocity ? "ps" : "")));
        break;
      }
    }
  }
}

void SimulationRecorder::append_row(std::string& out) const {
  const Simulation& sim = simulation_;
  // The row describes tick k - 1 (the one step() just did): its time and its true state are
  // those before integration, which the truth model still holds.
  const long k = sim.tick() > 0 ? sim.tick() - 1 : 0;
  core::CsvField(static_cast<double>(k) * sim.settings().dt_s).append_to(out);
  const auto put = [&out](const core::CsvField& f) {
    out += ',';
    f.append_to(out);
  };
  for (const double x : sim.truth().q()) {
    put(x);
  }
  for (const double x : sim.truth().v()) {
    put(x);
  }
  const controller::ControllerOutput& o = sim.controller().output();
  const Eigen::Index joints = static_cast<Eigen::Index>(sim.truth().joints().size());
  for (Eigen::Index j = 0; j < joints; ++j) {
    put(j < o.tau.size() ? o.tau[j] : 0.0);
  }
  const auto& constraints = sim.controller().constraints();
  for (std::size_t c = 0; c < constraints.size(); ++c) {
    const std::span<const controller::RowRecord> records =
        sim.controller().rows(static_cast<int>(c));
    for (std::size_t r = 0; r < records.size(); ++r) {
      const controller::RowRecord& rec = records[r];
      if (constraints[c]->kind() == controller::RowKind::kVelocity) {
        put(rec.hd);  // the velocity margin sdot - bound
      } else {
        put(rec.h);
        put(rec.hd);
      }
      put(rec.bound);
      put(rec.active);
      put(rec.kp);
      put(rec.kv);
      put(sim.true_margin(c, r));
    }
  }
  put(controller::qp::to_string(o.status));
  put(o.fallback);
  const std::string conflict = conflict_text(o.conflict);
  put(std::string_view(conflict));
  put(o.iterations);
  put(o.active_rows);
  put(o.timing.model_s);
  put(o.timing.build_s);
  put(o.timing.solve_s);
  put(sim.last_integration_s());
  for (const double e : sim.task_final_errors()) {
    put(e);
  }
  if (sim.estimates_base()) {
    put(sim.base_estimation_error().position_m);
    put(sim.base_estimation_error().orientation_rad);
    put(sim.base_estimation_error().velocity_mps);
  }
  const std::vector<core::Vector6d>& wrenches = sim.contact_wrenches();
  const std::vector<plants::FootContact>& feet = sim.foot_contacts();
  for (std::size_t i = 0; i < wrenches.size(); ++i) {
    for (const double x : wrenches[i]) {
      put(x);
    }
    if (i < feet.size()) {
      const plants::FootContact& c = feet[i];
      put(c.centre_of_pressure_m.x());
      put(c.centre_of_pressure_m.y());
      put(c.centre_of_pressure_m.z());
      put(c.tangential_ratio);
      put(c.in_contact ? 1L : 0L);
    }
  }
  for (std::size_t g = 0; g < sim.group_names().size(); ++g) {
    double smallest = kInf;
    for (std::size_t c = 0; c < constraints.size(); ++c) {
      if (sim.constraint_groups()[c] == g) {
        for (int r = 0; r < constraints[c]->size(); ++r) {
          smallest = std::min(smallest, sim.true_margin(c, static_cast<std::size_t>(r)));
        }
      }
    }
    put(smallest);
  }
  out += '\n';
}

json SimulationRecorder::summary() const {
  const Simulation& sim = simulation_;
  const auto row_json = [](const MarginMetrics& m) {
    return json{{"min_h", core::json_number(m.min_h)},
                {"max_violation", core::json_number(m.max_violation)},
                {"time_in_violation_s", m.time_in_violation_s},
                {"min_value", core::json_number(m.min_value)},
                {"chattering_index", core::json_number(m.chattering)},
                {"rate_jerk", core::json_number(m.rate_jerk)},
                {"time_to_stop_s", core::json_number(m.time_to_stop_s)},
                {"activations", m.activations},
                {"active_ticks", m.active_ticks}};
  };
  json constraints = json::array();
  const auto& cs = sim.controller().constraints();
  for (std::size_t c = 0; c < cs.size(); ++c) {
    const bool velocity = cs[c]->kind() == controller::RowKind::kVelocity;
    json entry = row_json(sim.constraint_metrics()[c]);
    entry["name"] = cs[c]->name();
    entry["kind"] = velocity ? "velocity" : "position";
    entry["unit"] = velocity ? sim.constraint_units()[c] + "/s" : sim.constraint_units()[c];
    json rows = json::array();
    for (std::size_t r = 0; r < sim.row_metrics()[c].size(); ++r) {
      json row = row_json(sim.row_metrics()[c][r]);
      row["name"] = cs[c]->row_name(static_cast<int>(r));
      rows.push_back(std::move(row));
    }
    entry["rows"] = std::move(rows);
    constraints.push_back(std::move(entry));
  }
  json groups = json::array();
  for (std::size_t g = 0; g < sim.group_names().size(); ++g) {
    json entry = row_json(sim.group_metrics()[g]);
    entry["name"] = sim.group_names()[g];
    json members = json::array();
    for (std::size_t c = 0; c < cs.size(); ++c) {
      if (sim.constraint_groups()[c] == g) {
        members.push_back(cs[c]->name());
      }
    }
    entry["constraints"] = std::move(members);
    groups.push_back(std::move(entry));
  }
  json statuses = json::object();
  for (std::size_t i = 0; i < kStatuses.size(); ++i) {
    statuses[std::string(controller::qp::to_string(kStatuses[i]))] =
        sim.qp_statistics().status_ticks[i];
  }
  json tasks = json::array();
  for (std::size_t i = 0; i < sim.task_final_errors().size(); ++i) {
    tasks.push_back({{"name", sim.controller().tasks()[i]->name()},
                     {"unit", sim.task_units()[i]},
                     {"final_error", core::json_number(sim.task_final_errors()[i])},
                     {"max_error", core::json_number(sim.task_max_errors()[i])}});
  }
  std::vector<double> times = sim.controller_times();
  double median = 0, maximum = 0;
  if (!times.empty()) {
    std::sort(times.begin(), times.end());
    median = times.size() % 2 == 1 ? times[times.size() / 2]
                                   : 0.5 * (times[times.size() / 2 - 1] + times[times.size() / 2]);
    maximum = times.back();
  }
  const long done = sim.tick();
  const double sim_time = sim.time();
  json out = json{
      {"ticks", sim.ticks()},
      {"ticks_done", done},
      {"dt_s", sim.settings().dt_s},
      {"t_end_s", sim.settings().t_end_s},
      {"simulated_time_s", sim_time},
      {"constraints", std::move(constraints)},
      {"groups", std::move(groups)},
      {"qp",
       {{"failures", sim.qp_statistics().failures},
        {"fallback_ticks", sim.qp_statistics().fallback_ticks},
        {"status_ticks", std::move(statuses)},
        {"max_iterations", sim.qp_statistics().max_iterations},
        {"mean_iterations", done > 0 ? static_cast<double>(sim.qp_statistics().total_iterations) /
                                           static_cast<double>(done)
                                     : 0.0},
        {"max_active_rows", sim.qp_statistics().max_active_rows},
        {"conflicts", sim.qp_statistics().conflicts}}},
      {"tasks", std::move(tasks)},
      {"wall_time_s",
       {{"model", sim.wall_times().model_s},
        {"qp_build", sim.wall_times().build_s},
        {"qp_solve", sim.wall_times().solve_s},
        {"integration", sim.wall_times().integration_s},
        {"recording", sim.wall_times().recording_s},
        {"total", sim.wall_times().total()}}},
      {"controller_time_per_tick_s",
       {{"median", median}, {"max", maximum}, {"budget", sim.settings().dt_s}}},
      {"real_time_factor", sim.real_time_factor()},
      {"plant",
       {{"integrator", std::string(plants::to_string(sim.settings().plant.integrator))},
        {"rtol", sim.settings().plant.rtol},
        {"atol", sim.settings().plant.atol},
        {"steps", sim.plant().total_counters().steps},
        {"rhs_evals", sim.plant().total_counters().rhs_evals},
        {"failed_steps", sim.plant().total_counters().failed_steps},
        {"rhs_evals_per_tick", done > 0
                                   ? static_cast<double>(sim.plant().total_counters().rhs_evals) /
                                         static_cast<double>(done)
                                   : 0.0}}},
  };
  if (sim.estimates_base()) {
    const Simulation::BaseEstimationError& e = sim.max_base_estimation_error();
    out["base_estimation"] = {{"max_position_error_m", e.position_m},
                              {"max_orientation_error_rad", e.orientation_rad},
                              {"max_velocity_error_mps", e.velocity_mps}};
  }
  return out;
}

}  // namespace odilab::studies
