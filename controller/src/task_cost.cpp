#include "task_cost.hpp"

namespace odilab::controller::detail {

void desired_acceleration(const Task& task, const TaskEvaluation& evaluation,
                          Eigen::Ref<Eigen::VectorXd> out) {
  out = task.stiffness() * evaluation.error - task.damping() * evaluation.velocity;  // eq. 12
}

void add_task_cost(const Task& task, const TaskEvaluation& evaluation,
                   Eigen::Ref<Eigen::VectorXd> residual, qp::Problem& problem) {
  if (task.weight() == 0.0) {
    return;
  }
  const Eigen::MatrixXd& J = evaluation.jacobian;
  const Eigen::Index nv = J.cols();
  desired_acceleration(task, evaluation, residual);
  residual = evaluation.drift - residual;  // Jdot v - xdd*
  const double w2 = 2.0 * task.weight();
  // eq. 14, lower triangle only (mirrored by complete_symmetric_cost once all tasks are in)
  problem.H.topLeftCorner(nv, nv).selfadjointView<Eigen::Lower>().rankUpdate(J.transpose(), w2);
  problem.g.head(nv).noalias() += w2 * J.transpose() * residual;
}

void complete_symmetric_cost(qp::Problem& problem) {
  problem.H.triangularView<Eigen::StrictlyUpper>() = problem.H.transpose();
}

}  // namespace odilab::controller::detail
