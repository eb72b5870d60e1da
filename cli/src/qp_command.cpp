/// `odilab qp FILE [--format text|json]`: solves a QP in the Maros-Meszaros text format and
/// prints status, objective, iterations, x and the multipliers (docs/qp.md).

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.hpp"
#include "odilab/controller/qp/solver.hpp"
#include "odilab/controller/qp/text_format.hpp"
#include "options.hpp"

namespace odilab::cli {
namespace {

namespace qp = controller::qp;

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

std::string side_name(qp::Side side) {
  switch (side) {
    case qp::Side::Lower:
      return "lower";
    case qp::Side::Upper:
      return "upper";
    case qp::Side::Inactive:
      break;
  }
  return "inactive";
}

std::vector<std::string> side_names(const std::vector<qp::Side>& sides) {
  std::vector<std::string> names;
  names.reserve(sides.size());
  for (const qp::Side s : sides) {
    names.push_back(side_name(s));
  }
  return names;
}

// "0:lower 3:upper", or "none".
std::string active_list(const std::vector<qp::Side>& sides) {
  std::string text;
  for (std::size_t i = 0; i < sides.size(); ++i) {
    if (sides[i] != qp::Side::Inactive) {
      text += fmt::format("{}{}:{}", text.empty() ? "" : " ", i, side_name(sides[i]));
    }
  }
  return text.empty() ? "none" : text;
}

void print_json(const qp::TextProblem& file, const qp::Result& r, const char* kernels) {
  nlohmann::json out;
  out["problem"] = file.name;
  out["n"] = file.problem.num_variables();
  out["equalities"] = file.problem.num_equalities();
  out["rows"] = file.problem.num_rows();
  out["status"] = std::string(qp::to_string(r.status));
  out["message"] = std::string(r.message());
  out["objective"] = r.objective + file.cost_offset;
  if (file.reference_cost) {
    out["reference_objective"] = *file.reference_cost;
  }
  out["iterations"] = r.iterations;
  out["proximal_iterations"] = r.proximal_iterations;
  out["regularization"] = r.regularization;
  out["kernels"] = kernels;
  out["x"] = to_vector(r.x);
  out["y_eq"] = to_vector(r.y_eq);
  out["z_row"] = to_vector(r.z_row);
  out["row_side"] = side_names(r.active.rows);
  out["z_bound"] = to_vector(r.z_bound);
  out["bound_side"] = side_names(r.active.bounds);
  out["kkt"] = {{"stationarity", r.kkt.stationarity},
                {"primal", r.kkt.primal},
                {"dual_sign", r.kkt.dual_sign},
                {"complementarity", r.kkt.complementarity}};
  std::cout << out.dump(2) << '\n';
}

void print_text(const qp::TextProblem& file, const qp::Result& r, const char* kernels) {
  const qp::Problem& p = file.problem;
  fmt::print("problem      {} (n = {}, equalities = {}, rows = {})\n", file.name, p.num_variables(),
             p.num_equalities(), p.num_rows());
  fmt::print("status       {}{}\n", qp::to_string(r.status),
             r.message().empty() ? "" : fmt::format(" ({})", r.message()));
  fmt::print("objective    {:.12g}", r.objective + file.cost_offset);
  if (file.reference_cost) {
    fmt::print("   (reference {:.12g})", *file.reference_cost);
  }
  fmt::print("\niterations   {} (proximal {}, regularization {:g})\n", r.iterations,
             r.proximal_iterations, r.regularization);
  fmt::print("kernels      {}\n", kernels);
  fmt::print(
      "kkt          stationarity {:.2e}, primal {:.2e}, dual sign {:.2e}, "
      "complementarity {:.2e}\n",
      r.kkt.stationarity, r.kkt.primal, r.kkt.dual_sign, r.kkt.complementarity);
  fmt::print("x            {:.12g}\n", fmt::join(to_vector(r.x), " "));
  fmt::print("y_eq         {:.12g}\n", fmt::join(to_vector(r.y_eq), " "));
  fmt::print("z_row        {:.12g}\n", fmt::join(to_vector(r.z_row), " "));
  fmt::print("z_bound      {:.12g}\n", fmt::join(to_vector(r.z_bound), " "));
  fmt::print("active rows  {}\n", active_list(r.active.rows));
  fmt::print("active bounds {}\n", active_list(r.active.bounds));
}

}  // namespace

int run_qp(const Args& args) {
  po::options_description options("qp options");
  options.add_options()("file", po::value<std::string>()->required(),
                        "QP in the Maros-Meszaros text format")(
      "format", po::value<std::string>(), "output format: text (default) or json");
  po::positional_options_description positional;
  positional.add("file", 1);
  po::variables_map vm;
  if (!parse_args(args, options, vm,
                  "usage: odilab qp FILE [--format text|json]\n"
                  "Solves min 0.5 x'Px + q'x + r s.t. l <= Cx <= u, lb <= x <= ub read from\n"
                  "FILE; exit code 0 when the status is Optimal, 1 otherwise.",
                  &positional)) {
    return 0;
  }
  const Format output = format(vm);
  const qp::TextProblem file = qp::read_text_problem_file(vm["file"].as<std::string>());
  qp::Solver solver;
  const qp::Result& result = solver.solve(file.problem);
  if (output == Format::Json) {
    print_json(file, result, solver.kernels());
  } else {
    print_text(file, result, solver.kernels());
  }
  return result.status == qp::Status::Optimal ? 0 : 1;
}

}  // namespace odilab::cli
