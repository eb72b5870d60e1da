# odilab::controller: the 200 Hz task-space QP controller (tasks, constraints and their
# formulations, contacts) and its dense QP solver.
odilab_add_module(controller
  SOURCES
    src/base_estimator.cpp
    src/constraint.cpp
    src/constraint_rows.cpp
    src/constraints/cartesian_box_constraint.cpp
    src/constraints/collision_constraint.cpp
    src/constraints/com_polygon_constraint.cpp
    src/constraints/field_of_view_constraint.cpp
    src/constraints/joint_position_constraint.cpp
    src/constraints/joint_velocity_constraint.cpp
    src/constraints/relative_velocity_constraint.cpp
    src/contact_set.cpp
    src/fallback.cpp
    src/friction_cone.cpp
    src/geometry/closed_form_distance.cpp
    src/geometry/convex_hull_file.cpp
    src/geometry/shape_distance.cpp
    src/qp/active_factorization.cpp
    src/qp/dense_kernels.cpp
    src/qp/dense_kernels_avx2.cpp
    src/qp/dense_kernels_baseline.cpp
    src/qp/farkas.cpp
    src/qp/kkt.cpp
    src/qp/problem.cpp
    src/qp/result.cpp
    src/qp/solver.cpp
    src/qp/text_format.cpp
    src/qp/workspace.cpp
    src/task.cpp
    src/task_cost.cpp
    src/task_space_controller.cpp
    src/tasks/com_task.cpp
    src/tasks/frame_orientation_task.cpp
    src/tasks/frame_position_task.cpp
    src/tasks/posture_task.cpp
  PUBLIC_DEPS odilab::analysis odilab::core Eigen3::Eigen
  PRIVATE_DEPS fcl fmt::fmt)
