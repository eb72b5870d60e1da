#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "odilab/controller/qp/problem.hpp"
#include "problem_check.hpp"

namespace odilab::controller::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSymmetryTolerance = 1e-9;

bool check_size(const char* name, Eigen::Index got, Eigen::Index expected, const char* what,
                Message& message) {
  if (got == expected) {
    return true;
  }
  std::snprintf(message.data(), message.size(), "%s has %ld %s, expected %ld", name,
                static_cast<long>(got), what, static_cast<long>(expected));
  return false;
}

// Finds the first NaN (and, when finite_only, infinite) entry of m.
bool check_entries(const char* name, const Eigen::MatrixXd& m, bool finite_only, Message& message) {
  // x * 0 is 0 for a finite x and NaN for an infinite or NaN one, so one vectorised sum
  // screens the whole matrix.
  if (finite_only ? (m.array() * 0.0).sum() == 0.0 : !m.hasNaN()) {
    return true;
  }
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double v = m(i, j);
      if (std::isnan(v) || (finite_only && !std::isfinite(v))) {
        std::snprintf(message.data(), message.size(), "%s(%ld,%ld) = %g is not %s", name,
                      static_cast<long>(i), static_cast<long>(j), v,
                      finite_only ? "finite" : "a number");
        return false;
      }
    }
  }
  return true;
}

bool check_vector(const char* name, const Eigen::VectorXd& v, bool finite_only, Message& message) {
  if (finite_only ? v.allFinite() : !v.hasNaN()) {
    return true;
  }
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (std::isnan(v(i)) || (finite_only && !std::isfinite(v(i)))) {
      std::snprintf(message.data(), message.size(), "%s(%ld) = %g is not %s", name,
                    static_cast<long>(i), v(i), finite_only ? "finite" : "a number");
      return false;
    }
  }
  return true;
}

bool check_symmetric(const Eigen::MatrixXd& H, Message& message) {
  const auto exactly_symmetric = [&H] {
    for (Eigen::Index j = 0; j < H.cols(); ++j) {
      for (Eigen::Index i = j + 1; i < H.rows(); ++i) {
        if (H(i, j) != H(j, i)) {
          return false;
        }
      }
    }
    return true;
  };
  if (exactly_symmetric()) {
    return true;
  }
  const double scale = std::max(1.0, H.cwiseAbs().maxCoeff());
  for (Eigen::Index j = 0; j < H.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < H.rows(); ++i) {
      if (std::abs(H(i, j) - H(j, i)) > kSymmetryTolerance * scale) {
        std::snprintf(message.data(), message.size(),
                      "H is not symmetric: H(%ld,%ld) = %g but H(%ld,%ld) = %g",
                      static_cast<long>(i), static_cast<long>(j), H(i, j), static_cast<long>(j),
                      static_cast<long>(i), H(j, i));
        return false;
      }
    }
  }
  return true;
}

}  // namespace

Problem Problem::zeros(int n, int n_eq, int n_rows) {
  Problem p;
  p.H.setZero(n, n);
  p.g.setZero(n);
  p.A_eq.setZero(n_eq, n);
  p.b_eq.setZero(n_eq);
  p.C.setZero(n_rows, n);
  p.l.setConstant(n_rows, -kInf);
  p.u.setConstant(n_rows, kInf);
  p.lb.setConstant(n, -kInf);
  p.ub.setConstant(n, kInf);
  return p;
}

int ActiveSet::size() const {
  const auto is_active = [](Side s) { return s != Side::Inactive; };
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), is_active) +
                          std::count_if(bounds.begin(), bounds.end(), is_active));
}

bool check_problem(const Problem& p, Message& message) {
  const Eigen::Index n = p.g.size();
  const Eigen::Index n_eq = p.b_eq.size();
  const Eigen::Index n_rows = p.l.size();
  const bool sizes_ok = check_size("H", p.H.rows(), n, "rows", message) &&
                        check_size("H", p.H.cols(), n, "columns", message) &&
                        check_size("A_eq", p.A_eq.rows(), n_eq, "rows (size of b_eq)", message) &&
                        (n_eq == 0 || check_size("A_eq", p.A_eq.cols(), n, "columns", message)) &&
                        check_size("C", p.C.rows(), n_rows, "rows (size of l)", message) &&
                        check_size("u", p.u.size(), n_rows, "entries", message) &&
                        (n_rows == 0 || check_size("C", p.C.cols(), n, "columns", message)) &&
                        check_size("lb", p.lb.size(), n, "entries", message) &&
                        check_size("ub", p.ub.size(), n, "entries", message);
  return sizes_ok && check_entries("H", p.H, true, message) &&
         check_vector("g", p.g, true, message) && check_entries("A_eq", p.A_eq, true, message) &&
         check_vector("b_eq", p.b_eq, true, message) && check_entries("C", p.C, true, message) &&
         check_vector("l", p.l, false, message) && check_vector("u", p.u, false, message) &&
         check_vector("lb", p.lb, false, message) && check_vector("ub", p.ub, false, message) &&
         check_symmetric(p.H, message);
}

std::string validate(const Problem& problem) {
  Message message{};
  if (check_problem(problem, message)) {
    return {};
  }
  return std::string(message.data());
}

}  // namespace odilab::controller::qp
