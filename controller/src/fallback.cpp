#include "fallback.hpp"

#include "odilab/controller/qp/text_format.hpp"
#include "odilab/core/atomic_file.hpp"

#include <fmt/format.h>
#include <Eigen/Cholesky>

namespace odilab::controller::detail {

void fallback_torque(const Eigen::MatrixXd& M, const Eigen::VectorXd& N,
                     const Eigen::VectorXd& vdot, bool floating_base,
                     std::span<const int> joint_v_index, const Eigen::MatrixXd& contact_jacobians,
                     const Eigen::VectorXd& tau_min, const Eigen::VectorXd& tau_max,
                     Eigen::VectorXd& work, Eigen::VectorXd& tau) {
  work.noalias() = M * vdot;
  work += N;  // eq. 1 with the unknown efforts on the right: S' tau + J_c' f = M vdot + N
  if (floating_base && contact_jacobians.rows() > 0) {
    // Base rows: J_c,base' f = r_base, f of minimum norm: f = A' (A A')^-1 r_base with
    // A = J_c,base' (6 x 6 n_c, full row rank for a free-flyer base).
    const auto A = contact_jacobians.leftCols<6>().transpose();
    const Eigen::Matrix<double, 6, 6> AAt = A * A.transpose();
    const Eigen::Matrix<double, 6, 1> y = AAt.ldlt().solve(work.head<6>());
    const Eigen::VectorXd f = A.transpose() * y;  // (a fallback tick may allocate)
    for (std::size_t j = 0; j < joint_v_index.size(); ++j) {
      const Eigen::Index v = joint_v_index[j];
      tau(static_cast<Eigen::Index>(j)) = work(v) - contact_jacobians.col(v).dot(f);
    }
  } else {
    for (std::size_t j = 0; j < joint_v_index.size(); ++j) {
      tau(static_cast<Eigen::Index>(j)) = work(joint_v_index[j]);
    }
  }
  tau = tau.cwiseMax(tau_min).cwiseMin(tau_max);  // eq. 3
}

std::string write_dump(const std::filesystem::path& folder, long tick, const qp::Problem& problem) {
  core::ensure_directory(folder, "dump_folder");
  const std::string name = fmt::format("qp_tick_{:06d}", tick);
  const std::filesystem::path path = folder / (name + ".txt");
  core::AtomicFile file(path, "dump_folder");
  qp::write_text_problem(file.stream(), problem, name);
  file.commit();
  return path.string();
}

}  // namespace odilab::controller::detail
