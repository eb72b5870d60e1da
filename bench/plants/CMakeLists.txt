# Benchmarks of the plants module: per-tick model cost and plant stepping against Simbody's
# own Runge-Kutta-Merson integrator.
odilab_add_benchmark(bench_robot_model
  SOURCES bench_robot_model.cpp ${PROJECT_SOURCE_DIR}/tests/support/new_counter.cpp
  LIBS odilab::plants)
target_include_directories(bench_robot_model PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
odilab_add_benchmark(bench_plant_stepping SOURCES bench_plant_stepping.cpp LIBS odilab::plants)
# A timed program, not a Google Benchmark: every plant integrator on the stiff cases at equal
# accuracy, in one process (docs/benchmarks.md, docs/plants.md).
add_executable(bench_plant_stiffness bench_plant_stiffness.cpp)
target_link_libraries(bench_plant_stiffness PRIVATE odilab::plants odilab::studies)
odilab_set_warnings(bench_plant_stiffness)
