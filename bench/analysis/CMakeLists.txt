odilab_add_benchmark(bench_analysis SOURCES bench_analysis.cpp LIBS odilab::analysis)
