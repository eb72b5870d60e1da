// Fuzz target: the plain-text QP format (controller/qp/text_format.hpp). A problem that
// reads must write (write_text_problem) and read back to the same problem.

#include <sstream>
#include <string>

#include "fuzz_support.hpp"
#include "odilab/controller/qp/text_format.hpp"
#include "odilab/core/error.hpp"

namespace {

bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace qp = odilab::controller::qp;
  using odilab::fuzz::require;
  std::istringstream in{std::string(odilab::fuzz::as_text(data, size))};
  qp::TextProblem first;
  try {
    first = qp::read_text_problem(in, "fuzz.txt");
  } catch (const odilab::core::InvalidInput&) {
    return 0;
  }
  std::ostringstream out;
  qp::write_text_problem(out, first.problem, "QP", first.cost_offset, first.reference_cost);
  std::istringstream back(out.str());
  qp::TextProblem second;
  try {
    second = qp::read_text_problem(back, "written.txt");
  } catch (const odilab::core::InvalidInput&) {
    require(false, "write_text_problem output does not read back");
  }
  const qp::Problem& a = first.problem;
  const qp::Problem& b = second.problem;
  require(same(a.H, b.H) && same(a.g, b.g), "H or g differ after writing and reading");
  require(same(a.A_eq, b.A_eq) && same(a.b_eq, b.b_eq), "equalities differ");
  require(same(a.C, b.C) && same(a.l, b.l) && same(a.u, b.u), "inequalities differ");
  require(same(a.lb, b.lb) && same(a.ub, b.ub), "bounds differ");
  require(first.cost_offset == second.cost_offset, "cost offset differs");
  require(first.reference_cost == second.reference_cost, "reference cost differs");
  return 0;
}
