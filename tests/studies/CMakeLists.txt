odilab_add_gtest(test_studies
  SOURCES
    test_bound_schedule.cpp
    test_closed_loop.cpp
    test_metrics.cpp
    test_margin_metrics.cpp
    test_scenario.cpp
    test_no_allocation.cpp
    test_verify.cpp
    test_verify_cli.cpp
    test_sweep_cli.cpp
    test_distributed_sweep_cli.cpp
    test_sweep_config.cpp
    test_tune.cpp
    test_simulation.cpp
    test_base_estimator.cpp
    test_arm_scenarios.cpp
    test_jvrc1_scenario.cpp
    test_jvrc1_collision.cpp
    test_study_cli.cpp
    ${PROJECT_SOURCE_DIR}/tests/support/new_counter.cpp
  LIBS odilab::studies nlohmann_json::nlohmann_json)
target_include_directories(test_studies PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# The CLI tests (verify, sweep, tune) run bin/odilab.
add_dependencies(test_studies odilab)
