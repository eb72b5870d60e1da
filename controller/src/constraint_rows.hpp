#pragma once

// The scalar rows of all constraints of a TaskSpaceController: their evaluation buffers, one
// formulation per row, the row records, and which rows are in this tick's QP (eq. 10). Rows
// keep a global id (constraint offset + row) so that the previous tick's active set can be
// mapped onto this tick's QP rows.

#include "odilab/analysis/formulation.hpp"
#include "odilab/controller/constraint.hpp"
#include "odilab/controller/qp/problem.hpp"
#include "odilab/controller/task_space_controller.hpp"

#include <memory>
#include <span>
#include <vector>

namespace odilab::controller::detail {

class ConstraintRows {
 public:
  /// Adds a constraint whose rows use `formulation`; throws core::InvalidInput("formulation")
  /// when its kind does not fit the constraint's RowKind, or naming a formulation parameter.
  Constraint& add(std::unique_ptr<Constraint> constraint,
                  const analysis::FormulationParameters& formulation);
  /// Takes constraint c out of the QP (its rows inactive, their formulations reset) or puts it
  /// back (its rows activate afresh).
  void set_enabled(int c, bool enabled);
  bool enabled(int c) const;
  /// Sizes the row buffers for a model with nv velocities (after every add()).
  void resize(int nv);
  /// Forgets every row's activation and the previous QP's rows.
  void reset();

  /// Evaluates every constraint at the model's current state and time t.
  void evaluate(const core::RobotModel& model, double t_s);
  /// Runs each row's formulation on this tick's evaluation, fills the records and the list of
  /// active rows; returns their number.
  int update_formulations(double t_s);
  /// Writes the active rows into problem.C (columns [0, nv): J_s; the rest 0), l and u
  /// (already sized to the number of active rows).
  void fill(qp::Problem& problem) const;
  /// Row sides of the warm start: the side row r had in the previous QP (`previous`, which
  /// was solved with the previous tick's active rows), Inactive for rows new in the QP.
  void map_warm_start(const qp::ActiveSet& previous, std::vector<qp::Side>& rows) const;
  /// Remembers this tick's active rows as the previous QP's.
  void commit();

  /// The constraint (index, insertion order) of row k of this tick's QP.
  int constraint_of_qp_row(int k) const;
  int total_rows() const noexcept { return static_cast<int>(records_.size()); }
  int active_rows() const noexcept { return static_cast<int>(active_.size()); }
  const std::vector<std::unique_ptr<Constraint>>& constraints() const noexcept {
    return constraints_;
  }
  std::span<const RowRecord> records(int c) const;

 private:
  std::vector<std::unique_ptr<Constraint>> constraints_;
  std::vector<int> offset_;  ///< first global row of each constraint
  std::vector<RowEvaluation> evaluations_;
  std::vector<analysis::Formulation> formulations_;
  std::vector<char> enabled_;  ///< per constraint
  std::vector<RowRecord> records_;
  std::vector<double> lower_;        ///< QP lower side of each active row (eq. 10)
  std::vector<int> active_;          ///< global ids of this tick's QP rows, in QP order
  std::vector<int> previous_;        ///< global ids of the previous QP's rows
  std::vector<int> previous_index_;  ///< per global row: its index in the previous QP, or -1
};

}  // namespace odilab::controller::detail
