# libFuzzer harnesses, one per loader (docs/hardening.md; scripts/fuzz.sh builds and runs them).
# With clang: fuzz_<harness> are libFuzzer binaries (-fsanitize=fuzzer,address,undefined; the
# libraries are instrumented by the top-level CMakeLists.txt). With another compiler: the same
# names are built with the standalone driver (fuzz/standalone_main.cpp) instead.
# The CTest smoke tests fuzz_smoke_<harness> (any compiler) are registered by tests/CMakeLists.txt.
file(GLOB _fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(_libfuzzer OFF)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(_libfuzzer ON)
else()
  message(WARNING "FFIBVS_BUILD_FUZZ: libFuzzer needs clang (CMAKE_CXX_COMPILER=clang++); "
                  "building the harnesses with the standalone driver instead")
endif()

foreach(src IN LISTS _fuzz_sources)
  get_filename_component(name ${src} NAME_WE)
  if(_libfuzzer)
    add_executable(${name} ${src})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${name} ${src} standalone_main.cpp)
  endif()
  target_link_libraries(${name} PRIVATE ffibvs_io ffibvs_warnings)
  target_compile_definitions(${name} PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
