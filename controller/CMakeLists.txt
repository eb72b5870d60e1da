# odilab::controller: the whole-body controller's QP solver (and, later, its tasks and
# constraints).
odilab_add_module(controller
  SOURCES
    src/geometry/closed_form_distance.cpp
    src/geometry/convex_hull_file.cpp
    src/geometry/shape_distance.cpp
    src/qp/active_factorization.cpp
    src/qp/kkt.cpp
    src/qp/problem.cpp
    src/qp/result.cpp
    src/qp/solver.cpp
    src/qp/text_format.cpp
    src/qp/workspace.cpp
  PUBLIC_DEPS odilab::core Eigen3::Eigen
  PRIVATE_DEPS fcl fmt::fmt)
