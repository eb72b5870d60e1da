odilab_add_benchmark(bench_integrator SOURCES bench_integrator.cpp LIBS odilab::core)
