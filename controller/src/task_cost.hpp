#pragma once

// The task part of the cost of eq. 14 as a QP cost 0.5 x'Hx + g'x.

#include "odilab/controller/qp/problem.hpp"
#include "odilab/controller/task.hpp"

#include <Eigen/Core>

namespace odilab::controller::detail {

/// Adds w |J vdot + Jdot v - xdd*|^2 with xdd* = Kp e - Kd J v (eq. 12) to the cost, as
/// H[vdot, vdot] += 2 w J'J (lower triangle only) and g[vdot] += 2 w J'(Jdot v - xdd*) (the
/// constant term is dropped). `residual` is scratch space of the task's dimension.
void add_task_cost(const Task& task, const TaskEvaluation& evaluation,
                   Eigen::Ref<Eigen::VectorXd> residual, qp::Problem& problem);

/// The desired task acceleration of eq. 12, xdd* = Kp e - Kd xd, into `out`.
void desired_acceleration(const Task& task, const TaskEvaluation& evaluation,
                          Eigen::Ref<Eigen::VectorXd> out);

/// Copies the lower triangle of H onto its upper triangle (H exactly symmetric).
void complete_symmetric_cost(qp::Problem& problem);

}  // namespace odilab::controller::detail
