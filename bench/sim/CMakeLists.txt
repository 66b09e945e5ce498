# Simulator benchmarks (docs/simulator.md): realtime factor of one landing, 1000 landings on
# 2 threads; and sim_landings, the tool that produced the landing statistics in the doc.
ffibvs_add_bench(bench_sim
  SOURCES bench_sim.cpp
  LIBS ffibvs_io ffibvs_sim)
target_compile_definitions(bench_sim PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sim_landings EXCLUDE_FROM_ALL sim_landings.cpp)
add_dependencies(benchmarks sim_landings)
target_link_libraries(sim_landings PRIVATE ffibvs_io ffibvs_sim ffibvs_warnings)
target_compile_definitions(sim_landings PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
