#include "constraint_rows.hpp"

#include <algorithm>

#include "odilab/core/error.hpp"

#include <limits>
#include <string>

namespace odilab::controller::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Throws unless the formulation's kind fits the constraint's row kind.
void require_fitting(const Constraint& constraint, analysis::FormulationKind kind) {
  const bool velocity = constraint.kind() == RowKind::kVelocity;
  if (velocity != analysis::info(kind).velocity_rows) {
    std::string names;
    for (const analysis::FormulationInfo& i : analysis::formulation_table()) {
      if (i.velocity_rows == velocity) {
        names += (names.empty() ? "" : ", ") + std::string(i.name);
      }
    }
    throw core::InvalidInput(
        "formulation",
        std::string(analysis::to_string(kind)) + " for constraint " + constraint.name(),
        (velocity ? "for velocity rows: " : "for position rows: ") + names);
  }
}

}  // namespace

Constraint& ConstraintRows::add(std::unique_ptr<Constraint> constraint,
                                const analysis::FormulationParameters& formulation) {
  if (constraint == nullptr) {
    throw core::InvalidInput("constraint", "null", "a constraint");
  }
  require_fitting(*constraint, analysis::kind_of(formulation));
  const analysis::Formulation prototype(formulation);  // validates the parameters once
  offset_.push_back(total_rows());
  formulations_.insert(formulations_.end(), static_cast<std::size_t>(constraint->size()),
                       prototype);
  records_.resize(formulations_.size());
  enabled_.push_back(1);
  constraints_.push_back(std::move(constraint));
  return *constraints_.back();
}

void ConstraintRows::set_enabled(int c, bool enabled) {
  (void)records(c);  // checks the index
  const auto i = static_cast<std::size_t>(c);
  if ((enabled_[i] != 0) == enabled) {
    return;
  }
  enabled_[i] = enabled ? 1 : 0;
  const auto first = static_cast<std::size_t>(offset_[i]);
  const auto end = first + static_cast<std::size_t>(constraints_[i]->size());
  for (std::size_t r = first; r < end; ++r) {
    formulations_[r].reset();
    records_[r] = RowRecord{};
  }
}

bool ConstraintRows::enabled(int c) const {
  (void)records(c);
  return enabled_[static_cast<std::size_t>(c)] != 0;
}

void ConstraintRows::resize(int nv) {
  const auto n = records_.size();
  evaluations_.resize(n);
  for (RowEvaluation& row : evaluations_) {
    row.jacobian.setZero(nv);
  }
  lower_.assign(n, -kInf);
  active_.reserve(n);
  previous_.reserve(n);
  previous_index_.assign(n, -1);
  active_.clear();
  previous_.clear();
}

void ConstraintRows::reset() {
  for (analysis::Formulation& formulation : formulations_) {
    formulation.reset();
  }
  for (RowRecord& record : records_) {
    record = RowRecord{};
  }
  for (const int r : previous_) {
    previous_index_[static_cast<std::size_t>(r)] = -1;
  }
  previous_.clear();
  active_.clear();
}

void ConstraintRows::evaluate(const core::RobotModel& model, double t_s) {
  for (std::size_t c = 0; c < constraints_.size(); ++c) {
    if (enabled_[c] == 0) {
      continue;
    }
    const auto first = static_cast<std::size_t>(offset_[c]);
    const auto size = static_cast<std::size_t>(constraints_[c]->size());
    constraints_[c]->evaluate(model, t_s,
                              std::span<RowEvaluation>(evaluations_.data() + first, size));
  }
}

int ConstraintRows::update_formulations(double t_s) {
  active_.clear();
  for (std::size_t c = 0; c < constraints_.size(); ++c) {
    const bool velocity = constraints_[c]->kind() == RowKind::kVelocity;
    const auto first = static_cast<std::size_t>(offset_[c]);
    const auto end = first + static_cast<std::size_t>(constraints_[c]->size());
    if (enabled_[c] == 0) {
      for (std::size_t r = first; r < end; ++r) {
        lower_[r] = -kInf;
      }
      continue;
    }
    for (std::size_t r = first; r < end; ++r) {
      const RowEvaluation& row = evaluations_[r];
      analysis::ConstraintState state;
      state.t = t_s;
      state.hd = row.rate;
      // Position rows: margin h = s - bound, its rate sdot - bound'; the row is on sddot, so
      // the bound's acceleration is added to hdd_min. Velocity rows (eq. 23): the margin is
      // sdot - bound, given to the velocity ODI as hd with bound_rate = bound; the row on sddot
      // adds the bound's rate.
      state.h = velocity ? 0.0 : row.value - row.bound.value;
      state.bound_rate = velocity ? row.bound.value : row.bound.rate;
      const analysis::RowBound bound = formulations_[r].update(state);
      RowRecord& record = records_[r];
      record.h = state.h;
      record.hd = state.margin_rate();
      record.bound = row.bound.value;
      record.active = bound.active;
      record.activated = bound.activated;
      record.kp = bound.kp;
      record.kv = bound.kv;
      record.hdd_min = bound.hdd_min;
      if (bound.active) {
        // eq. 10: J_s vdot >= hdd_min + bound'' - Jdot_s v (position), + bound' (velocity).
        const double bound_term = velocity ? row.bound.rate : row.bound.acceleration;
        lower_[r] = bound.hdd_min + bound_term - row.drift;
        active_.push_back(static_cast<int>(r));
      } else {
        lower_[r] = -kInf;
      }
    }
  }
  return active_rows();
}

void ConstraintRows::fill(qp::Problem& problem) const {
  problem.C.setZero();
  for (std::size_t k = 0; k < active_.size(); ++k) {
    const auto r = static_cast<std::size_t>(active_[k]);
    const auto i = static_cast<Eigen::Index>(k);
    const Eigen::RowVectorXd& jacobian = evaluations_[r].jacobian;
    problem.C.row(i).head(jacobian.size()) = jacobian;
    problem.l(i) = lower_[r];
    problem.u(i) = kInf;
  }
}

void ConstraintRows::map_warm_start(const qp::ActiveSet& previous,
                                    std::vector<qp::Side>& rows) const {
  rows.resize(active_.size());
  for (std::size_t k = 0; k < active_.size(); ++k) {
    const int p = previous_index_[static_cast<std::size_t>(active_[k])];
    const bool known = p >= 0 && static_cast<std::size_t>(p) < previous.rows.size();
    rows[k] = known ? previous.rows[static_cast<std::size_t>(p)] : qp::Side::Inactive;
  }
}

void ConstraintRows::commit() {
  for (const int r : previous_) {
    previous_index_[static_cast<std::size_t>(r)] = -1;
  }
  previous_.assign(active_.begin(), active_.end());
  for (std::size_t k = 0; k < previous_.size(); ++k) {
    previous_index_[static_cast<std::size_t>(previous_[k])] = static_cast<int>(k);
  }
}

int ConstraintRows::constraint_of_qp_row(int k) const {
  const int row = active_[static_cast<std::size_t>(k)];
  // offset_ is nondecreasing: the last constraint whose first row is at or before `row`.
  const auto after = std::upper_bound(offset_.begin(), offset_.end(), row);
  return static_cast<int>(after - offset_.begin()) - 1;
}

std::span<const RowRecord> ConstraintRows::records(int c) const {
  if (c < 0 || c >= static_cast<int>(constraints_.size())) {
    throw core::InvalidInput("constraint", std::to_string(c),
                             "an index below " + std::to_string(constraints_.size()));
  }
  return {records_.data() + offset_[static_cast<std::size_t>(c)],
          static_cast<std::size_t>(constraints_[static_cast<std::size_t>(c)]->size())};
}

}  // namespace odilab::controller::detail
