#pragma once

// What a tick does when its QP is not solved: the joint torques of the fallback acceleration,
// and the dump of the failed QP.

#include "odilab/controller/qp/problem.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <span>
#include <string>

namespace odilab::controller::detail {

/// Joint torques realising `vdot` by the equation of motion (eq. 1), clipped to
/// [tau_min, tau_max] (eq. 3). With r = M vdot + N: a fixed base gives tau = r; a floating base
/// takes the contact wrenches f (6 per contact frame, the rows of `contact_jacobians`,
/// 6 n_c x nv) as the minimum-norm solution of the 6 base rows r_base = J_c,base' f, then
/// tau_j = r_j - (J_c' f)_j on the joint rows (without contacts tau_j = r_j, and the base rows
/// stay unbalanced). `work` is scratch space of nv entries.
void fallback_torque(const Eigen::MatrixXd& M, const Eigen::VectorXd& N,
                     const Eigen::VectorXd& vdot, bool floating_base,
                     std::span<const int> joint_v_index, const Eigen::MatrixXd& contact_jacobians,
                     const Eigen::VectorXd& tau_min, const Eigen::VectorXd& tau_max,
                     Eigen::VectorXd& work, Eigen::VectorXd& tau);

/// Writes `problem` in the `odilab qp` text format to FOLDER/qp_tick_NNNNNN.txt (tick number
/// with 6 digits at least) through core::AtomicFile, creating the folder when needed; returns
/// the path. Throws core::InvalidInput("dump_folder") when the file cannot be written.
std::string write_dump(const std::filesystem::path& folder, long tick, const qp::Problem& problem);

}  // namespace odilab::controller::detail
