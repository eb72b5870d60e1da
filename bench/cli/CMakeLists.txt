# Timed comparison of the whole `odilab viable-map` command, 1 thread against 2 threads:
# run bench/cli/viable_map_threads.sh [BINARY] [REPEATS] by hand (it is not a Google
# Benchmark program and is not registered in ctest).
