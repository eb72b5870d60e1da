#include "odilab/controller/qp/solver.hpp"

#include "dense_kernels.hpp"
#include "workspace.hpp"

namespace odilab::controller::qp {

Solver::Solver(const Settings& settings) : workspace_(std::make_unique<Workspace>(settings)) {}

Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

void Solver::reserve(int n, int n_eq, int n_rows) {
  workspace_->resize(n, n_eq, n_rows);
}

const Result& Solver::solve(const Problem& problem) {
  return workspace_->solve(problem, nullptr);
}

const Result& Solver::solve(const Problem& problem, const ActiveSet& warm_start) {
  return workspace_->solve(problem, &warm_start);
}

const Result& Solver::result() const {
  return workspace_->result_;
}

const Settings& Solver::settings() const {
  return workspace_->settings_;
}

void Solver::set_settings(const Settings& settings) {
  workspace_->settings_ = settings;
}

const char* Solver::kernels() const {
  return kernels::select(workspace_->settings_.kernels == Settings::Kernels::Baseline).name;
}

}  // namespace odilab::controller::qp
