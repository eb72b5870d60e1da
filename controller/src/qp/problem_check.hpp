#pragma once

// Allocation-free validation of a qp::Problem, shared by validate() and Solver::solve().

#include <array>

#include "odilab/controller/qp/problem.hpp"

namespace odilab::controller::qp {

using Message = std::array<char, 256>;

// Returns true when `problem` is valid; otherwise writes a one-line reason into `message`.
bool check_problem(const Problem& problem, Message& message);

}  // namespace odilab::controller::qp
