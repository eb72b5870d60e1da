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
    test_qp_infeasible.cpp
    test_qp_maros_meszaros.cpp
    test_qp_cli.cpp
    test_qp_text_format.cpp
    test_qp_warm_start.cpp
  LIBS odilab::controller PkgConfig::IPOPT NLopt::nlopt)

# The allocation test compiles the solver's sources itself, with Eigen's malloc guard
# (EIGEN_RUNTIME_NO_MALLOC) and assertions enabled even in Release builds. Not with sanitizers:
# its malloc interposer forwards to glibc's allocator while ASan replaces malloc and free, so
# blocks from one are freed by the other (the program crashes before main's tests run).
if(NOT ODILAB_SANITIZE)
  get_target_property(qp_sources odilab_controller SOURCES)
  get_target_property(qp_source_dir odilab_controller SOURCE_DIR)
  list(TRANSFORM qp_sources PREPEND ${qp_source_dir}/)
  odilab_add_gtest(test_qp_no_malloc
    SOURCES test_qp_no_malloc.cpp constructed_qp.cpp ${qp_sources}
    LIBS odilab::core Eigen3::Eigen fmt::fmt)
  target_include_directories(test_qp_no_malloc PRIVATE ${qp_source_dir}/include)
  target_compile_definitions(test_qp_no_malloc PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(test_qp_no_malloc PRIVATE -UNDEBUG)
endif()
