ffibvs_add_bench(bench_ibvs
  SOURCES bench_ibvs.cpp
  LIBS ffibvs_ibvs ffibvs_camera)
