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

# landing_timeline: one landing tick by tick (truth, ours' deck estimate and forecast, the terminal
# phase's commits and wave-offs) as CSV, for scripts/plots/landing_timeline.py.
add_executable(landing_timeline EXCLUDE_FROM_ALL landing_timeline.cpp)
add_dependencies(benchmarks landing_timeline)
target_link_libraries(landing_timeline PRIVATE ffibvs_io ffibvs_sim ffibvs_warnings)

# deck_study: the deck-motion study of issue 18 (forecast vs baselines, attitude, pad velocity,
# NEES/NIS pooled over N landings, as JSON), run by scripts/deck_study.sh into reports/deck_motion/.
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
add_executable(deck_study EXCLUDE_FROM_ALL deck_study.cpp)
add_dependencies(benchmarks deck_study)
target_link_libraries(deck_study PRIVATE ffibvs_replay ffibvs_io ffibvs_sim nlohmann_json::nlohmann_json CLI11::CLI11 ffibvs_warnings)

# deck_filter_limit: the deck estimator's camera-only pad velocity with perfect inputs (true UAV
# motion, white camera fixes of the true relative position): the filter's own limit.
add_executable(deck_filter_limit EXCLUDE_FROM_ALL deck_filter_limit.cpp)
add_dependencies(benchmarks deck_filter_limit)
target_link_libraries(deck_filter_limit PRIVATE ffibvs_io ffibvs_sim CLI11::CLI11 ffibvs_warnings)
