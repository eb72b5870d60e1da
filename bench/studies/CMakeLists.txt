odilab_add_benchmark(bench_studies SOURCES bench_closed_loop.cpp LIBS odilab::studies)
odilab_add_benchmark(bench_arm_collision SOURCES bench_arm_collision.cpp LIBS odilab::studies)
# A timed program, not a Google Benchmark: the distribution of a sweep's case times for the
# scaling model of docs/sweep.md (bench/studies/scaling_model.py).
add_executable(sweep_case_times sweep_case_times.cpp)
target_link_libraries(sweep_case_times PRIVATE odilab::studies)
odilab_set_warnings(sweep_case_times)
odilab_add_benchmark(bench_humanoid SOURCES bench_humanoid.cpp LIBS odilab::studies)
