# The benchmarks are not part of the default build (the test command stays within CI's time):
# `cmake --build build --target benchmarks` builds them all, and scripts/bench.sh does it itself.
add_custom_target(benchmarks)

# ffibvs_add_bench(<name> SOURCES ... LIBS ...): one Google Benchmark executable in build/bin,
# built by the `benchmarks` target.
function(ffibvs_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} EXCLUDE_FROM_ALL ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark_main ffibvs_warnings)
  add_dependencies(benchmarks ${name})
endfunction()

foreach(m camera ibvs estimation stack sim vision io replay tune)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
