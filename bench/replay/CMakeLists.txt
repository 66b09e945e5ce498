ffibvs_add_bench(bench_replay SOURCES bench_replay.cpp LIBS ffibvs_replay)
