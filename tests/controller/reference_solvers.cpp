#include "reference_solvers.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <nlopt.hpp>

namespace odilab::controller::qp::testing {
namespace {

constexpr double kIpoptInf = 2e19;

double clip(double v) {
  return std::isinf(v) ? (v > 0 ? kIpoptInf : -kIpoptInf) : v;
}

// min 0.5 x'Hx + g'x s.t. [A_eq; C] x in [[b_eq; l], [b_eq; u]], lb <= x <= ub.
class QpNlp : public Ipopt::TNLP {
 public:
  explicit QpNlp(const Problem& p) : p_(p) {
    M_.resize(p.num_equalities() + p.num_rows(), p.num_variables());
    if (p.num_equalities() > 0) {
      M_.topRows(p.num_equalities()) = p.A_eq;
    }
    if (p.num_rows() > 0) {
      M_.bottomRows(p.num_rows()) = p.C;
    }
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = static_cast<Ipopt::Index>(M_.cols());
    m = static_cast<Ipopt::Index>(M_.rows());
    nnz_jac = n * m;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    for (Ipopt::Index i = 0; i < n; ++i) {
      x_l[i] = clip(p_.lb(i));
      x_u[i] = clip(p_.ub(i));
    }
    const int n_eq = p_.num_equalities();
    for (Ipopt::Index i = 0; i < m; ++i) {
      g_l[i] = clip(i < n_eq ? p_.b_eq(i) : p_.l(i - n_eq));
      g_u[i] = clip(i < n_eq ? p_.b_eq(i) : p_.u(i - n_eq));
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    for (Ipopt::Index i = 0; i < n; ++i) {
      x[i] = std::min(std::max(0.0, p_.lb(i)), p_.ub(i));
    }
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    f = 0.5 * v.dot(p_.H * v) + p_.g.dot(v);
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(grad, n) = p_.H * v + p_.g;
    return true;
  }

  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m,
              Ipopt::Number* g) override {
    Eigen::Map<Eigen::VectorXd>(g, m) = M_ * Eigen::Map<const Eigen::VectorXd>(x, n);
    return true;
  }

  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    Ipopt::Index k = 0;
    for (Ipopt::Index i = 0; i < m; ++i) {
      for (Ipopt::Index j = 0; j < n; ++j, ++k) {
        if (values == nullptr) {
          rows[k] = i;
          cols[k] = j;
        } else {
          values[k] = M_(i, j);
        }
      }
    }
    return true;
  }

  bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols,
              Ipopt::Number* values) override {
    Ipopt::Index k = 0;
    for (Ipopt::Index i = 0; i < n; ++i) {
      for (Ipopt::Index j = 0; j <= i; ++j, ++k) {
        if (values == nullptr) {
          rows[k] = i;
          cols[k] = j;
        } else {
          values[k] = obj_factor * p_.H(i, j);
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    result.converged = status == Ipopt::SUCCESS;
    result.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    result.objective = obj_value;
  }

  ReferenceResult result;

 private:
  const Problem& p_;
  Eigen::MatrixXd M_;
};

struct SlsqpData {
  const Problem* problem;
};

double slsqp_objective(unsigned n, const double* x, double* grad, void* data) {
  const Problem& p = *static_cast<SlsqpData*>(data)->problem;
  const Eigen::Map<const Eigen::VectorXd> v(x, n);
  const Eigen::VectorXd Hx = p.H * v;
  if (grad != nullptr) {
    Eigen::Map<Eigen::VectorXd>(grad, n) = Hx + p.g;
  }
  return 0.5 * v.dot(Hx) + p.g.dot(v);
}

// Rows of the inequality constraints c(x) <= 0: finite l - Cx and Cx - u.
struct Inequalities {
  Eigen::MatrixXd G;
  Eigen::VectorXd h;  // G x - h <= 0
};

void slsqp_inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad,
                        void* data) {
  const Inequalities& c = *static_cast<Inequalities*>(data);
  const Eigen::Map<const Eigen::VectorXd> v(x, n);
  Eigen::Map<Eigen::VectorXd>(result, m) = c.G * v - c.h;
  if (grad != nullptr) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) =
        c.G;
  }
}

}  // namespace

ReferenceResult solve_with_ipopt(const Problem& problem, double tolerance) {
  Ipopt::SmartPtr<QpNlp> nlp = new QpNlp(problem);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", tolerance);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetStringValue("honor_original_bounds", "yes");
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetStringValue("mehrotra_algorithm", "yes");
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    return {};
  }
  app->OptimizeTNLP(nlp);
  return nlp->result;
}

ReferenceResult solve_with_slsqp(const Problem& p, double tolerance) {
  const int n = p.num_variables();
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  SlsqpData data{&p};
  opt.set_min_objective(slsqp_objective, &data);
  std::vector<double> lb(p.lb.data(), p.lb.data() + n);
  std::vector<double> ub(p.ub.data(), p.ub.data() + n);
  opt.set_lower_bounds(lb);
  opt.set_upper_bounds(ub);
  Inequalities inequalities;
  int count = 0;
  for (int i = 0; i < p.num_rows(); ++i) {
    count += (std::isfinite(p.l(i)) ? 1 : 0) + (std::isfinite(p.u(i)) ? 1 : 0);
  }
  inequalities.G.resize(count, n);
  inequalities.h.resize(count);
  int k = 0;
  for (int i = 0; i < p.num_rows(); ++i) {
    if (std::isfinite(p.l(i))) {
      inequalities.G.row(k) = -p.C.row(i);
      inequalities.h(k++) = -p.l(i);
    }
    if (std::isfinite(p.u(i))) {
      inequalities.G.row(k) = p.C.row(i);
      inequalities.h(k++) = p.u(i);
    }
  }
  Inequalities equalities{p.A_eq, p.b_eq};
  if (count > 0) {
    opt.add_inequality_mconstraint(slsqp_inequalities, &inequalities,
                                   std::vector<double>(count, 1e-12));
  }
  if (p.num_equalities() > 0) {
    opt.add_equality_mconstraint(slsqp_inequalities, &equalities,
                                 std::vector<double>(p.num_equalities(), 1e-12));
  }
  opt.set_xtol_rel(tolerance);
  opt.set_ftol_rel(tolerance);
  opt.set_maxeval(20000);
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) {
    x[i] = std::min(std::max(0.0, p.lb(i)), p.ub(i));
  }
  ReferenceResult result;
  try {
    double f = 0.0;
    const nlopt::result status = opt.optimize(x, f);
    result.converged = status > 0;
    result.objective = f;
  } catch (const std::exception&) {
    result.converged = false;
  }
  result.x = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  return result;
}

}  // namespace odilab::controller::qp::testing
