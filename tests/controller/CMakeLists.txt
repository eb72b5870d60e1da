# Tests of the controller module. The Ipopt/NLopt cross-checks live here only: the
# library itself links neither.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
odilab_add_gtest(test_qp
  SOURCES
    constructed_qp.cpp
    reference_solvers.cpp
    test_qp_constructed.cpp
    test_qp_cross_check.cpp
    test_qp_farkas.cpp
    test_qp_infeasible.cpp
    test_qp_maros_meszaros.cpp
    test_qp_cli.cpp
    test_qp_text_format.cpp
    test_qp_warm_start.cpp
  LIBS odilab::controller PkgConfig::IPOPT NLopt::nlopt)

# The solver's dense kernels (an internal header of src/qp) against Eigen's products.
odilab_add_gtest(test_qp_kernels
  SOURCES test_qp_kernels.cpp
  LIBS odilab::controller)
target_include_directories(test_qp_kernels PRIVATE ${PROJECT_SOURCE_DIR}/controller/src/qp)
target_compile_definitions(test_qp_kernels PRIVATE ODILAB_QP_AVX2_OBJECT="${PROJECT_BINARY_DIR}/controller/CMakeFiles/odilab_controller.dir/src/qp/dense_kernels_avx2.cpp.o")

# The task-space controller: formulations per row, tasks, constraints, QP assembly.
odilab_add_gtest(test_controller
  SOURCES
    test_constraints.cpp
    test_constraint_formulation.cpp
    test_task_space_controller.cpp
    test_tasks.cpp
  LIBS odilab::controller odilab::plants)

# Distance to collision meshes read by the URDF loader (assimp, qhull) against brute force.
odilab_add_gtest(test_mesh_distance
  SOURCES test_mesh_distance.cpp
  LIBS odilab::controller odilab::plants)

# Signed distance between collision shapes: closed forms, FCL, the JVRC-1 convex hulls.
odilab_add_gtest(test_shape_distance
  SOURCES test_shape_distance.cpp ${PROJECT_SOURCE_DIR}/tests/support/new_counter.cpp
  LIBS odilab::controller)
target_include_directories(test_shape_distance PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The allocation test compiles the solver's sources itself, with Eigen's malloc guard
# (EIGEN_RUNTIME_NO_MALLOC) and assertions enabled even in Release builds. Not with sanitizers:
# its malloc interposer forwards to glibc's allocator while ASan replaces malloc and free, so
# blocks from one are freed by the other (the program crashes before main's tests run).
if(NOT ODILAB_SANITIZE)
  get_target_property(qp_sources odilab_controller SOURCES)
  get_target_property(qp_source_dir odilab_controller SOURCE_DIR)
  list(FILTER qp_sources INCLUDE REGEX "^src/qp/")
  list(TRANSFORM qp_sources PREPEND ${qp_source_dir}/)
  odilab_add_gtest(test_qp_no_malloc
    SOURCES test_qp_no_malloc.cpp constructed_qp.cpp ${qp_sources}
    LIBS odilab::core Eigen3::Eigen fmt::fmt)
  target_include_directories(test_qp_no_malloc PRIVATE ${qp_source_dir}/include)
  target_compile_definitions(test_qp_no_malloc PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(test_qp_no_malloc PRIVATE -UNDEBUG)
endif()
