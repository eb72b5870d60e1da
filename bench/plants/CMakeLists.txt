# Benchmarks of the plants module: per-tick model cost and plant stepping against Simbody's
# own Runge-Kutta-Merson integrator.
odilab_add_benchmark(bench_robot_model
  SOURCES bench_robot_model.cpp ${PROJECT_SOURCE_DIR}/tests/support/new_counter.cpp
  LIBS odilab::plants)
target_include_directories(bench_robot_model PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_robot_model PRIVATE ODILAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
odilab_add_benchmark(bench_plant_stepping SOURCES bench_plant_stepping.cpp LIBS odilab::plants)
target_compile_definitions(bench_plant_stepping PRIVATE ODILAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
