find_package(nlohmann_json REQUIRED)
# Fast unit tests (subprocess, Python discovery, run kinds, errors) and the figure tests, which
# run matplotlib (a few seconds per report), in two executables.
ffibvs_add_test(test_report SOURCES subprocess_test.cpp python_test.cpp report_errors_test.cpp
                LIBS ffibvs_report ffibvs_io ffibvs_sim nlohmann_json::nlohmann_json)
ffibvs_add_test(test_report_figures SOURCES report_test.cpp
                LIBS ffibvs_report ffibvs_io ffibvs_sim nlohmann_json::nlohmann_json)
target_compile_definitions(test_report_figures PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# End to end through the command line: a small `ffibvs sim`, then `ffibvs report` (every figure
# written), and a Python without matplotlib (exit code 2 and the fix in the message).
if(TARGET ffibvs)
  add_test(NAME Report.Cli.SimEndToEnd
           COMMAND ${CMAKE_COMMAND} -DFFIBVS=$<TARGET_FILE:ffibvs> -DSRC=${PROJECT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_e2e -DCASE=e2e -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
  add_test(NAME Report.Cli.NoMatplotlibExits2
           COMMAND ${CMAKE_COMMAND} -DFFIBVS=$<TARGET_FILE:ffibvs> -DSRC=${PROJECT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_nompl -DCASE=no_matplotlib -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
  set_tests_properties(Report.Cli.SimEndToEnd PROPERTIES TIMEOUT 120 SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
