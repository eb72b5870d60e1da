odilab_add_benchmark(bench_studies SOURCES bench_closed_loop.cpp LIBS odilab::studies)
