# odilab::controller: the whole-body controller's QP solver (and, later, its tasks and
# constraints).
odilab_add_module(controller
  SOURCES
    src/qp/active_factorization.cpp
    src/qp/kkt.cpp
    src/qp/problem.cpp
    src/qp/result.cpp
    src/qp/solver.cpp
    src/qp/text_format.cpp
    src/qp/workspace.cpp
  PUBLIC_DEPS odilab::core Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
