cmake_minimum_required(VERSION 3.20)
project(ffibvs VERSION 0.1.0 LANGUAGES CXX)

# ffibvs: vision-based autonomous landing of multirotors on a moving ship deck.
# Release by default; every target is C++20 and clean under -Wall -Wextra -Wpedantic.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(FFIBVS_BUILD_TESTS "Build the test suite" ON)
option(FFIBVS_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(FFIBVS_WERROR "Treat warnings as errors" OFF)
option(FFIBVS_BUILD_FUZZ "Build the fuzz harnesses of fuzz/ (libFuzzer with clang; docs/hardening.md)" OFF)

# libFuzzer build (scripts/fuzz.sh): every target is instrumented for coverage and checked by
# AddressSanitizer and UndefinedBehaviorSanitizer (a UB report aborts, so the fuzzer records it).
if(FFIBVS_BUILD_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(ffibvs_warnings INTERFACE)
target_compile_options(ffibvs_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(FFIBVS_WERROR)
  target_compile_options(ffibvs_warnings INTERFACE -Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# Each lib/ folder is one library target, ffibvs_<folder>, depending only on folders before it.
add_subdirectory(lib)
add_subdirectory(tools)

if(FFIBVS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(FFIBVS_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(FFIBVS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
