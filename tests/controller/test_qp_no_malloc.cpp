// solve() after reserve() does not allocate. This program compiles the solver's sources
// itself with EIGEN_RUNTIME_NO_MALLOC (and assertions on), so Eigen's guard covers the
// library code; a malloc interposer also counts every heap allocation (std containers
// included) made while the guard is on.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <vector>

#include "constructed_qp.hpp"
#include "odilab/controller/qp/solver.hpp"

// glibc's own allocator entry points, which the interposer forwards to: reserved names by
// definition, declared here because glibc has no header for them.
// NOLINTBEGIN(bugprone-reserved-identifier)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}
// NOLINTEND(bugprone-reserved-identifier)

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void count() {
  if (counting.load(std::memory_order_relaxed)) {
    allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* pointer, std::size_t size) {
  count();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) {
  count();
  *pointer = __libc_memalign(alignment, size);
  return *pointer != nullptr ? 0 : 12;
}
}

namespace odilab::controller::qp {
namespace {

class NoAllocation {
 public:
  NoAllocation() {
    allocations = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    counting = true;
  }
  ~NoAllocation() {
    counting = false;
    Eigen::internal::set_is_malloc_allowed(true);
  }
  NoAllocation(const NoAllocation&) = delete;
  NoAllocation& operator=(const NoAllocation&) = delete;
};

TEST(QpNoAllocation, EigenGuardIsActiveInThisBuild) {
  Eigen::internal::set_is_malloc_allowed(false);
  EXPECT_DEATH({ Eigen::VectorXd v(100); }, "");
  Eigen::internal::set_is_malloc_allowed(true);
}

TEST(QpNoAllocation, InterposerCountsStdAllocations) {
  {
    const NoAllocation guard;
    auto vector = std::make_unique<std::vector<int>>(1000, 1);
    EXPECT_EQ(vector->size(), 1000U);
    counting = false;
  }
  EXPECT_GE(allocations.load(), 2);
}

TEST(QpNoAllocation, ColdWarmSemidefiniteAndChangedHessianSolves) {
  testing::ConstructionOptions o;
  o.n = 40;
  o.n_eq = 8;
  o.n_rows = 60;
  o.active_fraction = 0.6;
  Problem p = testing::construct_qp(o, 5).problem;
  const Problem p_changed = testing::construct_qp(o, 6).problem;
  Problem lp = p;
  lp.H.setZero();  // semidefinite: regularisation and proximal iterations
  lp.lb.setConstant(-10.0);
  lp.ub.setConstant(10.0);
  Problem infeasible = p;
  infeasible.lb(0) = 1.0;
  infeasible.ub(0) = 1.0;
  infeasible.C.row(0).setZero();
  infeasible.C(0, 0) = 1.0;
  infeasible.l(0) = 2.0;
  infeasible.u(0) = 3.0;

  Solver solver;
  solver.reserve(o.n, o.n_eq, o.n_rows);
  Status statuses[6];
  {
    const NoAllocation guard;
    statuses[0] = solver.solve(p).status;
    statuses[1] = solver.solve(p, solver.result().active).status;
    statuses[2] = solver.solve(p_changed, solver.result().active).status;
    statuses[3] = solver.solve(lp).status;
    statuses[4] = solver.solve(infeasible).status;
    p.g(0) = std::numeric_limits<double>::quiet_NaN();
    statuses[5] = solver.solve(p).status;
  }
  EXPECT_EQ(allocations.load(), 0);
  EXPECT_EQ(statuses[0], Status::Optimal);
  EXPECT_EQ(statuses[1], Status::Optimal);
  EXPECT_EQ(statuses[2], Status::Optimal);
  EXPECT_EQ(statuses[3], Status::Optimal);
  EXPECT_EQ(statuses[4], Status::Infeasible);
  EXPECT_EQ(statuses[5], Status::InvalidInput);
}

}  // namespace
}  // namespace odilab::controller::qp
