# ffibvs_add_bench(<name> SOURCES ... LIBS ...): one Google Benchmark executable in build/bin.
function(ffibvs_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark_main ffibvs_warnings)
endfunction()

foreach(m camera ibvs estimation stack sim vision io replay tune)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
