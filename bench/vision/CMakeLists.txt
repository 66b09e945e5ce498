ffibvs_add_bench(bench_vision SOURCES bench_vision.cpp LIBS ffibvs_vision)
