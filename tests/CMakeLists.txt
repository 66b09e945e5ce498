# ffibvs_add_test(<name> SOURCES ... LIBS ...): one GoogleTest executable, registered with CTest.
function(ffibvs_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main ffibvs_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

foreach(m core stats camera ibvs estimation pad mission stack formats sim vision io replay tune campaign report tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()

# Fuzz smoke tests (docs/hardening.md): every harness of fuzz/ in one executable built with the
# normal compiler and the standalone driver; fuzz_smoke_<harness> runs the harness's corpus, then
# at most 2000 fixed-seed mutated inputs or 3 s. Label "fuzz". The harnesses are compiled as one
# unity translation unit (each lives in its own namespace): the headers are parsed once, ~15 s.
file(GLOB _fuzz_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
add_executable(fuzz_smoke ${_fuzz_sources} ${PROJECT_SOURCE_DIR}/fuzz/standalone_main.cpp)
set_target_properties(fuzz_smoke PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
set_source_files_properties(${PROJECT_SOURCE_DIR}/fuzz/standalone_main.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(fuzz_smoke PRIVATE ffibvs_io ffibvs_warnings)
target_compile_definitions(fuzz_smoke PRIVATE FFIBVS_FUZZ_COMBINED FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(fuzz_smoke PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
foreach(src IN LISTS _fuzz_sources)
  get_filename_component(h ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" h ${h})
  add_test(NAME fuzz_smoke_${h}
           COMMAND fuzz_smoke --harness ${h} --mutations 2000 --seconds 3 ${PROJECT_SOURCE_DIR}/fuzz/corpus/${h}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz_smoke_${h} PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()
