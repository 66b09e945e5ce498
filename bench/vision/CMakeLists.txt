ffibvs_add_bench(bench_vision SOURCES bench_vision.cpp LIBS ffibvs_vision)
ffibvs_add_bench(bench_pad_pose SOURCES bench_pad_pose.cpp LIBS ffibvs_vision)
