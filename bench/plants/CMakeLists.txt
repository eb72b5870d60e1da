# Benchmarks of the plants module: per-tick model cost.
odilab_add_benchmark(bench_robot_model SOURCES bench_robot_model.cpp LIBS odilab::plants)
target_compile_definitions(bench_robot_model PRIVATE ODILAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
